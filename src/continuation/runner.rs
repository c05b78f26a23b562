//! The continuation loop of `dcone run`: steps of the control (force,
//! displacement or arclength), each predicted along the branch's tangent
//! from the current equilibrium and judged by [`super::trial`]: a step is
//! accepted only when it follows the branch. A step that does not (a saddle
//! on the branch, or no state of the branch near the prediction) hands over
//! to [`super::instability`], which brackets where the branch ends,
//! classifies the end and leaves it. Steps adapt to the Newton iterations
//! they cost; every accepted step is checkpointed atomically.
use super::azimuthal::Rings;
use super::curve::Row;
use super::events::{Event, Thresholds};
use super::journal::{Entry, Held, Journal, Key};
use super::output::Output;
use super::solve::{problem, solve, Settings, Target};
use super::state::{Point, RunState};
use super::trial::{self, Candidate, Verdict};
use crate::energy::TermKind;
use crate::minimize::problem::{max_distance, max_step};
use crate::minimize::Termination;
use crate::model::Model;
use crate::scene::{Control, RunSpec, Scene};
use crate::stability::analyze_reusing;

/// An equilibrium of the branch a trial starts from, `h` along the control
/// from the current point (`h = 0`: the current point itself).
#[derive(Clone)]
pub struct Anchor {
    pub h: f64,
    pub x: Vec<f64>,
    pub tangent: Option<Vec<f64>>,
    /// The lowest eigenvector there (unit norm), if known.
    pub mode: Option<Vec<f64>>,
    pub lambda: f64,
    /// The value it gives the regula falsi of a bracket ([`Candidate::falsi_lambda`]).
    pub falsi: f64,
}

/// The target of the current point itself, for the problem (free
/// coordinates) its second-order check used: the tip's z free under force
/// control, held otherwise (arclength's corrector holds it too).
fn here_target(control: Control, here: Point) -> Target {
    match control {
        Control::Force => Target::Force(here.force),
        _ => Target::Displacement(here.z),
    }
}

pub struct Runner<'o> {
    pub spec: RunSpec,
    pub model: Model,
    pub settings: Settings,
    pub state: RunState,
    pub(super) d: f64,
    pub(super) rings: Rings,
    thresholds: Thresholds,
    pub(super) out: &'o mut Output,
    /// This invocation's start, and the seconds of the ones before.
    started: std::time::Instant,
    seconds_before: f64,
    /// The counters when the last row was accepted (the next row's profile starts here).
    step_start: crate::profile::Snapshot,
    /// The reference sheet's mirror symmetry about the x axis, if it has one.
    pub(super) mirror: Option<crate::mesh::mirror::Mirror>,
    /// Trials are a bracket's ([`Runner::locate`]): each first tries
    /// Newton-Raphson to the branch's stationary point ([`Runner::trial`]).
    pub(super) bracketing: bool,
    /// The last branch switch's try of the wrinkle's other orientation
    /// (`run.keep_mirror`), for its event: (key, value) pairs.
    pub(super) turned: Vec<(&'static str, serde_json::Value)>,
    /// Exit (status 75) once a located end is checkpointed as pending
    /// (`DCONE_EXIT_AFTER_BRACKET`, for the tests); not after a resume
    /// from such an end.
    pub(super) exit_after_bracket: bool,
    /// The evaluations since the last checkpoint ([`super::journal`]).
    journal: Journal,
    /// While set, evaluations neither replay nor record (a trial a resumed
    /// run adds: [`Runner::resume_pending`]).
    pub(super) journal_paused: bool,
    /// The last replayed evaluation's state, target and factor, to rebuild
    /// once the replay ends.
    restore: Option<(Vec<f64>, Target, Held)>,
    /// The profiles of replayed evaluations, added to the next row's.
    credit: crate::profile::Breakdown,
    /// Exit (status 75) after this many evaluations recorded inside
    /// brackets (`DCONE_EXIT_IN_BRACKET`, for the tests), and the count.
    exit_in_bracket: Option<usize>,
    bracket_evaluations: usize,
}

/// Environment variable: exit (status 75) after this many evaluations
/// recorded in the journal inside brackets, as a kill mid-bracket would
/// (`tests/run_cli.rs`).
pub const EXIT_IN_BRACKET: &str = "DCONE_EXIT_IN_BRACKET";

/// The journal entries' format, part of their keys (3: a held factor's
/// `Made` records `as_llt`, and the solves run dcone's sweeps).
const JOURNAL_FORMAT: u64 = 3;

/// The check's factor at `x` for `target`, rebuilt in the vertex order
/// `order` (a resumed run's, identical to the one the interrupted run held).
fn rebuild_factor(model: &Model, settings: &Settings, x: &[f64], target: &Target, order: Vec<u32>) -> Option<crate::sparse_cholesky::Cholesky> {
    let p = problem(model, settings, target);
    model.refresh(x);
    crate::stability::analyze_reusing(&p, x, false, crate::sparse_cholesky::Cholesky::with_order(order)).ok().map(|(_, chol)| chol)
}

impl<'o> Runner<'o> {
    /// A fresh run from the scene's start, or `resume` from a checkpoint.
    pub fn new(scene: Scene, model: Model, settings: Settings, resume: Option<RunState>, out: &'o mut Output) -> Self {
        let spec = scene.run.clone();
        let d = scene.sheet.spacing;
        let rings = Rings::new(&model.mesh.positions, d);
        let thresholds = Thresholds::from_spec(&spec, d);
        let resuming = resume.is_some();
        let state = resume.unwrap_or_else(|| RunState::start(scene, model.mesh.positions.clone(), spec.step, spec.force_scale));
        let seconds_before = state.seconds;
        // a resumed run rebuilds the factor the interrupted one had kept
        if let (Some(order), true) = (&state.ordering, spec.stability) {
            *settings.factor.borrow_mut() = rebuild_factor(&model, &settings, &state.x, &here_target(spec.control, state.here), order.clone());
        }
        let mirror = settings.mirror.clone().or_else(|| crate::mesh::mirror::Mirror::of(&model.mesh.positions, d));
        let journal = Journal::open(&out.dir, resuming);
        if journal.pending() > 0 {
            out.log(&format!("  the journal holds {} evaluations since the checkpoint: replayed as the run meets them", journal.pending()));
        }
        let exit_in_bracket = std::env::var(EXIT_IN_BRACKET).ok().and_then(|v| v.parse().ok());
        Runner {
            spec,
            model,
            settings,
            state,
            d,
            rings,
            thresholds,
            out,
            started: std::time::Instant::now(),
            seconds_before,
            step_start: crate::profile::snapshot(),
            mirror,
            bracketing: false,
            turned: Vec::new(),
            exit_after_bracket: std::env::var_os(super::instability::EXIT_AFTER_BRACKET).is_some(),
            journal,
            journal_paused: false,
            restore: None,
            credit: Default::default(),
            exit_in_bracket,
            bracket_evaluations: 0,
        }
    }

