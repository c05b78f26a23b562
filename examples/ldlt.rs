//! Time of the numeric `L L^T` and `L D L^T` factorizations of a run's
//! Hessian (made definite by a shift), one after the other in turn:
//! `cargo run --release --example ldlt -- DIR [ROUNDS]` reads DIR's checkpoint.
use dcone::continuation::output::read_checkpoint;
use std::path::PathBuf;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let dir = args.next().ok_or_else(|| anyhow::anyhow!("usage: ldlt DIR [ROUNDS]"))?;
    let rounds: usize = args.next().map_or(Ok(5), |r| r.parse())?;
    let state = read_checkpoint(&PathBuf::from(&dir).join("checkpoint.json"))?;
    let model = dcone::scene::build::build_model(&state.scene);
    model.refresh(&state.x);
    let mut h = model.assemble_hessian(&state.x, None);
    let shift = 1e-3 * dcone::minimize::newton::diagonal_scale(&h);
    let mut chol = dcone::sparse_cholesky::Cholesky::default();
    anyhow::ensure!(chol.factor(&mut h, shift, &state.x), "not definite");
    let (mut llt, mut ldlt) = (Vec::new(), Vec::new());
    for _ in 0..rounds {
        let t = Instant::now();
        anyhow::ensure!(chol.factor(&mut h, shift, &state.x));
        llt.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        anyhow::ensure!(chol.factor_ldlt(&mut h, shift, &state.x) && chol.negative_pivots() == Some(0));
        ldlt.push(t.elapsed().as_secs_f64());
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (a, b) = (median(&mut llt), median(&mut ldlt));
    println!("{} unknowns, factor {} values: L L^T {:.1} ms, L D L^T {:.1} ms ({:.3}x), medians of {rounds}", h.ncols(), chol.factor_nnz(), 1e3 * a, 1e3 * b, b / a);
    Ok(())
}
