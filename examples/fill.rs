//! The sparse Cholesky's fill and numeric time for fill-reducing orderings
//! of one run's Hessian (a tool for choosing the ordering):
//! `cargo run --release --example fill -- DIR [LEAF ...]` reads DIR's
//! checkpoint, assembles the Hessian at its state and factorizes it with the
//! geometric nested dissection at each leaf size (default `ordering::LEAF`), each with
//! faer's default supernode relaxation and with a stricter one, with METIS'
//! nested dissection (the solver's ordering) and with faer's AMD.
use dcone::continuation::output::read_checkpoint;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering};
use faer::sparse::linalg::SymbolicSupernodalParams;
use faer::{Par, Side};
use std::path::PathBuf;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(!args.is_empty(), "usage: fill DIR [LEAF ...]");
    let state = read_checkpoint(&PathBuf::from(&args[0]).join("checkpoint.json"))?;
    let leaves: Vec<usize> = if args.len() > 1 { args[1..].iter().map(|a| a.parse().expect("a leaf size")).collect() } else { vec![dcone::ordering::LEAF] };
    let model = dcone::scene::build::build_model(&state.scene);
    model.refresh(&state.x);
    let mut h = model.assemble_hessian(&state.x, None);
    // shifted to be definite wherever the state is a saddle
    let scale = dcone::minimize::newton::diagonal_scale(&h);
    let s = h.symbolic().to_owned().map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let (cp, ri) = (s.col_ptr(), s.row_idx());
    let diagonal: Vec<usize> = (0..cp.len() - 1).filter_map(|c| (cp[c] as usize..cp[c + 1] as usize).find(|&k| ri[k] as usize == c)).collect();
    diagonal.iter().for_each(|&k| h.val_mut()[k] += 1e-3 * scale);
    println!("{} vertices, Hessian {} stored values", s.ncols() / 3, ri.len());
    let strict: &[(usize, f64)] = &[(4, 1.0), (16, 0.3), (48, 0.1), (usize::MAX, 0.05)];
    let mut variants: Vec<(String, Option<Vec<u32>>, Option<&[(usize, f64)]>)> = Vec::new();
    for &leaf in &leaves {
        let t = Instant::now();
        let order = dcone::ordering::vertex_order_with(s.as_ref(), &state.x, leaf);
        println!("  nested dissection, leaf {leaf}: order {:.2} s", t.elapsed().as_secs_f64());
        variants.push((format!("nd leaf {leaf}"), Some(order.clone()), None));
        variants.push((format!("nd leaf {leaf} strict relax"), Some(order), Some(strict)));
    }
    let t = Instant::now();
    if let Some(order) = dcone::ordering::metis_order(s.as_ref()) {
        println!("  METIS nested dissection: order {:.2} s", t.elapsed().as_secs_f64());
        variants.push(("metis".into(), Some(order), None));
    }
    variants.push(("amd".into(), None, None));
    for (name, order, relax) in variants {
        let t = Instant::now();
        let perm = order.as_ref().map(|o| dcone::ordering::permutation(o));
        let ordering = match &perm {
            Some((f, i)) => SymmetricOrdering::Custom(PermRef::new_checked(f, i, f.len())),
            None => SymmetricOrdering::Amd,
        };
        let mut params = CholeskySymbolicParams::default();
        if let Some(r) = relax {
            params.supernodal_params = SymbolicSupernodalParams { relax: Some(r) };
        }
        let sym = factorize_symbolic_cholesky(s.as_ref(), Side::Lower, ordering, params).map_err(|e| anyhow::anyhow!("{e:?}"))?;
        let t_sym = t.elapsed().as_secs_f64();
        let req = sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default());
        let mut work = MemBuffer::new(req);
        let mut val = vec![0.0; sym.len_val()];
        let t = Instant::now();
        let ok = sym.factorize_numeric_llt(&mut val, h.as_ref(), Side::Lower, LltRegularization::default(), Par::Seq, MemStack::new(&mut work), Default::default()).is_ok();
        println!(
            "{name:>28}: factor {:>11} values ({:.0} MB), {:.3e} flops, scratch {:.0} MB, symbolic {t_sym:.2} s, numeric {:.2} s{}",
            sym.len_val(),
            sym.len_val() as f64 * 8e-6,
            dcone::sparse_cholesky::factor_flops(&sym),
            req.size_bytes() as f64 * 1e-6,
            t.elapsed().as_secs_f64(),
            if ok { "" } else { " (not definite)" }
        );
    }
    Ok(())
}