    /// Empties the journal (after a checkpoint); a failure is logged, not fatal.
    pub(super) fn clear_journal(&mut self) {
        if let Err(e) = self.journal.clear() {
            self.out.log(&format!("  could not empty the journal: {e}"));
        }
    }

    /// The key of an evaluation ([`super::journal`]): everything it reads.
    fn evaluation_key(&self, start: &[f64], target: Target, branch: &str, travel: Option<f64>) -> u64 {
        let neutral = self.settings.neutral.borrow();
        Key::new()
            .f64s(start)
            .str(&format!("{target:?}"))
            .str(branch)
            .f64s(travel.as_slice())
            .word(self.settings.params.max_iterations as u64)
            .word(self.settings.stationary.get() as u64)
            .f64s(neutral.as_ref().map_or(&[][..], |n| n.mode()))
            // the entries' format: 2 since `Held::Factor` lost its
            // `check_indefinite` (an older entry must not be decoded as one)
            .word(JOURNAL_FORMAT)
            .finish()
    }

    /// A journal entry's evaluation, replayed: its time credited, its
    /// factor rebuilt once the replay ends.
    fn replayed(&mut self, e: Entry) -> Candidate {
        self.credit.add(&e.spent);
        self.seconds_before += e.spent.seconds;
        let held = e.held.clone();
        let spent = e.spent.seconds;
        let c = e.into_candidate();
        self.out.log(&format!("  replayed from the journal: F = {} z = {}, {} after {} it, {} ({spent:.2} s when computed)", c.force, c.z, c.report.status.key(), c.report.iterations, held.describe()));
        self.restore = Some((c.x.clone(), c.target, held));
        if self.journal.pending() == 0 {
            self.restore_factor();
        }
        c
    }

    /// After a replay: the factor the last replayed evaluation left.
    fn restore_factor(&mut self) {
        if let Some((x, target, held)) = self.restore.take() {
            // (the factor held until now goes first: two factors at once
            // took the paper's sheet from 3.8 to 6.2 GB)
            *self.settings.factor.borrow_mut() = None;
            let chol = match held {
                Held::Check(order) => rebuild_factor(&self.model, &self.settings, &x, &target, order),
                Held::Factor { made, order, single, tag } => {
                    let p = problem(&self.model, &self.settings, &target);
                    self.model.refresh(&made.x);
                    let mut h = p.hessian(&made.x);
                    let mut chol = crate::sparse_cholesky::Cholesky::rebuild(&made, &mut h, order);
                    if let Some(c) = chol.as_mut() {
                        if single {
                            c.demote();
                        }
                        c.tag = tag;
                    } else {
                        self.out.log("  the replayed evaluation's factor could not be rebuilt (another matrix): the run goes on without it");
                    }
                    chol
                }
                _ => None,
            };
            *self.settings.factor.borrow_mut() = chol;
        }
    }

    /// Writes the journal entry of an evaluation just computed (see [`Runner::evaluate`]).
    fn record(&mut self, key: u64, c: &Candidate, spent: crate::profile::Breakdown) {
        let here = crate::sparse_cholesky::fingerprint(&c.x, &problem(&self.model, &self.settings, &c.target).free);
        let arclength = matches!(c.target, Target::Arclength { .. });
        let held = match self.settings.factor.borrow().as_ref() {
            None => Held::Nothing,
            Some(f) if self.spec.stability && c.stability.is_some() && f.tag == Some(here) => Held::Check(f.vertex_order().to_vec()),
            Some(f) => match f.made() {
                Some(made) if !arclength => Held::Factor { made: made.clone(), order: f.vertex_order().to_vec(), single: f.is_single(), tag: f.tag },
                _ => Held::Other,
            },
        };
        let mut candidate = c.clone();
        let mode = candidate.stability.as_mut().map_or(Vec::new(), |s| std::mem::take(&mut s.mode));
        let t0 = std::time::Instant::now();
        let written = self.journal.record(&Entry { key, held, candidate, mode, spent });
        if std::env::var_os("DCONE_TRACE_JOURNAL").is_some() {
            self.out.log(&format!("  journal: entry written in {:.3} s", t0.elapsed().as_secs_f64()));
        }
        if let Err(e) = written {
            self.out.log(&format!("  could not write the journal entry: {e} (a kill before the next checkpoint loses this evaluation)"));
        }
        if self.bracketing {
            self.bracket_evaluations += 1;
            if self.exit_in_bracket == Some(self.bracket_evaluations) {
                self.out.log(&format!("  {EXIT_IN_BRACKET}: exiting after {} evaluations in brackets", self.bracket_evaluations));
                std::process::exit(75);
            }
        }
    }

    /// Writes the checkpoint (and the outputs derived from it), with the time so far.
    pub fn checkpoint(&mut self) -> crate::error::Result<()> {
        self.state.pending_end = None;
        // the check's factor at the current state goes on to the next step
        // (its first Newton step, and the symbolic analysis); its vertex
        // order goes into the checkpoint, so that a resumed run factorizes
        // exactly this again; any other factor is dropped (a resumed run
        // could not rebuild it)
        let target = here_target(self.spec.control, self.state.here);
        let here = crate::sparse_cholesky::fingerprint(&self.state.x, &problem(&self.model, &self.settings, &target).free);
        let kept = self.spec.stability && self.settings.factor.borrow().as_ref().is_some_and(|f| f.tag == Some(here));
        self.state.ordering = if kept { self.settings.factor.borrow().as_ref().map(|f| f.vertex_order().to_vec()) } else { None };
        if !kept {
            *self.settings.factor.borrow_mut() = None;
        }
        self.save_state()?;
        self.clear_journal();
        Ok(())
    }

    /// Writes the state as it is (the time so far updated), the factor and
    /// its vertex order left as the last checkpoint had them.
    pub(super) fn save_state(&mut self) -> crate::error::Result<()> {
        self.state.seconds = self.seconds_before + self.started.elapsed().as_secs_f64();
        self.out.checkpoint(&self.state)
    }

    /// The equilibrium at `start` for `target` (minimized; stopped as
    /// `departed` beyond `travel` from the start), its second-order check,
    /// the branch's tangent and slope there. The verdict is left to [`Runner::trial`].
    /// A resumed run replays it from the journal where the interrupted run
    /// computed it ([`super::journal`]).
    pub(super) fn evaluate(&mut self, start: &[f64], target: Target, branch: &str, travel: Option<f64>) -> Candidate {
        if self.journal_paused {
            return self.compute(start, target, branch, travel);
        }
        let key = self.evaluation_key(start, target, branch, travel);
        if let Some(e) = self.journal.take(key) {
            return self.replayed(e);
        }
        // (the replay, if any, ended here)
        self.restore_factor();
        let t0 = crate::profile::snapshot();
        let c = self.compute(start, target, branch, travel);
        self.record(key, &c, t0.elapsed());
        c
    }

