//! The second-order check: the lowest eigenvalues of the Hessian at an
//! equilibrium, on the free coordinates, so that a saddle is reported as a
//! saddle.
//!
//! Method: Lanczos (full reorthogonalization) on the inverse Hessian,
//! factorized once by an unpivoted `L D L^T`, whose pivots give the
//! Hessian's inertia (Sylvester's law): with none negative `H` is positive
//! definite (the largest eigenvalue `theta` of its inverse gives `lambda_min
//! = 1/theta`); else the most negative `theta` gives the negative eigenvalue
//! nearest zero (on an indefinite Hessian `lambda_min` is that one, the
//! eigenvalue that crossed); else, where the `L D L^T` is inaccurate, as
//! `(H + s I)^-1` with a shift `s` that makes it definite. A few dozen
//! solves, where Lanczos on `H` itself would need thousands of products
//! (the spectrum spans 1e-2 to 1e7); converged on the Ritz residual.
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

#[derive(Clone, Debug, Serialize, serde::Deserialize)]
pub struct Stability {
    /// Lowest eigenvalue orthogonal to the rigid rotation about z; where the
    /// Hessian is indefinite and its `L D L^T` serves, the negative
    /// eigenvalue nearest zero (the one that crossed; below -1e-8, else the
    /// lowest from a shifted factorization).
    pub lambda_min: f64,
    /// Lowest eigenvalue with nothing projected out.
    pub lambda_min_all: f64,
    /// Rayleigh quotient of the rigid rotation about z (0 for an exact symmetry).
    pub lambda_rotation: f64,
    /// Shift used for the factorization.
    pub shift: f64,
    /// Lanczos steps.
    pub steps: usize,
    /// Relative Ritz residual of `lambda_min`'s eigenpair (converged below 1e-9).
    pub residual: f64,
    /// The eigenvector of `lambda_min` (unit norm), for snapshots of the mode.
    #[serde(skip)]
    pub mode: Vec<f64>,
}

/// Eigenvalues within this of zero are zero to the Hessian's round-off: a
/// sparse factorization of a Hessian whose spectrum reaches 1e7 (R = 100
/// and the paper's sheet) resolves an eigenvalue to about `eps |H|` = 2e-9,
/// so a state is a saddle only below `-SADDLE_TOLERANCE`, and a mode with
/// `|lambda| <` this is neutral ([`Stability::is_neutral`]).
pub const SADDLE_TOLERANCE: f64 = 1e-8;

