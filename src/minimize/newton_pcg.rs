//! Inexact Newton whose linear solves are preconditioned CG on exact
//! Hessian-vector products, preconditioned by a sparse Cholesky factor of an
//! earlier (lagged) Hessian: the factorization of [`super::newton`] reused
//! across iterations, refreshed only when the inner CG needs more than
//! `refactor_after` iterations (the preconditioner has gone stale) or a step
//! fails. Where a factorization costs many Hessian-vector products (large
//! sheets) this trades factorizations for cheap products. The factor serves
//! as a preconditioner only, so its values are kept in single precision
//! while it does ([`crate::mixed_solve`]): each inner iteration's solve
//! reads half the bytes, and CG on the exact products converges to the same
//! step (at R = 100 the same inner iterations, solves 1.27x faster).
use super::driver::{Minimizer, State, Step, Termination};
use super::neutral::Neutral;
use super::newton::{backtrack, diagonal_scale, factor_shifted, StallWatch};
use super::problem::{dot, norm, Problem};
use crate::sparse_cholesky::Cholesky;

pub struct NewtonPcg {
    pub max_inner: usize,
    pub refactor_after: usize,
    pub max_displacement: f64,
    cholesky: Cholesky,
    factored: bool,
    mu: f64,
    last_inner: usize,
    g0_norm: f64,
    failures: usize,
    stall: StallWatch,
    /// A soft mode the steps leave out or cap apart ([`super::neutral`]), and whether it is fitted to the current factor.
    neutral: Option<Neutral>,
    fitted: bool,
    /// Iterations since the last factorization, and the largest force then.
    since_factor: usize,
    force_at_factor: f64,
    /// The last inner CG met negative curvature on an unshifted factor or
    /// on one handed over (`handed`, the check's): the factor is refreshed
    /// next. A shifted factor of its own is not refreshed for it: it is
    /// definite where the Hessian is not, and CG on the exact Hessian meets
    /// the negative curvature again in every iteration (at a saddle trial of
    /// R = 100: a refresh in each of 13 iterations, 2 inner steps each); the
    /// stale-factor rule still applies to it. The check's factor at a
    /// neutral anchor is shifted by 1e-7 and must be refreshed: at the
    /// paper's sheet, h = 0.0425 from z = 0.3661 converges in 6 iterations
    /// with that refresh and crept for 16 without it. (Refreshing all but
    /// the factors themselves refreshed for negative curvature was measured
    /// and dropped: at R = 100 the snap from the wavenumber-3 end took 46
    /// factorizations and 119 iterations instead of 11 and 52.)
    negative: bool,
    handed: bool,
}

/// A factor that has served this many iterations without the largest force
/// falling tenfold is refreshed: at R = 100, in the snap from the end of a
/// wavenumber-3 branch, steps on the lagged factor of the branch's last
/// state alternated between 2.5e-4 and 3.7e-4 sigma, each accepted whole,
/// each with 3 inner iterations (below `refactor_after`), for over 14
/// minutes.
pub const STALE_AFTER: usize = 8;

impl Default for NewtonPcg {
    fn default() -> Self {
        NewtonPcg {
            max_inner: 100,
            refactor_after: 12,
            max_displacement: 0.5,
            cholesky: Cholesky::default(),
            factored: false,
            mu: 0.0,
            last_inner: 0,
            g0_norm: 0.0,
            failures: 0,
            stall: StallWatch::default(),
            neutral: None,
            fitted: false,
            since_factor: 0,
            force_at_factor: f64::INFINITY,
            handed: false,
            negative: false,
        }
    }
}