    fn compute(&mut self, start: &[f64], target: Target, branch: &str, travel: Option<f64>) -> Candidate {
        // a trial (with a travel limit) is also held to a few iterations
        let max_iterations = self.settings.params.max_iterations;
        self.settings.params.max_travel = travel;
        if travel.is_some() {
            self.settings.params.max_iterations = max_iterations.min(trial::MAX_ITERATIONS);
        }
        let s = solve(&mut self.model, &self.settings, start, target);
        self.settings.params.max_travel = None;
        self.settings.params.max_iterations = max_iterations;
        let energies = self.model.energies(&s.x, None);
        let (mut tangent, mut slope) = (None, f64::NAN);
        let mut antisymmetric = None;
        let converged = s.report.status == Termination::Converged;
        let stability = if self.spec.stability && converged {
            let _stage = crate::profile::Timer::start(crate::profile::Phase::Check);
            let p = problem(&self.model, &self.settings, &target);
            let chol = self.settings.factor.borrow_mut().take().unwrap_or_default();
            match analyze_reusing(&p, &s.x, false, chol) {
                Ok((st, chol)) => {
                    // where the scene keeps the mirror, so do the check and the predictor
                    let kept = self.settings.kept_mirror(&s.x);
                    let (st, mut chol, note, anti) = kept_sector(&self.model, &self.settings, kept, &s.x, target, st, chol);
                    antisymmetric = anti;
                    if let Some(note) = note {
                        self.out.log(&note);
                    }
                    let tz = 3 * self.model.tip() + 2;
                    let neutral = st.is_neutral().then_some(st.mode.as_slice());
                    let keep = |mut t: Option<Vec<f64>>| {
                        if let (Some(t), Some(m)) = (t.as_mut(), kept) {
                            m.symmetrize(t);
                        }
                        t
                    };
                    match target {
                        Target::Force(_) => {
                            tangent = keep(super::solve::tangent(&p, &mut chol, st.shift, &s.x, &target, neutral));
                            slope = tangent.as_ref().map_or(f64::NAN, |t| -1.0 / t[tz]);
                        }
                        _ => {
                            // the z-controlled tangent dx/dz: the predictor of
                            // displacement control, and dF/dz = -(H t)_tip,z
                            let t = keep(super::solve::tangent(&p, &mut chol, st.shift, &s.x, &Target::Displacement(s.z), neutral));
                            if let Some(t) = &t {
                                let mut ht = vec![0.0; t.len()];
                                self.model.hvp(&s.x, t, &mut ht);
                                slope = -ht[tz];
                            }
                            // (arclength control predicts along its secant, but
                            // classifies the ends of branches with this tangent)
                            tangent = t;
                        }
                    }
                    *self.settings.factor.borrow_mut() = Some(chol);
                    Some(st)
                }
                Err(e) => {
                    self.out.log(&format!("second-order check failed: {e}"));
                    None
                }
            }
        } else {
            None
        };
        let spectrum = self.rings.spectrum(&s.x);
        let moved = max_distance(&s.x, &start);
        let verdict = if converged { Verdict::Continues } else { Verdict::Failed };
        Candidate { target, x: s.x, force: s.force, z: s.z, report: s.report, energies, stability, spectrum, branch: branch.into(), tangent, slope, moved, reach: f64::INFINITY, verdict, antisymmetric }
    }

    /// A trial step to `h` along the control from the current point,
    /// predicted from `from` (the current point or a point of the branch
    /// between it and `h`), with its verdict ([`super::trial`]).
    pub(super) fn trial(&mut self, from: &Anchor, h: f64) -> Candidate {
        let start = crate::profile::timed(crate::profile::Phase::Predictor, || self.predictor(from, h));
        self.trial_from(from, start, h, trial::reach)
    }

    /// Whether `far`, a stable state found at `h_far` beyond the reach of its
    /// trial from `from`, lies on the branch of `from` turned between them (a
    /// kink: contacts entering or leaving the WCA cutoff change the Hessian,
    /// and so the tangent, at once) rather than on another branch: a trial
    /// at the midpoint, predicted on the secant from `from` to `far`, that
    /// lands within [`trial::bridge_reach`] of its prediction, stable. Ok
    /// (that midpoint state) where it does, Err (the midpoint's trial) where
    /// it does not.
    pub(super) fn bridges(&mut self, from: &Anchor, h_far: f64, far: &Candidate) -> Result<Candidate, Candidate> {
        let h = 0.5 * (from.h + h_far);
        let x = &from.x;
        let delta: Vec<f64> = far.x.iter().zip(x).map(|(a, b)| 0.5 * (a - b)).collect();
        let start = crate::profile::timed(crate::profile::Phase::Predictor, || self.guard(x, delta, h - from.h));
        self.out.log(&format!("  a stable state {:.3} from the prediction at z = {:.6}: the midpoint on the secant to it tried", far.moved, far.z));
        let mid = self.trial_from(from, start, h, trial::bridge_reach);
        if mid.verdict != Verdict::Continues {
            return Err(mid);
        }
        self.out.log(&format!(
            "  the state found is the branch's own, turned between (lambda_min {:.4e} -> {:.4e} -> {:.4e})",
            from.lambda,
            mid.lambda(),
            far.lambda()
        ));
        Ok(mid)
    }

    /// Whether `far`, a stable state found at `h` beyond the reach of an
    /// earlier trial, is the branch's own seen from `from`, a point of the
    /// branch nearer to it: the tangent's prediction from `from` lands within
    /// reach of it, as a trial from `from` would accept it had its
    /// minimization ended there. Some (the state, so judged) where it does,
    /// at the cost of a prediction instead of a trial.
    pub(super) fn rejudged(&mut self, from: &Anchor, h: f64, far: &Candidate) -> Option<Candidate> {
        if far.verdict != Verdict::Elsewhere {
            return None;
        }
        let start = crate::profile::timed(crate::profile::Phase::Predictor, || self.predictor(from, h));
        let predicted = max_distance(&start, &from.x);
        let reach = trial::reach(predicted, self.d);
        let moved = max_distance(&far.x, &start);
        if moved > reach {
            return None;
        }
        self.out.log(&format!(
            "  the state found at h = {h:.6e} (z = {:.6}) is the branch's own: {moved:.3} from the prediction from h = {:.6e} (predicted {predicted:.3}, reach {reach:.3}); no trial",
            far.z,
            from.h
        ));
        let mut c = far.clone();
        c.moved = moved;
        c.reach = reach;
        c.verdict = Verdict::Continues;
        Some(c)
    }

