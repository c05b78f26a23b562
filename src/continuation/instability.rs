//! Where a branch ends, what the end is, and where the sheet goes from it.
//!
//! **Locate.** A step whose trial did not follow the branch brackets the
//! branch's end between the last equilibrium of the branch (`lo`) and the
//! failed trial (`hi`). The bracket shrinks by trials from `lo`: regula
//! falsi (the ITP rule, [`Falsi`]) on lambda_min while `hi` is a saddle of
//! the branch; where `hi` has no state of the branch (past a fold there is
//! none at all), lambda_min's fall on the stable side extrapolated to zero
//! ([`end_estimate`]: like the square root of the distance at a fold,
//! linearly at a crossing); bisection otherwise. lambda_min jumps where a
//! pair enters or leaves the WCA cutoff: where it does not fall towards
//! zero on the stable side, the trials go beside the places between `lo`
//! and a saddle `hi` where pairs cross the cutoff ([`super::contacts`],
//! [`beside_crossing`]) before any regula falsi ([`bracket_rule`]).
//! A verdict at `hi` that may only say the step was long (no state near the
//! prediction) is tried again from every nearer `lo`: a branch that goes on
//! through `hi` was only curved, and a different state found there on the
//! way is reported as `branch_found`. A stable state found beyond a trial's
//! reach is first tried as the branch's own, turned at a kink between
//! (`Runner::bridges`: contacts entering or leaving the WCA cutoff change
//! the tangent at once; past the R = 100 d-cone most such states were
//! that, and each had cost a bracket and a spurious `jump` or
//! `bifurcation`); where it is, the bracket goes on from it. The bracket ends `fc_tolerance / 4`
//! wide (relative), so its midpoint is within `fc_tolerance`
//! (`slide_tolerance` past the d-cone and its trace-back, where it is set;
//! `bifurcation_tolerance` between the symmetry breaking and the d-cone,
//! where it is set, for crossings on the branch once lambda_min is seen to
//! fall to zero, a d-cone found so closed again: [`Runner::reclose`]).
//!
//! **Classify.** The critical mode (the saddle's lowest eigenvector at
//! `hi`, or the last stable one's at `lo`) against the branch's tangent
//! where the failed step started (a step before the end, where the tangent
//! is not yet dominated by the softening mode): a fold (limit point) has
//! them parallel, a bifurcation orthogonal (|cos| above or below 1/2).
//! Where lambda_min does not go to zero but jumps below it (a contact
//! leaving its WCA cutoff), the end is `discontinuous`. The first sign change of lambda_min on the
//! axisymmetric branch is the `symmetry_breaking`; a branch that ends and
//! snaps from a stretching-dominated state into a bending-dominated one is
//! the paper's `dcone`; any other end is a `limit_point` (fold) or a
//! `bifurcation`. Under displacement and arclength control, limit points of
//! F(z) are regular points of the branch: they are located by regula falsi
//! (ITP, [`Falsi`]) on dF/dz; the d-cone's F_c is then the largest of them on the
//! stretched branch, where force control leaves it.
//!
//! **Leave.** From a saddle, descend along its unstable mode (both signs,
//! the lower first) and minimize, repeating from a saddle found that way; a
//! seeded random push is the last resort. From the end of a fold, the same
//! from the last stable state along its critical mode.
use super::events::Event;
use super::hysteresis::{maxwell, Sample};
use super::runner::{Anchor, Runner};
use super::solve::{descend_along, problem, Target};
use super::state::{Critical, PendingEnd, Point, Resume};
use serde::{Deserialize, Serialize};
use super::trial::{self, Candidate, Verdict};
use crate::mesh::turn::Turn;
use crate::minimize::problem::{max_distance, max_step};
use crate::minimize::Termination;
use crate::rng::SplitMix64;
use crate::scene::Control;

/// Environment variable: exit (status 75) right after a located end is
/// checkpointed as pending, as a kill there would (`tests/run_cli.rs`).
pub const EXIT_AFTER_BRACKET: &str = "DCONE_EXIT_AFTER_BRACKET";

/// Trials one bracket may take.
const MAX_TRIALS: usize = 60;
/// Rounds of descent from successive saddles when leaving an unstable state.
const MAX_ROUNDS: usize = 4;

/// What locating a failed step found.
pub enum Located {
    /// The branch goes on through the step (it was only curved): its
    /// equilibrium at the step's end, and `branch_found` events.
    Continues(Candidate, Vec<Event>),
    /// The branch ends inside the bracket: its last equilibrium found (None:
    /// the current point), the first trial beyond, and how it was found.
    End(Option<Candidate>, Candidate, Search),
}

/// What [`Runner::bracketed`] makes of a located end.
struct Bracketed {
    crit: Critical,
    critical_mode: Option<Vec<f64>>,
    /// `hi` is a saddle of the branch (else it found no state of the branch).
    on_branch: bool,
    continuous: bool,
    /// Where lambda_min is zero: (event key, the control's name, value).
    lambda_zero: Option<(&'static str, &'static str, f64)>,
    z_hi: f64,
}

/// What closing a d-cone's coarse bracket again gave.
enum Reclosed {
    /// The bracket closed to fc_tolerance: the end again.
    Closed(Bracketed),
    /// The run has moved on (the branch went on, or the run finished).
    Done,
}

/// How an end was located: trials taken, and lambda_min along the branch
/// (h from the current point, lambda; NaN where the check's Lanczos did not
/// converge, see [`Candidate::falsi_lambda`]), the last entry at the
/// bracket's `lo`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Search {
    pub trials: usize,
    #[serde(with = "crate::io::nan_as_null_pairs")]
    pub lambdas: Vec<(f64, f64)>,
    pub h_hi: f64,
    /// The relative tolerance it was closed to.
    pub tolerance: f64,
    /// The branch's tangent where the failed step started: a step away from
    /// the end, where it is not yet dominated by the softening mode (at lo,
    /// near a bifurcation of an asymmetric branch, `(b . v) / lambda_min`
    /// makes any tangent parallel to the mode).
    pub tangent: Option<Vec<f64>>,
}

impl Search {
    /// Does lambda_min fall to zero within the bracket, as at a fold (like
    /// the square root of the distance) or a crossing (linearly)? From the
    /// last two points with a known lambda_min: the extrapolation of
    /// lambda^2 to the bracket's far end must lose at least half of it.
    /// Where a contact leaves its WCA cutoff instead, lambda_min jumps from a
    /// finite value to below zero.
    pub fn continuous(&self) -> bool {
        falls_to_zero(&self.lambdas, self.h_hi)
    }

    /// From the bracket's lo (the last entry of `lambdas`) to its far end.
    pub fn width(&self) -> f64 {
        self.h_hi - self.lambdas.last().map_or(0.0, |p| p.0)
    }

    /// The same bracket with h measured from its lo.
    pub fn rebased(&self) -> Search {
        let h_lo = self.h_hi - self.width();
        Search { lambdas: self.lambdas.iter().map(|&(h, l)| (h - h_lo, l)).collect(), h_hi: self.width(), ..self.clone() }
    }

    /// Where lambda_min reaches zero (h from the current point, as in
    /// `lambdas`): linear between the last converged value above zero and
    /// the next one at or below it, the bracket's `hi` (`hi_lambda`, NaN
    /// when unknown) included. A state counts as a saddle only below
    /// `-SADDLE_TOLERANCE`, so the bracket closes where lambda_min reaches
    /// -1e-8, not 0: on the paper's sheet (lambda_min = -1.11e-4 (z - z0))
    /// that is 9e-5 sigma past the crossing. None without such a pair.
    pub fn lambda_zero(&self, hi_lambda: f64) -> Option<f64> {
        let mut pts: Vec<(f64, f64)> = self.lambdas.iter().copied().chain(std::iter::once((self.h_hi, hi_lambda))).filter(|(h, l)| h.is_finite() && l.is_finite()).collect();
        pts.sort_by(|a, b| a.0.total_cmp(&b.0));
        let i = pts.iter().rposition(|&(_, l)| l > 0.0)?;
        let &(h1, l1) = pts.get(i + 1)?;
        let (h0, l0) = pts[i];
        Some(h0 + l0 * (h1 - h0) / (l0 - l1))
    }
}

/// [`Search::continuous`] on lambda_min along the branch (`lambdas`, h
/// from the current point) and the bracket's far end at `h_hi`.
fn falls_to_zero(lambdas: &[(f64, f64)], h_hi: f64) -> bool {
    // a crossing seen by converged checks: lambda_min went from above
    // zero to below it (beyond the noise of 1e-9) on the branch itself,
    // inside the saddle tolerance (the paper's sheet: +9.5e-11, -1.7e-9,
    // -7.3e-9 at the last three stable points, where lambda^2 grows)
    let known: Vec<(f64, f64)> = lambdas.iter().copied().filter(|(_, l)| l.is_finite()).collect();
    if known.windows(2).any(|w| w[0].1 > 0.0 && w[1].1 < -0.1 * crate::stability::SADDLE_TOLERANCE) {
        return true;
    }
    let mut known = known.iter().rev();
    let (Some(&(h1, l1)), Some(&(h0, l0))) = (known.next(), known.next()) else {
        return true;
    };
    if h1 <= h0 {
        return true;
    }
    let slope = (l1 * l1 - l0 * l0) / (h1 - h0);
    let at_hi = l1 * l1 + slope * (h_hi - h1);
    at_hi <= 0.5 * l1 * l1
}

/// The next trial of a bracket `[lo, hi]` on a value that changes sign
/// across it (lambda_min at an end of a branch, dF/dz at a limit point of
/// F(z)): the ITP rule (interpolate, truncate, project; Oliveira and
/// Takahashi, ACM TOMS 47, 2020). The regula falsi point, pushed towards the
/// midpoint by `0.2 w^2 / w0` (so that the next trial lands past the zero
/// and closes the bracket from the other side, which plain regula falsi
/// never does), and kept close enough to the midpoint that the bracket
/// reaches `tol` in at most one trial more than bisection would take.
/// Bisection while either value is unknown or the signs do not differ.
/// (To close [0, 1] to 1e-4, where bisection takes 14 trials, ITP takes 6
/// for a linear value, 6 for a curved one and 15 for a cubic one; the
/// Illinois rule before it took 4, 6 and 24: no slower on a smooth value,
/// and bounded on a flat one.)
pub struct Falsi {
    pub lo: f64,
    pub hi: f64,
    /// The bracket's first width, its tolerance, and the trials budgeted and taken.
    w0: f64,
    tol: f64,
    n_max: i32,
    j: i32,
}

