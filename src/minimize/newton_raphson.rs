//! Newton-Raphson to the nearest stationary point, minimum or saddle: full
//! steps `x -= H^{-1} g` on the Hessian's `L D L^T` (no shift, no line
//! search), as a continuation code's corrector. It is not a minimizer: past
//! the end of a branch's stability it converges to the branch's saddle in a
//! few iterations, where [`super::newton::Newton`], whose shifted steps
//! descend, drifts along the unstable mode for dozens of iterations before
//! it leaves or gives up. Its first step is a chord step on a handed-over
//! unshifted factor (the continuation's last second-order check), and later
//! ones reuse their last factor, while such steps contract the force
//! fourfold, as [`super::newton::Newton`]'s do. It runs
//! in the one driver loop ([`super::driver::minimize`]) for its stopping
//! rules, and it gives up
//! early (as `stalled`, with the reason) when a step on a fresh factor
//! does not halve the largest force, so that a start outside its basin costs a few iterations.
use super::driver::{Minimizer, State, Step, Termination};
use super::problem::{axpy, max_force, max_step, norm, Problem};
use super::newton::{CHORD_CAP, CHORD_CONTRACTION};
use crate::sparse_cholesky::Cholesky;

/// Each step must cut the largest force by at least this factor (Newton's
/// own steps near a regular stationary point cut it quadratically).
pub const CONTRACTION: f64 = 0.5;

pub struct NewtonRaphson {
    /// The largest step (sigma per vertex) it takes; a longer one means the
    /// start is not near a stationary point.
    pub max_displacement: f64,
    cholesky: Cholesky,
    /// The held factor's last step contracted the force: the next may reuse it.
    reuse: bool,
}

impl NewtonRaphson {
    pub fn new(max_displacement: f64) -> Self {
        NewtonRaphson { max_displacement, cholesky: Cholesky::default(), reuse: false }
    }
}

impl Default for NewtonRaphson {
    fn default() -> Self {
        NewtonRaphson::new(0.5)
    }
}

impl Minimizer for NewtonRaphson {
    fn name(&self) -> &'static str {
        "newton-raphson"
    }

    fn warm(&mut self, factor: Cholesky) {
        self.cholesky = factor;
    }

    fn take_factor(&mut self) -> Option<Cholesky> {
        Some(std::mem::take(&mut self.cholesky))
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        let fail = |why: String| Step::Fail(Termination::Stalled, format!("newton-raphson: {why}"));
        // a chord step on the handed-over factor (the last second-order
        // check's, of a nearby state) when it is an unshifted factor of this
        // problem's Hessian, or on this minimization's last factor while its
        // steps contract the force by CHORD_CONTRACTION; a fresh L D L^T of
        // this iterate's Hessian otherwise. (A shifted factor's step along a
        // mode whose eigenvalue is below the shift, the one going unstable in
        // a bracket, points away from the saddle.)
        let exact = self.cholesky.factored_ok() && (self.cholesky.is_indefinite() || self.cholesky.factored_shift() == Some(0.0));
        let handed = s.iteration == 0 && self.cholesky.tag.is_some_and(|(_, free)| free == crate::sparse_cholesky::free_fingerprint(&p.free));
        let chord = exact && (handed || (s.iteration > 0 && self.reuse));
        self.reuse = false;
        if chord {
            if let Ok(Some(ratio)) = self.take(p, s, true) {
                self.reuse = ratio <= CHORD_CONTRACTION;
                return Step::Continue;
            }
        }
        let mut h = p.hessian(&s.x);
        if h.val().iter().any(|v| !v.is_finite()) {
            return Step::Fail(Termination::NonFinite, format!("the Hessian is not finite: {}", p.model.describe_non_finite(&s.x)));
        }
        p.count_factorization();
        if !self.cholesky.factor_ldlt(&mut h, 0.0, &s.x) {
            return fail("the Hessian's L D L^T met a zero pivot (a singular Hessian: the start sits on a fold or bifurcation)".into());
        }
        match self.take(p, s, false) {
            Ok(Some(ratio)) => {
                self.reuse = ratio <= CHORD_CONTRACTION;
                Step::Continue
            }
            Ok(None) => unreachable!("a fresh factor's step is taken or failed"),
            Err(why) => fail(why),
        }
    }
}

impl NewtonRaphson {
    /// The step `-H^{-1} g` on the held factor (one refinement against the
    /// exact Hessian-vector product); `Ok(Some(ratio))` when taken (the
    /// largest force's ratio after to before), `Ok(None)` when a chord step
    /// (`chord`) was longer than [`CHORD_CAP`] or did not contract the force
    /// by [`CHORD_CONTRACTION`] (refactorize), `Err` with the reason when a
    /// fresh factor's step fails.
    fn take(&mut self, p: &Problem, s: &mut State, chord: bool) -> Result<Option<f64>, String> {
        let reject = |why: String| if chord { Ok(None) } else { Err(why) };
        let mut d: Vec<f64> = s.g.iter().map(|v| -v).collect();
        self.cholesky.solve(&mut d);
        p.restrict(&mut d);
        let mut hd = vec![0.0; d.len()];
        p.hvp(&s.x, &d, &mut hd);
        let mut r: Vec<f64> = s.g.iter().zip(&hd).map(|(g, a)| -g - a).collect();
        p.restrict(&mut r);
        let r0 = norm(&r);
        self.cholesky.solve(&mut r);
        p.restrict(&mut r);
        d.iter_mut().zip(&r).for_each(|(di, ri)| *di += ri);
        if !chord && !(r0 <= 1e-3 * norm(&s.g)) {
            return Err(format!("the unpivoted L D L^T solve is inaccurate (residual {:.1e} of the force's {:.1e})", r0, norm(&s.g)));
        }
        let len = max_step(&d);
        if chord && !(len <= CHORD_CAP) {
            return Ok(None);
        }
        if !(len <= self.max_displacement) {
            return reject(format!("the step moves a vertex {len:.3} sigma, more than {:.3}: not near a stationary point", self.max_displacement));
        }
        let alpha = p.advance(&s.x, &d).min(1.0);
        if alpha < 1.0 {
            return reject(format!("a contact allows only {alpha:.3} of the step"));
        }
        let before = max_force(&s.g);
        let x = axpy(&s.x, 1.0, &d);
        let mut g = vec![0.0; d.len()];
        let e = p.energy_gradient(&x, &mut g);
        let after = max_force(&g);
        if !(after <= if chord { CHORD_CONTRACTION } else { CONTRACTION } * before) {
            return reject(format!("a step took the largest force from {before:.3e} to {after:.3e}: outside its basin"));
        }
        s.x = x;
        s.e = e;
        s.g = g;
        Ok(Some(after / before))
    }
}