    /// A trial to `h` from `start`, the prediction from `from`, its reach
    /// `reach(predicted motion, d)`.
    fn trial_from(&mut self, from: &Anchor, start: Vec<f64>, h: f64, reach: fn(f64, f64) -> f64) -> Candidate {
        let target = self.target(h);
        let predicted = max_distance(&start, &from.x);
        let reach = reach(predicted, self.d);
        let branch = self.state.branch.clone();
        let t0 = std::time::Instant::now();
        let corrected = self.correct(&start, target, &branch, reach);
        let neutral = self.soft_mode(from, reach).filter(|_| corrected.is_none());
        let handed = neutral.is_some();
        *self.settings.neutral.borrow_mut() = neutral;
        let travel = if self.bracketing { trial::bracket_travel(reach) } else { trial::travel(reach, self.d) };
        let mut c = corrected.unwrap_or_else(|| self.evaluate(&start, target, &branch, Some(travel)));
        *self.settings.neutral.borrow_mut() = None;
        c.reach = reach;
        c.verdict = trial::verdict(c.report.status, c.moved, reach, c.saddle());
        self.out.log(&format!(
            "  trial h = {h:.6e}: F = {:.6} z = {:.6} {} ({} it, {:.3} from the prediction, predicted {predicted:.3}, reach {:.3}, {:.2} s) lambda_min {:.4e} ({} Lanczos{}){}{}{}",
            c.force,
            c.z,
            c.verdict.key(),
            c.report.iterations,
            c.moved,
            reach,
            t0.elapsed().as_secs_f64(),
            c.lambda(),
            c.stability.as_ref().map_or(0, |s| s.steps),
            // a check whose Lanczos stopped short of its residual (near a
            // singular Hessian its solves lose the soft mode) says so
            match &c.stability {
                Some(s) if !s.converged() => format!(", not converged: Ritz residual {:.1e}", s.residual),
                _ => String::new(),
            },
            if handed { format!(", the anchor's soft mode (lambda_min {:.1e}) handed to Newton", from.lambda) } else { String::new() },
            // run.keep_mirror: whether the state kept it
            match self.settings.mirror.as_ref().map(|m| m.asymmetry(&c.x)) {
                Some(a) if a <= super::solve::MIRROR_TOLERANCE => ", mirror kept".to_string(),
                Some(a) => format!(", mirror left (asymmetry {a:.1e})"),
                None => String::new(),
            },
            if c.verdict == Verdict::Failed { format!(": {} ({})", c.report.status.key(), c.report.message) } else { String::new() }
        ));
        c
    }

    /// A bracket's trial first converges Newton-Raphson from the prediction
    /// to the branch's state at the trial's control, a minimum or a saddle
    /// ([`crate::minimize::newton_raphson`]; at most
    /// [`trial::CORRECTOR_ITERATIONS`], never farther than the reach): the
    /// bracket needs that state's stability, and past a subcritical
    /// bifurcation the minimizer's descending steps drift along the
    /// unstable mode to their iteration limit instead. None (the trial then
    /// minimizes as any other, from the prediction) where it does not
    /// converge, or under arclength control, whose corrector is its own.
    /// (Minimizing from the corrector's last iterate instead, where it had
    /// taken a step, was measured and dropped: on the paper's sheet 41
    /// Newton iterations against 34 over five such trials, at R = 100 the
    /// same time to z = 8.)
    fn correct(&mut self, start: &[f64], target: Target, branch: &str, reach: f64) -> Option<Candidate> {
        if !self.bracketing || !self.spec.stability || matches!(target, Target::Arclength { .. }) {
            return None;
        }
        let max_iterations = self.settings.params.max_iterations;
        self.settings.params.max_iterations = trial::CORRECTOR_ITERATIONS;
        self.settings.stationary.set(true);
        let t0 = std::time::Instant::now();
        let c = self.evaluate(start, target, branch, Some(reach));
        self.settings.stationary.set(false);
        self.settings.params.max_iterations = max_iterations;
        // (under displacement control the distance is from the prediction,
        // whose tip the guard may have left short of the target)
        if c.converged() && c.stability.is_some() && c.moved <= reach {
            return Some(c);
        }
        self.out.log(&format!("  Newton-Raphson from the prediction: {} after {} it ({}, {:.2} s); minimizing", c.report.status.key(), c.report.iterations, c.report.message, t0.elapsed().as_secs_f64()));
        None
    }

    /// The soft mode a trial from `from` (its reach `reach`) hands to its
    /// minimizer ([`crate::minimize::neutral`]): the anchor's lowest mode
    /// where lambda_min is neutral, inside the saddle tolerance (and below
    /// `ftol / travel`, where a displacement along it within the trial's
    /// travel changes no force by more than ftol). Handing every mode below
    /// `ftol / travel` (4e-6) was measured and dropped: on the paper's sheet
    /// it did not rescue the trials from an anchor at lambda_min = 2.4e-8
    /// (the mode's Rayleigh quotient at the prediction was 9.4e-6, not soft
    /// there), and at R = 100 it moved the path onto the `+mode` branch,
    /// whose snap at the wavenumber-3 bifurcation then ran for over 14
    /// minutes.
    pub fn soft_mode(&self, from: &Anchor, reach: f64) -> Option<crate::minimize::neutral::Neutral> {
        let (ftol, travel) = (self.settings.params.ftol, trial::travel(reach, self.d));
        let lambda_max = (ftol / travel).min(crate::stability::SADDLE_TOLERANCE);
        let soft = from.lambda > -crate::stability::SADDLE_TOLERANCE && from.lambda < lambda_max;
        from.mode.as_ref().filter(|_| soft).map(|m| crate::minimize::neutral::Neutral::new(m.clone(), ftol, lambda_max))
    }

    /// The symmetric state the current branch was born from at a pitchfork,
    /// while the current point is the branch's first state (under force or
    /// displacement control).
    pub(super) fn pitchfork_origin(&self) -> Option<&[f64]> {
        match &self.state.origin {
            Some((branch, x_sym)) if *branch == self.state.branch && self.state.x_prev.is_none() && self.spec.control != Control::Arclength => Some(x_sym),
            _ => None,
        }
    }

    /// The current point as an anchor.
    pub fn here_anchor(&self) -> Anchor {
        let lambda = self.state.rows.get(self.state.here_row).map_or(f64::NAN, |r| r.lambda_min);
        let falsi = self.state.here_falsi.unwrap_or(lambda);
        Anchor { h: 0.0, x: self.state.x.clone(), tangent: self.state.tangent.clone(), mode: self.state.mode.clone(), lambda, falsi }
    }