impl Falsi {
    /// Values `lo` and `hi` at the ends of a bracket `w0` wide, to close to `tol`.
    pub fn new(lo: f64, hi: f64, w0: f64, tol: f64) -> Self {
        let n_half = ((w0 / tol).log2().ceil() as i32).max(0);
        Falsi { lo, hi, w0, tol, n_max: n_half + 1, j: 0 }
    }

    /// The same bracket, now `w` wide, to close to `tol` instead (the
    /// values at its ends kept): a no-op where `tol` is unchanged.
    pub fn retarget(&mut self, w: f64, tol: f64) {
        if tol != self.tol {
            *self = Falsi::new(self.lo, self.hi, w, tol);
        }
    }

    /// The next trial inside `(h_lo, h_hi)`; by regula falsi only where `interpolate`.
    pub fn next(&mut self, h_lo: f64, h_hi: f64, interpolate: bool) -> f64 {
        let rule = if interpolate { Next::Interpolate(self.lo, self.hi) } else { Next::Bisect };
        self.next_by(h_lo, h_hi, rule)
    }

    /// The next trial inside `(h_lo, h_hi)` by `rule` ([`bracket_rule`]):
    /// bisection; regula falsi on values at the ends (bisection where they
    /// are unknown or of one sign); or a model's aim, only projected (the
    /// model has placed it past the zero already).
    pub fn next_by(&mut self, h_lo: f64, h_hi: f64, rule: Next) -> f64 {
        let w = h_hi - h_lo;
        let half = h_lo + 0.5 * w;
        // how far from the midpoint a trial may be, with `slack` trials more
        // than the budget
        let room = |slack: i32| (0.5 * self.tol * 2f64.powi(self.n_max + slack - self.j) - 0.5 * w).max(0.0);
        let radius = room(0);
        let aim_radius = room(AIM_SLACK);
        self.j += 1;
        let (a, b) = match rule {
            Next::Interpolate(a, b) if a.is_finite() && b.is_finite() && a * b < 0.0 => (a, b),
            Next::Aim(aim) | Next::Beside(aim) if aim > h_lo && aim < h_hi => {
                let radius = aim_radius;
                let toward = (half - aim).signum();
                let h = if (aim - half).abs() <= radius { aim } else { half - toward * radius };
                return h.clamp(h_lo + 1e-3 * w, h_hi - 1e-3 * w);
            }
            _ => return half,
        };
        let falsi = h_lo + w * a / (a - b);
        let toward = (half - falsi).signum();
        let delta = 0.2 * w * w / self.w0;
        let truncated = if delta <= (half - falsi).abs() { falsi + toward * delta } else { half };
        let h = if (truncated - half).abs() <= radius { truncated } else { half - toward * radius };
        h.clamp(h_lo + 1e-3 * w, h_hi - 1e-3 * w)
    }
}

/// How a bracket picks its next trial ([`Falsi::next_by`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Next {
    Bisect,
    /// Regula falsi on these values at `lo` and `hi` (ITP).
    Interpolate(f64, f64),
    /// A model's estimate of the end, put past it.
    Aim(f64),
    /// Beside a place where pairs cross the WCA cutoff ([`beside_crossing`]).
    Beside(f64),
}

/// The next trial's rule of a bracket with `lo` (`h_lo`, stable) and `hi`
/// (`h_hi`), to close to `tol`:
///
/// - `hi` a saddle of the branch (`on_branch`) where lambda_min does not
///   fall towards zero on the stable side ([`falls_to_zero`]: a jump, not a
///   crossing) and pairs leave the WCA cutoff between `lo` and `hi`
///   (`crossings`, called only then: the controls where they do, sorted;
///   [`super::contacts`]): lambda_min jumps there, and no line through its
///   values at the ends models it; the trial beside one of them
///   ([`beside_crossing`]).
/// - `hi` a saddle of the branch (`on_branch`; `lo` and `hi` their values of
///   [`Candidate::falsi_lambda`]): regula falsi on lambda_min shifted by the
///   saddle tolerance, since a state is a saddle only below
///   `-SADDLE_TOLERANCE` (unshifted, a stable `lo` at lambda_min -4.4e-9
///   beside the paper's symmetry breaking had the sign of `hi`, and the
///   bracket bisected six trials of 13 to 25 s each to a zero it could
///   have interpolated).
/// - no state of the branch at `hi` (departed, elsewhere, failed): where
///   lambda_min falls towards `hi` on the last stable points (`lambdas`),
///   the end's estimate of [`end_estimate`], half a tolerance past it (and
///   at most half a tolerance short of `hi`: the trial that closes the
///   bracket if it is stable), so that it lands past the end as often as
///   short of it; `overshot` such trials in a row having landed past the end
///   since `lo` last moved, the estimate of a fold (lambda^2 linear, the
///   lowest of the estimates), then bisection. An estimate outside the
///   bracket is no model of it: bisection. Where a pair leaves the WCA
///   cutoff ahead of `lo` (along its tangent) with a jump that alone takes
///   lambda_min below zero (`crossings`: the first such), the end is no
///   farther: the trial beside it, unless the estimate is nearer.
#[allow(clippy::too_many_arguments)]
pub fn bracket_rule(lambdas: &[(f64, f64)], h_lo: f64, lo: f64, h_hi: f64, hi: f64, on_branch: bool, crossings: &mut dyn FnMut() -> Vec<f64>, tol: f64, overshot: usize) -> Next {
    const S: f64 = crate::stability::SADDLE_TOLERANCE;
    if on_branch {
        if !falls_to_zero(lambdas, h_hi) {
            if let Some(h) = beside_crossing(&crossings(), h_lo, h_hi, tol) {
                return Next::Beside(h);
            }
        }
        return Next::Interpolate(lo + S, hi + S);
    }
    let estimate = match overshot {
        0 => end_estimate(lambdas, true),
        1 => end_estimate(lambdas, false),
        _ => None,
    };
    // (a pair leaving the cutoff whose jump alone takes lambda_min below
    // zero bounds the end: beside it, unless the fall's estimate is nearer)
    let estimate = estimate.filter(|&e| e > h_lo && e < h_hi);
    let aim = estimate.map_or(Next::Bisect, |e| Next::Aim((e + 0.5 * tol).min(h_hi - 0.5 * tol)));
    match crossings().first() {
        Some(&b) if estimate.is_none_or(|e| b < e) => beside_crossing(&[b], h_lo, h_hi, tol).map_or(aim, Next::Beside),
        _ => aim,
    }
}

/// The trial beside the middle one of `crossings` (sorted, inside the
/// bracket `(h_lo, h_hi)` that closes to `tol`), a quarter of `tol` from it:
/// on `hi`'s side, or on `lo`'s where it lies within half a tolerance of
/// `hi`. Either the jump is at that crossing, and the trial beside it on
/// the other side closes the bracket, or the bracket loses the crossings
/// on one side of it (bisection on the crossings, where there are many).
/// None without a crossing with room beside it.
pub fn beside_crossing(crossings: &[f64], h_lo: f64, h_hi: f64, tol: f64) -> Option<f64> {
    let eps = 0.25 * tol;
    let beside: Vec<f64> = crossings
        .iter()
        .map(|&b| if h_hi - b < 2.0 * eps { b - eps } else { b + eps })
        .filter(|&h| h > h_lo + 0.5 * eps && h < h_hi - 0.5 * eps)
        .collect();
    beside.get(beside.len() / 2).copied()
}

/// Where lambda_min along a branch reaches zero, from its last three known
/// points (`lambdas`: h, lambda_min; NaN unknown): lambda^q through the last
/// two extrapolated linearly, with `q` in [1, 2] such that the third last
/// lies on the same line (`fit`), else q = 2. Near a fold lambda_min falls
/// like the square root of the distance (q = 2), at a crossing linearly (q
/// = 1); for lambda_min falling like any power between, the fit is exact,
/// and q = 2 is the lowest estimate of them. None unless lambda_min is
/// positive and falls over the three, or where the fit finds no such `q`
/// (lambda_min curved otherwise: bisection is then as good; from two
/// points the estimate was too poor, at R = 100 a symmetry breaking's
/// bracket took 13 trials instead of 7).
pub fn end_estimate(lambdas: &[(f64, f64)], fit: bool) -> Option<f64> {
    let mut known: Vec<(f64, f64)> = lambdas.iter().copied().filter(|(h, l)| h.is_finite() && l.is_finite()).collect();
    known.sort_by(|a, b| a.0.total_cmp(&b.0));
    let [.., (hm, lm), (h0, l0), (h1, l1)] = known[..] else {
        return None;
    };
    if !(hm < h0 && h0 < h1 && l1 > 0.0 && l0 > l1 && lm > l0) {
        return None;
    }
    let q = if fit { power_fit([(hm, lm), (h0, l0), (h1, l1)])? } else { 2.0 };
    Some(h1 + (h1 - h0) / ((l0 / l1).powf(q) - 1.0))
}

/// The `q` in [1, 2] that puts the three points' `l^q` on one line (None
/// where none near does).
fn power_fit(p: [(f64, f64); 3]) -> Option<f64> {
    let [(h0, l0), (h1, l1), (h2, l2)] = p;
    // lambda^q at h2 on the line through the first two, less its own,
    // scaled by the last lambda^q
    let off = |q: f64| {
        let (a, b) = ((l0 / l2).powf(q), (l1 / l2).powf(q));
        b + (b - a) * (h2 - h1) / (h1 - h0) - 1.0
    };
    // (searched a little wider, so that an exact power at either end is found)
    let (mut lo, mut hi) = (0.8, 2.5);
    let (f_lo, f_hi) = (off(lo), off(hi));
    if f_lo * f_hi > 0.0 {
        return None;
    }
    for _ in 0..40 {
        let m = 0.5 * (lo + hi);
        if off(m) * f_lo > 0.0 {
            lo = m;
        } else {
            hi = m;
        }
    }
    Some((0.5 * (lo + hi)).clamp(1.0, 2.0))
}

/// A crossing of the WCA cutoff inside a bracket is a place lambda_min may
/// jump ([`Runner::crossings_between`]) where its jump of the lowest modes'
/// Rayleigh quotient is at least this share of lambda_min's fall across the
/// bracket.
pub const CROSSING_SHARE: f64 = 0.1;

