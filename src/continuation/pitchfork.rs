//! The first step on a branch born at a pitchfork. Its asymmetric part
//! grows like the square root of the control's distance from the
//! bifurcation, `a(c) = a1 sqrt((delta + s) / delta)` from the branch's
//! first state (`a1` at `delta` past it), so its tangent there is `a1 /
//! (2 delta)`: without bound as the bracket that located the bifurcation
//! narrows, while the state itself moves little. A tangent prediction then
//! overshoots by most of its length (at R = 100, R_h = 25: predicted
//! 1.12 sigma for a step of 3.6e-3 sigma of tip z, the equilibrium 1.06
//! sigma from it; the bracket that followed took 49 s to find the branch
//! continuing). Here the tangent `t` at the first state `x1` is split into
//! its part along the asymmetric displacement `e = x1 - x_sym` from the
//! symmetric state at the same control and the rest; the first gives
//! `delta = 1 / (2 k)` (`t = t_perp + k e`), and the prediction is
//! `x1 + s t_perp + (sqrt(1 + 2 k s) - 1) e`, which is the tangent's to
//! first order in `s`.
use crate::minimize::problem::{dot, max_step};

/// `k` (the tangent's growth rate of the asymmetric part, per unit of the
/// control) when it is positive, with `t_perp`.
fn split(x1: &[f64], x_sym: &[f64], t: &[f64]) -> Option<(f64, Vec<f64>, Vec<f64>)> {
    let e: Vec<f64> = x1.iter().zip(x_sym).map(|(a, b)| a - b).collect();
    let ee = dot(&e, &e);
    if !(ee > 0.0) {
        return None;
    }
    let k = dot(t, &e) / ee;
    if !(k > 0.0 && k.is_finite()) {
        return None;
    }
    let t_perp = t.iter().zip(&e).map(|(ti, ei)| ti - k * ei).collect();
    Some((k, t_perp, e))
}

/// `s t_perp + (sqrt(1 + 2 k s) - 1) e` (with `1 + 2 k s > 0`).
fn law(k: f64, t_perp: &[f64], e: &[f64], s: f64) -> Vec<f64> {
    let r = (1.0 + 2.0 * k * s).sqrt() - 1.0;
    t_perp.iter().zip(e).map(|(tp, ei)| s * tp + r * ei).collect()
}

/// The motion `s t_perp + (sqrt(1 + 2 k s) - 1) e` of a step `s` of the
/// control, or None where the square-root law does not apply (the tangent
/// does not grow the asymmetry, or `s` goes back past the bifurcation).
pub fn motion(x1: &[f64], x_sym: &[f64], t: &[f64], s: f64) -> Option<Vec<f64>> {
    let (k, t_perp, e) = split(x1, x_sym, t)?;
    (1.0 + 2.0 * k * s > 0.0).then(|| law(k, &t_perp, &e, s))
}

/// The largest step `s <= h` (> 0) whose motion moves no vertex more than
/// `cap`, or None where the law does not apply.
pub fn largest_step(x1: &[f64], x_sym: &[f64], t: &[f64], h: f64, cap: f64) -> Option<f64> {
    let (k, t_perp, e) = split(x1, x_sym, t)?;
    let moved = |s: f64| max_step(&law(k, &t_perp, &e, s));
    if moved(h) <= cap {
        return Some(h);
    }
    let (mut lo, mut hi) = (0.0, h);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if moved(mid) <= cap {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo > 0.0).then_some(lo)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// On an exact square-root branch `x(s) = x_sym(s) + sqrt(delta + s) v`
    /// the prediction from `s = 0` is exact, where the tangent's is not.
    #[test]
    fn predicts_a_square_root_branch_exactly() {
        let n = 6;
        let v: Vec<f64> = (0..n).map(|i| if i % 3 == 2 { 0.0 } else { 0.3 + 0.1 * i as f64 }).collect();
        // the symmetric branch's tangent is orthogonal to the asymmetric mode (by symmetry)
        let w0: Vec<f64> = (0..n).map(|i| if i % 3 == 2 { -1.0 } else { 0.05 * i as f64 }).collect();
        let c = dot(&w0, &v) / dot(&v, &v);
        let w: Vec<f64> = w0.iter().zip(&v).map(|(a, b)| a - c * b).collect();
        let delta = 1e-6;
        let sym = |s: f64| -> Vec<f64> { w.iter().map(|wi| s * wi).collect() };
        let branch = |s: f64| -> Vec<f64> { sym(s).iter().zip(&v).map(|(a, vi)| a + (delta + s).sqrt() * vi).collect() };
        let x1 = branch(0.0);
        let x_sym = sym(0.0);
        // the branch's tangent at s = 0
        let t: Vec<f64> = w.iter().zip(&v).map(|(wi, vi)| wi + vi / (2.0 * delta.sqrt())).collect();
        for s in [1e-6, 1e-4, 1e-2] {
            let exact: Vec<f64> = branch(s).iter().zip(&x1).map(|(a, b)| a - b).collect();
            let m = motion(&x1, &x_sym, &t, s).unwrap();
            let err = max_step(&m.iter().zip(&exact).map(|(a, b)| a - b).collect::<Vec<f64>>());
            assert!(err <= 1e-12 * max_step(&exact).max(1.0), "s = {s}: error {err:e}");
            let tangent_err = max_step(&t.iter().zip(&exact).map(|(ti, b)| s * ti - b).collect::<Vec<f64>>());
            if s >= 1e-4 {
                assert!(tangent_err > 2.0 * max_step(&exact), "s = {s}: the tangent's error {tangent_err:e} against {:e}", max_step(&exact));
            }
        }
        // the step whose motion is capped, and no law where the tangent shrinks the asymmetry
        let s = largest_step(&x1, &x_sym, &t, 1.0, 0.05).unwrap();
        assert!((max_step(&motion(&x1, &x_sym, &t, s).unwrap()) - 0.05).abs() < 1e-9);
        let t_in: Vec<f64> = t.iter().zip(&v).map(|(ti, vi)| ti - 2.0 * vi / (2.0 * delta.sqrt())).collect();
        assert!(motion(&x1, &x_sym, &t_in, 1e-3).is_none());
    }
}