    /// The target of a step of size `h` (> 0) from the current point, in the run's direction.
    pub fn target(&self, h: f64) -> Target {
        let (here, s) = (self.state.here, self.state.direction * h);
        match self.spec.control {
            Control::Force => Target::Force(here.force + s),
            Control::Displacement => Target::Displacement(here.z + s),
            Control::Arclength => match (self.state.before, self.state.f_scale) {
                (Some(prev), Some(fs)) => {
                    let (dz, df) = (here.z - prev.z, (here.force - prev.force) / fs);
                    let len = dz.hypot(df).max(1e-300);
                    Target::Arclength { z0: here.z, f0: here.force, tz: dz / len, tf: df / len, h, f_scale: fs }
                }
                _ => Target::Displacement(here.z + s),
            },
        }
    }

    /// The start of a trial to `h` from `from`: its equilibrium moved along
    /// the branch's tangent (force and displacement control) or along the
    /// secant (arclength control, or where no tangent is known), guarded by
    /// [`Runner::guard`].
    pub fn predictor(&self, from: &Anchor, h: f64) -> Vec<f64> {
        let step = h - from.h;
        let s = self.state.direction * step;
        let x = &from.x;
        let control = self.spec.control;
        // from a branch's first state past a pitchfork, its square-root law
        let origin = if from.h == 0.0 { self.pitchfork_origin() } else { None };
        let delta: Option<Vec<f64>> = match (&from.tangent, control) {
            (Some(t), Control::Force | Control::Displacement) => Some(match origin.and_then(|x_sym| super::pitchfork::motion(x, x_sym, t, s)) {
                Some(born) => born,
                None => {
                    let mut linear: Vec<f64> = t.iter().map(|v| s * v).collect();
                    if let Some(q) = self.parabola(from, t, s).filter(|q| max_step(q) <= max_step(&linear)) {
                        linear.iter_mut().zip(&q).for_each(|(l, c)| *l += c);
                    }
                    linear
                }
            }),
            // the secant from the current point to a nearer anchor
            _ if from.h > 0.0 => Some(x.iter().zip(&self.state.x).map(|(a, b)| step / from.h * (a - b)).collect()),
            (None, Control::Displacement | Control::Arclength) | (Some(_), Control::Arclength) => match (&self.state.x_prev, self.state.before) {
                (Some(xp), Some(b)) => {
                    let a = self.state.here;
                    let prev_h = match control {
                        Control::Displacement => (a.z - b.z).abs(),
                        _ => (a.z - b.z).hypot((a.force - b.force) / self.state.f_scale.unwrap_or(1.0)),
                    };
                    (prev_h > 0.0).then(|| x.iter().zip(xp).map(|(xi, pi)| step / prev_h * (xi - pi)).collect())
                }
                // the first z step: the secant from the undeformed start (z = 0)
                _ if self.state.rows.len() == 1 && self.state.here.z > 0.0 && self.state.direction > 0.0 => {
                    let r = step / self.state.here.z;
                    Some(x.iter().zip(&self.model.mesh.positions).map(|(xi, pi)| r * (xi - pi)).collect())
                }
                _ => None,
            },
            _ => None,
        };
        match delta {
            Some(d) => self.guard(x, d, step),
            None => x.clone(),
        }
    }

    /// The second-order term of the parabola through the current point and
    /// the previous equilibrium of its branch ([`super::parabola`]) for a
    /// step `s` of the control from the current point
    /// (`run.predictor = "parabola"`, once the d-cone is located); None
    /// where it does not apply.
    fn parabola(&self, from: &Anchor, t: &[f64], s: f64) -> Option<Vec<f64>> {
        let st = &self.state;
        if self.spec.predictor != crate::scene::Predictor::Parabola || st.dcone.is_none() || from.h != 0.0 {
            return None;
        }
        let (xp, before) = (st.x_prev.as_ref()?, st.before?);
        let u = match self.spec.control {
            Control::Force => before.force - st.here.force,
            Control::Displacement => before.z - st.here.z,
            Control::Arclength => return None,
        };
        super::parabola::term(&st.x, t, xp, u, s)
    }

    /// `x + r delta` with the largest `r <= 1` that keeps the extrapolation
    /// safe: no vertex moves more than eight times the step's tip motion
    /// (`max_dz` under force control; near a fold the tangent grows without
    /// bound along the softening mode) or [`trial::MAX_PREDICTED`] lattice
    /// spacings, whichever is larger (past the R = 100 d-cone the flap moves
    /// 12-25 sigma per sigma of tip z: eight tip motions cut its prediction
    /// short and every step started 0.07-0.09 sigma from its equilibrium,
    /// against 0.008 uncut). Regular steps are already held to MAX_PREDICTED d by
    /// `clamp`, so the floor binds only trials from a bracket's anchors:
    /// near a fold, where an anchor's tangent grows along the softening mode,
    /// such a trial may now be extrapolated up to d (its reach grows with
    /// it), and at every sample of the path,
    /// taken every d/2 of the largest vertex motion, the contact energy
    /// (self-avoidance and hole) does not jump (more than doubling plus 100
    /// WCA energies), which would mean layers pushed into or through each
    /// other, or through the ring: a minimizer started there finds a
    /// tunnelled, unphysical state. The extrapolation ends before the first
    /// sample that fails. Every segment between samples is also held to the
    /// conservative-advancement bound of the contacts ([`Model::advance`]).
    fn guard(&self, x: &[f64], delta: Vec<f64>, step: f64) -> Vec<f64> {
        let tip_motion = match self.spec.control {
            Control::Force => self.spec.max_dz(self.d),
            _ => step.abs(),
        };
        let cap = (8.0 * tip_motion).max(trial::MAX_PREDICTED * self.d);
        let len = max_step(&delta);
        let r_max = if len > cap { cap / len } else { 1.0 };
        // the contact terms only (stretching and bending would double the cost)
        let contact = |y: &[f64]| -> f64 {
            self.model.terms.iter().filter(|t| matches!(t.kind(), TermKind::SelfAvoid | TermKind::Hole)).map(|t| t.energy(y)).sum()
        };
        let sc = &self.state.scene;
        let wca = sc.self_avoid.as_ref().map(|t| t.epsilon).into_iter().chain(sc.hole.as_ref().map(|t| t.epsilon)).fold(0.0, f64::max);
        let allowed = 2.0 * contact(x) + 100.0 * wca;
        let samples = ((r_max * len) / (0.5 * self.d)).ceil().max(1.0) as usize;
        let at = |r: f64| -> Vec<f64> { x.iter().zip(&delta).map(|(a, b)| a + r * b).collect() };
        let mut r_ok = 0.0;
        for k in 1..=samples {
            let r = r_max * k as f64 / samples as f64;
            // conservative advancement over the segment from the last sample
            let segment: Vec<f64> = delta.iter().map(|v| (r - r_ok) * v).collect();
            let safe = self.model.advance(&at(r_ok), &segment);
            if safe < 1.0 {
                r_ok += safe * (r - r_ok);
                break;
            }
            if contact(&at(r)) > allowed {
                break;
            }
            r_ok = r;
        }
        at(r_ok)
    }

