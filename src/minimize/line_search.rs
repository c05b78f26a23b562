//! A line search for the strong Wolfe conditions (Nocedal & Wright, Alg.
//! 3.5-3.6, cubic interpolation), that also accepts the approximate Wolfe
//! conditions of Hager & Zhang (2005) once energy differences drown in
//! round-off: with energies of 1e5 and forces of 1e-6, `E(x + a d) - E(x)` is
//! below the energy's last digit, and a test on energies alone stalls (as
//! LAMMPS' CG does); the approximate test uses the directional derivative.
use super::problem::{axpy, dot, max_step, Problem};

#[derive(Clone, Debug)]
pub struct LsParams {
    pub c1: f64,
    pub c2: f64,
    pub max_evals: usize,
    /// Relative energy change treated as round-off.
    pub eps_energy: f64,
    /// Largest per-vertex displacement of one step (sigma).
    pub max_displacement: f64,
}

impl Default for LsParams {
    fn default() -> Self {
        LsParams { c1: 1e-4, c2: 0.9, max_evals: 40, eps_energy: 1e-12, max_displacement: 1.0 }
    }
}

/// An accepted point of the line search.
pub struct LsPoint {
    pub alpha: f64,
    pub x: Vec<f64>,
    pub e: f64,
    pub g: Vec<f64>,
}

struct Trial {
    a: f64,
    e: f64,
    de: f64,
    x: Vec<f64>,
    g: Vec<f64>,
}

/// Searches along the descent direction `d` from `x` (energy `e0`, gradient
/// `g0`) starting with step `alpha0`. Errors say why it failed.
pub fn wolfe(p: &Problem, x: &[f64], e0: f64, g0: &[f64], d: &[f64], alpha0: f64, par: &LsParams) -> Result<LsPoint, String> {
    let de0 = dot(g0, d);
    if !(de0 < 0.0) {
        return Err(format!("not a descent direction (g.d = {de0:e})"));
    }
    let a_max = par.max_displacement / max_step(d).max(1e-300);
    // conservative advancement: no contact pair closes more than a fraction of its gap
    let a_max = a_max * p.advance(x, &d.iter().map(|v| a_max * v).collect::<Vec<f64>>());
    let eval = |a: f64| -> Trial {
        let xa = axpy(x, a, d);
        let mut g = vec![0.0; x.len()];
        let e = p.energy_gradient(&xa, &mut g);
        Trial { a, e, de: dot(&g, d), x: xa, g }
    };
    let round_off = par.eps_energy * e0.abs().max(1.0);
    let sufficient = |t: &Trial| t.e <= e0 + par.c1 * t.a * de0;
    let curvature = |t: &Trial| t.de.abs() <= par.c2 * de0.abs();
    let approx = |t: &Trial| t.e <= e0 + round_off && t.de >= par.c2 * de0 && t.de <= (2.0 * par.c1 - 1.0) * de0 && curvature(t);
    let accept = |t: &Trial| (sufficient(t) && curvature(t)) || approx(t);
    let done = |t: Trial| LsPoint { alpha: t.a, x: t.x, e: t.e, g: t.g };

    let mut evals = 0;
    let mut prev = Trial { a: 0.0, e: e0, de: de0, x: x.to_vec(), g: g0.to_vec() };
    let mut a = alpha0.min(a_max);
    if !(a > 0.0 && a.is_finite()) {
        a = a_max.min(1.0);
    }
    let (mut lo, mut hi);
    loop {
        let t = eval(a);
        evals += 1;
        if !t.e.is_finite() || !t.de.is_finite() {
            // overlap blow-up: step back
            a *= 0.1;
            if evals >= par.max_evals {
                return Err("non-finite energy along the search direction".into());
            }
            continue;
        }
        if accept(&t) {
            return Ok(done(t));
        }
        if !sufficient(&t) || (evals > 1 && t.e >= prev.e) {
            lo = prev;
            hi = t;
            break;
        }
        if t.de >= 0.0 {
            lo = t;
            hi = prev;
            break;
        }
        if evals >= par.max_evals || a >= a_max {
            if sufficient(&t) && t.e < e0 {
                return Ok(done(t)); // the largest allowed step, still going down
            }
            return Err(format!("no acceptable step up to the displacement limit after {evals} evaluations"));
        }
        prev = t;
        a = (2.0 * a).min(a_max);
    }
    // zoom between lo (satisfies sufficient decrease, lowest so far) and hi
    loop {
        if evals >= par.max_evals {
            if lo.a > 0.0 && lo.e < e0 {
                return Ok(done(lo));
            }
            return Err(format!("zoom did not find a Wolfe point in {evals} evaluations (bracket [{:e}, {:e}])", lo.a, hi.a));
        }
        let a = cubic_min(&lo, &hi);
        let t = eval(a);
        evals += 1;
        if !t.e.is_finite() {
            hi = t;
            continue;
        }
        if accept(&t) {
            return Ok(done(t));
        }
        if !sufficient(&t) || t.e >= lo.e {
            hi = t;
        } else {
            if t.de * (hi.a - lo.a) >= 0.0 {
                hi = lo;
            }
            lo = t;
        }
        if (hi.a - lo.a).abs() <= 1e-14 * lo.a.abs().max(1e-300) {
            if lo.a > 0.0 && lo.e <= e0 {
                return Ok(done(lo));
            }
            return Err("the bracket shrank to nothing".into());
        }
    }
}

/// Minimizer of the cubic through two points with derivatives, kept inside
/// the bracket (bisection when the cubic is unusable).
fn cubic_min(lo: &Trial, hi: &Trial) -> f64 {
    let (a0, a1) = (lo.a, hi.a);
    let mid = 0.5 * (a0 + a1);
    if !hi.e.is_finite() || !hi.de.is_finite() {
        return a0 + 0.1 * (a1 - a0);
    }
    let d1 = lo.de + hi.de - 3.0 * (lo.e - hi.e) / (a0 - a1);
    let disc = d1 * d1 - lo.de * hi.de;
    if disc < 0.0 {
        return mid;
    }
    let d2 = (a1 - a0).signum() * disc.sqrt();
    let a = a1 - (a1 - a0) * (hi.de + d2 - d1) / (hi.de - lo.de + 2.0 * d2);
    let (l, h) = (a0.min(a1), a0.max(a1));
    let margin = 0.05 * (h - l);
    if a.is_finite() && a > l + margin && a < h - margin {
        a
    } else {
        mid
    }
}
