//! The second-order check: the lowest eigenvalues of the Hessian at an
//! equilibrium, on the free coordinates, so that a saddle is reported as a
//! saddle.
//!
//! Method: Lanczos (full reorthogonalization) on the shift-inverted operator
//! `(H + s I)^-1`, factorized once by sparse Cholesky with the smallest shift
//! `s >= 0` that makes it positive definite; its largest eigenvalue `theta`
//! gives `lambda_min = 1/theta - s` in a few dozen products, where Lanczos on
//! `H` itself would need thousands (the spectrum spans 1e-2 to 1e7).
//!
//! Rotation about the z axis: the sheet's energy is invariant under it, the
//! smooth ring too, and the discrete ring nearly (its eigenvalue moves between
//! about -0.12 and +0.3 along a loading branch at R = 20, R_h = 10). dcone
//! reports `lambda_min` on the subspace orthogonal to the rigid rotation of
//! the sheet (the physically meaningful stability), `lambda_rotation`, the
//! Rayleigh quotient of the rigid rotation itself, and `lambda_min_all`, the
//! lowest eigenvalue with nothing projected out.
use crate::minimize::newton::diagonal_scale;
use crate::sparse_cholesky::Cholesky;
use crate::minimize::problem::{dot, Problem};
use crate::rng::SplitMix64;
use nalgebra::{DMatrix, SymmetricEigen};
use serde::Serialize;

#[derive(Clone, Debug, Serialize)]
pub struct Stability {
    /// Lowest eigenvalue orthogonal to the rigid rotation about z.
    pub lambda_min: f64,
    /// Lowest eigenvalue with nothing projected out.
    pub lambda_min_all: f64,
    /// Rayleigh quotient of the rigid rotation about z (0 for an exact symmetry).
    pub lambda_rotation: f64,
    /// Shift used for the factorization.
    pub shift: f64,
    /// Lanczos steps.
    pub steps: usize,
    /// The eigenvector of `lambda_min` (unit norm), for snapshots of the mode.
    #[serde(skip)]
    pub mode: Vec<f64>,
}

impl Stability {
    /// True when an eigenvalue orthogonal to the rotation is negative beyond `tol`.
    pub fn is_saddle(&self, tol: f64) -> bool {
        self.lambda_min < -tol
    }
}

/// The rigid rotation about z on the free coordinates, unit norm.
pub fn rotation_mode(p: &Problem, x: &[f64]) -> Vec<f64> {
    let mut r: Vec<f64> = x.chunks_exact(3).flat_map(|c| [-c[1], c[0], 0.0]).collect();
    p.project(&mut r);
    let n = dot(&r, &r).sqrt();
    r.iter_mut().for_each(|v| *v /= n.max(1e-300));
    r
}