    /// The relative tolerance of the point a bracket locates: `slide_tolerance`
    /// once the d-cone is located and its trace-back done, `fc_tolerance` before.
    pub(super) fn located_tolerance(&self) -> f64 {
        match self.spec.slide_tolerance {
            Some(t) if self.state.dcone.is_some() && self.state.trace_back.is_none() => t,
            _ => self.spec.fc_tolerance,
        }
    }

    /// The relative tolerance a crossing of zero by lambda_min on the branch
    /// is bracketed to where it is not `located_tolerance`:
    /// `bifurcation_tolerance` between the symmetry breaking and the d-cone
    /// (the d-cone's own bracket, where it was such a crossing, is then
    /// closed again to fc_tolerance: `Runner::reclose`). Not under
    /// arclength control: there a re-close from the coarse bracket's lo
    /// would measure its ends on two different hyperplanes.
    pub(super) fn crossing_tolerance(&self) -> Option<f64> {
        let between = self.state.symmetry_breaking.is_some() && self.state.dcone.is_none() && self.state.trace_back.is_none();
        self.spec.bifurcation_tolerance.filter(|_| between && self.spec.control != Control::Arclength)
    }

    /// The size of `h` in the units of the tolerance of located points: F,
    /// z, or the distance in (z, F / force_scale).
    pub(super) fn control_scale(&self) -> f64 {
        let p = self.state.here;
        match self.spec.control {
            Control::Force => p.force.abs(),
            Control::Displacement => p.z.abs(),
            Control::Arclength => p.z.hypot(p.force / self.state.f_scale.unwrap_or(1.0)),
        }
        .max(1e-12)
    }

    pub(super) fn row(&self, c: &Candidate) -> Row {
        let e = &c.energies;
        Row {
            force: c.force,
            z: c.z,
            z_over_d: c.z / self.d,
            stretch: e.stretch,
            bend: e.bend,
            self_avoid: e.self_avoid,
            hole: e.hole,
            total: e.stretch + e.bend + e.self_avoid + e.hole,
            max_force: c.report.max_force,
            iterations: c.report.iterations,
            lambda_min: c.lambda(),
            status: match &c.stability {
                Some(s) if s.is_saddle(crate::stability::SADDLE_TOLERANCE) => "saddle",
                Some(_) => "minimum",
                None => "converged",
            }
            .into(),
            lambda_rotation: c.stability.as_ref().map_or(f64::NAN, |s| s.lambda_rotation),
            asymmetry: c.spectrum.asymmetry(),
            wavenumber: c.spectrum.wavenumber(),
            branch: c.branch.clone(),
            step: self.state.rows.len(),
        }
    }

    /// Makes `c` the current point: a row, its events, snapshots, the checkpoint.
    pub(super) fn accept(&mut self, c: Candidate, extra: Vec<Event>) -> crate::error::Result<()> {
        // an intersecting state is an error, never a row
        self.model.check_intersections(&c.x, &format!("the equilibrium at F = {} z = {} that would have been step {}", c.force, c.z, self.state.rows.len()))?;
        let row = self.row(&c);
        let here_falsi = c.antisymmetric.map(|_| c.falsi_lambda());
        let branch_changed = c.branch != self.state.branch;
        if branch_changed {
            self.state.branch_limit = None;
        } else {
            self.state.origin = None;
        }
        self.state.branch = c.branch.clone();
        let prev_row = self.state.here_row;
        self.state.rows.push(row);
        let step = self.state.rows.len() - 1;
        // where this row's time went (since the row before was accepted)
        let now = crate::profile::snapshot();
        let mut spent = self.step_start.until(&now);
        spent.add(&std::mem::take(&mut self.credit));
        self.step_start = now;
        self.out.log(&format!("  step {step} profile: {}", spent.line()));
        self.state.profile.push(spent);
        let mut events = extra;
        let done = self.done_reason();
        // the row this one continues from (after a traced-back branch, not the row before it)
        let prev = (step > 0).then_some(prev_row);
        events.extend(self.state.detector.observe(&self.state.rows, prev, &self.thresholds, done.is_some()));
        let old = std::mem::replace(&mut self.state.x, c.x);
        let old_point = std::mem::replace(&mut self.state.here, Point { force: c.force, z: c.z });
        self.state.here_row = step;
        self.state.tangent = c.tangent;
        self.state.slope = c.slope;
        self.state.before_falsi = if branch_changed { None } else { self.state.here_falsi };
        self.state.here_falsi = here_falsi;
        self.state.mode = c.stability.map(|s| s.mode).filter(|m| !m.is_empty());
        // a new branch has no secant yet
        (self.state.x_prev, self.state.before) = if branch_changed || step == 0 { (None, None) } else { (Some(old), Some(old_point)) };
        if self.spec.control == Control::Arclength && self.state.f_scale.is_none() && step == 1 {
            let (a, b) = (&self.state.rows[1], &self.state.rows[0]);
            self.state.f_scale = Some(((a.force - b.force) / (a.z - b.z)).abs().max(1e-12));
        }
        let snapshot = !events.is_empty() || step == 0 || (self.spec.snapshot_every > 0 && step % self.spec.snapshot_every == 0);
        for e in &events {
            self.out.log(&format!("event {} at step {step}: F = {:.6} z = {:.6}", e.kind, e.force, e.z));
        }
        self.state.events.extend(events);
        let tracing_back = self.state.trace_back.is_some();
        if let Some(why) = &done {
            if !tracing_back {
                self.state.finished = Some(why.clone());
            }
        }
        if snapshot {
            self.out.snapshot(&self.model, &self.state.x, self.state.rows.last().expect("row"), &format!("step_{step:06}"))?;
        }
        self.checkpoint()?;
        self.out.progress(&self.spec, self.state.rows.last().expect("row"));
        if let (Some(why), true) = (done, tracing_back) {
            self.out.log(&format!("  the traced-back branch reached the start ({why}) without ending"));
            self.finish_trace_back(None)?;
        }
        Ok(())
    }

