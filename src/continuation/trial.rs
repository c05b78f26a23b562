//! One trial equilibrium of the continuation and its verdict: did the step
//! follow the branch it started from?
//!
//! A step from the current equilibrium is predicted along the branch's
//! tangent and minimized from there. On the branch the correction is of
//! second order in the step while the prediction is of first order, so the
//! equilibrium is accepted as the continuation only when it lies within
//! `reach = max(ρ · predicted motion, floor)` of the prediction (largest
//! per-vertex distance; `ρ` = [`REACH_RATIO`], floor [`REACH_FLOOR`] d). A
//! minimum farther away is another state (`Elsewhere`) unless a trial at the
//! midpoint, predicted on the secant to it, shows the branch turned between
//! ([`bridge_reach`]), or the prediction from a nearer point of the branch
//! reaches it (`Runner::rejudged`, in a bracket); a minimization
//! that wanders beyond [`TRAVEL_FACTOR`] reaches ([`BRACKET_TRAVEL_FACTOR`]
//! in a bracket) is stopped (`Departed`)
//! rather than converged, so that a step across the end of a branch costs a
//! few iterations, not a snap.
use super::azimuthal::Spectrum;
use crate::minimize::{Report, Termination};
use crate::model::Energies;
use crate::stability::Stability;

/// The correction may be this fraction of the predicted motion.
pub const REACH_RATIO: f64 = 0.5;
/// A secant trial (a bridge, [`bridge_reach`]) may land this fraction of its
/// predicted motion from its prediction.
pub const BRIDGE_RATIO: f64 = 1.0 / 3.0;
/// ... or at least this many lattice spacings.
pub const REACH_FLOOR: f64 = 0.1;
/// A trial's minimization stops once it is this many reaches from its start
/// (4 and 0.5 d before: the same curve to z = 0.8 at R = 100, R_h = 25, with
/// 95 Newton iterations in departing trials instead of 112, 1.09x overall).
/// A departing trial spends most of its iterations near its start: past the
/// end of an asymmetric branch the prediction lies on the branch's unstable
/// continuation, where the force has almost no component along the unstable
/// mode, and the minimizer leaves only as round-off along it grows. (A push
/// of 1e-3 d along the anchor's softest mode made those trials leave sooner
/// but turned saddles the regula falsi uses into departures: the quickstart
/// took 15-16 s instead of 12-13 and its d-cone moved by 3e-4; not kept.)
pub const TRAVEL_FACTOR: f64 = 2.5;
/// ... and it may always travel this many lattice spacings.
pub const TRAVEL_FLOOR: f64 = 0.25;
/// A step is shortened so that its tangent predicts no vertex to move more
/// than this many lattice spacings (0.5 before; README, Where the time
/// goes: the steps past the d-cone).
pub const MAX_PREDICTED: f64 = 1.0;
/// A trial that needs more Newton iterations than this did not follow its
/// branch smoothly. (On-branch trials from the tangent's prediction converge
/// in at most 9 at R = 100, R_h = 25, 108 of 109; a budget of 12 cut the
/// quickstart from 19.1 to 15.3 s but broke a small-hole scene, whose
/// contact-limited steps need more than 12 at any step size, and moved a
/// symmetry breaking under displacement control by 0.8 %: not kept.)
pub const MAX_ITERATIONS: usize = 30;

/// A bracket's trial gives Newton-Raphson from its prediction this many
/// iterations to reach the branch's stationary point before it minimizes
/// instead (`Runner::correct`).
pub const CORRECTOR_ITERATIONS: usize = 6;

/// How a trial step ended.
#[derive(Copy, Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Verdict {
    /// A minimum near the prediction: the branch continues.
    Continues,
    /// A saddle near the prediction: the branch lost stability inside the step.
    Unstable,
    /// A minimum far from the prediction: another state, not the continuation.
    Elsewhere,
    /// The minimization left the prediction's neighbourhood (or converged
    /// to a far saddle): no state of the branch was found.
    Departed,
    /// The minimizer failed (iteration or time limit, non-finite, ...).
    Failed,
}

