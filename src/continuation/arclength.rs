//! The pseudo-arclength corrector: Newton on the equilibrium equations with
//! the tip's z as an unknown and one more equation, the hyperplane
//! `tz (z - z_p) + tf (F - F_p) / f_scale = 0` through the predicted point,
//! F being the sheet's reaction at the tip.
//!
//! With `y` the other free coordinates and `H` the Hessian, one iteration
//! solves the bordered system by block elimination on `H_yy` (the Hessian of
//! displacement control, factorized once per iteration, two solves):
//! `a = H_yy^-1 g_y`, `b = H_yy^-1 H_yz`, the tangent stiffness
//! `k_t = H_zz - H_zy b` (= dF/dz along the branch), then
//! `dz = -(N - c H_zy a) / (tz + c k_t)` with `c = tf / f_scale`, and
//! `dy = -a - b dz`. Limit points of F(z) (where force control fails) are
//! regular points here. Where `H_yy` is indefinite (off the curve, along the
//! nearly-symmetric rotation about z, or past a snap-back in z) it is shifted
//! until it factorizes: a modified Newton step with the same solution, which
//! converges linearly instead of quadratically while the shift is on.
use super::solve::Settings;
use crate::minimize::problem::{dot, max_distance, max_force, max_step, norm};
use crate::minimize::{Problem, Report, Termination};
use crate::model::Model;
use crate::minimize::newton::{diagonal_scale, factor_shifted};
use crate::sparse_cholesky::Cholesky;

/// The hyperplane of one corrector: through `(z, f)`, normal `(tz, tf)` in (z, F / f_scale).
pub struct Plane {
    pub z: f64,
    pub f: f64,
    pub tz: f64,
    pub tf: f64,
    pub f_scale: f64,
}

pub fn correct(model: &Model, s: &Settings, mut x: Vec<f64>, plane: &Plane) -> (Vec<f64>, Report) {
    let t0 = std::time::Instant::now();
    let p = Problem::displacement(model, s.tip);
    let tz = 3 * model.tip() + 2;
    let n = x.len();
    let c = plane.tf / plane.f_scale;
    // the run's factor: its symbolic analysis serves (the values are refactorized every iteration)
    let mut chol: Cholesky = s.factor.borrow_mut().take().unwrap_or_default();
    let mut g = vec![0.0; n];
    let mut e_tz = vec![0.0; n];
    e_tz[tz] = 1.0;
    let mut col = vec![0.0; n];
    let (mut status, mut message, mut iterations, mut evaluations) = (Termination::MaxIterations, String::new(), 0, 0);
    let max_it = s.params.max_iterations.min(100);
    let x_start = x.clone();
    let mut residual_n;
    loop {
        let en = model.energies(&x, Some(&mut g));
        evaluations += 1;
        let reaction = -g[tz];
        let z = s.z_tip0 - x[tz];
        residual_n = plane.tz * (z - plane.z) + c * (reaction - plane.f);
        p.project(&mut g);
        if !en.total.is_finite() || g.iter().any(|v| !v.is_finite()) {
            status = Termination::NonFinite;
            message = format!("energy or force became non-finite at corrector iteration {iterations}: take a smaller arclength step");
            break;
        }
        if max_force(&g) <= s.params.ftol && residual_n.abs() <= 1e-9 {
            status = Termination::Converged;
            break;
        }
        if iterations >= max_it {
            message = format!("the arclength corrector did not converge in {max_it} iterations (max force {:.3e}, plane residual {:.3e})", max_force(&g), residual_n);
            break;
        }
        let mut h = p.hessian(&x);
        // Off the curve (a predicted point) or along the nearly-symmetric
        // rotation about z, H_yy can be indefinite: shift it (a modified
        // Newton step; the solution is that of the unshifted equations).
        let mu_min = 1e-9 * diagonal_scale(&h);
        if factor_shifted(&p, &mut chol, &mut h, 0.0, mu_min, &x).is_none() {
            status = Termination::Stalled;
            message = "no shift made the displacement-controlled Hessian factorizable; take a smaller arclength step".into();
            break;
        }
        model.hvp(&x, &e_tz, &mut col);
        let h_zz = col[tz];
        // H_yz: the free part of the Hessian's tip-z column (z_tip = z_tip0 - z, so dz = -dz_tip)
        let mut h_yz = col.clone();
        p.project(&mut h_yz);
        h_yz.iter_mut().for_each(|v| *v = -*v);
        let mut a = g.clone();
        chol.solve(&mut a);
        p.project(&mut a);
        let mut b = h_yz.clone();
        chol.solve(&mut b);
        p.project(&mut b);
        let k_t = h_zz - dot(&h_yz, &b);
        let denom = plane.tz + c * k_t;
        if denom.abs() < 1e-14 * (plane.tz.abs() + (c * k_t).abs()) {
            status = Termination::Stalled;
            message = "the bordered system is singular (the hyperplane is tangent to the curve): take a smaller step".into();
            break;
        }
        let dz = -(residual_n - c * dot(&h_yz, &a)) / denom;
        let mut dy: Vec<f64> = a.iter().zip(&b).map(|(ai, bi)| -ai - bi * dz).collect();
        dy[tz] = -dz; // the tip's own z: z_tip = z_tip0 - z
        let cap = max_step(&dy).max(dz.abs());
        let alpha = if cap > 0.5 { 0.5 / cap } else { 1.0 };
        // conservative advancement: no contact pair closes more than a fraction of its gap
        let alpha = alpha * model.advance(&x, &dy.iter().map(|v| alpha * v).collect::<Vec<f64>>());
        x.iter_mut().zip(&dy).for_each(|(xi, di)| *xi += alpha * di);
        iterations += 1;
        crate::profile::iteration();
        if let Some(limit) = s.params.max_travel {
            let far = max_distance(&x, &x_start);
            if far > limit {
                status = Termination::Departed;
                message = format!("a vertex moved {far:.3} sigma from the start, farther than max_travel = {limit:.3} (corrector iteration {iterations})");
                let _ = model.energies(&x, Some(&mut g));
                p.project(&mut g);
                break;
            }
        }
    }
    *s.factor.borrow_mut() = Some(chol);
    let en = model.energies(&x, None);
    let report = Report {
        method: "arclength-newton".into(),
        status,
        message,
        iterations,
        evaluations,
        hvps: iterations,
        factorizations: iterations,
        energy: en.total,
        max_force: max_force(&g),
        force_norm: norm(&g),
        tip_z: x[tz],
        seconds: t0.elapsed().as_secs_f64(),
    };
    (x, report)
}