impl Minimizer for NewtonPcg {
    fn name(&self) -> &'static str {
        "newton-pcg"
    }

    // a lagged factor: the first iterations precondition with it as it is
    fn warm(&mut self, factor: Cholesky) {
        if let Some(shift) = factor.factored_shift() {
            self.factored = true;
            self.mu = shift;
        }
        self.handed = true;
        self.cholesky = factor;
    }

    fn take_factor(&mut self) -> Option<Cholesky> {
        Some(std::mem::take(&mut self.cholesky))
    }

    fn neutral(&mut self, mode: Neutral) {
        self.neutral = Some(mode);
        self.fitted = false;
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        if let Some(fail) = self.stall.check(&s.g) {
            return fail;
        }
        let n = s.x.len();
        let force = super::problem::max_force(&s.g);
        let stale = self.since_factor >= STALE_AFTER && force > 0.1 * self.force_at_factor;
        if !self.factored || self.last_inner > self.refactor_after || self.failures > 0 || stale || self.negative {
            let mut h = p.hessian(&s.x);
            let mu_min = 1e-9 * diagonal_scale(&h);
            let start = if self.failures > 0 { (16.0 * self.mu).max(1e3 * mu_min) } else { self.mu / 16.0 };
            let Some(mu) = factor_shifted(p, &mut self.cholesky, &mut h, if start < mu_min { 0.0 } else { start }, mu_min, &s.x) else {
                return Step::Fail(Termination::Stalled, "no shift made the Hessian factorizable; try --method newton-cg".into());
            };
            self.mu = mu;
            self.factored = true;
            self.fitted = false;
            self.since_factor = 0;
            self.force_at_factor = force;
            self.handed = false;
        }
        self.since_factor += 1;
        // a preconditioner only: its values in single precision, whose
        // solves read half the bytes (`Cholesky::demote`; its error along a
        // mode of curvature lambda is about eps32 sqrt(|H| lambda) + eps32^2
        // |H|, 4e-8 at the paper's sheet: kept in double precision where a
        // neutral mode of curvature below 1e-8 is fitted to the factor)
        if self.neutral.is_none() {
            self.cholesky.demote();
        }
        if let Some(nm) = self.neutral.as_mut().filter(|_| !self.fitted) {
            nm.refresh(p, &s.x, &mut self.cholesky);
            self.fitted = true;
        }
        // the soft mode left out of the solve where its force is below ftol
        let neutral = self.neutral.as_ref().filter(|nm| nm.leaves_out(&s.g));
        let gnorm = norm(&s.g);
        if self.g0_norm == 0.0 {
            self.g0_norm = gnorm;
        }
        let eta = 0.5f64.min((gnorm / self.g0_norm).sqrt()).max(1e-12);
        // PCG on H d = -g with M = lagged (H + mu I)
        let mut d = vec![0.0; n];
        let mut r: Vec<f64> = s.g.iter().map(|v| -v).collect();
        // on the complement of that mode (left in, its residual would stay)
        neutral.inspect(|nm| nm.deflate(&mut r));
        let mut z = r.clone();
        self.cholesky.solve(&mut z);
        p.restrict(&mut z);
        neutral.inspect(|nm| nm.deflate(&mut z));
        let mut dir = z.clone();
        let mut rz = dot(&r, &z);
        let mut hd = vec![0.0; n];
        let mut inner = 0;
        let mut met_negative = false;
        while inner < self.max_inner {
            inner += 1;
            p.hvp(&s.x, &dir, &mut hd);
            let kappa = dot(&dir, &hd);
            if kappa <= 0.0 {
                if inner == 1 {
                    d = dir.clone(); // negative curvature at once: the preconditioned gradient step
                }
                // the lagged factor is definite where the Hessian is not:
                // refactorize next (a shifted factor of the Hessian here).
                // (Stepping along the negative curvature itself, stretched
                // and extended as Newton's shifted step is, was measured and
                // dropped: at R = 100 the trial across the symmetry breaking,
                // z = 0.25 -> 0.5, then slid into the wrinkled state within
                // its reach and the symmetry breaking was never bracketed.)
                met_negative = true;
                break;
            }
            let alpha = rz / kappa;
            for i in 0..n {
                d[i] += alpha * dir[i];
                r[i] -= alpha * hd[i];
            }
            if norm(&r) <= eta * gnorm {
                break;
            }
            z.copy_from_slice(&r);
            self.cholesky.solve(&mut z);
            p.restrict(&mut z);
            neutral.inspect(|nm| nm.deflate(&mut z));
            let rz1 = dot(&r, &z);
            let beta = rz1 / rz;
            rz = rz1;
            for i in 0..n {
                dir[i] = z[i] + beta * dir[i];
            }
        }
        self.last_inner = inner;
        self.negative = met_negative && (self.mu == 0.0 || self.handed);
        // what DCONE_TRACE_NEWTON prints, computed only then
        let trace = std::env::var_os("DCONE_TRACE_NEWTON").is_some();
        let along = self.neutral.as_ref().filter(|nm| trace && nm.active()).map(|nm| (nm.lambda(), nm.leaves_out(&s.g), nm.along(&d)));
        if let Some(nm) = &self.neutral {
            nm.limit(&mut d, &s.g, self.max_displacement);
        }
        let dlen = if trace { super::problem::max_step(&d) } else { f64::NAN };
        let alpha = backtrack(p, s, d, self.max_displacement, false);
        if trace {
            eprintln!("newton-pcg: mu {:.3e} inner {inner}{} |d| {dlen:.3e} alpha {alpha:?} soft (lambda, left out, along) {along:?}", self.mu, if met_negative { " negative curvature" } else { "" });
        }
        if alpha.is_some() {
            self.failures = 0;
            return Step::Continue;
        }
        self.failures += 1;
        if self.failures < 8 {
            return Step::Continue;
        }
        Step::Fail(Termination::LineSearchFailed, "no decrease along the preconditioned Newton step, 8 times; try --method newton".into())
    }
}