impl Verdict {
    /// Continues, or lost stability on the branch: the branch was found at the trial's control.
    pub fn on_branch(self) -> bool {
        matches!(self, Verdict::Continues | Verdict::Unstable)
    }
    pub fn key(self) -> &'static str {
        match self {
            Verdict::Continues => "continues",
            Verdict::Unstable => "unstable",
            Verdict::Elsewhere => "elsewhere",
            Verdict::Departed => "departed",
            Verdict::Failed => "failed",
        }
    }
}

/// An equilibrium (or a failed attempt at one) with everything a row needs
/// (serialized for the journal, [`super::journal`], which keeps the
/// stability's mode apart).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Candidate {
    /// What the trial prescribed.
    pub target: super::solve::Target,
    pub x: Vec<f64>,
    pub force: f64,
    pub z: f64,
    pub report: Report,
    pub energies: Energies,
    pub stability: Option<Stability>,
    pub spectrum: Spectrum,
    pub branch: String,
    /// The branch's tangent at `x` (dx per unit of the control).
    pub tangent: Option<Vec<f64>>,
    /// dF/dz along the branch at `x` (NaN when unknown).
    pub slope: f64,
    /// Largest per-vertex distance from the prediction (the minimizer's start).
    pub moved: f64,
    /// The distance within which it counts as the continuation.
    pub reach: f64,
    pub verdict: Verdict,
    /// Where the scene keeps the mirror (`run.keep_mirror`), `x` has it and
    /// the check's lowest mode is antisymmetric about the x axis: that
    /// eigenvalue, and whether the symmetric fields' lowest replaced it as
    /// `lambda_min` (above `-ANTISYMMETRIC_NEUTRAL`).
    pub antisymmetric: Option<(f64, bool)>,
}

impl Candidate {
    pub fn converged(&self) -> bool {
        self.report.status == Termination::Converged
    }
    pub fn saddle(&self) -> bool {
        self.stability.as_ref().is_some_and(|s| s.is_saddle(crate::stability::SADDLE_TOLERANCE))
    }
    pub fn lambda(&self) -> f64 {
        self.stability.as_ref().map_or(f64::NAN, |s| s.lambda_min)
    }
    /// lambda_min for the regula falsi of a bracket: NaN (bisection) where the
    /// check's Lanczos did not converge. At the paper's sheet, beside a
    /// bracketed symmetry breaking (lambda_min 1e-10, the Hessian singular to
    /// round-off), one check stopped at 60 steps with lambda_min 2.3e-4 where
    /// its neighbours had 1e-10 and -9e-8; the regula falsi then crawled at
    /// 2 % of the bracket a trial (2 minutes each) while the Illinois rule
    /// then in use halved the bad value.
    ///
    /// Where the mirror is kept and the lowest mode is antisymmetric
    /// (`antisymmetric`), the kept branch ends where that eigenvalue passes
    /// `-ANTISYMMETRIC_NEUTRAL` or the symmetric fields' passes zero: the
    /// value is the lesser of the two, the first shifted by the threshold,
    /// so that it changes sign where the branch ends and stays continuous
    /// across the threshold (where `lambda_min` jumps from the symmetric
    /// fields' lowest to the antisymmetric eigenvalue: on the six-fold sheet
    /// from 1.58 to -5.8e-5, which the bracket took for a `jump`).
    pub fn falsi_lambda(&self) -> f64 {
        let lambda = self.stability.as_ref().filter(|s| s.converged()).map_or(f64::NAN, |s| s.lambda_min);
        match self.antisymmetric {
            Some((a, replaced)) => {
                let shifted = a + super::solve::ANTISYMMETRIC_NEUTRAL;
                if replaced {
                    lambda.min(shifted)
                } else {
                    shifted
                }
            }
            None => lambda,
        }
    }
    pub fn mode(&self) -> Option<&[f64]> {
        self.stability.as_ref().map(|s| s.mode.as_slice()).filter(|m| !m.is_empty())
    }
    /// The energy the control minimizes (the load's potential included under force control).
    pub fn energy(&self) -> f64 {
        self.report.energy
    }
}

/// The reach of a trial whose prediction moved `predicted` (sigma), lattice spacing `d`.
pub fn reach(predicted: f64, d: f64) -> f64 {
    (REACH_RATIO * predicted).max(REACH_FLOOR * d)
}

