//! Time of a solve with the sparse Cholesky factor of a run's Hessian, its
//! values in double and in single precision (`Cholesky::demote`):
//! `cargo run --release --example solve32 -- DIR [geometric]` reads DIR's checkpoint
//! (`geometric`: the geometric nested dissection instead of the solver's METIS order);
//! with `KERNELS=1` it also times the sweeps alone against faer's solve on
//! faer's own factor of the same matrix.
use dcone::continuation::output::read_checkpoint;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let dir = std::env::args().nth(1).ok_or_else(|| anyhow::anyhow!("usage: solve32 DIR"))?;
    let state = read_checkpoint(&PathBuf::from(&dir).join("checkpoint.json"))?;
    let model = dcone::scene::build::build_model(&state.scene);
    model.refresh(&state.x);
    let mut h = model.assemble_hessian(&state.x, None);
    let scale = dcone::minimize::newton::diagonal_scale(&h);
    // the solver's ordering (METIS), or with `geometric` the geometric nested dissection
    let geometric = std::env::args().nth(2).as_deref() == Some("geometric");
    let mut chol = if geometric {
        dcone::sparse_cholesky::Cholesky::with_order(dcone::ordering::vertex_order_with(h.symbolic(), &state.x, dcone::ordering::LEAF))
    } else {
        dcone::sparse_cholesky::Cholesky::default()
    };
    anyhow::ensure!(chol.factor(&mut h, 1e-3 * scale, &state.x), "not definite");
    let n = h.ncols();
    let b: Vec<f64> = (0..n).map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0).collect();
    let time = |chol: &mut dcone::sparse_cholesky::Cholesky| -> (f64, Vec<f64>) {
        let mut y = b.clone();
        chol.solve(&mut y);
        let t = Instant::now();
        for _ in 0..20 {
            y.copy_from_slice(&b);
            chol.solve(&mut y);
        }
        (t.elapsed().as_secs_f64() / 20.0, y)
    };
    if std::env::var_os("KERNELS").is_some() {
        kernels(&h, &state.x);
    }
    let (t64, y64) = time(&mut chol);
    let t = Instant::now();
    chol.demote();
    let td = t.elapsed().as_secs_f64();
    let (t32, y32) = time(&mut chol);
    let err = y32.iter().zip(&y64).fold(0.0f64, |m, (p, q)| m.max((p - q).abs())) / y64.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    println!("{} unknowns, factor {} values: solve f64 {:.1} ms, f32 {:.1} ms ({:.2}x), demote {:.1} ms, relative difference {err:.2e}", n, chol.factor_nnz(), 1e3 * t64, 1e3 * t32, t64 / t32, 1e3 * td);
    Ok(())
}

/// The kernels alone on faer's factor of the same matrix: faer's solve, the
/// double-precision sweeps and the single-precision ones.
fn kernels(h0: &faer::sparse::SparseColMat<u32, f64>, x: &[f64]) {
    let mut h = h0.clone();
    let scale = dcone::minimize::newton::diagonal_scale(&h);
    let (cp, ri) = (h0.symbolic().col_ptr().to_vec(), h0.symbolic().row_idx().to_vec());
    for c in 0..cp.len() - 1 {
        for k in cp[c] as usize..cp[c + 1] as usize {
            if ri[k] as usize == c {
                h.val_mut()[k] += 1e-3 * scale;
            }
        }
    }
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymbolicCholeskyRaw, SymmetricOrdering};
    use faer::{Conj, Par, Side};
    let order = dcone::ordering::vertex_order(h.symbolic(), x);
    let (f, i) = dcone::ordering::permutation(&order);
    let sym = factorize_symbolic_cholesky(h.symbolic(), Side::Lower, SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(&f, &i, f.len())), Default::default()).unwrap();
    let mut val = vec![0.0; sym.len_val()];
    let mut work = MemBuffer::new(sym.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
    sym.factorize_numeric_llt(&mut val, h.as_ref(), Side::Lower, Default::default(), Par::Seq, MemStack::new(&mut work), Default::default()).unwrap();
    let SymbolicCholeskyRaw::Supernodal(sn) = sym.raw() else { panic!() };
    let ns = sn.n_supernodes();
    let widths: Vec<usize> = (0..ns).map(|s| (sn.supernode_end()[s] - sn.supernode_begin()[s]) as usize).collect();
    let big = widths.iter().filter(|&&w| w >= 32).count();
    println!("{ns} supernodes, mean width {:.1}, {big} of width >= 32 holding {:.0} % of the values", widths.iter().sum::<usize>() as f64 / ns as f64,
        100.0 * (0..ns).filter(|&s| widths[s] >= 32).map(|s| (sn.col_ptr_for_val()[s + 1] - sn.col_ptr_for_val()[s]) as f64).sum::<f64>() / val.len() as f64);
    let tri: f64 = widths.iter().map(|&w| (w * (w + 1) / 2) as f64).sum();
    println!("{:.0} % of the values in the diagonal blocks' triangles", 100.0 * tri / val.len() as f64);
    let n = h.ncols();
    let b: Vec<f64> = (0..n).map(|k| ((k * 7919) % 101) as f64 / 50.0 - 1.0).collect();
    let mut sw = MemBuffer::new(sym.solve_in_place_scratch::<f64>(1, Par::Seq));
    let mut y = b.clone();
    let t = Instant::now();
    for _ in 0..10 {
        y.copy_from_slice(&b);
        LltRef::new(&sym, &val).solve_in_place_with_conj(Conj::No, faer::MatMut::from_column_major_slice_mut(&mut y, n, 1), Par::Seq, MemStack::new(&mut sw));
    }
    let tf = t.elapsed().as_secs_f64() / 10.0;
    let mut tmp = Vec::new();
    let t = Instant::now();
    for _ in 0..10 {
        y.copy_from_slice(&b);
        dcone::mixed_solve::solve_permuted(sn, &val, &mut y, &mut tmp);
    }
    let t64 = t.elapsed().as_secs_f64() / 10.0;
    let v32: Vec<f32> = val.iter().map(|&v| v as f32).collect();
    let t = Instant::now();
    for _ in 0..10 {
        y.copy_from_slice(&b);
        dcone::mixed_solve::solve_permuted(sn, &v32, &mut y, &mut tmp);
    }
    let t32 = t.elapsed().as_secs_f64() / 10.0;
    println!("faer {:.1} ms, sweeps f64 {:.1} ms, sweeps f32 {:.1} ms", 1e3 * tf, 1e3 * t64, 1e3 * t32);
}