    fn done_reason(&self) -> Option<String> {
        let last = self.state.rows.last()?;
        if self.state.trace_back.is_some() {
            // tracing back: only the start of the schedule ends it
            let at_start = match self.spec.control {
                Control::Force | Control::Arclength => last.force <= self.spec.start,
                Control::Displacement => last.z <= self.spec.start,
            };
            return at_start.then(|| format!("run.start = {} reached", self.spec.start));
        }
        if self.spec.stop_after_dcone && self.state.dcone.is_some() {
            return Some("stop_after_dcone: the d-cone was located".into());
        }
        if let Some(f) = self.spec.max_force {
            if last.force >= f * (1.0 - 1e-12) {
                return Some(format!("max_force = {f} reached"));
            }
        }
        if let Some(z) = self.spec.max_z {
            if last.z >= z * (1.0 - 1e-12) {
                return Some(format!("max_z = {z} reached"));
            }
        }
        if self.state.rows.len() > self.spec.max_steps {
            return Some(format!("max_steps = {} reached", self.spec.max_steps));
        }
        None
    }

    /// The step, shortened so that the tangent predicts no vertex to move
    /// more than [`trial::MAX_PREDICTED`] lattice spacings (near a
    /// bifurcation the new branch's amplitude grows like the square root of
    /// the distance, and its tangent without bound), and so that the run
    /// ends exactly at max_force / max_z (or, tracing back, at the start).
    fn clamp(&self, h: f64) -> f64 {
        let here = self.state.here;
        let rate = self.state.tangent.as_ref().map_or(0.0, |t| max_step(t));
        let cap = trial::MAX_PREDICTED * self.d;
        let born = match (self.pitchfork_origin(), &self.state.tangent) {
            (Some(x_sym), Some(t)) if self.state.direction > 0.0 => super::pitchfork::largest_step(&self.state.x, x_sym, t, h, cap),
            _ => None,
        };
        let h = match born {
            Some(hb) => hb,
            None if rate > 0.0 => h.min(cap / rate),
            None => h,
        };
        let room = if self.state.trace_back.is_some() {
            match self.spec.control {
                Control::Force => here.force - self.spec.start,
                Control::Displacement => here.z - self.spec.start,
                Control::Arclength => f64::INFINITY,
            }
        } else {
            match self.spec.control {
                Control::Force => self.spec.max_force.map_or(f64::INFINITY, |f| f - here.force),
                Control::Displacement => self.spec.max_z.map_or(f64::INFINITY, |z| z - here.z),
                Control::Arclength => f64::INFINITY,
            }
        };
        h.min(room).max(self.spec.min_step().min(h))
    }

    /// The first point of the schedule (left along its unstable mode if it is a saddle).
    fn first_point(&mut self) -> crate::error::Result<()> {
        let t = match self.spec.control {
            Control::Displacement => Target::Displacement(self.spec.start),
            _ => Target::Force(self.spec.start),
        };
        let x0 = self.state.x.clone();
        let c = self.evaluate(&x0, t, "symmetric", None);
        if !c.converged() {
            self.state.finished = Some(format!("the first point did not converge: {} ({})", c.report.status.key(), c.report.message));
            self.state.failed = true;
            return self.checkpoint();
        }
        let c = if c.saddle() { crate::profile::timed(crate::profile::Phase::Bracketing, || self.switch_branch(c, t)) } else { c };
        self.accept(c, Vec::new())
    }

    /// Runs (or continues) until an end of the schedule or a failure.
    pub fn run(&mut self) -> crate::error::Result<()> {
        if self.state.rows.is_empty() {
            self.first_point()?;
        }
        if let Some(p) = self.state.pending_end.take() {
            self.resume_pending(p)?;
        }
        let (min_step, max_step) = (self.spec.min_step(), self.spec.max_step());
        while self.state.finished.is_none() {
            let h = self.clamp(self.state.h);
            let here = self.here_anchor();
            let c = self.trial(&here, h);
            match c.verdict {
                Verdict::Continues => {
                    let iterations = c.report.iterations;
                    let easy = c.moved <= 0.5 * c.reach;
                    // adapt: grow where the response is smooth and cheap,
                    // shrink where it struggles (set before the checkpoint)
                    self.state.h = if iterations <= 8 && easy {
                        (1.5 * h).min(max_step)
                    } else if iterations > 25 {
                        (0.5 * h).max(min_step)
                    } else {
                        h
                    };
                    self.continued(h, c)?;
                }
                Verdict::Failed if self.spec.stability == false => {
                    // without the second-order check nothing can be located: halve
                    if h / 2.0 < min_step {
                        let last = self.state.here;
                        self.state.finished = Some(format!(
                            "a step failed at the smallest step size {min_step:e} from F = {} z = {}: {} ({}); try another [minimize] method or a smaller run.min_step",
                            last.force, last.z, c.report.status.key(), c.report.message
                        ));
                        self.state.failed = true;
                        self.checkpoint()?;
                        break;
                    }
                    self.state.h = h / 2.0;
                }
                _ => {
                    // a stable state beyond the reach may be the branch
                    // itself, turned at a kink inside the step: then both
                    // states are its rows, and the step size stays
                    let mut known = None;
                    if c.verdict == Verdict::Elsewhere {
                        match self.bridges(&here, h, &c) {
                            Ok(mid) => {
                                self.continued(0.5 * h, mid)?;
                                if self.state.finished.is_none() {
                                    self.continued(0.5 * h, c)?;
                                }
                                continue;
                            }
                            // a stable midpoint the bracket starts from
                            // (`locate` keeps it where it is a stable state)
                            Err(mid) => known = Some((0.5 * h, mid)),
                        }
                    }
                    self.out.log(&format!("step {h:.4e} from F = {} z = {}: {}; locating where the branch ends", self.state.here.force, self.state.here.z, c.verdict.key()));
                    self.locate_and_leave(h, c, known)?;
                }
            }
        }
        Ok(())
    }

    /// The step `h` from the current point failed (`c`): locates where the
    /// branch ends, and leaves the end; or, where the branch goes on
    /// (curved at this step size), follows it with the step halved.
    pub(super) fn locate_and_leave(&mut self, h: f64, c: Candidate, known: Option<(f64, Candidate)>) -> crate::error::Result<()> {
        self.bracketing = true;
        let crossing = self.crossing_tolerance();
        let located = crate::profile::timed(crate::profile::Phase::Bracketing, || self.locate(h, c, known, crossing));
        self.bracketing = false;
        match located {
            super::instability::Located::Continues(c, events) => {
                self.state.h = (0.5 * h).max(self.spec.min_step());
                self.state.events.extend(events);
                self.continued(h, c)
            }
            super::instability::Located::End(lo, hi, search) => crate::profile::timed(crate::profile::Phase::Bracketing, || self.end_of_branch(lo, hi, search)),
        }
    }