/// The reach of a bridge: a trial at the midpoint between an anchor and a
/// stable state found beyond its trial's reach, predicted on the secant
/// between them (`Runner::bridges`). Where the two lie on one branch turned
/// between them (a kink, where contacts enter or leave the WCA cutoff and
/// the tangent changes at once), the midpoint's state lies within the turn's
/// quarter of the secant's prediction; where the far state is another
/// branch's, a jump of size D over a branch motion M, it lies about D/2 from
/// it, so a bridge holds only for D below M / 2 (ratio 1/3): as sensitive
/// as the tangent's own test (a landing more than `REACH_RATIO` of the
/// predicted motion away).
pub fn bridge_reach(predicted: f64, d: f64) -> f64 {
    (BRIDGE_RATIO * predicted).max(REACH_FLOOR * d)
}

/// How far a trial's minimization may wander before it is stopped.
pub fn travel(reach: f64, d: f64) -> f64 {
    (TRAVEL_FACTOR * reach).max(TRAVEL_FLOOR * d)
}

/// A bracket's trial stops once it is this many reaches from its start,
/// with no floor: its question is only whether the branch's state lies
/// within reach, and a trial past the end of a branch leaves at a crawl
/// (at z = 2.90 on the paper's sheet, 0.02 to 0.05 sigma per Newton
/// iteration). On the paper's sheet from z = 2.8489 to 3.3704 (a `jump`'s
/// bracket and a fold's): the same trials, verdicts and rows, 366 Newton
/// iterations against 395 and 93 factorizations against 100; the departing
/// trials of the jump's bracket 9 to 13 iterations against 16 to 18.
pub const BRACKET_TRAVEL_FACTOR: f64 = 1.5;

/// How far a bracket's trial may wander ([`BRACKET_TRAVEL_FACTOR`]).
pub fn bracket_travel(reach: f64) -> f64 {
    BRACKET_TRAVEL_FACTOR * reach
}

/// The verdict on a finished trial.
pub fn verdict(status: Termination, moved: f64, reach: f64, saddle: bool) -> Verdict {
    match status {
        Termination::Converged if moved <= reach => {
            if saddle {
                Verdict::Unstable
            } else {
                Verdict::Continues
            }
        }
        Termination::Converged if saddle => Verdict::Departed,
        Termination::Converged => Verdict::Elsewhere,
        Termination::Departed => Verdict::Departed,
        _ => Verdict::Failed,
    }
}

/// |cos| of the angle between `mode` and `tangent` on the coordinates where
/// `free` is true (NaN when either vanishes there).
pub fn overlap(mode: &[f64], tangent: &[f64], free: &[bool]) -> f64 {
    let (mut mt, mut mm, mut tt) = (0.0, 0.0, 0.0);
    for ((m, t), &f) in mode.iter().zip(tangent).zip(free) {
        if f {
            mt += m * t;
            mm += m * m;
            tt += t * t;
        }
    }
    if mm > 0.0 && tt > 0.0 {
        mt.abs() / (mm * tt).sqrt()
    } else {
        f64::NAN
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn verdicts() {
        use Termination::*;
        assert_eq!(verdict(Converged, 0.01, 0.1, false), Verdict::Continues);
        assert_eq!(verdict(Converged, 0.01, 0.1, true), Verdict::Unstable);
        assert_eq!(verdict(Converged, 0.5, 0.1, false), Verdict::Elsewhere);
        assert_eq!(verdict(Converged, 0.5, 0.1, true), Verdict::Departed);
        assert_eq!(verdict(Departed, 0.5, 0.1, false), Verdict::Departed);
        assert_eq!(verdict(MaxIterations, 0.0, 0.1, false), Verdict::Failed);
        assert!((reach(1.0, 1.0) - 0.5).abs() < 1e-15 && (reach(0.0, 1.0) - 0.1).abs() < 1e-15);
    }

    #[test]
    fn overlap_ignores_held_coordinates() {
        let free = [true, true, false];
        assert!((overlap(&[1.0, 0.0, 5.0], &[2.0, 0.0, -7.0], &free) - 1.0).abs() < 1e-15);
        assert!(overlap(&[1.0, 0.0, 0.0], &[0.0, 3.0, 1.0], &free).abs() < 1e-15);
        assert!(overlap(&[0.0, 0.0, 1.0], &[1.0, 0.0, 0.0], &free).is_nan());
    }
}
