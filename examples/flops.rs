//! The floating-point work of the sparse Cholesky factor of one scene's
//! Hessian and the rate its numeric factorization reaches on this machine:
//! `cargo run --release --example flops -- [SCENE]` (default the paper's
//! sheet, `problems/bench/r290_flat.toml`). The flops are counted from the
//! supernodal structure of the ordering the solver uses (METIS)
//! (`w^3/3 + p w^2 + p^2 w` for a supernode of `w` columns and `p` rows
//! below them), by supernode width; the numeric factorization is timed once more at
//! that shift, on one thread.
use dcone::commands::load_model;
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymbolicCholeskyRaw, SymmetricOrdering};
use faer::Side;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    rayon::ThreadPoolBuilder::new().num_threads(1).build_global()?;
    let path = std::env::args().nth(1).unwrap_or("problems/bench/r290_flat.toml".into());
    let (_scene, model, x) = load_model(std::path::Path::new(&path), None, None)?;
    let p = dcone::minimize::Problem::new(&model, dcone::minimize::TipMode::Axis);
    let mut h = p.hessian(&x);
    let s = h.symbolic();
    let order = dcone::ordering::vertex_order(s, &x);
    let (fwd, inv) = dcone::ordering::permutation(&order);
    let perm = PermRef::new_checked(&fwd, &inv, fwd.len());
    let sym = factorize_symbolic_cholesky(s, Side::Lower, SymmetricOrdering::Custom(perm), Default::default()).map_err(|e| anyhow::anyhow!("{e:?}"))?;
    let SymbolicCholeskyRaw::Supernodal(sn) = sym.raw() else { anyhow::bail!("a supernodal factor expected") };
    let (begin, end) = (sn.supernode_begin(), sn.supernode_end());
    let (mut flops, mut nnz) = (0f64, 0f64);
    let mut by_width = [0f64; 6];
    for k in 0..sn.n_supernodes() {
        let (width, below) = ((end[k] - begin[k]) as usize, sn.supernode(k).pattern().len());
        let f = dcone::sparse_cholesky::supernode_flops(width, below);
        let (w, rows) = (width as f64, below as f64);
        flops += f;
        nnz += w * (w + 1.0) / 2.0 + rows * w;
        let bin = match width {
            0..=8 => 0,
            9..=32 => 1,
            33..=128 => 2,
            129..=512 => 3,
            513..=2048 => 4,
            _ => 5,
        };
        by_width[bin] += f;
    }
    println!("{} unknowns, {} supernodes, {:.1}M values in the factor (unrelaxed), {:.3e} flops", h.ncols(), sn.n_supernodes(), nnz / 1e6, flops);
    let share: Vec<String> = ["<= 8", "9-32", "33-128", "129-512", "513-2048", "> 2048"].iter().zip(by_width).map(|(w, f)| format!("{w}: {:.0} %", 100.0 * f / flops)).collect();
    println!("flops by supernode width: {}", share.join(", "));
    let mut chol = dcone::sparse_cholesky::Cholesky::default();
    // the smallest shift of ten times the last that factorizes (0 first)
    let scale = dcone::minimize::newton::diagonal_scale(&h);
    let shift = std::iter::once(0.0)
        .chain((0..24).map(|k| 1e-12 * scale * 10f64.powi(k)))
        .find(|&s| chol.factor(&mut h, s, &x))
        .ok_or_else(|| anyhow::anyhow!("no shift made the Hessian factorizable"))?;
    let t = Instant::now();
    anyhow::ensure!(chol.factor(&mut h, shift, &x), "the factorization failed");
    let secs = t.elapsed().as_secs_f64();
    println!("numeric factorization {secs:.2} s: {:.1} GFlop/s on one thread (shift {shift:.3e}, {:.1e} of the mean diagonal)", flops / secs / 1e9, shift / scale);
    Ok(())
}