impl Stability {
    /// True when an eigenvalue orthogonal to the rotation is negative beyond `tol`.
    pub fn is_saddle(&self, tol: f64) -> bool {
        self.lambda_min < -tol
    }
    /// True when the lowest eigenpair is trusted and its eigenvalue is zero
    /// to round-off (`|lambda_min| < SADDLE_TOLERANCE`): a numerically
    /// neutral mode, which the tangent and the next trial's Newton steps
    /// leave alone ([`crate::minimize::neutral`]).
    pub fn is_neutral(&self) -> bool {
        self.converged() && self.lambda_min.abs() < SADDLE_TOLERANCE && !self.mode.is_empty()
    }
    /// True when the Ritz residual of `lambda_min`'s eigenpair is at most
    /// [`TRUSTED_RESIDUAL`]: its value can be used (a stalled Lanczos reports
    /// some other eigenvalue of the soft cluster).
    pub fn converged(&self) -> bool {
        self.residual <= TRUSTED_RESIDUAL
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

/// The Ritz values (ascending) and vectors of the tridiagonal `alpha`, `beta`.
fn ritz(alpha: &[f64], beta: &[f64]) -> SymmetricEigen<f64, nalgebra::Dyn> {
    let k = alpha.len();
    let t = DMatrix::from_fn(k, k, |i, j| if i == j { alpha[i] } else if i + 1 == j || j + 1 == i { beta[i.min(j)] } else { 0.0 });
    SymmetricEigen::new(t)
}

/// Which Ritz value Lanczos converges: the largest (a positive definite
/// inverse: the lowest eigenvalue), or the most negative (an indefinite
/// inverse: the negative eigenvalue nearest zero).
#[derive(Copy, Clone, PartialEq)]
enum Wanted {
    Largest,
    MostNegative,
}

/// Relative Ritz residual `|op v - theta v| / |theta|` at which Lanczos stops.
const RESIDUAL: f64 = 1e-9;
/// The Ritz residual below which an eigenpair is trusted (a saddle's mode
/// confirmed, a value fed to the bracketing).
pub const TRUSTED_RESIDUAL: f64 = 1e-6;

/// One eigenpair of a symmetric operator on the range of `project`
/// (Lanczos with full reorthogonalization from a fixed random start),
/// converged when the Ritz residual of the wanted value, `beta_k |y_k|`,
/// is below [`RESIDUAL`] of it (checked every step; a stalled Ritz value
/// is not taken for a converged one). Returns the Ritz value, its vector,
/// the steps and the relative residual reached.
fn lanczos(n: usize, steps: usize, op: &dyn Fn(&[f64]) -> Vec<f64>, project: &dyn Fn(&mut [f64]), wanted: Wanted) -> (f64, Vec<f64>, usize, f64) {
    let mut rng = SplitMix64::new(12345);
    let mut q: Vec<f64> = (0..n).map(|_| rng.uniform_pm1()).collect();
    project(&mut q);
    let qn = dot(&q, &q).sqrt();
    q.iter_mut().for_each(|v| *v /= qn);
    let mut basis: Vec<Vec<f64>> = vec![q];
    let mut alpha = Vec::new();
    let mut beta: Vec<f64> = Vec::new();
    let pick = |e: &SymmetricEigen<f64, nalgebra::Dyn>| -> usize {
        let v = e.eigenvalues.as_slice();
        let better = |a: f64, b: f64| if wanted == Wanted::Largest { a > b } else { a < b };
        (0..v.len()).fold(0, |m, i| if better(v[i], v[m]) { i } else { m })
    };
    let mut residual = f64::INFINITY;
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
        let e = ritz(&alpha, &beta);
        let i = pick(&e);
        let theta = e.eigenvalues[i];
        residual = bn * e.eigenvectors[(j, i)].abs() / theta.abs().max(1e-300);
        // no negative Ritz value after 20 steps: none worth waiting for
        let hopeless = wanted == Wanted::MostNegative && j >= 20 && theta > 0.0;
        if residual <= RESIDUAL || hopeless || bn < 1e-12 * a.abs().max(1e-300) || j + 1 == steps.min(n) {
            break;
        }
        beta.push(bn);
        basis.push(w.iter().map(|v| v / bn).collect());
    }
    let e = ritz(&alpha, &beta);
    let i = pick(&e);
    let y = e.eigenvectors.column(i);
    let k = alpha.len();
    let mut v = vec![0.0; n];
    for (c, b) in basis.iter().take(k).enumerate() {
        v.iter_mut().zip(b).for_each(|(vi, bi)| *vi += y[c] * bi);
    }
    (e.eigenvalues[i], v, k, residual)
}

/// The lowest eigenvalues of the Hessian at `x` (see the module docs).
pub fn analyze(p: &Problem, x: &[f64]) -> Result<Stability, String> {
    analyze_with(p, x, true)
}

/// As [`analyze`]; without `all`, `lambda_min_all` is not computed (NaN), which halves the work.
pub fn analyze_with(p: &Problem, x: &[f64], all: bool) -> Result<Stability, String> {
    analyze_factored(p, x, all).map(|(s, _)| s)
}

/// As [`analyze_with`], also returning the factor (`L D L^T` or `L L^T`)
/// of `H + shift I` it used (the exact Hessian when `shift` is 0), for
/// tangent predictors.
pub fn analyze_factored(p: &Problem, x: &[f64], all: bool) -> Result<(Stability, Cholesky), String> {
    analyze_reusing(p, x, all, Cholesky::default())
}

/// As [`analyze_factored`], factorizing into `chol` (whose symbolic
/// analysis serves when the pattern is the same: one analysis for a run's
/// checks and minimizations).
///
/// One factorization in most cases: `H` by `L D L^T`; with no negative
/// pivot `H` is positive definite (Lanczos on `H^-1` gives the lowest
/// eigenvalue, well separated as `1/lambda`, and the factor serves the
/// tangent and the next minimization as a Cholesky factor would); else,
/// where the negative pivots are the rotation's alone (the count off the
/// rotation from the inertia of the bordered Hessian,
/// [`negative_off_rotation`]: with `pin_rotation` the discrete ring's
/// corrugation can make the pinned rotation itself unstable), Lanczos on
/// the compressed indefinite `H^-1` gives the lowest eigenvalue off the
/// rotation as on a definite one; else Lanczos on the indefinite `H^-1`
/// gives the negative eigenvalue nearest zero, the one that crossed, as
/// sharply, accepted when a solve's residual is small. Else (after a zero
/// pivot, the unshifted `L L^T` first; an inaccurate solve; a negative
/// value within the saddle tolerance) `H + s I` by Cholesky with the
/// smallest `s` of a schedule that works. A shift far above `|lambda|`
/// squeezes the soft eigenvalues together (`1/(lambda_i + s)`) so that
/// Lanczos cannot tell them apart: a saddle with `lambda =
/// -1e-5` beside a mode at `4e-4` under a shift of 1.7 (R = 100) was
/// reported as a minimum with `lambda = +4e-4`.
pub fn analyze_reusing(p: &Problem, x: &[f64], all: bool, chol: Cholesky) -> Result<(Stability, Cholesky), String> {
    let mut chol = chol;
    if !p.free.iter().any(|&f| f) {
        return Err("no free coordinates".into());
    }
    let mut h = p.hessian(x);
    if h.val().iter().any(|v| !v.is_finite()) {
        return Err(format!("the Hessian is not finite: {}", p.model.describe_non_finite(x)));
    }
    let n = x.len();
    let diag = diagonal_scale(&h);
    let r = rotation_mode(p, x);
    let mut hr = vec![0.0; n];
    p.hvp(x, &r, &mut hr);
    let lambda_rotation = dot(&r, &hr);
    let steps = 60;
    let proj_free = |v: &mut [f64]| p.project(v);
    let proj_rot = |v: &mut [f64]| {
        p.project(v);
        let c = dot(v, &r);
        v.iter_mut().zip(&r).for_each(|(vi, ri)| *vi -= c * ri);
    };
    // one unshifted L D L^T: by Sylvester's law of inertia its pivots say
    // whether H is positive definite (then its values serve as a Cholesky
    // factor's would) or has negative eigenvalues (an L L^T tried first
    // failed there, most often at its last supernode, at nearly the cost of
    // a whole factorization)
    p.count_factorization();
    let factored = chol.factor_ldlt(&mut h, 0.0, x);
    if factored && chol.negative_pivots() == Some(0) {
        // the Hessian is not needed past its factor: free it before the
        // Lanczos basis (up to 60 vectors of n values) is built
        drop(h);
        // its solves (Lanczos, then the tangent and Newton's first step) as an L L^T's
        chol.definite_to_llt();
        return Ok(definite(p, x, n, steps, chol, 0.0, all, lambda_rotation, &r, &proj_free, &proj_rot));
    }
    if factored && solves_accurately(&h, &mut chol) {
        // the indefinite inverse: definite off the rotation (by inertia),
        // its lowest eigenvalue there; else the negative eigenvalue nearest
        // zero, trusted when converged, confirmed by its Rayleigh quotient
        // and beyond the saddle tolerance (else the shifted factorization
        // below decides, which finds the lowest eigenvalue)
        let negative = chol.negative_pivots().unwrap_or(usize::MAX);
        let cell = std::cell::RefCell::new(std::mem::take(&mut chol));
        let found = {
            let (op, op_rot, r_inv_r) = compressed(&cell, &r);
            // definite off the rotation: the negative eigenvalue is the
            // pinned rotation's own (the discrete ring's corrugation against
            // the pin), and the lowest eigenvalue off it comes from this
            // factor as from a definite one. (A shifted factorization, tried
            // next otherwise, squeezed the soft eigenvalues together: at the
            // paper sheet's d-cone its checks stopped at 60 Lanczos steps,
            // residual 1e-3.)
            let definite_off = negative_off_rotation(negative, r_inv_r) == Some(0);
            let wanted = if definite_off { Wanted::Largest } else { Wanted::MostNegative };
            let (theta, mode, k, residual) = lanczos(n, steps, &op_rot, &proj_rot, wanted);
            let accepted = if definite_off {
                theta > 0.0 && residual <= TRUSTED_RESIDUAL
            } else {
                let mut hv = vec![0.0; n];
                p.hvp(x, &mode, &mut hv);
                confirms_saddle(theta, residual, dot(&mode, &hv))
            };
            accepted.then(|| {
                // the negative eigenvalue of everything nearest zero; where
                // Lanczos finds none, the saddle's own, or unknown (NaN)
                // where only the rotation is unstable
                let lambda_min_all = if all {
                    let t = lanczos(n, steps, &op, &proj_free, Wanted::MostNegative).0;
                    if t < 0.0 {
                        1.0 / t
                    } else if definite_off {
                        f64::NAN
                    } else {
                        1.0 / theta
                    }
                } else {
                    f64::NAN
                };
                Stability { lambda_min: 1.0 / theta, lambda_min_all, lambda_rotation, shift: 0.0, steps: k, residual, mode }
            })
        };
        chol = cell.into_inner();
        if let Some(stability) = found {
            chol.tag = Some(crate::sparse_cholesky::fingerprint(x, &p.free));
            return Ok((stability, chol));
        }
    }
    // the L D L^T met a zero pivot: the unshifted L L^T
    if !factored {
        p.count_factorization();
        if chol.factor(&mut h, 0.0, x) {
            drop(h);
            return Ok(definite(p, x, n, steps, chol, 0.0, all, lambda_rotation, &r, &proj_free, &proj_rot));
        }
    }
    // not a saddle beyond the tolerance, but singular to round-off (a
    // near-symmetry of the lattice, the crossing of a symmetry breaking):
    // a shift just above the tolerance makes it definite and keeps
    // 1/(lambda + s) far from the next eigenvalues, where the schedule
    // below (from 1e-6 diag, about 2 on the paper's sheet) squeezed them
    // together: there such checks stopped at 60 Lanczos steps and
    // reported the next eigenvalue, 2.3e-4 for 1e-10
    let small = 10.0 * SADDLE_TOLERANCE;
    if small < 1e-6 * diag {
        p.count_factorization();
        if chol.factor(&mut h, small, x) {
            drop(h);
            return Ok(definite(p, x, n, steps, chol, small, all, lambda_rotation, &r, &proj_free, &proj_rot));
        }
    }
    // 1e-6 diag * 4^15 = 1.07e3 diag: a bounded schedule
    let mut shift = 1e-6 * diag.max(1e-300);
    for tries in 0.. {
        p.count_factorization();
        if chol.factor(&mut h, shift, x) {
            break;
        }
        shift *= 4.0;
        if tries >= 16 || !(shift <= 1e3 * diag) {
            return Err(format!("the Hessian did not become positive definite with shifts up to {shift:e}"));
        }
    }
    drop(h);
    Ok(definite(p, x, n, steps, chol, shift, all, lambda_rotation, &r, &proj_free, &proj_rot))
}

type Op<'a> = Box<dyn Fn(&[f64]) -> Vec<f64> + 'a>;

/// The factor's inverse, and the inverse of the Hessian compressed to the
/// complement of the rotation `r`, exactly: `y = A^-1 b - (r.A^-1 b / r.A^-1 r) A^-1 r`;
/// and `r.A^-1 r`.
fn compressed<'a>(chol: &'a std::cell::RefCell<Cholesky>, r: &[f64]) -> (Op<'a>, Op<'a>, f64) {
    let solve = move |v: &[f64]| {
        let mut w = v.to_vec();
        chol.borrow_mut().solve(&mut w);
        w
    };
    let u = solve(r);
    let c = dot(r, &u);
    let r = r.to_vec();
    let op_rot = move |v: &[f64]| {
        let mut w = solve(v);
        if c.abs() > 0.0 && c.is_finite() {
            let a = dot(&r, &w) / c;
            w.iter_mut().zip(&u).for_each(|(wi, ui)| *wi -= a * ui);
        }
        w
    };
    (Box::new(solve), Box::new(op_rot), c)
}