    /// Accepts a step that followed the branch; under displacement and
    /// arclength control, first locates a limit point of F(z) inside it.
    pub(super) fn continued(&mut self, h: f64, c: Candidate) -> crate::error::Result<()> {
        if self.spec.control != Control::Force {
            let (s0, s1) = (self.state.slope, c.slope);
            if s0.is_finite() && s1.is_finite() && s0 * s1 < 0.0 {
                let maximum = s0 > 0.0;
                if let Some((peak, crit)) = crate::profile::timed(crate::profile::Phase::Bracketing, || self.locate_limit(h, &c)) {
                    let ev = super::instability::event_of(&crit, self.state.rows.len()).with("extremum", if maximum { "maximum" } else { "minimum" });
                    if maximum {
                        self.state.branch_limit = Some(crit);
                    }
                    self.accept(peak, vec![ev])?;
                    if self.state.finished.is_some() {
                        return Ok(());
                    }
                }
            }
        }
        self.accept(c, Vec::new())
    }
}

/// Where the scene keeps the mirror and `x` has it (`kept`, `run.keep_mirror`):
/// a check whose lowest mode is antisymmetric with an eigenvalue between
/// `-ANTISYMMETRIC_NEUTRAL` and `-SADDLE_TOLERANCE` (a saddle by the
/// tolerance, but only along the lattice's weak pinning of the
/// wrinkle's orientation) is replaced by the symmetric fields' lowest
/// eigenpair from the same factor, the antisymmetric eigenvalue kept as
/// `lambda_min_all`; the log says so. Else `st` as it is. Also
/// [`Candidate::antisymmetric`]: where `x` keeps the mirror and the
/// converged check's lowest mode is antisymmetric, that eigenvalue and
/// whether it was replaced.
#[allow(clippy::type_complexity)]
fn kept_sector(
    model: &Model,
    settings: &Settings,
    kept: Option<&crate::mesh::mirror::Mirror>,
    x: &[f64],
    target: Target,
    st: crate::stability::Stability,
    chol: crate::sparse_cholesky::Cholesky,
) -> (crate::stability::Stability, crate::sparse_cholesky::Cholesky, Option<String>, Option<(f64, bool)>) {
    use crate::stability::SADDLE_TOLERANCE;
    let antisymmetric = (kept.is_some_and(|m| !super::solve::mostly_symmetric(m, &st.mode)) && st.converged()).then_some(st.lambda_min);
    if !(antisymmetric.is_some() && st.is_saddle(SADDLE_TOLERANCE) && st.lambda_min >= -super::solve::ANTISYMMETRIC_NEUTRAL) {
        return (st, chol, None, antisymmetric.map(|a| (a, false)));
    }
    let mut p = problem(model, settings, &target);
    p.mirror = kept;
    let (found, chol) = crate::stability::restricted_lowest(&p, x, chol);
    match found {
        Some(mut sym) => {
            let note = format!(
                "  the lowest mode is antisymmetric about the x axis (lambda {:.4e}, above -{:.0e}: run.keep_mirror takes it for neutral); the symmetric fields' lowest: lambda {:.4e} ({} Lanczos)",
                st.lambda_min,
                super::solve::ANTISYMMETRIC_NEUTRAL,
                sym.lambda_min,
                sym.steps
            );
            sym.lambda_min_all = st.lambda_min;
            sym.lambda_rotation = st.lambda_rotation;
            (sym, chol, Some(note), antisymmetric.map(|a| (a, true)))
        }
        None => {
            let note = format!("  the lowest mode is antisymmetric (lambda {:.4e}); the symmetric fields' Lanczos did not converge: the state stays a saddle", st.lambda_min);
            (st, chol, Some(note), antisymmetric.map(|a| (a, false)))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The quickstart's first step (F = 100 -> 600) lands on a stable state
    /// 0.2 sigma from the tangent's prediction, beyond its reach: `elsewhere`
    /// from the first point, but the branch's own, curved. Seen from the
    /// state at F = 350 (a trial that continues), the prediction reaches it:
    /// judged so without a trial, and it is the state a trial from there
    /// finds. A bracket from the first point to it takes one trial (the
    /// midpoint) and goes on through it.
    #[test]
    fn a_state_found_elsewhere_is_the_branchs_own_seen_from_nearer() {
        let _exclusive = crate::profile::TEST_EXCLUSIVE.lock().unwrap_or_else(|e| e.into_inner());
        let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/problems/quickstart.toml")).unwrap();
        let scene = Scene::from_toml(&text).unwrap();
        let model = crate::scene::build::build_model(&scene);
        let settings = Settings::from_scene(&scene, &model);
        let dir = std::env::temp_dir().join(format!("dcone_rejudged_{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut out = Output::new(&dir, false, false).unwrap();
        let mut r = Runner::new(scene, model, settings, None, &mut out);
        r.first_point().unwrap();
        let here = r.here_anchor();
        let far = r.trial(&here, 500.0);
        assert_eq!(far.verdict, Verdict::Elsewhere, "moved {} reach {}", far.moved, far.reach);
        assert!(r.rejudged(&here, 500.0, &far).is_none(), "from where it was found, it stays elsewhere");
        let mid = r.trial(&here, 250.0);
        assert_eq!(mid.verdict, Verdict::Continues);
        let lo = Anchor { h: 250.0, x: mid.x.clone(), tangent: mid.tangent.clone(), mode: mid.mode().map(<[f64]>::to_vec), lambda: mid.lambda(), falsi: mid.falsi_lambda() };
        let judged = r.rejudged(&lo, 500.0, &far).expect("the prediction from F = 350 reaches the state");
        assert_eq!(judged.verdict, Verdict::Continues);
        assert!(judged.moved <= judged.reach && judged.moved < far.moved, "{} {} {}", judged.moved, judged.reach, far.moved);
        let tried = r.trial(&lo, 500.0);
        assert_eq!(tried.verdict, Verdict::Continues);
        let apart = max_distance(&tried.x, &judged.x);
        assert!(apart < 1e-4, "the trial from F = 350 found a state {apart:.2e} sigma from the one judged");
        r.bracketing = true;
        let located = r.locate(500.0, far.clone(), None, None);
        let super::super::instability::Located::Continues(c, events) = located else { panic!("the bracket found an end") };
        assert!(events.is_empty());
        assert_eq!(max_distance(&c.x, &far.x), 0.0, "the state found, not a new one");
        drop(r);
        let log = std::fs::read_to_string(dir.join("run.log")).unwrap();
        assert_eq!(log.matches("is the branch's own").count(), 2, "{log}");
        assert_eq!(log.matches("  trial h").count(), 4, "{log}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
