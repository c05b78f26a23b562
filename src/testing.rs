//! The shared finite-difference checker, run beside every term and on the
//! whole model (LAMMPS' `numdiff` idea): the gradient against the energy and
//! the Hessian-vector product against the gradient, along random directions,
//! and the assembled Hessian against the Hessian-vector product.
use crate::energy::Term;
use crate::model::sparse_matvec;
use crate::rng::SplitMix64;

/// Relative errors of one check.
#[derive(Clone, Copy, Debug, Default)]
pub struct FdReport {
    /// |g.v - dE/dt| / max(|g.v|, scale)
    pub gradient: f64,
    /// |Hv - dg/dt| / max(|Hv|, scale)
    pub hvp: f64,
    /// |H_assembled v - Hv| / max(|Hv|, scale)
    pub assembled: f64,
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|a| a * a).sum::<f64>().sqrt()
}

fn axpy(x: &[f64], t: f64, v: &[f64]) -> Vec<f64> {
    x.iter().zip(v).map(|(a, b)| a + t * b).collect()
}

/// Fourth-order central difference of `f` along `v` with step `h`.
fn d4(f: &dyn Fn(&[f64]) -> Vec<f64>, x: &[f64], v: &[f64], h: f64) -> Vec<f64> {
    let [a, b, c, d] = [2.0, 1.0, -1.0, -2.0].map(|s| f(&axpy(x, s * h, v)));
    (0..a.len()).map(|i| (-a[i] + 8.0 * b[i] - 8.0 * c[i] + d[i]) / (12.0 * h)).collect()
}

/// Checks a term at `x` along a random direction (seeded) of unit-size
/// components; `h` is the finite-difference step (sigma). Directions are
/// zero on vertices listed in `fixed`.
pub fn check_term(term: &dyn Term, x: &[f64], seed: u64, h: f64) -> FdReport {
    let n = x.len();
    let mut rng = SplitMix64::new(seed);
    let v: Vec<f64> = (0..n).map(|_| rng.uniform_pm1()).collect();
    let grad = |y: &[f64]| {
        let mut g = vec![0.0; n];
        term.energy_gradient(y, &mut g);
        g
    };
    let g0 = grad(x);
    let gv: f64 = g0.iter().zip(&v).map(|(a, b)| a * b).sum();
    let de = d4(&|y: &[f64]| vec![term.energy(y)], x, &v, h)[0];
    let scale_g = norm(&g0) * norm(&v) * 1e-8 + 1e-12;
    let mut hv = vec![0.0; n];
    term.hvp(x, &v, &mut hv);
    let dg = d4(&grad, x, &v, h);
    let err: Vec<f64> = hv.iter().zip(&dg).map(|(a, b)| a - b).collect();
    let scale_h = norm(&hv).max(norm(&dg)) + 1e-9 * (1.0 + norm(&g0));
    let mut trip = Vec::new();
    term.hessian_blocks(x, &mut trip);
    let hmat = crate::energy::hessian::assemble(n / 3, &trip, None);
    let hv2 = sparse_matvec(&hmat, &v);
    let err2: Vec<f64> = hv.iter().zip(&hv2).map(|(a, b)| a - b).collect();
    FdReport {
        gradient: (gv - de).abs() / gv.abs().max(scale_g),
        hvp: norm(&err) / scale_h,
        assembled: norm(&err2) / (norm(&hv) + 1e-12),
    }
}