/// A model's aim ([`Next::Aim`], and a trial beside a crossing of the WCA
/// cutoff, [`Next::Beside`]) may stray farther from the midpoint than
/// regula falsi's, by this many trials of budget: the bracket then takes at
/// most two trials more than bisection, not one (its estimates far from the end, from points far
/// apart, are poor, and would use up the slack the close ones need: on a
/// fold curved as sqrt(x) (1 + 0.8 x), 13 trials against 15, where bisection
/// takes 14; unit tests).
const AIM_SLACK: i32 = 1;

struct Failure {
    h: f64,
    c: Candidate,
    /// The anchor's h when this verdict was reached.
    from: f64,
}

/// The event of a located point.
pub fn event_of(c: &Critical, step: usize) -> Event {
    Event::new(&c.kind, c.force, c.z, step)
        .with("force_lo", c.force_lo)
        .with("force_hi", c.force_hi)
        .with("z_lo", c.z_lo)
        .with("z_hi", c.z_hi)
        .with("lambda_lo", num(c.lambda_lo))
        .with("lambda_hi", num(c.lambda_hi))
        .with("mechanism", c.mechanism.clone())
        .with("overlap", num(c.overlap))
        .with("wavenumber", c.wavenumber)
        .with("bisections", c.bisections)
        .with("branch", c.branch.clone())
}

/// JSON has no NaN: null.
fn num(v: f64) -> serde_json::Value {
    serde_json::Number::from_f64(v).map_or(serde_json::Value::Null, serde_json::Value::Number)
}

/// A failed trial at `h`: a stable state found there is kept (for
/// `branch_found`); the value of lambda_min it gives the regula falsi.
fn note_failure(found: &mut Vec<(f64, Candidate)>, h: f64, c: &Candidate) -> f64 {
    if c.verdict == Verdict::Elsewhere {
        found.push((h, c.clone()));
    }
    if c.verdict == Verdict::Unstable {
        c.falsi_lambda()
    } else {
        f64::NAN
    }
}

/// The bracket's `lo` moves to the trial `c` at `h`.
fn advance_to(lambdas: &mut Vec<(f64, f64)>, lo_cand: &mut Option<Candidate>, h: f64, c: Candidate) -> Anchor {
    lambdas.push((h, c.falsi_lambda()));
    let a = anchor(h, &c);
    *lo_cand = Some(c);
    a
}

fn anchor(h: f64, c: &Candidate) -> Anchor {
    Anchor { h, x: c.x.clone(), tangent: c.tangent.clone(), mode: c.mode().map(<[f64]>::to_vec), lambda: c.lambda(), falsi: c.falsi_lambda() }
}

