//! A soft mode handed to Newton: left out of its steps while the force along
//! it is below the tolerance, capped apart from the rest of the step otherwise.
//!
//! Past the paper sheet's symmetry breaking (R = 290.7, wavenumber 2) the
//! wrinkled branch keeps its lowest eigenvalue between 1e-10 and a few 1e-8:
//! the wrinkle's orientation against the lattice, a symmetry of the
//! continuum sheet that the lattice breaks only weakly (and the wrinkle's
//! amplitude is still small). A Newton step divides the gradient's
//! component along such a mode by its eigenvalue: even a component whose
//! force is below `ftol` gives tens of sigma along the mode, the
//! displacement cap then shortens the whole step with it, and the trials
//! there crawled and failed at every step size (0.007 to 0.11 sigma).
//!
//! The continuation hands the anchor's lowest mode to a trial's minimizer
//! when its eigenvalue is neutral, inside the saddle tolerance
//! (`Runner::soft_mode`; `lambda_max` here, the most it lets the fitted
//! mode's Rayleigh quotient reach; handing every mode below `ftol / travel`
//! was measured and dropped, see there). The minimizer fits it to each factor it uses (one inverse
//! iteration from the anchor's mode, `v = M^-1 v0 / |M^-1 v0|`: its error is
//! the ratio of the soft eigenvalue to the next, 1e-10 to 2e-4 on the paper
//! sheet) and, at each step:
//! - where the force along the mode is below `ftol / 2` at every vertex
//!   (`|g . v| max|v_i|`), leaves the mode out of the step (it cannot be
//!   resolved by, and does not matter to, the convergence test);
//! - otherwise keeps the Newton step along it but caps that part at the
//!   displacement cap by itself, so that the rest of the step is not
//!   shortened with it.
//!
//! The mode is dropped once its Rayleigh quotient leaves `lambda_max` or goes
//! below the saddle tolerance, or it turns away from the anchor's mode; the
//! convergence test is untouched (the full gradient), and the check at the
//! new state sees every mode.
use super::problem::{dot, Problem};
use crate::sparse_cholesky::Cholesky;
use crate::stability::SADDLE_TOLERANCE;

#[derive(Clone, Debug)]
pub struct Neutral {
    /// The anchor's mode (unit norm, free coordinates).
    anchor: Vec<f64>,
    /// The mode fitted to the current factor, its largest component and Rayleigh quotient.
    v: Vec<f64>,
    vmax: f64,
    lambda: f64,
    active: bool,
    ftol: f64,
    lambda_max: f64,
}

impl Neutral {
    /// From the anchor's mode on the free coordinates (the check's
    /// eigenvector), the minimization's force tolerance and the largest
    /// eigenvalue treated as soft.
    pub fn new(mut mode: Vec<f64>, ftol: f64, lambda_max: f64) -> Self {
        let n = dot(&mode, &mode).sqrt();
        let active = n > 0.0 && n.is_finite();
        mode.iter_mut().for_each(|v| *v /= n.max(1e-300));
        let vmax = mode.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        Neutral { v: mode.clone(), anchor: mode, vmax, lambda: f64::NAN, active, ftol, lambda_max }
    }

    /// The anchor's mode (unit norm).
    pub fn mode(&self) -> &[f64] {
        &self.anchor
    }

    /// The same soft mode with `restrict` applied to it (the symmetric part
    /// of a mode that a minimization keeping the mirror leaves out, so that
    /// its deflations keep the steps exactly symmetric), renormalized.
    pub fn restricted(self, restrict: impl Fn(&mut [f64])) -> Self {
        let mut mode = self.anchor;
        restrict(&mut mode);
        Neutral::new(mode, self.ftol, self.lambda_max)
    }

    pub fn active(&self) -> bool {
        self.active
    }

    /// The mode's Rayleigh quotient at the last fit (NaN before).
    pub fn lambda(&self) -> f64 {
        self.lambda
    }

    /// Fits the mode to the factor `chol` (of the Hessian at `x`, maybe
    /// shifted): one solve and one Hessian-vector product.
    pub fn refresh(&mut self, p: &Problem, x: &[f64], chol: &mut Cholesky) {
        if !self.active {
            return;
        }
        let mut w = self.anchor.clone();
        chol.solve(&mut w);
        p.restrict(&mut w);
        let n = dot(&w, &w).sqrt();
        if !(n > 0.0 && n.is_finite()) {
            self.active = false;
            return;
        }
        w.iter_mut().for_each(|v| *v /= n);
        let mut hw = vec![0.0; w.len()];
        p.hvp(x, &w, &mut hw);
        self.lambda = dot(&w, &hw);
        let overlap = dot(&w, &self.anchor).abs();
        self.active = self.lambda >= -SADDLE_TOLERANCE && self.lambda <= self.lambda_max && overlap >= 0.5;
        if std::env::var_os("DCONE_TRACE_NEWTON").is_some() {
            eprintln!("soft mode fitted: Rayleigh quotient {:.3e}, overlap with the anchor's {overlap:.4}, shift {:?}: {}", self.lambda, chol.factored_shift(), if self.active { "kept" } else { "dropped" });
        }
        self.vmax = w.iter().fold(0.0f64, |m, a| m.max(a.abs()));
        self.v = w;
    }

    /// True when the step should leave the mode out: it is active and the
    /// force along it, `|g . v| max|v_i|`, is below `ftol / 2`.
    pub fn leaves_out(&self, g: &[f64]) -> bool {
        self.active && dot(g, &self.v).abs() * self.vmax <= 0.5 * self.ftol
    }

    /// The component of `d` along the mode.
    pub fn along(&self, d: &[f64]) -> f64 {
        dot(d, &self.v)
    }

    /// Removes the mode's component from `d` (when active).
    pub fn deflate(&self, d: &mut [f64]) {
        if self.active {
            let c = dot(d, &self.v);
            d.iter_mut().zip(&self.v).for_each(|(di, vi)| *di -= c * vi);
        }
    }

    /// The step `d` with the mode left out (where [`Neutral::leaves_out`]
    /// at the gradient `g`) or its part along the mode capped to move no
    /// vertex more than `cap` (otherwise; when active).
    pub fn limit(&self, d: &mut [f64], g: &[f64], cap: f64) {
        if !self.active {
            return;
        }
        if self.leaves_out(g) {
            return self.deflate(d);
        }
        let c = dot(d, &self.v);
        let allowed = cap / self.vmax.max(1e-300);
        if c.abs() > allowed {
            let cut = c - allowed.copysign(c);
            d.iter_mut().zip(&self.v).for_each(|(di, vi)| *di -= cut * vi);
        }
    }
}