/// The number of negative eigenvalues of a nonsingular symmetric `A` on
/// the complement of a vector `r`, from `A`'s own count (`negative`, the
/// negative pivots of its `L D L^T`) and `c = r.A^-1 r`: by Haynsworth's
/// inertia additivity on the bordered matrix `[[A, r], [r^T, 0]]`, whose
/// inertia is `In(A) + In(-c)` and also the compressed `A`'s plus one
/// positive and one negative eigenvalue, one fewer than `A`'s where `c <
/// 0`, as many where `c > 0`. None where `c` is zero or not finite.
fn negative_off_rotation(negative: usize, c: f64) -> Option<usize> {
    if !(c.is_finite() && c != 0.0) {
        return None;
    }
    if c < 0.0 {
        negative.checked_sub(1)
    } else {
        Some(negative)
    }
}

/// Lanczos on `(H + shift I)^-1`, factorized positive definite in `chol`:
/// the lowest eigenvalue off the rotation (and of everything, with `all`).
#[allow(clippy::too_many_arguments)]
fn definite(p: &Problem, x: &[f64], n: usize, steps: usize, chol: Cholesky, shift: f64, all: bool, lambda_rotation: f64, r: &[f64], proj_free: &dyn Fn(&mut [f64]), proj_rot: &dyn Fn(&mut [f64])) -> (Stability, Cholesky) {
    let cell = std::cell::RefCell::new(chol);
    let stability = {
        let (op, op_rot, _) = compressed(&cell, r);
        let theta_all = if all { lanczos(n, steps, &op, proj_free, Wanted::Largest).0 } else { f64::NAN };
        let (theta, mode, k, residual) = lanczos(n, steps, &op_rot, proj_rot, Wanted::Largest);
        Stability { lambda_min: 1.0 / theta - shift, lambda_min_all: 1.0 / theta_all - shift, lambda_rotation, shift, steps: k, residual, mode }
    };
    let mut chol = cell.into_inner();
    chol.tag = Some(crate::sparse_cholesky::fingerprint(x, &p.free));
    (stability, chol)
}