impl Runner<'_> {
    /// Brackets the end of the branch between the current point and the
    /// failed trial `bad` at `h_bad` (see the module docs); a `bad` found
    /// elsewhere has been tried as a kink of the branch (`Runner::bridges`),
    /// and `known` is that trial's midpoint, where it found a stable state
    /// beyond its reach too.
    pub(super) fn locate(&mut self, h_bad: f64, bad: Candidate, known: Option<(f64, Candidate)>, crossing: Option<f64>) -> Located {
        // relative tolerances: a crossing on the branch (hi a saddle of it)
        // closes to `crossing` where it is set (`run.bifurcation_tolerance`);
        // an end with no state of the branch beyond (a snap, as the d-cone's
        // most often is) to `located_tolerance`
        // (and only once lambda_min is seen to fall to zero on the way, so
        // that the bracket's width does not read a crossing as a jump: R =
        // 100 at z = 0.777, lambda_min 2.1e-6 at lo and -1.4e-6 at hi)
        let (fine, scale) = (self.located_tolerance(), 0.25 * self.control_scale());
        let relative = |c: &Candidate, h: f64, lambdas: &[(f64, f64)]| match crossing {
            Some(coarse) if c.verdict == Verdict::Unstable && falls_to_zero(lambdas, h) => coarse,
            _ => fine,
        };
        let tol = |c: &Candidate, h: f64, lambdas: &[(f64, f64)]| scale * relative(c, h, lambdas);
        let mut lo = self.here_anchor();
        let mut lo_cand: Option<Candidate> = None;
        let mut found: Vec<(f64, Candidate)> = Vec::new();
        if bad.verdict == Verdict::Elsewhere {
            found.push((h_bad, bad.clone()));
        }
        let mut fails = vec![Failure { h: h_bad, c: bad, from: 0.0 }];
        // (a stable state found elsewhere counts as a failure of the branch
        // until a trial from a nearer point, or its prediction, says
        // otherwise: `lo` is fresh, and fails[0] is tried again from it)
        let mut fresh = false;
        if let Some((h, c)) = known.filter(|(h, c)| *h > 0.0 && *h < h_bad && c.verdict == Verdict::Elsewhere) {
            found.push((h, c.clone()));
            fails.insert(0, Failure { h, c, from: 0.0 });
            fresh = true;
        }
        let mut events = Vec::new();
        let mut trials = 0;
        // model trials in a row past the end since lo last moved (bracket_rule)
        let mut overshot = 0;
        let mut lambdas = self.branch_history();
        lambdas.push((0.0, lo.falsi));
        // regula falsi (ITP) on lambda_min while hi is a saddle of the
        // branch and lo stable; bisection otherwise
        let mut falsi = Falsi::new(lo.falsi, fails[0].c.falsi_lambda(), fails[0].h - lo.h, tol(&fails[0].c, fails[0].h, &lambdas));
        loop {
            loop {
                // a verdict that may only say the step was long is judged
                // again from a fresh lo: a stable state found there that the
                // prediction from lo reaches is the branch's own; else it is
                // tried again once lo is at least four times as close
                while fresh && fails[0].c.verdict != Verdict::Unstable {
                    let hf = fails[0].h;
                    let r = match self.rejudged(&lo, hf, &fails[0].c) {
                        Some(r) => r,
                        None if hf - lo.h < 0.25 * (hf - fails[0].from) => {
                            let r = self.trial(&lo, hf);
                            trials += 1;
                            if r.verdict != Verdict::Continues {
                                falsi.hi = note_failure(&mut found, hf, &r);
                                fails[0] = Failure { h: hf, c: r, from: lo.h };
                                break;
                            }
                            r
                        }
                        None => break,
                    };
                    fails.remove(0);
                    // one coexisting state reported per bracket
                    if events.is_empty() {
                        if let Some((_, other)) = found.iter().find(|(hh, o)| *hh == hf && max_distance(&o.x, &r.x) > r.reach) {
                            let dist = max_distance(&other.x, &r.x);
                            events.push(self.branch_found(other, &r, dist));
                        }
                    }
                    found.retain(|(hh, _)| *hh != hf);
                    if fails.is_empty() {
                        return Located::Continues(r, events);
                    }
                    falsi = Falsi::new(r.falsi_lambda(), fails[0].c.falsi_lambda(), fails[0].h - hf, tol(&fails[0].c, fails[0].h, &lambdas));
                    overshot = 0;
                    lo = advance_to(&mut lambdas, &mut lo_cand, hf, r);
                }
                fresh = false;
                // (the tolerance may change as the trials see lambda_min fall)
                let t = tol(&fails[0].c, fails[0].h, &lambdas);
                if fails[0].h - lo.h <= t || trials >= MAX_TRIALS {
                    break;
                }
                falsi.retarget(fails[0].h - lo.h, t);
                let on_branch = fails[0].c.verdict == Verdict::Unstable;
                // (how many crossings the rule saw, for the log)
                let mut seen = 0;
                let rule = {
                    let (hi, values) = (&fails[0], (falsi.lo, falsi.hi));
                    let mut find = || {
                        let found = self.crossings_between(&lo, hi.h, &hi.c, values, t);
                        seen = found.len();
                        found
                    };
                    bracket_rule(&lambdas, lo.h, falsi.lo, hi.h, falsi.hi, on_branch, &mut find, t, overshot)
                };
                let h = falsi.next_by(lo.h, fails[0].h, rule);
                let projected = |aim: f64| if h == aim { String::new() } else { format!(", projected to h = {h:.6e}") };
                match rule {
                    Next::Aim(aim) => self.out.log(&format!("  the end extrapolated from lambda_min's fall on the stable side: aimed at h = {aim:.6e}{}", projected(aim))),
                    Next::Beside(aim) if on_branch => self.out.log(&format!(
                        "  pairs leave the WCA cutoff between lo and hi at {} places (lambda_min may jump there): the trial beside one, at h = {aim:.6e}{}",
                        seen,
                        projected(aim)
                    )),
                    Next::Beside(aim) => self.out.log(&format!(
                        "  a pair leaves the WCA cutoff ahead of lo whose jump alone takes lambda_min below zero: the trial beside it, at h = {aim:.6e}{}",
                        projected(aim)
                    )),
                    _ => {}
                }
                let c = self.trial(&lo, h);
                trials += 1;
                if c.verdict != Verdict::Continues {
                    overshot += matches!(rule, Next::Aim(_)) as usize;
                    falsi.hi = note_failure(&mut found, h, &c);
                    fails.insert(0, Failure { h, c, from: lo.h });
                    continue;
                }
                falsi.lo = c.falsi_lambda();
                overshot = 0;
                lo = advance_to(&mut lambdas, &mut lo_cand, h, c);
                fresh = true;
            }
            // a stable state at the bracket's far end may be the branch's own,
            // turned at a kink inside the bracket (`Runner::bridges`): then the
            // bracket goes on from it to the next failure (the failed step
            // itself the runner has tried so before it called this)
            let tried = lo.h == 0.0 && fails[0].h == h_bad;
            if fails[0].c.verdict != Verdict::Elsewhere || tried || trials >= MAX_TRIALS {
                break;
            }
            trials += 1;
            if self.bridges(&lo, fails[0].h, &fails[0].c).is_err() {
                break;
            }
            let f = fails.remove(0);
            found.retain(|(hh, _)| *hh != f.h);
            if fails.is_empty() {
                return Located::Continues(f.c, events);
            }
            falsi = Falsi::new(f.c.falsi_lambda(), fails[0].c.falsi_lambda(), fails[0].h - f.h, tol(&fails[0].c, fails[0].h, &lambdas));
            overshot = 0;
            lo = advance_to(&mut lambdas, &mut lo_cand, f.h, f.c);
        }
        self.state.events.extend(events);
        let hi = fails.remove(0);
        let tolerance = relative(&hi.c, hi.h, &lambdas);
        Located::End(lo_cand, hi.c, Search { trials, lambdas, h_hi: hi.h, tolerance, tangent: self.state.tangent.clone() })
    }

    /// Where pairs leave the WCA cutoff between the bracket's `lo` and its
    /// far end `hi` (at `h_hi`; pairs entering it cannot lower lambda_min:
    /// [`super::contacts::Crossing`]), as controls inside the
    /// bracket, merged within a quarter of `tol`. `hi` a saddle of the
    /// branch: those between the two states whose jump of their lowest
    /// modes' Rayleigh quotients is at least [`CROSSING_SHARE`] of lambda_min's
    /// fall between them (`values`, at `lo` and `hi`: a pair where the
    /// critical mode does not move cannot make it cross; where the fall is
    /// unknown, every one). No state of the branch at `hi`: the first pair
    /// to leave ahead of `lo` along its tangent whose jump of `lo`'s lowest
    /// mode's Rayleigh quotient is at least lambda_min at `lo`, so that it
    /// alone takes lambda_min below zero (the Rayleigh quotient bounds it
    /// from above). Without a converged lambda_min at `lo`, or its mode,
    /// none.
    fn crossings_between(&self, lo: &Anchor, h_hi: f64, hi: &Candidate, values: (f64, f64), tol: f64) -> Vec<f64> {
        use super::contacts::{leaving_ahead, leaving_between, Side};
        // (under arclength control the tangent is dx/dz, not per unit of h)
        let per_h = self.spec.control != Control::Arclength;
        let along = self.state.direction;
        let a = Side { h: lo.h, x: &lo.x, tangent: lo.tangent.as_deref().filter(|_| per_h), along, mode: lo.mode.as_deref() };
        let found: Vec<_> = if hi.verdict == Verdict::Unstable {
            let b = Side { h: h_hi, x: &hi.x, tangent: hi.tangent.as_deref().filter(|_| per_h), along, mode: hi.mode() };
            let fall = values.0 - values.1;
            leaving_between(&self.model.terms, &a, &b, 0.25 * tol).into_iter().filter(|c| !(c.jump < CROSSING_SHARE * fall)).collect()
        } else {
            leaving_ahead(&self.model.terms, &a, h_hi, 0.25 * tol).into_iter().filter(|c| c.jump >= values.0).take(1).collect()
        };
        found.into_iter().filter(|c| c.h > lo.h && c.h < h_hi).map(|c| c.h).collect()
    }

    /// The row before the current point on its branch, as (h, lambda_min)
    /// with h < 0 its distance along the control.
    fn branch_history(&self) -> Vec<(f64, f64)> {
        let (k, rows) = (self.state.here_row, &self.state.rows);
        match (self.state.before, k.checked_sub(1).map(|j| &rows[j])) {
            (Some(b), Some(r)) if r.branch == rows[k].branch => {
                let here = self.state.here;
                let dist = match self.spec.control {
                    Control::Force => (here.force - b.force).abs(),
                    Control::Displacement => (here.z - b.z).abs(),
                    Control::Arclength => (here.z - b.z).hypot((here.force - b.force) / self.state.f_scale.unwrap_or(1.0)),
                };
                // (where the mirror is kept, the value the bracket follows)
                vec![(-dist, self.state.before_falsi.unwrap_or(r.lambda_min))]
            }
            _ => Vec::new(),
        }
    }

    /// A `branch_found` event for `other`, a stable state at the same
    /// control as `on` (the branch's own), `dist` from it; writes its snapshot.
    fn branch_found(&mut self, other: &Candidate, on: &Candidate, dist: f64) -> Event {
        let step = self.state.rows.len();
        let stem = format!("branch_found_{step:06}_{}", self.state.events.iter().filter(|e| e.kind == "branch_found").count());
        let row = self.row(other);
        if let Err(e) = self.out.snapshot(&self.model, &other.x, &row, &stem) {
            self.out.log(&format!("  could not write the snapshot of the state found: {e}"));
        }
        self.out.log(&format!("  another stable state at F = {} z = {}: {dist:.3} from the branch's own (snapshot {stem})", other.force, other.z));
        Event::new("branch_found", other.force, other.z, step)
            .with("distance", dist)
            .with("energy", other.energy())
            .with("energy_branch", on.energy())
            .with("z_branch", on.z)
            .with("force_branch", on.force)
            .with("stretch", other.energies.stretch)
            .with("bend", other.energies.bend)
            .with("wavenumber", other.spectrum.wavenumber())
            .with("snapshot", format!("snapshots/{stem}.snapshot.json"))
    }

    /// What a located end is, from the current point (the bracket's last
    /// state, its row accepted) and the first trial beyond (`hi`): the
    /// critical point, classified by its mode against the branch's tangent,
    /// and where lambda_min is zero; logged.
    fn bracketed(&mut self, hi: &Candidate, search: &Search) -> Bracketed {
        let lo_row = self.state.rows[self.state.here_row].clone();
        let free = problem(&self.model, &self.settings, &hi.target).free;
        let on_branch = hi.verdict == Verdict::Unstable;
        let critical_mode: Option<Vec<f64>> = if on_branch { hi.mode().map(<[f64]>::to_vec) } else { self.state.mode.clone() };
        let overlap = match (&critical_mode, search.tangent.as_ref().or(self.state.tangent.as_ref())) {
            (Some(m), Some(t)) => trial::overlap(m, t, &free),
            _ => f64::NAN,
        };
        let continuous = search.continuous();
        let mechanism = if !continuous {
            "discontinuous"
        } else if overlap > 0.5 {
            "fold"
        } else if overlap.is_finite() {
            "subcritical_bifurcation"
        } else {
            "unknown"
        };
        let wavenumber = critical_mode.as_ref().map_or(0, |m| self.rings.spectrum(m).wavenumber());
        let (f_hi, z_hi) = match hi.target {
            Target::Force(f) => (f, if on_branch { hi.z } else { f64::NAN }),
            Target::Displacement(z) => (if on_branch { hi.force } else { f64::NAN }, z),
            Target::Arclength { z0, tz, h, .. } => (if on_branch { hi.force } else { f64::NAN }, if on_branch { hi.z } else { z0 + h * tz }),
        };
        let (force, z) = match self.spec.control {
            Control::Force => (0.5 * (lo_row.force + f_hi), lo_row.z),
            Control::Displacement => (lo_row.force, 0.5 * (lo_row.z + z_hi)),
            Control::Arclength => (lo_row.force, lo_row.z),
        };
        let crit = Critical {
            kind: String::new(),
            force,
            z,
            force_lo: lo_row.force,
            force_hi: f_hi,
            z_lo: lo_row.z,
            z_hi,
            lambda_lo: lo_row.lambda_min,
            lambda_hi: if on_branch { hi.lambda() } else { f64::NAN },
            mechanism: mechanism.into(),
            overlap,
            wavenumber,
            bisections: search.trials,
            branch: "none".into(),
        };
        // a crossing (not a fold's square root): where lambda_min is zero, in the control
        // (key, the control's name, value); arclength's h is not a control value
        let h_lo = search.lambdas.last().map_or(f64::NAN, |p| p.0);
        let zero = if continuous && mechanism != "fold" { search.lambda_zero(if on_branch { hi.falsi_lambda() } else { f64::NAN }) } else { None };
        let lambda_zero = zero
            .and_then(|h| match self.spec.control {
                Control::Force => Some(("force_lambda_zero", "F", lo_row.force + self.state.direction * (h - h_lo))),
                Control::Displacement => Some(("z_lambda_zero", "z", lo_row.z + self.state.direction * (h - h_lo))),
                Control::Arclength => None,
            })
            .filter(|&(_, _, v)| v.is_finite());
        self.out.log(&format!(
            "  the branch {} ends between F = {} z = {} (lambda_min {:.4e}) and F = {f_hi} z = {z_hi} ({}, lambda_min {:.4e}): {mechanism} (overlap {overlap:.3}), wavenumber {wavenumber}, {} trials{}",
            self.state.branch,
            lo_row.force,
            lo_row.z,
            lo_row.lambda_min,
            hi.verdict.key(),
            hi.lambda(),
            search.trials,
            lambda_zero.map_or(String::new(), |(_, name, v)| format!("; lambda_min = 0 at {name} = {v}"))
        ));
        Bracketed { crit, critical_mode, on_branch, continuous, lambda_zero, z_hi }
    }

    /// Writes the checkpoint with the located end pending
    /// (`RunState::pending_end`): the bracket as seen from the current
    /// point, its last state on the branch. Leaving an end can take as long
    /// as its bracket (the paper's sheet: 89 to 884 s); a run killed
    /// meanwhile then closes the bracket again with one trial
    /// ([`Runner::resume_pending`]). The next checkpoint clears it.
    fn mark_pending(&mut self, search: &Search, hi: &Candidate) -> crate::error::Result<()> {
        if self.spec.control == Control::Arclength {
            // (the bracket's hyperplane is the original point's, not the current one's)
            return Ok(());
        }
        self.state.pending_end = Some(PendingEnd { search: search.rebased(), h: self.state.h, verdict: hi.verdict.key().to_string() });
        self.save_state()?;
        // (the bracket's evaluations are done with; the leaving's go on the journal)
        self.clear_journal();
        if self.exit_after_bracket {
            // a kill at the worst moment, for the tests (README, Tests)
            self.out.log(&format!("  {EXIT_AFTER_BRACKET}: exiting with the end pending"));
            std::process::exit(75);
        }
        Ok(())
    }

    /// A run resumed with an end pending: one trial from the current point
    /// to the bracket's far end, then the end is classified and left as the
    /// interrupted run would have (its trials' lambda_min and tangent kept).
    pub(super) fn resume_pending(&mut self, p: PendingEnd) -> crate::error::Result<()> {
        let mut search = p.search;
        let width = search.h_hi;
        self.out.log(&format!("  resumed with a located end pending: its far end {width:.4e} away tried again"));
        self.exit_after_bracket = false;
        let here = self.here_anchor();
        // (a trial the interrupted run did not take: the journal, which
        // holds the leaving's evaluations, is neither read nor written)
        self.bracketing = true;
        self.journal_paused = true;
        let c = self.trial(&here, width);
        self.journal_paused = false;
        self.bracketing = false;
        self.state.h = p.h;
        if c.verdict.key() != p.verdict {
            // the far end reads otherwise from here (the bracket's own trial
            // came from a farther state): the bracket from the current point
            self.out.log(&format!("  the far end is {} from here, {} in the bracket: locating again", c.verdict.key(), p.verdict));
            return self.locate_and_leave(width, c, None);
        }
        search.trials += 1;
        crate::profile::timed(crate::profile::Phase::Bracketing, || self.end_of_branch(None, c, search))
    }

    /// The d-cone found at the end of a bracket coarser than fc_tolerance
    /// (`run.bifurcation_tolerance`): the bracket is closed again to
    /// fc_tolerance, from the current point (its last state before the
    /// snap) to `hi`. The snapped state stays: an equilibrium of the d-cone
    /// branch at the coarse bracket's far end. Where the branch turns out to
    /// go on through `hi` from a nearer state (the coarse bracket's `hi` only
    /// said its step was long), it is followed and the snapped state dropped:
    /// a run never leaves a branch because a step was large.
    fn reclose(&mut self, hi: &Candidate, search: &Search) -> crate::error::Result<Reclosed> {
        let h = search.width();
        self.out.log(&format!("  the end is the d-cone: its bracket ({:.3e} of the control, to {:e}) closed again to fc_tolerance = {:e}", h, search.tolerance, self.spec.fc_tolerance));
        // (its trials converge Newton-Raphson from the prediction first, as any bracket's)
        self.bracketing = true;
        let located = self.locate(h, hi.clone(), None, None);
        self.bracketing = false;
        match located {
            Located::Continues(c, events) => {
                self.out.log(&format!("  the branch {} goes on through F = {} z = {}: no end there; the state it snapped to is dropped", self.state.branch, c.force, c.z));
                self.state.events.extend(events);
                self.state.h = (0.5 * h).max(self.spec.min_step());
                self.continued(h, c)?;
                Ok(Reclosed::Done)
            }
            Located::End(lo, hi, s) => {
                if let Some(lo) = lo {
                    self.accept(lo, Vec::new())?;
                    if self.state.finished.is_some() {
                        return Ok(Reclosed::Done);
                    }
                }
                let mut b = self.bracketed(&hi, &s);
                b.crit.bisections += search.trials;
                Ok(Reclosed::Closed(b))
            }
        }
    }

    /// The located end of the branch: classified, reported, and left (see the module docs).
    pub(super) fn end_of_branch(&mut self, lo: Option<Candidate>, hi: Candidate, search: Search) -> crate::error::Result<()> {
        if let Some(lo) = lo {
            // the last state of the branch is a row of the curve
            self.accept(lo, Vec::new())?;
            if self.state.finished.is_some() {
                return Ok(());
            }
        }
        self.mark_pending(&search, &hi)?;
        let Bracketed { mut crit, mut critical_mode, on_branch, mut continuous, mut lambda_zero, z_hi } = self.bracketed(&hi, &search);
        let mut lo_row = self.state.rows[self.state.here_row].clone();
        let mut lo_x = self.state.x.clone();
        let lo_mode = self.state.mode.clone();
        // where the sheet snaps to: displacement control stands in for the hyperplane of arclength
        let target = match hi.target {
            Target::Arclength { .. } => Target::Displacement(z_hi),
            t => t,
        };
        if self.state.branch == "symmetric" && self.state.symmetry_breaking.is_none() && on_branch && self.state.trace_back.is_none() {
            let switched = self.switch_branch(hi.clone(), target);
            let asym_before = lo_row.asymmetry;
            crit.kind = "symmetry_breaking".into();
            if continuous {
                crit.mechanism = if max_distance(&switched.x, &hi.x) <= trial::travel(hi.reach, self.d) { "supercritical_bifurcation" } else { "subcritical_bifurcation" }.into();
            }
            crit.branch = if switched.saddle() { "none".into() } else { switched.branch.clone() };
            if let Some(m) = &critical_mode {
                self.out.mode(&self.model, &lo_x, m, &crit, "symmetry_breaking")?;
            }
            let ev = event_of(&crit, self.state.rows.len())
                .with("asymmetry_before", asym_before)
                .with("asymmetry_after", switched.spectrum.asymmetry())
                .with("wavenumber_after", switched.spectrum.wavenumber())
                .with("mode_snapshot", "symmetry_breaking_mode.snapshot.json");
            let ev = match lambda_zero {
                Some((k, _, v)) => ev.with(k, v),
                None => ev,
            };
            // a branch that starts beside the symmetric state: its first
            // step follows the square-root law of a pitchfork
            self.state.origin = (crit.mechanism == "supercritical_bifurcation" || max_distance(&switched.x, &hi.x) <= trial::travel(hi.reach, self.d))
                .then(|| (switched.branch.clone(), hi.x.clone()));
            self.state.symmetry_breaking = Some(crit);
            return self.accept(switched, vec![ev]);
        }
        // the branch ends: the sheet snaps to another state
        self.turned.clear();
        let far = if on_branch { self.switch_branch(hi.clone(), target) } else { self.leave(&lo_x, lo_mode.as_deref(), target) };
        if !far.converged() {
            // a sheet pulled through the hole has no state beyond: the message says so
            let hint = if far.report.status == Termination::FellThrough { "" } else { "; try another [minimize] method" };
            self.state.finished = Some(format!(
                "the branch ends near F = {} z = {}, and no equilibrium was found beyond it: {} ({}){hint}",
                crit.force,
                crit.z,
                far.report.status.key(),
                far.report.message
            ));
            self.state.failed = true;
            return self.checkpoint();
        }
        let tracing_back = self.state.trace_back.is_some();
        let folded = |st: f64, be: f64| be > st;
        let dcone = !tracing_back && self.state.dcone.is_none() && !folded(lo_row.stretch, lo_row.bend) && folded(far.energies.stretch, far.energies.bend);
        // tracing the d-cone branch back: it ends where the sheet unfolds
        let unfolds = tracing_back && !folded(far.energies.stretch, far.energies.bend);
        let mut tolerance = search.tolerance;
        let mut reclosed_from = None;
        if dcone && tolerance > self.spec.fc_tolerance {
            match self.reclose(&hi, &search)? {
                Reclosed::Closed(b) => {
                    (crit, critical_mode, continuous, lambda_zero) = (b.crit, b.critical_mode, b.continuous, b.lambda_zero);
                    lo_row = self.state.rows[self.state.here_row].clone();
                    lo_x = self.state.x.clone();
                    reclosed_from = Some(tolerance);
                    tolerance = self.spec.fc_tolerance;
                }
                Reclosed::Done => return Ok(()),
            }
        }
        let step = self.state.rows.len();
        crit.kind = if dcone {
            "dcone"
        } else if unfolds {
            "dcone_end"
        } else if !continuous {
            "jump"
        } else if crit.mechanism == "fold" {
            "limit_point"
        } else {
            "bifurcation"
        }
        .into();
        let (snap_force, snap_z) = (crit.force, crit.z);
        if dcone && self.spec.control != Control::Force {
            // force control leaves the stretched branch at its largest force
            if let Some(lim) = self.state.branch_limit.clone() {
                crit.force = lim.force;
                crit.z = lim.z;
                crit.force_lo = lim.force_lo;
                crit.force_hi = lim.force_hi;
                crit.z_lo = lim.z_lo;
                crit.z_hi = lim.z_hi;
                crit.mechanism = "fold".into();
            }
        }
        let mut far = far;
        far.branch = if dcone {
            "dcone".into()
        } else {
            self.state.branches += 1;
            if tracing_back {
                format!("dcone_back_{}", self.state.branches)
            } else {
                format!("branch_{}", self.state.branches)
            }
        };
        crit.branch = far.branch.clone();
        let mut ev = event_of(&crit, step);
        if let Some((k, _, v)) = lambda_zero.filter(|_| crit.kind == "bifurcation") {
            ev = ev.with(k, v);
        }
        if let Some(t) = reclosed_from {
            // the snapped state was reached from the coarse bracket's hi
            ev = ev.with("reclosed_from", t).with("snapped_from_z", hi.z).with("snapped_from_force", hi.force);
        }
        let mut ev = ev
            .with("continuous", continuous)
            .with("bracket_tolerance", tolerance)
            .with("stretch_before", lo_row.stretch)
            .with("bend_before", lo_row.bend)
            .with("stretch_after", far.energies.stretch)
            .with("bend_after", far.energies.bend)
            .with("wavenumber_before", lo_row.wavenumber)
            .with("wavenumber_after", far.spectrum.wavenumber())
            .with("asymmetry_after", far.spectrum.asymmetry())
            .with("snap_force", snap_force)
            .with("snap_z", snap_z)
            .with("snap_iterations", far.report.iterations)
            .with("snap_distance", max_distance(&far.x, &lo_x));
        for (k, v) in std::mem::take(&mut self.turned) {
            ev = ev.with(k, v);
        }
        ev = match self.spec.control {
            Control::Force => ev.with("z_after", far.z),
            _ => ev.with("force_after", far.force).with("z_after", far.z),
        };
        if dcone {
            if let Some(m) = &critical_mode {
                self.out.mode(&self.model, &lo_x, m, &crit, "dcone")?;
                ev = ev.with("mode_snapshot", "dcone_mode.snapshot.json");
            }
            self.state.dcone = Some(crit.clone());
            self.state.detector.dcone_seen = true;
        }
        if unfolds {
            // the unfolded state is not a row: the run resumes on the d-cone branch
            self.state.events.push(ev);
            self.out.log(&format!("event dcone_end: F = {} z = {}", crit.force, crit.z));
            return self.finish_trace_back(Some(crit));
        }
        let stretched_branch = self.state.branch.clone();
        self.accept(far, vec![ev])?;
        if dcone && self.spec.trace_back && self.state.finished.is_none() {
            self.start_trace_back(stretched_branch)?;
        }
        Ok(())
    }

    /// Puts the forward run aside and follows the d-cone branch backwards.
    fn start_trace_back(&mut self, stretched_branch: String) -> crate::error::Result<()> {
        let s = &mut self.state;
        s.trace_back = Some(Resume {
            x: s.x.clone(),
            here: s.here,
            tangent: s.tangent.clone(),
            slope: s.slope,
            mode: s.mode.clone(),
            h: s.h,
            branch: s.branch.clone(),
            row: s.here_row,
            stretched_branch,
        });
        s.direction = -1.0;
        s.h = self.spec.step;
        s.branch = "dcone_back".into();
        s.x_prev = None;
        s.before = None;
        self.out.log("tracing the d-cone branch back to where it ends");
        self.checkpoint()
    }

    /// Ends the trace-back (at the branch's located end, or without one):
    /// the Maxwell point of the two branches, then the forward run resumes.
    pub(super) fn finish_trace_back(&mut self, end: Option<Critical>) -> crate::error::Result<()> {
        let Some(r) = self.state.trace_back.take() else { return Ok(()) };
        let force_control = self.spec.control == Control::Force;
        let sample = |row: &super::curve::Row| {
            if force_control {
                Sample { u: row.force, g: row.total - row.force * row.z, dg: -row.z }
            } else {
                Sample { u: row.z, g: row.total, dg: row.force }
            }
        };
        let rows = &self.state.rows;
        // each side as its segments (a branch label's consecutive rows): the
        // stretched states before the d-cone, the d-cone branch traced back
        let segments = |range: &[super::curve::Row], keep: &dyn Fn(&super::curve::Row) -> bool| -> Vec<Vec<Sample>> {
            let mut out: Vec<Vec<Sample>> = Vec::new();
            let mut label: Option<&str> = None;
            for w in range.iter().filter(|w| keep(w)) {
                if label != Some(w.branch.as_str()) {
                    out.push(Vec::new());
                    label = Some(w.branch.as_str());
                }
                out.last_mut().expect("segment").push(sample(w));
            }
            out
        };
        let stretched = segments(&rows[..r.row], &|w| w.stretch >= w.bend);
        let mut folded = segments(&rows[r.row..], &|w| w.branch.starts_with("dcone_back"));
        if let Some(first) = folded.first_mut() {
            first.insert(0, sample(&rows[r.row]));
        }
        let step = rows.len() - 1;
        match maxwell(&stretched, &folded) {
            Some(c) => {
                let ev = if force_control {
                    Event::new("dcone_maxwell", c.u, -c.dg_a, step).with("z_stretched", -c.dg_a).with("z_dcone", -c.dg_b).with("energy", c.g)
                } else {
                    Event::new("dcone_maxwell", c.dg_a, c.u, step).with("force_stretched", c.dg_a).with("force_dcone", c.dg_b).with("energy", c.g)
                };
                self.out.log(&format!("event dcone_maxwell: F = {} z = {}", ev.force, ev.z));
                self.state.events.push(ev.with("dcone_end_found", end.is_some()));
            }
            None => self.out.log("  the two branches' energies do not cross where both were traced: no Maxwell point"),
        }
        let s = &mut self.state;
        s.x = r.x;
        s.here = r.here;
        s.here_row = r.row;
        // (the snapped state's value for a bracket is its lambda_min: the
        // d-cone leaves the mirror)
        s.here_falsi = None;
        s.before_falsi = None;
        s.tangent = r.tangent;
        s.slope = r.slope;
        s.mode = r.mode;
        s.h = r.h;
        s.branch = r.branch;
        s.direction = 1.0;
        s.x_prev = None;
        s.before = None;
        self.out.log("resuming the forward run from the d-cone's snapped state");
        self.checkpoint()
    }

    /// Leaves the saddle `c` (see the module docs); the result is named
    /// after how it was reached (`+mode`, `-mode`, `random`), or is `c`
    /// itself when nothing left it.
    pub(super) fn switch_branch(&mut self, c: Candidate, target: Target) -> Candidate {
        if let Some(turned) = self.other_orientation(&c, target) {
            return turned;
        }
        let mut current = c.clone();
        for round in 0..MAX_ROUNDS {
            if !current.saddle() {
                return current;
            }
            let Some(mode) = current.mode().map(<[f64]>::to_vec) else { break };
            let mode = self.mirror_aligned(&current.x, mode, target, current.lambda());
            let x = current.x.clone();
            let (next, _) = self.descend_both(&x, &mode, target, round);
            match next {
                Some(n) => current = self.mirror_regained(n, target),
                None => break,
            }
        }
        if !current.saddle() && current.converged() {
            return current;
        }
        // the last resort: a seeded random push
        let p = problem(&self.model, &self.settings, &target);
        let mut rng = SplitMix64::new(self.spec.seed ^ (self.state.rows.len() as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let eps = self.spec.perturbation;
        let mut push: Vec<f64> = c.x.iter().map(|_| eps * rng.uniform_pm1()).collect();
        p.project(&mut push);
        let start: Vec<f64> = c.x.iter().zip(&push).map(|(x, d)| x + d).collect();
        let t = self.evaluate(&start, target, "random", None);
        self.out.log(&format!("  branch random: {} lambda_min {:.4e}", t.report.status.key(), t.lambda()));
        if t.converged() && !t.saddle() {
            return t;
        }
        self.out.log("  warning: no perturbation left the saddle; accepting it (status saddle)");
        c
    }

    /// A scene that keeps the mirror (`run.keep_mirror`), at the saddle `c`
    /// where a broken-symmetry branch that kept the mirror ends along the
    /// wrinkle's orientation mode (antisymmetric about the x axis, at least
    /// half of it along the pattern's turn against the lattice,
    /// [`Turn::generator`]): the wrinkle sits at the maximum of its
    /// orientation energy, whose valley descends to the other orientation
    /// symmetric about the x axis, the pattern of (even) wavenumber m
    /// turned by 180/m degrees ([`crate::mesh::turn`]). That state, made symmetric and
    /// minimized with the mirror kept, where it is converged, no saddle (the
    /// check of every mode, with `ANTISYMMETRIC_NEUTRAL`) and below `c`'s
    /// energy; else None (the descent along the mode follows).
    fn other_orientation(&mut self, c: &Candidate, target: Target) -> Option<Candidate> {
        use crate::minimize::problem::{dot, norm};
        if self.state.symmetry_breaking.is_none() || !c.saddle() {
            return None;
        }
        let m = self.settings.kept_mirror(&c.x)?.clone();
        let mode = c.mode()?;
        if super::solve::mostly_symmetric(&m, mode) {
            return None;
        }
        // the wrinkle of wavenumber m turned by 180/m degrees is reversed:
        // another orientation against the lattice where m is even (for odd
        // m it is the same one, the lattice's turns by 60 degrees and its
        // half turn relating them)
        let m_wave = c.spectrum.wavenumber();
        if m_wave % 2 != 0 {
            return None;
        }
        let Some(turn) = Turn::of(&self.model.mesh.positions, self.d, std::f64::consts::PI / m_wave as f64) else {
            self.out.log("  the sheet is no triangular lattice with a row along x: its wrinkle's other orientation is not tried");
            return None;
        };
        // the turn's field, antisymmetric about the x axis (its lattice
        // differences are so only to their error)
        let g0 = turn.generator(&c.x);
        let mut g: Vec<f64> = g0.iter().zip(m.symmetric_part(&g0)).map(|(a, s)| a - s).collect();
        let p = problem(&self.model, &self.settings, &target);
        p.project(&mut g);
        let overlap = dot(&g, mode).abs() / (norm(&g) * norm(mode)).max(1e-300);
        self.turned = vec![("orientation_overlap", overlap.into())];
        if !(overlap >= 0.5) {
            self.out.log(&format!("  the critical mode is antisymmetric about the x axis but not the wrinkle's turn against the lattice (overlap {overlap:.3})"));
            return None;
        }
        let mut x = turn.apply(&c.x);
        m.symmetrize(&mut x);
        let t = self.evaluate(&x, target, "turned", None);
        let taken = t.converged() && t.stability.as_ref().is_some_and(|s| s.converged()) && !t.saddle() && t.energy() < c.energy();
        self.out.log(&format!(
            "  the critical mode is the wrinkle's turn against the lattice (overlap {overlap:.3}): the pattern of wavenumber {m_wave} turned by 180/{m_wave} degrees, minimized with the mirror kept, {} energy {:.10e} against {:.10e} lambda_min {:.4e} ({} it){}",
            t.report.status.key(),
            t.energy(),
            c.energy(),
            t.lambda(),
            t.report.iterations,
            if taken { ": the branch goes on in the other orientation" } else { ": not taken, the descent along the mode follows" }
        ));
        self.turned.extend([
            ("turned_wavenumber", (m_wave as u64).into()),
            ("turned_energy", t.energy().into()),
            ("turned_energy_above", (t.energy() - c.energy()).into()),
            ("turned_lambda_min", t.lambda().into()),
            ("turned_iterations", (t.report.iterations as u64).into()),
            ("turned_taken", taken.into()),
        ]);
        taken.then_some(t)
    }

    /// A scene that keeps the mirror (`run.keep_mirror`), after leaving a
    /// saddle of the kept branch along an antisymmetric mode: where the state
    /// reached `c` is within a tenth of `run.perturbation` of its mirror
    /// image (the flat valley of the paper sheet's wrinkle orientation ends
    /// on the other orientation symmetric about the x axis, where the
    /// minimizer stops short by what the force tolerance allows), its
    /// symmetric part minimized with the mirror kept; that state where it is
    /// no saddle (the check of every mode, with `ANTISYMMETRIC_NEUTRAL`),
    /// else `c`.
    fn mirror_regained(&mut self, c: Candidate, target: Target) -> Candidate {
        let Some(m) = self.settings.mirror.as_ref() else { return c };
        let asymmetry = m.asymmetry(&c.x);
        if !c.converged() || asymmetry <= super::solve::MIRROR_TOLERANCE || asymmetry > 0.1 * self.spec.perturbation {
            return c;
        }
        let mut x = c.x.clone();
        m.symmetrize(&mut x);
        let t = self.evaluate(&x, target, &c.branch, None);
        let regained = t.converged() && !t.saddle();
        self.out.log(&format!(
            "  the state reached is {asymmetry:.1e} from its mirror image: its symmetric part minimized with the mirror kept, {} ({} it, lambda_min {:.4e}){}",
            t.report.status.key(),
            t.report.iterations,
            t.lambda(),
            if regained { ": the branch keeps the mirror" } else { ": not a minimum, the state reached stands" }
        ));
        if regained {
            t
        } else {
            c
        }
    }

    /// The mode to leave the saddle `x` along: where `x` is mirror-symmetric
    /// about the x axis (to a tenth of `run.perturbation`), the mode's
    /// mirror-symmetric part when it holds between a tenth and 0.999 of it
    /// (a degenerate pair's lattice-aligned member, [`crate::mesh::mirror`]); else
    /// the mode itself (on the paper's sheet Lanczos returned it symmetric
    /// already, 1.000).
    ///
    /// A scene that keeps the mirror (`run.keep_mirror`) leaves along the
    /// exactly symmetric part wherever that part is a descent of the same
    /// order: a mode symmetric already, and a degenerate pair's member
    /// returned nearly antisymmetric (on the six-fold sheet the wavenumber-4
    /// pair came as 0.01 symmetric: its symmetric part is the other member,
    /// of the same curvature), so that the branch born keeps the mirror
    /// and its minimizations are restricted; a mode whose symmetric part
    /// curves less than half as much (an antisymmetric mode, its symmetric
    /// part round-off) is left along as it is, and the branch leaves the
    /// mirror.
    fn mirror_aligned(&mut self, x: &[f64], mode: Vec<f64>, target: Target, lambda: f64) -> Vec<f64> {
        let Some(m) = &self.mirror else { return mode };
        // symmetric to within a tenth of the descent's first push (the
        // symmetric branch holds its mirror to the minimizer's tolerance:
        // 1.6e-7 sigma on the R = 20 six-fold scene)
        if m.asymmetry(x) > 0.1 * self.spec.perturbation {
            return mode;
        }
        use crate::minimize::problem::{dot, norm};
        let s = m.symmetric_part(&mode);
        let part = norm(&s) / norm(&mode).max(1e-300);
        if self.settings.kept_mirror(x).is_some() {
            let n = norm(&s);
            let s: Vec<f64> = s.into_iter().map(|v| v / n.max(1e-300)).collect();
            self.model.refresh(x);
            let p = problem(&self.model, &self.settings, &target);
            let mut hs = vec![0.0; s.len()];
            p.hvp(x, &s, &mut hs);
            let rho = dot(&s, &hs);
            if part > 1e-6 && rho < 0.5 * lambda {
                self.out.log(&format!("  the critical mode is left along its part symmetric about the x axis ({part:.3} of it, curvature {rho:.4e} against {lambda:.4e}): the new branch keeps the mirror (run.keep_mirror)"));
                return s;
            }
            self.out.log(&format!("  the critical mode is antisymmetric about the x axis (its symmetric part {part:.1e} of it, curvature {rho:.4e} against {lambda:.4e}): the new branch leaves the mirror"));
            return mode;
        }
        if !(part >= 0.1) || part > 0.999 {
            return mode;
        }
        self.out.log(&format!("  the critical mode is left along its part symmetric about the x axis ({part:.3} of it): the new branch keeps the lattice's mirror"));
        let n = norm(&s);
        s.into_iter().map(|v| v / n).collect()
    }

    /// From `x`, descends along `+mode` and `-mode` (energies only), then
    /// minimizes from the lower end first: the first minimum reached, else
    /// the lowest saddle reached (to descend from again), else None.
    fn descend_both(&mut self, x: &[f64], mode: &[f64], target: Target, round: usize) -> (Option<Candidate>, bool) {
        let m = max_step(mode).max(1e-300);
        let (scale, s_max) = (self.spec.perturbation / m, 2.0 / m);
        let mut starts: Vec<(Vec<f64>, f64, &str)> = [(1.0, "+mode"), (-1.0, "-mode")]
            .into_iter()
            .map(|(sign, name)| {
                let v: Vec<f64> = mode.iter().map(|m| sign * m).collect();
                let (x, e) = descend_along(&mut self.model, &target, x, &v, scale, s_max);
                (x, e, name)
            })
            .collect();
        starts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut saddle: Option<Candidate> = None;
        for (start, e_line, name) in starts {
            let t = self.evaluate(&start, target, name, None);
            self.out.log(&format!(
                "  branch {name} (round {round}): descent to {e_line:.10e}, then {} energy {:.10e} lambda_min {:.4e} asymmetry {:.3e} ({} it)",
                t.report.status.key(),
                t.energy(),
                t.lambda(),
                t.spectrum.asymmetry(),
                t.report.iterations
            ));
            if t.converged() && !t.saddle() {
                return (Some(t), true);
            }
            if t.converged() && saddle.as_ref().is_none_or(|s| t.energy() < s.energy()) {
                saddle = Some(t);
            }
        }
        (saddle, false)
    }

    /// From the last stable state `x` of a branch that ended (no state of
    /// it at `target`): along its critical mode, then directly.
    fn leave(&mut self, x: &[f64], mode: Option<&[f64]>, target: Target) -> Candidate {
        let mut x = x.to_vec();
        if let Target::Displacement(z) = target {
            let tz = 3 * self.model.tip() + 2;
            x[tz] = self.settings.z_tip0 - z;
        }
        if let Some(mode) = mode {
            let (c, minimum) = self.descend_both(&x, &mode.to_vec(), target, 0);
            if let Some(c) = c {
                return if minimum { c } else { self.switch_branch(c, target) };
            }
        }
        let c = self.evaluate(&x, target, "snap", None);
        self.out.log(&format!("  snap from the last stable state: {} lambda_min {:.4e} ({} it)", c.report.status.key(), c.lambda(), c.report.iterations));
        if c.saddle() {
            self.switch_branch(c, target)
        } else {
            c
        }
    }

    /// A limit point of F(z) inside the accepted step to `h` (dF/dz changes
    /// sign between the current point and `c`), by regula falsi on dF/dz
    /// ([`Falsi`]): the state of the extreme force found, and the point.
    pub(super) fn locate_limit(&mut self, h: f64, c: &Candidate) -> Option<(Candidate, Critical)> {
        let tol = 0.25 * self.located_tolerance() * self.control_scale();
        let s0 = self.state.slope;
        let maximum = s0 > 0.0;
        let here_row = self.state.rows[self.state.here_row].clone();
        let mut lo = self.here_anchor();
        let (mut lo_p, mut hi_p) = (Point { force: here_row.force, z: here_row.z }, Point { force: c.force, z: c.z });
        let (mut b, mut trials) = (h, 0);
        let mut best: Option<Candidate> = None;
        // regula falsi (ITP) on dF/dz, nearly linear across the extremum
        let mut falsi = Falsi::new(s0, c.slope, h, tol);
        while b - lo.h > tol && trials < MAX_TRIALS {
            let m = falsi.next(lo.h, b, true);
            let t = self.trial(&lo, m);
            trials += 1;
            if t.verdict != Verdict::Continues || !t.slope.is_finite() {
                break;
            }
            let better = best.as_ref().is_none_or(|bb| if maximum { t.force > bb.force } else { t.force < bb.force });
            let p = Point { force: t.force, z: t.z };
            if t.slope * s0 > 0.0 {
                falsi.lo = t.slope;
                lo = anchor(m, &t);
                lo_p = p;
            } else {
                falsi.hi = t.slope;
                b = m;
                hi_p = p;
            }
            if better {
                best = Some(t);
            }
        }
        let best = best?;
        let crit = Critical {
            kind: "limit_point".into(),
            force: best.force,
            z: best.z,
            force_lo: lo_p.force,
            force_hi: hi_p.force,
            z_lo: lo_p.z,
            z_hi: hi_p.z,
            lambda_lo: best.lambda(),
            lambda_hi: f64::NAN,
            mechanism: "fold".into(),
            overlap: f64::NAN,
            wavenumber: best.spectrum.wavenumber(),
            bisections: trials,
            branch: self.state.branch.clone(),
        };
        self.out.log(&format!("  limit point of F(z): F = {} z = {} ({trials} trials)", crit.force, crit.z));
        Some((best, crit))
    }
}

#[cfg(test)]
mod tests {
    use super::{beside_crossing, bracket_rule, end_estimate, Falsi, Next, Search};

    /// Trials the rule takes to close a bracket of [0, 1] on `f` to `tol`.
    fn closes(f: impl Fn(f64) -> f64, tol: f64) -> (usize, f64, f64) {
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut falsi = Falsi::new(f(lo), f(hi), hi - lo, tol);
        let mut trials = 0;
        while hi - lo > tol && trials < 100 {
            let m = falsi.next(lo, hi, true);
            trials += 1;
            if f(m) * f(0.0) > 0.0 {
                falsi.lo = f(m);
                lo = m;
            } else {
                falsi.hi = f(m);
                hi = m;
            }
        }
        (trials, lo, hi)
    }

    #[test]
    fn regula_falsi_closes_both_ends_of_the_bracket() {
        // dF/dz across a maximum of F(z): nearly linear, curved a little;
        // bisection to 1e-4 takes 14 trials
        let curved_root = (-1.0 + (1.0f64 + 1.6).sqrt()) / 1.6;
        for (f, root) in [(Box::new(|z: f64| 0.3 - z) as Box<dyn Fn(f64) -> f64>, 0.3), (Box::new(|z: f64| 0.5 - z - 0.8 * z * z), curved_root), (Box::new(|z: f64| (0.62 - z).powi(3)), 0.62)] {
            let (trials, lo, hi) = closes(&f, 1e-4);
            // both ends moved in: the bracket closed around the zero from both sides
            assert!(lo > 0.0 && hi < 1.0, "[{lo}, {hi}]");
            assert!(lo <= root && root <= hi && hi - lo <= 1e-4, "[{lo}, {hi}] against {root}");
            // never more than one trial beyond bisection's 14
            assert!(trials <= 15, "{trials} trials");
        }
        // a simple root: less than half of bisection's trials
        assert!(closes(|z| 0.5 - z - 0.8 * z * z, 1e-4).0 <= 6);
        assert!(closes(|z| 0.3 - z, 1e-4).0 <= 6);
        // unknown or equal signs, or no interpolation asked: bisection
        assert_eq!(Falsi::new(f64::NAN, -1.0, 1.0, 1e-3).next(0.0, 1.0, true), 0.5);
        assert!((Falsi::new(1.0, 2.0, 0.2, 1e-3).next(0.2, 0.4, true) - 0.3).abs() < 1e-15);
        assert!((Falsi::new(1.0, -2.0, 0.2, 1e-3).next(0.2, 0.4, false) - 0.3).abs() < 1e-15);
    }

    /// Trials a bracket of [0, 1] takes to close to `tol` around the end of
    /// a branch at `end`, beyond which there is no state of it (the trials
    /// there depart: no lambda_min), lambda_min known on the way (from h0 < 0).
    fn closes_departing(lambda: impl Fn(f64) -> f64, end: f64, h0: f64, tol: f64) -> (usize, f64, f64) {
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut lambdas = vec![(h0, lambda(h0)), (0.0, lambda(0.0))];
        let mut falsi = Falsi::new(lambda(0.0), f64::NAN, 1.0, tol);
        let (mut trials, mut overshot) = (0, 0);
        while hi - lo > tol && trials < 100 {
            let rule = bracket_rule(&lambdas, lo, falsi.lo, hi, f64::NAN, false, &mut Vec::new, tol, overshot);
            let m = falsi.next_by(lo, hi, rule);
            trials += 1;
            if m < end {
                falsi.lo = lambda(m);
                lambdas.push((m, lambda(m)));
                lo = m;
                overshot = 0;
            } else {
                hi = m;
                overshot += matches!(rule, Next::Aim(_)) as usize;
            }
        }
        (trials, lo, hi)
    }

    #[test]
    fn a_departing_bracket_extrapolates_lambda_to_the_end() {
        // bisection to 1e-4 takes 14 trials
        let tol = 1e-4;
        let fold = |x: f64| 2e-3 * x.max(0.0).sqrt();
        let crossing = |x: f64| 3e-3 * x;
        let power = |x: f64| 2e-3 * x.max(0.0).powf(0.75);
        let curved_fold = |x: f64| 2e-3 * x.max(0.0).sqrt() * (1.0 + 0.8 * x);
        let curved_crossing = |x: f64| 3e-3 * x * (1.0 + 2.0 * x);
        for end in [0.62, 0.05, 0.97, 0.3] {
            for h0 in [-1.0, -0.3, -0.05] {
                let mut counts = Vec::new();
                for (name, f) in [("fold", &fold as &dyn Fn(f64) -> f64), ("crossing", &crossing), ("power 3/4", &power), ("curved fold", &curved_fold), ("curved crossing", &curved_crossing)] {
                    let (trials, lo, hi) = closes_departing(|h| f(end - h), end, h0, tol);
                    assert!(lo <= end && end <= hi && hi - lo <= tol, "{name} at {end}: [{lo}, {hi}]");
                    // never much beyond bisection
                    assert!(trials <= 16, "{name} at {end}: {trials} trials");
                    counts.push(trials);
                }
                // lambda_min as a power of the distance: under two thirds of
                // bisection's trials; curved: under 12
                assert!(counts[..3].iter().all(|&n| n <= 9) && counts[3..].iter().all(|&n| n <= 11), "{end} {h0}: {counts:?}");
            }
        }
        // lambda_min rising towards hi, or unknown at lo: no model; an
        // estimate beyond hi: bisection
        assert_eq!(end_estimate(&[(-0.1, 3e-6), (0.0, 1e-6), (0.1, 2e-6)], true), None);
        assert_eq!(end_estimate(&[(-0.1, 3e-6), (0.0, 1e-6), (0.1, f64::NAN)], true), None);
        assert_eq!(bracket_rule(&[(0.0, 3e-6), (0.05, 2e-6), (0.1, 1e-6)], 0.1, 1e-6, 0.11, f64::NAN, false, &mut Vec::new, 1e-3, 0), Next::Bisect);
        // a fold: exact from any three points
        let e = end_estimate(&[(0.0, fold(0.6)), (0.1, fold(0.5)), (0.3, fold(0.3))], true).unwrap();
        assert!((e - 0.6).abs() < 1e-12, "{e}");
        // a stable lo inside the saddle tolerance interpolates against a saddle hi
        let Next::Interpolate(a, b) = bracket_rule(&[], 0.0, -4.4e-9, 1.0, -4.8e-7, true, &mut Vec::new, 1e-3, 0) else { panic!() };
        assert!(a > 0.0 && b < 0.0);
    }

    /// Trials a bracket of [0, 1] whose far end is a saddle of the branch
    /// takes to close to `tol` where lambda_min jumps from +1e-3 to -5e-4 at
    /// `jump`, one of the places `at` where pairs cross the cutoff, each
    /// estimated off by `err` times the bracket's width squared (the linear
    /// interpolation between its ends), with and without those places.
    fn closes_at_a_jump(at: &[f64], jump: f64, err: f64, tol: f64, aware: bool) -> (usize, f64, f64) {
        // (on the stable side lambda_min rises a little towards the jump)
        let lambda = |h: f64| if h < jump { 1e-3 * (1.0 + 0.1 * h) } else { -5e-4 };
        let (mut lo, mut hi) = (0.0, 1.0);
        let mut lambdas = vec![(-0.5, lambda(-0.5)), (0.0, lambda(0.0))];
        let mut falsi = Falsi::new(lambda(lo), lambda(hi), 1.0, tol);
        let mut trials = 0;
        while hi - lo > tol && trials < 100 {
            let w = hi - lo;
            let mut crossings = || at.iter().map(|b| b + err * w * w).filter(|&b| aware && b > lo && b < hi).collect();
            let rule = bracket_rule(&lambdas, lo, falsi.lo, hi, falsi.hi, true, &mut crossings, tol, 0);
            let m = falsi.next_by(lo, hi, rule);
            trials += 1;
            if lambda(m) > 0.0 {
                (lo, falsi.lo) = (m, lambda(m));
                lambdas.push((m, lambda(m)));
            } else {
                (hi, falsi.hi) = (m, lambda(m));
            }
        }
        (trials, lo, hi)
    }

    #[test]
    fn a_jump_where_pairs_cross_the_cutoff_closes_beside_the_crossing() {
        let tol = 1e-3;
        let at = [0.13, 0.37, 0.52, 0.81, 0.9];
        let (mut blind_all, mut aware_all) = (Vec::new(), Vec::new());
        for &jump in &at {
            for err in [0.0, 1e-4, -1e-4] {
                let (blind, lo, hi) = closes_at_a_jump(&at, jump, err, tol, false);
                assert!(lo <= jump && jump <= hi && hi - lo <= tol);
                let (aware, lo, hi) = closes_at_a_jump(&at, jump, err, tol, true);
                assert!(lo <= jump && jump <= hi && hi - lo <= tol, "{jump} {err}: [{lo}, {hi}]");
                blind_all.push(blind);
                aware_all.push(aware);
            }
        }
        // regula falsi on the two values: about bisection's 10 trials;
        // beside the crossings: bisection on five of them and two trials
        let (blind, aware): (usize, usize) = (blind_all.iter().sum(), aware_all.iter().sum());
        assert!(aware_all.iter().all(|&n| n <= 6) && 2 * aware <= blind, "{aware_all:?} against {blind_all:?}");
        // the trial beside the middle crossing, on hi's side, or on lo's
        // where hi is within half a tolerance of it; none without room
        let near = |got: Option<f64>, want: f64| got.is_some_and(|h| (h - want).abs() < 1e-12);
        assert!(near(beside_crossing(&[0.2, 0.5, 0.7], 0.0, 1.0, 0.04), 0.51));
        assert!(near(beside_crossing(&[0.99], 0.0, 1.0, 0.04), 0.98));
        assert!(near(beside_crossing(&[0.001], 0.0, 1.0, 0.04), 0.011));
        assert_eq!(beside_crossing(&[], 0.0, 1.0, 0.04), None);
        assert_eq!(beside_crossing(&[0.5], 0.49, 0.51, 0.04), None);
        // lambda_min falling towards zero on the stable side: a crossing,
        // regula falsi on it, whatever pairs cross the cutoff (they are not
        // even looked for)
        let mut looked = false;
        let falling = [(-0.2, 3e-6), (0.0, 1e-6)];
        let rule = bracket_rule(&falling, 0.0, 1e-6, 1.0, -2e-6, true, &mut || { looked = true; vec![0.5] }, 1e-3, 0);
        assert!(matches!(rule, Next::Interpolate(..)) && !looked, "{rule:?}");
        // no state of the branch at hi: a pair leaving ahead of lo bounds
        // the end; the fall's estimate, where nearer, goes first
        let flat = [(-0.2, 1e-3), (0.0, 1e-3)];
        let Next::Beside(h) = bracket_rule(&flat, 0.0, 1e-3, 1.0, f64::NAN, false, &mut || vec![0.3], 0.04, 0) else { panic!() };
        assert!((h - 0.31).abs() < 1e-12, "{h}");
        let fold = |x: f64| 1e-3 * (0.6 - x).max(0.0).sqrt();
        let falling = [(-0.2, fold(-0.2)), (-0.1, fold(-0.1)), (0.0, fold(0.0))];
        assert!(matches!(bracket_rule(&falling, 0.0, fold(0.0), 1.0, f64::NAN, false, &mut || vec![0.8], 0.04, 0), Next::Aim(_)));
        assert!(matches!(bracket_rule(&falling, 0.0, fold(0.0), 1.0, f64::NAN, false, &mut || vec![0.3], 0.04, 0), Next::Beside(_)));
    }

    fn search(lambdas: &[(f64, f64)], h_hi: f64) -> Search {
        Search { trials: 0, lambdas: lambdas.to_vec(), h_hi, tolerance: 1e-3, tangent: None }
    }

    #[test]
    fn lambda_zero_interpolates_the_crossing_inside_the_tolerance_band() {
        // lambda = 1e-8 (1.5 - h): zero at h = 1.5, the unconverged (NaN) value skipped
        let s = search(&[(-1.0, 2.5e-8), (0.0, 1.5e-8), (1.0, 5e-9), (1.2, f64::NAN), (1.7, -2e-9)], 2.5);
        assert!((s.lambda_zero(-1e-8).unwrap() - 1.5).abs() < 1e-12);
        // only the bracket's hi below zero
        let s = search(&[(0.0, 1.5e-8), (1.0, 5e-9)], 2.5);
        assert!((s.lambda_zero(-1e-8).unwrap() - 1.5).abs() < 1e-12);
        // nothing at or below zero known, or nothing above it
        assert!(s.lambda_zero(f64::NAN).is_none());
        assert!(search(&[(0.0, -1e-9)], 1.0).lambda_zero(-2e-8).is_none());
    }

    #[test]
    fn a_crossing_inside_the_tolerance_band_is_continuous() {
        // the paper sheet's bracket: lambda_min through zero before the bracket's lo
        assert!(search(&[(-0.05, 1.5e-6), (0.0674, 9.5e-11), (0.06969, -1.7e-9), (0.06974, -7.3e-9)], 0.06977).continuous());
        // a finite lambda_min at lo and a saddle beyond: a jump
        assert!(!search(&[(-0.05, 2.0e-3), (0.0, 1.9e-3)], 0.01).continuous());
        // noise around zero is not a crossing (nor, here, a fall to zero)
        assert!(!search(&[(0.0, 1e-10), (0.01, -5e-11), (0.02, 2e-3)], 0.03).continuous());
    }
}
