//! A numerically neutral mode, left alone by Newton's steps.
//!
//! Past the paper sheet's symmetry breaking (R = 290.7, wavenumber 2) the
//! wrinkled branch keeps one eigenvalue at about 1e-10: the wrinkle's
//! orientation against the lattice, a symmetry of the continuum sheet that
//! the lattice breaks only at round-off, far inside the saddle tolerance
//! ([`crate::stability::SADDLE_TOLERANCE`]). Along such a mode no force
//! within `ftol` builds up over any distance a step travels (1e-6 needs a
//! displacement of 1e4 sigma at 1e-10), but a Newton step divides the
//! gradient's tiny component along it by 1e-10: the step is all rotation,
//! the displacement cap shortens everything else with it, and the trials
//! there failed, departed, or landed on a rotated state (paper sheet, steps
//! of 0.007 to 0.11 sigma). The continuation hands the mode of the anchor's
//! check to the trial's minimizer, which takes its steps on the complement.
//!
//! The mode is re-fitted to each factor the minimizer uses: one inverse
//! iteration from the anchor's mode, `v = M^-1 v0 / |M^-1 v0|`, whose error
//! is the ratio of the neutral eigenvalue to the next (1e-10 to 2e-4 on the
//! paper's sheet), so that the factor's own near-singular direction is the
//! one deflated; the mode is dropped once its Rayleigh quotient leaves ten
//! times the tolerance or it turns away from the anchor's mode (it stiffened
//! or went unstable: Newton and the next check then see it whole). The
//! convergence test is untouched: the equilibrium is accepted on the full
//! gradient.
use super::problem::{dot, Problem};
use crate::sparse_cholesky::Cholesky;
use crate::stability::SADDLE_TOLERANCE;

pub struct Neutral {
    /// The anchor's mode (unit norm, free coordinates).
    anchor: Vec<f64>,
    /// The mode fitted to the current factor.
    v: Vec<f64>,
    active: bool,
}

impl Neutral {
    /// From the anchor's mode on the free coordinates (the check's eigenvector).
    pub fn new(mut mode: Vec<f64>) -> Self {
        let n = dot(&mode, &mode).sqrt();
        let active = n > 0.0 && n.is_finite();
        mode.iter_mut().for_each(|v| *v /= n.max(1e-300));
        Neutral { v: mode.clone(), anchor: mode, active }
    }

    pub fn active(&self) -> bool {
        self.active
    }

    /// Fits the mode to the factor `chol` (of the Hessian at `x`, maybe
    /// shifted): one solve and one Hessian-vector product.
    pub fn refresh(&mut self, p: &Problem, x: &[f64], chol: &mut Cholesky) {
        if !self.active {
            return;
        }
        let mut w = self.anchor.clone();
        chol.solve(&mut w);
        p.project(&mut w);
        let n = dot(&w, &w).sqrt();
        if !(n > 0.0 && n.is_finite()) {
            self.active = false;
            return;
        }
        w.iter_mut().for_each(|v| *v /= n);
        let mut hw = vec![0.0; w.len()];
        p.hvp(x, &w, &mut hw);
        let rayleigh = dot(&w, &hw);
        self.active = rayleigh.abs() <= 10.0 * SADDLE_TOLERANCE && dot(&w, &self.anchor).abs() >= 0.5;
        self.v = w;
    }

    /// Removes the mode's component from `d`.
    pub fn deflate(&self, d: &mut [f64]) {
        if self.active {
            let c = dot(d, &self.v);
            d.iter_mut().zip(&self.v).for_each(|(di, vi)| *di -= c * vi);
        }
    }
}
