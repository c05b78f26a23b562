//! The one loop that runs every minimizer: it owns the stopping rules, the
//! counters, the time limit, the non-finite guard and the observers; a
//! minimizer only takes steps ([`Minimizer::step`]).
use super::problem::{max_force, norm, Problem};
use serde::{Deserialize, Serialize};
use std::time::{Duration, Instant};

/// Stopping rules. The default test is the largest per-vertex force.
#[derive(Clone, Debug)]
pub struct Params {
    /// Converged when the largest per-vertex force is at most this.
    pub ftol: f64,
    /// Also require the force 2-norm at most this (LAMMPS' ftol), if set.
    pub ftol_norm: Option<f64>,
    /// Stop (as `stalled`, not converged) when the relative energy change of
    /// an iteration is below this; 0 = off.
    pub etol: f64,
    pub max_iterations: usize,
    pub max_evaluations: usize,
    pub time_limit: Option<Duration>,
    /// Stop (as `departed`, not converged) once some vertex is farther than
    /// this from where the minimization started (sigma): a continuation step
    /// that leaves the neighbourhood of its prediction has left its branch,
    /// and converging the far state would be wasted work.
    pub max_travel: Option<f64>,
}

impl Default for Params {
    fn default() -> Self {
        Params { ftol: 1e-6, ftol_norm: None, etol: 0.0, max_iterations: 100_000, max_evaluations: 1_000_000, time_limit: None, max_travel: None }
    }
}

/// Why a minimization ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    Converged,
    MaxIterations,
    MaxEvaluations,
    TimeLimit,
    LineSearchFailed,
    NonFinite,
    Stalled,
    /// Left the neighbourhood of the start set by [`Params::max_travel`].
    Departed,
    /// The whole sheet was pulled through the hole (the tip's z free and
    /// F > 0): no equilibrium exists at this force ([`crate::Model::fell_through`]).
    FellThrough,
}

impl Termination {
    pub fn key(self) -> &'static str {
        match self {
            Termination::Converged => "converged",
            Termination::MaxIterations => "max_iterations",
            Termination::MaxEvaluations => "max_evaluations",
            Termination::TimeLimit => "time_limit",
            Termination::LineSearchFailed => "line_search_failed",
            Termination::NonFinite => "non_finite",
            Termination::Stalled => "stalled",
            Termination::Departed => "departed",
            Termination::FellThrough => "fell_through",
        }
    }
}

/// The result of a minimization.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    pub method: String,
    /// `converged` only when the force criterion holds.
    pub status: Termination,
    /// What happened, where, and what to try, when not converged.
    pub message: String,
    pub iterations: usize,
    /// Energy (+gradient) evaluations.
    pub evaluations: usize,
    /// Hessian-vector products.
    pub hvps: usize,
    /// Sparse Hessian factorizations.
    pub factorizations: usize,
    pub energy: f64,
    pub max_force: f64,
    pub force_norm: f64,
    pub tip_z: f64,
    pub seconds: f64,
}

/// The iterate a minimizer works on; `g` is the projected gradient at `x`.
pub struct State {
    pub x: Vec<f64>,
    pub e: f64,
    pub g: Vec<f64>,
    pub iteration: usize,
}

/// What a step did.
pub enum Step {
    Continue,
    Fail(Termination, String),
}

/// One algorithm: `step` moves `state` to a better point and refreshes `e`, `g`.
pub trait Minimizer {
    fn name(&self) -> &'static str;
    fn step(&mut self, p: &Problem, s: &mut State) -> Step;
    /// Hands the minimizer a sparse Cholesky of an earlier, nearby
    /// state's (shifted) Hessian: its symbolic analysis and buffers serve
    /// every factorization of the same pattern, and a lagged-factor
    /// method also starts from its values. Ignored by methods without a factor.
    fn warm(&mut self, _factor: crate::sparse_cholesky::Cholesky) {}
    /// Hands the minimizer a soft mode of a nearby state, which its steps
    /// leave out or cap apart ([`super::neutral`]). Ignored by methods
    /// without a factor to fit it to.
    fn neutral(&mut self, _mode: super::neutral::Neutral) {}
    /// The factor the minimizer holds at its end, for the next one (or the second-order check).
    fn take_factor(&mut self) -> Option<crate::sparse_cholesky::Cholesky> {
        None
    }
}

/// Seen by observers after every iteration.
pub struct Progress<'a> {
    pub iteration: usize,
    pub evaluations: usize,
    pub hvps: usize,
    pub seconds: f64,
    pub energy: f64,
    pub max_force: f64,
    pub x: &'a [f64],
}