/// Whether a Ritz value `theta` of an indefinite inverse (its residual,
/// and its vector's Rayleigh quotient on the Hessian) confirms a saddle:
/// converged, negative curvature, below `-SADDLE_TOLERANCE`.
fn confirms_saddle(theta: f64, residual: f64, rayleigh: f64) -> bool {
    theta < 0.0 && residual <= TRUSTED_RESIDUAL && rayleigh < 0.0 && 1.0 / theta < -SADDLE_TOLERANCE
}

/// The lowest eigenpair of the Hessian on the fields the restricted
/// problem `p` keeps ([`Problem::restrict`]: those symmetric about the x
/// axis, `run.keep_mirror`), at `x`, from `chol`, the unshifted factor
/// (`L L^T` or `L D L^T`) of the full Hessian there that
/// [`analyze_reusing`] left, or its `L L^T` of `H + shift I`: no
/// factorization. Lanczos on the restricted inverse: from an indefinite `L D L^T`,
/// first for a negative eigenvalue (confirmed as in [`analyze_reusing`]:
/// converged, a negative Rayleigh quotient, below `-SADDLE_TOLERANCE`);
/// else for the largest inverse eigenvalue, the restricted Hessian's lowest
/// (less the shift). None when `chol` is no such factor, when Lanczos
/// does not converge, or when it finds a negative eigenvalue beyond the
/// tolerance that it cannot confirm (the caller then keeps the state a
/// saddle). `lambda_min_all` is left NaN.
pub fn restricted_lowest(p: &Problem, x: &[f64], chol: Cholesky) -> (Option<Stability>, Cholesky) {
    // a factor of a definite H + shift I, or an unshifted indefinite L D L^T
    let definite_shift = chol.factored_shift();
    if definite_shift.is_none() && !chol.unshifted() {
        return (None, chol);
    }
    let shift = definite_shift.unwrap_or(0.0);
    let n = x.len();
    let cell = std::cell::RefCell::new(chol);
    let found = {
        let op = |v: &[f64]| {
            let mut w = v.to_vec();
            cell.borrow_mut().solve(&mut w);
            w
        };
        let restrict = |v: &mut [f64]| p.restrict(v);
        let rayleigh = |m: &[f64]| {
            let mut hv = vec![0.0; n];
            p.hvp(x, m, &mut hv);
            dot(m, &hv)
        };
        // Ok(Some): a confirmed saddle of the symmetric fields; Ok(None): no
        // negative eigenvalue beyond the tolerance; Err: a negative Ritz
        // value beyond the tolerance that Lanczos did not confirm (not
        // converged, or a non-negative Rayleigh quotient), whose sector's
        // stability is then unknown, not the smallest positive eigenvalue
        let negative = if definite_shift.is_none() {
            let (theta, mode, k, residual) = lanczos(n, 60, &op, &restrict, Wanted::MostNegative);
            if theta < 0.0 && 1.0 / theta < -SADDLE_TOLERANCE {
                // (the Rayleigh quotient, a product, only for a negative value)
                if confirms_saddle(theta, residual, rayleigh(&mode)) {
                    Ok(Some(Stability { lambda_min: 1.0 / theta, lambda_min_all: f64::NAN, lambda_rotation: 0.0, shift: 0.0, steps: k, residual, mode }))
                } else {
                    Err(())
                }
            } else {
                Ok(None)
            }
        } else {
            Ok(None)
        };
        match negative {
            Err(()) => None,
            Ok(Some(saddle)) => Some(saddle),
            Ok(None) => {
                let (theta, mode, k, residual) = lanczos(n, 60, &op, &restrict, Wanted::Largest);
                (theta > 0.0 && residual <= TRUSTED_RESIDUAL)
                    .then(|| Stability { lambda_min: 1.0 / theta - shift, lambda_min_all: f64::NAN, lambda_rotation: 0.0, shift, steps: k, residual, mode })
            }
        }
    };
    (found, cell.into_inner())
}

