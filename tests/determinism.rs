//! Results are bit-identical for any number of threads.
mod common;
use common::*;

#[test]
fn energy_gradient_hvp_and_hessian_are_bit_identical_across_thread_counts() {
    let sc = scene("radius = 20.0", "");
    let (model, x) = case_model("c_fold", &sc);
    let v: Vec<f64> = (0..x.len()).map(|i| ((i * 7919) % 101) as f64 / 101.0 - 0.5).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            let mut g = vec![0.0; x.len()];
            let e = model.energy_gradient(&x, &mut g);
            let mut hv = vec![0.0; x.len()];
            model.hvp(&x, &v, &mut hv);
            let h = model.hessian(&x);
            (e.to_bits(), g.iter().map(|a| a.to_bits()).collect::<Vec<_>>(), hv.iter().map(|a| a.to_bits()).collect::<Vec<_>>(), h.val().iter().map(|a| a.to_bits()).collect::<Vec<_>>(), model.energy(&x).to_bits())
        })
    };
    let base = run(1);
    for t in [2, 3, 5] {
        assert!(run(t) == base, "{t} threads differ from 1 thread");
    }
}