/// Runs `m` from `x0` until a stopping rule holds.
pub fn minimize(
    p: &Problem,
    m: &mut dyn Minimizer,
    x0: Vec<f64>,
    params: &Params,
    observer: &mut dyn FnMut(&Progress),
) -> (Vec<f64>, Report) {
    let _stage = crate::profile::Timer::start(crate::profile::Phase::Minimize);
    let t0 = Instant::now();
    let (e0, c0, f0) = (p.evaluations(), p.hvp_count(), p.factorization_count());
    let n = x0.len();
    let x_start = if params.max_travel.is_some() { x0.clone() } else { Vec::new() };
    let mut s = State { x: x0, e: 0.0, g: vec![0.0; n], iteration: 0 };
    let mut message = String::new();
    let status;
    if let Err(e) = p.model.check_finite(&s.x) {
        status = Termination::NonFinite;
        message = format!("the start is not finite: {e}");
    } else {
        s.e = p.energy_gradient(&s.x, &mut s.g);
        let converged = |s: &State| {
            max_force(&s.g) <= params.ftol && params.ftol_norm.is_none_or(|t| norm(&s.g) <= t)
        };
        status = loop {
            if !s.e.is_finite() || s.g.iter().any(|v| !v.is_finite()) {
                let advice = if s.iteration == 0 {
                    "the start itself: check it for overlapping vertices (`dcone eval` names the term)"
                } else if m.name() == "newton" {
                    "a step reached it: report this state (dcone's steps are bounded so that this should not happen)"
                } else {
                    "a step reached it: try --method newton"
                };
                message = format!("energy or force became non-finite at iteration {}: {}; {advice}", s.iteration, p.model.describe_non_finite(&s.x));
                break Termination::NonFinite;
            }
            observer(&Progress {
                iteration: s.iteration,
                evaluations: p.evaluations() - e0,
                hvps: p.hvp_count() - c0,
                seconds: t0.elapsed().as_secs_f64(),
                energy: s.e,
                max_force: max_force(&s.g),
                x: &s.x,
            });
            if converged(&s) {
                break Termination::Converged;
            }
            if s.iteration >= params.max_iterations {
                message = format!("{} iterations reached; raise the limit or try another method", params.max_iterations);
                break Termination::MaxIterations;
            }
            if p.evaluations() - e0 >= params.max_evaluations {
                message = format!("{} evaluations reached", params.max_evaluations);
                break Termination::MaxEvaluations;
            }
            if params.time_limit.is_some_and(|t| t0.elapsed() >= t) {
                message = format!("time limit of {:.1} s reached", params.time_limit.unwrap().as_secs_f64());
                break Termination::TimeLimit;
            }
            let e_before = s.e;
            match m.step(p, &mut s) {
                Step::Continue => {}
                Step::Fail(t, why) => {
                    message = format!("{why} (iteration {}, max force {:.3e})", s.iteration, max_force(&s.g));
                    break t;
                }
            }
            s.iteration += 1;
            crate::profile::iteration();
            if let Some(limit) = params.max_travel {
                let travel = s.x.iter().zip(&x_start).map(|(a, b)| a - b).collect::<Vec<f64>>();
                let far = super::problem::max_step(&travel);
                if far > limit {
                    message = format!("a vertex moved {far:.3} sigma from the start, farther than max_travel = {limit:.3} (iteration {})", s.iteration);
                    break Termination::Departed;
                }
            }
            // with the tip's z free, a sheet pulled through the hole falls forever
            if p.free[3 * p.model.tip() + 2] && p.model.fell_through(&s.x) {
                message = format!(
                    "the whole sheet is below the ring's plane (tip z {:.3} sigma, iteration {}): it was pulled through the hole, and at F = {} no equilibrium exists; use a larger sheet (sheet.radius) or a smaller force",
                    s.x[3 * p.model.tip() + 2],
                    s.iteration,
                    p.model.load.force
                );
                break Termination::FellThrough;
            }
            if params.etol > 0.0 && (e_before - s.e).abs() <= params.etol * e_before.abs().max(1e-300) && !converged(&s) {
                message = format!("relative energy change below etol = {:e} while the max force is {:.3e} > ftol", params.etol, max_force(&s.g));
                break Termination::Stalled;
            }
        };
    }
    let tip = p.model.tip();
    let report = Report {
        method: m.name().to_string(),
        status,
        message,
        iterations: s.iteration,
        evaluations: p.evaluations() - e0,
        hvps: p.hvp_count() - c0,
        factorizations: p.factorization_count() - f0,
        energy: s.e,
        max_force: max_force(&s.g),
        force_norm: norm(&s.g),
        tip_z: s.x[3 * tip + 2],
        seconds: t0.elapsed().as_secs_f64(),
    };
    (s.x, report)
}