/// True when the (indefinite, unpivoted) factor in `chol` solves `H y = b`
/// for a random `b` with a normwise backward error
/// `|H y - b| / (|H| |y| + |b|)` of at most 1e-12 (a stable solve gives
/// about 1e-16; `|H|` is bounded by the largest absolute column sum).
fn solves_accurately(h: &faer::sparse::SparseColMat<u32, f64>, chol: &mut Cholesky) -> bool {
    let n = h.ncols();
    let mut rng = SplitMix64::new(777);
    let b: Vec<f64> = (0..n).map(|_| rng.uniform_pm1()).collect();
    let mut y = b.clone();
    chol.solve(&mut y);
    let hy = crate::model::sparse_matvec(h, &y);
    let res: f64 = hy.iter().zip(&b).map(|(a, c)| (a - c) * (a - c)).sum::<f64>().sqrt();
    let h_norm = crate::model::symmetric_norm1(h);
    y.iter().all(|v| v.is_finite()) && res <= 1e-12 * (h_norm * dot(&y, &y).sqrt() + dot(&b, &b).sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The count of negative eigenvalues off `r` from the inertia rule
    /// against a dense eigendecomposition of the compressed matrix, over
    /// random symmetric matrices with zero to three negative eigenvalues
    /// and random directions, some nearly along a negative eigenvector.
    #[test]
    fn negative_off_rotation_matches_the_compressed_spectrum() {
        let mut rng = SplitMix64::new(2024);
        let n = 9;
        let mut cases = [0usize; 2];
        for case in 0..400 {
            let q = DMatrix::from_fn(n, n, |_, _| rng.uniform_pm1()).qr().q();
            let negatives = case % 4;
            let lambda: Vec<f64> = (0..n).map(|i| if i < negatives { -(0.01 + rng.uniform_pm1().abs()) } else { 1e-3 + 10.0 * rng.uniform_pm1().abs() }).collect();
            let a = &q * DMatrix::from_diagonal(&nalgebra::DVector::from_vec(lambda)) * q.transpose();
            // r: random, or within 1e-2 of the first eigenvector (a negative one where there is one)
            let mut r = nalgebra::DVector::from_fn(n, |_, _| rng.uniform_pm1());
            if case % 3 == 0 {
                r = q.column(0) + 1e-2 * r;
            }
            let c = (r.transpose() * a.clone().try_inverse().unwrap() * &r)[(0, 0)];
            // an orthonormal basis of r's complement: the last n - 1 columns of a QR of [r, I]
            let mut m = DMatrix::identity(n, n);
            m.set_column(0, &r);
            let z = m.qr().q().columns(1, n - 1).into_owned();
            let compressed = z.transpose() * &a * &z;
            let expected = SymmetricEigen::new(compressed).eigenvalues.iter().filter(|&&v| v < 0.0).count();
            assert_eq!(negative_off_rotation(negatives, c), Some(expected), "case {case}: {negatives} negative, c = {c:e}");
            cases[usize::from(c < 0.0)] += 1;
        }
        // both signs of c were met
        assert!(cases[0] > 50 && cases[1] > 50, "{cases:?}");
        assert_eq!(negative_off_rotation(1, 0.0), None);
        assert_eq!(negative_off_rotation(0, -1.0), None);
    }
}