fn largest_ritz(alpha: &[f64], beta: &[f64]) -> f64 {
    let k = alpha.len();
    let t = DMatrix::from_fn(k, k, |i, j| if i == j { alpha[i] } else if i + 1 == j || j + 1 == i { beta[i.min(j)] } else { 0.0 });
    SymmetricEigen::new(t).eigenvalues.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Largest eigenpair of a symmetric operator on the range of `project`.
fn lanczos_max(n: usize, steps: usize, op: &dyn Fn(&[f64]) -> Vec<f64>, project: &dyn Fn(&mut [f64])) -> (f64, Vec<f64>, usize) {
    let mut rng = SplitMix64::new(12345);
    let mut q: Vec<f64> = (0..n).map(|_| rng.uniform_pm1()).collect();
    project(&mut q);
    let qn = dot(&q, &q).sqrt();
    q.iter_mut().for_each(|v| *v /= qn);
    let mut basis: Vec<Vec<f64>> = vec![q];
    let mut alpha = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let mut last_theta = f64::NAN;
    for j in 0..steps.min(n) {
        let mut w = op(&basis[j]);
        project(&mut w);
        let a = dot(&w, &basis[j]);
        alpha.push(a);
        // full reorthogonalization (twice is enough)
        for _ in 0..2 {
            for b in &basis {
                let c = dot(&w, b);
                w.iter_mut().zip(b).for_each(|(wi, bi)| *wi -= c * bi);
            }
        }
        let bn = dot(&w, &w).sqrt();
        if bn < 1e-12 * a.abs().max(1e-300) || j + 1 == steps.min(n) {
            break;
        }
        // converged: the largest Ritz value stopped moving (checked every 4 steps)
        if j >= 8 && j % 4 == 0 {
            let theta = largest_ritz(&alpha, &beta);
            if (theta - last_theta).abs() <= 1e-11 * theta.abs() {
                break;
            }
            last_theta = theta;
        }
        beta.push(bn);
        basis.push(w.iter().map(|v| v / bn).collect());
    }
    let k = alpha.len();
    let t = DMatrix::from_fn(k, k, |i, j| if i == j { alpha[i] } else if i + 1 == j || j + 1 == i { beta[i.min(j)] } else { 0.0 });
    let eig = SymmetricEigen::new(t);
    let (imax, theta) = eig.eigenvalues.iter().enumerate().fold((0, f64::NEG_INFINITY), |m, (i, &v)| if v > m.1 { (i, v) } else { m });
    let y = eig.eigenvectors.column(imax);
    let mut v = vec![0.0; n];
    for (c, b) in basis.iter().take(k).enumerate() {
        v.iter_mut().zip(b).for_each(|(vi, bi)| *vi += y[c] * bi);
    }
    (theta, v, k)
}

/// The lowest eigenvalues of the Hessian at `x` (see the module docs).
pub fn analyze(p: &Problem, x: &[f64]) -> Result<Stability, String> {
    analyze_with(p, x, true)
}

/// As [`analyze`]; without `all`, `lambda_min_all` is not computed (NaN), which halves the work.
pub fn analyze_with(p: &Problem, x: &[f64], all: bool) -> Result<Stability, String> {
    analyze_factored(p, x, all).map(|(s, _)| s)
}

/// As [`analyze_with`], also returning the Cholesky factor of `H + shift I`
/// it used (the exact Hessian when `shift` is 0), for tangent predictors.
pub fn analyze_factored(p: &Problem, x: &[f64], all: bool) -> Result<(Stability, Cholesky), String> {
    if !p.free.iter().any(|&f| f) {
        return Err("no free coordinates".into());
    }
    let h = p.hessian(x);
    if h.val().iter().any(|v| !v.is_finite()) {
        return Err(format!("the Hessian is not finite: {}", p.model.describe_non_finite(x)));
    }
    let n = x.len();
    let mut chol = Cholesky::default();
    let diag = diagonal_scale(&h);
    let mut shift = 0.0;
    // 1e-6 diag * 4^15 = 1.07e3 diag: a bounded schedule
    for tries in 0.. {
        p.count_factorization();
        if chol.factor(&h, shift, x) {
            break;
        }
        shift = if shift == 0.0 { 1e-6 * diag.max(1e-300) } else { 4.0 * shift };
        if tries >= 16 || !(shift <= 1e3 * diag) {
            return Err(format!("the Hessian did not become positive definite with shifts up to {shift:e}"));
        }
    }
    let chol = std::cell::RefCell::new(chol);
    let op = |v: &[f64]| {
        let mut w = v.to_vec();
        chol.borrow_mut().solve(&mut w);
        w
    };
    let r = rotation_mode(p, x);
    let mut hr = vec![0.0; n];
    p.hvp(x, &r, &mut hr);
    let lambda_rotation = dot(&r, &hr);
    let steps = 40;
    let proj_free = |v: &mut [f64]| p.project(v);
    let proj_rot = |v: &mut [f64]| {
        p.project(v);
        let c = dot(v, &r);
        v.iter_mut().zip(&r).for_each(|(vi, ri)| *vi -= c * ri);
    };
    let theta_all = if all { lanczos_max(n, steps, &op, &proj_free).0 } else { f64::NAN };
    let (theta, mode, k) = lanczos_max(n, steps, &op, &proj_rot);
    let stability = Stability { lambda_min: 1.0 / theta - shift, lambda_min_all: 1.0 / theta_all - shift, lambda_rotation, shift, steps: k, mode };
    Ok((stability, chol.into_inner()))
}
