//! The continuation loop of `dcone run`: steps of the control (force,
//! displacement or arclength), each warm-started from the last equilibrium;
//! adaptive step sizes; the second-order check of every equilibrium; the
//! d-cone's critical load by bisection; branch switching past an
//! instability; events; atomic checkpoints after every accepted step.
use super::azimuthal::{Rings, Spectrum};
use super::curve::Row;
use super::events::{Detector, Event, Thresholds};
use super::output::Output;
use super::solve::{descend_along, problem, solve, Settings, Target};
use crate::minimize::problem::max_step;
use crate::minimize::Report;
use crate::energy::TermKind;
use crate::model::{Energies, Model};
use crate::rng::SplitMix64;
use crate::scene::{Control, RunSpec, Scene};
use crate::stability::{analyze_factored, Stability};
use serde::{Deserialize, Serialize};

/// Everything needed to continue a run (written to `checkpoint.json`).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    pub format: String,
    pub scene: Scene,
    /// The last accepted equilibrium and the one before (for the secant predictor).
    pub x: Vec<f64>,
    pub x_prev: Option<Vec<f64>>,
    /// The branch's tangent at `x` (dx per unit of the control), when it
    /// could be computed there ([`super::solve::tangent`]): the predictor of
    /// the next step.
    #[serde(default)]
    pub tangent: Option<Vec<f64>>,
    /// The next step's size.
    pub h: f64,
    /// Arclength control: the unit of F that makes it comparable to z.
    pub f_scale: Option<f64>,
    /// Asymmetry of the last equilibrium on the symmetric branch.
    pub asym_ref: f64,
    pub branch: String,
    pub rows: Vec<Row>,
    pub events: Vec<Event>,
    pub detector: Detector,
    /// Why the run ended (None while it runs).
    pub finished: Option<String>,
    /// True when it ended because a step failed at the smallest step size.
    pub failed: bool,
    /// The critical point of the first d-cone.
    pub critical: Option<Critical>,
}

pub const FORMAT: &str = "dcone-run-1";

/// The first loss of stability of the axisymmetric branch.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Critical {
    pub force: f64,
    pub z: f64,
    /// Last stable and first unstable points of the bisection.
    pub force_lo: f64,
    pub force_hi: f64,
    pub z_lo: f64,
    pub z_hi: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_lo: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_hi: f64,
    /// Dominant azimuthal wavenumber of the critical mode's z component.
    pub wavenumber: usize,
    pub bisections: usize,
    /// How the branch was left: `+mode`, `-mode`, `random`, `spontaneous`, or `none`.
    pub branch: String,
}

/// A converged (or not) equilibrium with everything a row needs.
pub struct Candidate {
    pub x: Vec<f64>,
    pub force: f64,
    pub z: f64,
    pub report: Report,
    pub energies: Energies,
    pub stability: Option<Stability>,
    pub spectrum: Spectrum,
    pub branch: String,
    /// See [`RunState::tangent`].
    pub tangent: Option<Vec<f64>>,
    /// Largest per-vertex distance from the step's start to the equilibrium.
    pub moved: f64,
}

impl Candidate {
    pub fn converged(&self) -> bool {
        self.report.status == crate::minimize::Termination::Converged
    }
    pub fn saddle(&self) -> bool {
        self.stability.as_ref().is_some_and(|s| s.is_saddle(1e-8))
    }
    pub fn lambda(&self) -> f64 {
        self.stability.as_ref().map_or(f64::NAN, |s| s.lambda_min)
    }
    /// The energy the control minimizes (the load's potential included under force control).
    pub fn energy(&self) -> f64 {
        self.report.energy
    }
}

pub struct Runner<'o> {
    pub spec: RunSpec,
    pub model: Model,
    pub settings: Settings,
    pub state: RunState,
    d: f64,
    rings: Rings,
    thresholds: Thresholds,
    out: &'o mut Output,
}

impl<'o> Runner<'o> {
    /// A fresh run from the scene's start, or `resume` from a checkpoint.
    pub fn new(scene: Scene, model: Model, settings: Settings, resume: Option<RunState>, out: &'o mut Output) -> Self {
        let spec = scene.run.clone();
        let d = scene.sheet.spacing;
        let rings = Rings::new(&model.mesh.positions, d);
        let thresholds = Thresholds::from_spec(&spec, d);
        let state = resume.unwrap_or_else(|| RunState {
            format: FORMAT.into(),
            scene,
            x: model.mesh.positions.clone(),
            x_prev: None,
            tangent: None,
            h: spec.step,
            f_scale: spec.force_scale,
            asym_ref: 0.0,
            branch: "symmetric".into(),
            rows: Vec::new(),
            events: Vec::new(),
            detector: Detector::default(),
            finished: None,
            failed: false,
            critical: None,
        });
        Runner { spec, model, settings, state, d, rings, thresholds, out }
    }

    fn evaluate(&mut self, start: &[f64], target: Target, branch: &str) -> Candidate {
        let s = solve(&mut self.model, &self.settings, start, target);
        let energies = self.model.energies(&s.x, None);
        let mut tangent = None;
        let stability = if self.spec.stability && s.report.status == crate::minimize::Termination::Converged {
            let p = problem(&self.model, &self.settings, &target);
            match analyze_factored(&p, &s.x, false) {
                Ok((st, mut chol)) => {
                    tangent = super::solve::tangent(&p, &mut chol, st.shift, &s.x, &target);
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
        let moved = max_step(&s.x.iter().zip(start).map(|(a, b)| a - b).collect::<Vec<f64>>());
        Candidate { x: s.x, force: s.force, z: s.z, report: s.report, energies, stability, spectrum, branch: branch.into(), tangent, moved }
    }

    /// The target of a step of size `h` from the last accepted point.
    pub fn target(&self, h: f64) -> Target {
        let last = self.state.rows.last().expect("a first point");
        match self.spec.control {
            Control::Force => Target::Force(last.force + h),
            Control::Displacement => Target::Displacement(last.z + h),
            Control::Arclength => {
                let n = self.state.rows.len();
                match (n >= 2, self.state.f_scale) {
                    (true, Some(fs)) => {
                        let prev = &self.state.rows[n - 2];
                        let (dz, df) = (last.z - prev.z, (last.force - prev.force) / fs);
                        let len = dz.hypot(df).max(1e-300);
                        Target::Arclength { z0: last.z, f0: last.force, tz: dz / len, tf: df / len, h, f_scale: fs }
                    }
                    _ => Target::Displacement(last.z + h),
                }
            }
        }
    }

    /// The start of a step: the last equilibrium, extrapolated along the
    /// branch's tangent where the Hessian was definite (force and
    /// displacement control), otherwise along the secant under displacement
    /// and arclength control; see [`Runner::guard`] for how far.
    pub fn predictor(&self, h: f64) -> Vec<f64> {
        let x = &self.state.x;
        let n = self.state.rows.len();
        let delta: Option<Vec<f64>> = match (&self.state.tangent, &self.state.x_prev, self.spec.control) {
            (Some(t), _, Control::Force | Control::Displacement) => Some(t.iter().map(|v| h * v).collect()),
            (None, Some(xp), Control::Displacement | Control::Arclength) if n >= 2 => {
                let (a, b) = (&self.state.rows[n - 1], &self.state.rows[n - 2]);
                let prev_h = match self.spec.control {
                    Control::Displacement => a.z - b.z,
                    _ => (a.z - b.z).hypot((a.force - b.force) / self.state.f_scale.unwrap_or(1.0)),
                };
                (prev_h > 0.0).then(|| x.iter().zip(xp).map(|(xi, pi)| h / prev_h * (xi - pi)).collect())
            }
            // the first z step: the secant from the undeformed start (z = 0)
            (None, None, Control::Displacement | Control::Arclength) if n == 1 && self.state.rows[0].z > 0.0 => {
                let r = h / self.state.rows[0].z;
                Some(x.iter().zip(&self.model.mesh.positions).map(|(xi, pi)| r * (xi - pi)).collect())
            }
            _ => None,
        };
        match delta {
            Some(d) => self.guard(x, d, h),
            None => x.clone(),
        }
    }

    /// `x + r delta` with the largest `r <= 1` that keeps the extrapolation
    /// safe: no vertex moves more than eight times the step's tip motion
    /// (`max_dz` under force control; near a fold the tangent grows without
    /// bound along the softening mode), and at every sample of the path,
    /// taken every d/2 of the largest vertex motion, the contact energy
    /// (self-avoidance and hole) does not jump (more than doubling plus 100
    /// WCA energies), which would mean layers pushed into or through each
    /// other, or through the ring: a minimizer started there finds a
    /// tunnelled, unphysical state. The extrapolation ends before the first
    /// sample that fails.
    fn guard(&self, x: &[f64], delta: Vec<f64>, h: f64) -> Vec<f64> {
        let tip_motion = match self.spec.control {
            Control::Force => self.spec.max_dz(self.d),
            _ => h.abs(),
        };
        let cap = 8.0 * tip_motion;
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
            if contact(&at(r)) > allowed {
                break;
            }
            r_ok = r;
        }
        at(r_ok)
    }

    fn asym_floor(&self) -> f64 {
        0.1 * self.spec.perturbation
    }

    /// Left the symmetric branch: a saddle, or (before the first d-cone) an asymmetry jump.
    fn unstable(&self, c: &Candidate, asym_ref: f64) -> bool {
        c.saddle() || (!self.state.detector.dcone_seen && self.asym_jumped(c, asym_ref))
    }

    fn asym_jumped(&self, c: &Candidate, asym_ref: f64) -> bool {
        let a = c.spectrum.asymmetry();
        a > self.asym_floor() && a > self.spec.asymmetry_jump * asym_ref
    }

    fn bracket_scale(&self, lo: &Candidate) -> f64 {
        match self.spec.control {
            Control::Force => lo.force.abs(),
            Control::Displacement => lo.z.abs(),
            Control::Arclength => lo.z.hypot(lo.force / self.state.f_scale.unwrap_or(1.0)),
        }
    }

    /// Bisection between the last accepted (stable) point and the unstable
    /// candidate at step `h_hi`; every trial is warm-started from the latest
    /// stable one, so the branch is followed quasi-statically.
    fn bisect(&mut self, h_hi: f64, hi: &Candidate) -> (Critical, Candidate, Vec<f64>) {
        let x_last = self.state.x.clone();
        let start = self.target(0.0);
        let mut lo = self.evaluate(&x_last, start, "symmetric");
        let (mut h_lo, mut h_hi) = (0.0, h_hi);
        let (mut f_hi, mut z_hi, mut lambda_hi) = (hi.force, hi.z, hi.lambda());
        let tol = self.spec.fc_tolerance;
        let mut bisections = 0;
        let asym_ref = self.state.asym_ref;
        // regula falsi on lambda_min (Illinois: an end kept twice has its
        // value halved) while both ends have a signed eigenvalue; bisection
        // where lambda jumps or the asymmetry decided
        let mut lam_lo = lo.lambda();
        let mut lam_hi = lambda_hi;
        let mut kept: i8 = 0; // +1 lo kept last time, -1 hi kept
        let mut x_hi: Option<(f64, Vec<f64>)> = hi.saddle().then(|| (h_hi, hi.x.clone()));
        while h_hi - h_lo > 0.25 * tol * self.bracket_scale(&lo).max(1e-12) && bisections < 60 {
            let w = h_hi - h_lo;
            let h = if lam_lo > 0.0 && lam_hi < 0.0 {
                (h_lo + w * lam_lo / (lam_lo - lam_hi)).clamp(h_lo + 0.02 * w, h_hi - 0.02 * w)
            } else {
                h_lo + 0.5 * w
            };
            // start on the chord from the stable point to the nearest known
            // point of the same (symmetric) branch above: Newton then needs a
            // few iterations instead of re-deforming from the lower point
            let start: Vec<f64> = match &x_hi {
                Some((hh, xh)) if *hh > h_lo => {
                    let r = (h - h_lo) / (hh - h_lo);
                    lo.x.iter().zip(xh).map(|(a, b)| a + r * (b - a)).collect()
                }
                _ => lo.x.clone(),
            };
            let t = self.target(h);
            let c = self.evaluate(&start, t, "symmetric");
            bisections += 1;
            let stable = c.converged() && !self.unstable(&c, asym_ref);
            self.out.log(&format!(
                "  bisection {bisections}: F = {:.6} z = {:.6} lambda_min = {:.4e} asymmetry = {:.3e}: {}",
                c.force,
                c.z,
                c.lambda(),
                c.spectrum.asymmetry(),
                if stable { "stable" } else { "unstable" }
            ));
            if stable {
                h_lo = h;
                lam_lo = c.lambda();
                lo = c;
                if kept == -1 {
                    lam_hi *= 0.5;
                }
                kept = -1;
            } else {
                h_hi = h;
                (f_hi, z_hi, lambda_hi) = (c.force, c.z, c.lambda());
                if c.saddle() {
                    x_hi = Some((h, c.x.clone()));
                }
                lam_hi = if c.saddle() { c.lambda() } else { f64::NAN };
                if kept == 1 {
                    lam_lo *= 0.5;
                }
                kept = 1;
            }
        }
        let mode = lo.stability.as_ref().map(|s| s.mode.clone()).unwrap_or_default();
        let wavenumber = if mode.is_empty() { 0 } else { self.rings.spectrum(&mode).wavenumber() };
        let (force, z) = match self.spec.control {
            Control::Force => (0.5 * (lo.force + f_hi), lo.z),
            _ => (lo.force, 0.5 * (lo.z + z_hi)),
        };
        let crit = Critical {
            force,
            z,
            force_lo: lo.force,
            force_hi: f_hi,
            z_lo: lo.z,
            z_hi,
            lambda_lo: lo.lambda(),
            lambda_hi,
            wavenumber,
            bisections,
            branch: "none".into(),
        };
        (crit, lo, mode)
    }

    /// Leaves a saddle along its lowest mode (both signs; the lower energy
    /// wins), with a seeded random push as the fallback.
    fn switch_branch(&mut self, c: Candidate, target: Target) -> Candidate {
        if !c.saddle() {
            return c;
        }
        let mode = c.stability.as_ref().map(|s| s.mode.clone()).unwrap_or_default();
        let eps = self.spec.perturbation;
        let mut best: Option<Candidate> = None;
        if !mode.is_empty() {
            let scale = eps / max_step(&mode).max(1e-300);
            let s_max = 2.0 / max_step(&mode).max(1e-300);
            // descend along both signs (cheap: energies only), then minimize
            // from the lower first; the other only if that one fails
            let mut starts: Vec<(Vec<f64>, f64, &str)> = [(1.0, "+mode"), (-1.0, "-mode")]
                .into_iter()
                .map(|(sign, name)| {
                    let v: Vec<f64> = mode.iter().map(|m| sign * m).collect();
                    let (x, e) = descend_along(&mut self.model, &target, &c.x, &v, scale, s_max);
                    (x, e, name)
                })
                .collect();
            starts.sort_by(|a, b| a.1.total_cmp(&b.1));
            for (start, e_line, name) in starts {
                let t = self.evaluate(&start, target, name);
                self.out.log(&format!(
                    "  branch {name}: descent to {e_line:.10e}, then {} energy {:.10e} lambda_min {:.4e} asymmetry {:.3e}",
                    t.report.status.key(),
                    t.energy(),
                    t.lambda(),
                    t.spectrum.asymmetry()
                ));
                if t.converged() && !t.saddle() {
                    best = Some(t);
                    break;
                }
            }
        }
        if best.is_none() {
            let p = problem(&self.model, &self.settings, &target);
            let mut rng = SplitMix64::new(self.spec.seed ^ (self.state.rows.len() as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15));
            let mut push: Vec<f64> = c.x.iter().map(|_| eps * rng.uniform_pm1()).collect();
            p.project(&mut push);
            let start: Vec<f64> = c.x.iter().zip(&push).map(|(x, d)| x + d).collect();
            let t = self.evaluate(&start, target, "random");
            self.out.log(&format!("  branch random: {} lambda_min {:.4e}", t.report.status.key(), t.lambda()));
            if t.converged() && !t.saddle() {
                best = Some(t);
            }
        }
        match best {
            Some(b) => b,
            None => {
                self.out.log("  warning: no perturbation left the saddle; accepting it (status saddle)");
                c
            }
        }
    }

    fn row(&self, c: &Candidate) -> Row {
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
                Some(s) if s.is_saddle(1e-8) => "saddle",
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

    fn accept(&mut self, c: Candidate, extra: Vec<Event>) -> crate::error::Result<()> {
        let row = self.row(&c);
        let branch_changed = c.branch != self.state.branch;
        self.state.branch = c.branch.clone();
        if !self.state.detector.dcone_seen && !c.saddle() {
            self.state.asym_ref = row.asymmetry;
        }
        self.state.rows.push(row);
        let mut events = extra;
        let done = self.done_reason();
        events.extend(self.state.detector.observe(&self.state.rows, &self.thresholds, done.is_some()));
        let step = self.state.rows.len() - 1;
        let old = std::mem::replace(&mut self.state.x, c.x);
        self.state.tangent = c.tangent;
        // a new branch has no secant yet
        self.state.x_prev = if branch_changed { None } else { Some(old) };
        if self.spec.control == Control::Arclength && self.state.f_scale.is_none() && step == 1 {
            let (a, b) = (&self.state.rows[1], &self.state.rows[0]);
            self.state.f_scale = Some(((a.force - b.force) / (a.z - b.z)).abs().max(1e-12));
        }
        let snapshot = !events.is_empty() || step == 0 || (self.spec.snapshot_every > 0 && step % self.spec.snapshot_every == 0);
        for e in &events {
            self.out.log(&format!("event {} at step {step}: F = {:.6} z = {:.6}", e.kind, e.force, e.z));
        }
        self.state.events.extend(events);
        if let Some(why) = done {
            self.state.finished = Some(why);
        }
        if snapshot {
            self.out.snapshot(&self.model, &self.state.x, self.state.rows.last().expect("row"), &format!("step_{step:06}"))?;
        }
        self.out.checkpoint(&self.state)?;
        self.out.progress(&self.spec, self.state.rows.last().expect("row"));
        Ok(())
    }

    fn done_reason(&self) -> Option<String> {
        let last = self.state.rows.last()?;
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

    /// The step, shortened so that the run ends exactly at max_force / max_z.
    fn clamp(&self, h: f64) -> f64 {
        let last = self.state.rows.last().expect("row");
        match self.spec.control {
            Control::Force => self.spec.max_force.map_or(h, |f| h.min(f - last.force)),
            Control::Displacement => self.spec.max_z.map_or(h, |z| h.min(z - last.z)),
            Control::Arclength => h,
        }
        .max(self.spec.min_step().min(h))
    }

    /// Runs (or continues) until an end of the schedule or a failure.
    pub fn run(&mut self) -> crate::error::Result<()> {
        if self.state.rows.is_empty() {
            let t = match self.spec.control {
                Control::Displacement => Target::Displacement(self.spec.start),
                _ => Target::Force(self.spec.start),
            };
            let x0 = self.state.x.clone();
            let c = self.evaluate(&x0, t, "symmetric");
            if !c.converged() {
                self.state.finished = Some(format!("the first point did not converge: {} ({})", c.report.status.key(), c.report.message));
                self.state.failed = true;
                self.out.checkpoint(&self.state)?;
                return Ok(());
            }
            let c = self.switch_branch(c, t);
            self.accept(c, Vec::new())?;
        }
        let (min_step, max_step) = (self.spec.min_step(), self.spec.max_step());
        let max_dz = self.spec.max_dz(self.d);
        while self.state.finished.is_none() {
            let h = self.clamp(self.state.h);
            let target = self.target(h);
            let start = self.predictor(h);
            let c = self.evaluate(&start, target, &self.state.branch.clone());
            let last = self.state.rows.last().expect("row").clone();
            if !c.converged() {
                self.out.log(&format!("step {h:.4e} not converged ({}: {}); retrying with {:.4e}", c.report.status.key(), c.report.message, h / 2.0));
                if h / 2.0 < min_step {
                    self.state.finished = Some(format!(
                        "a step failed at the smallest step size {min_step:e} from F = {} z = {}: {} ({}); try another [minimize] method or a smaller run.min_step",
                        last.force, last.z, c.report.status.key(), c.report.message
                    ));
                    self.state.failed = true;
                    self.out.checkpoint(&self.state)?;
                    break;
                }
                self.state.h = h / 2.0;
                continue;
            }
            let dz = c.z - last.z;
            if self.spec.control == Control::Force && dz.abs() > max_dz && h > min_step {
                self.state.h = (h / 2.0).max(min_step);
                continue;
            }
            let was_stable = last.status != "saddle";
            let mut extra = Vec::new();
            let c = if self.unstable(&c, self.state.asym_ref) && was_stable && !self.state.detector.dcone_seen && self.spec.stability {
                self.out.log(&format!("instability between F = {} and F = {}: locating it", last.force, c.force));
                let (mut crit, lo, mode) = self.bisect(h, &c);
                let spontaneous = !c.saddle();
                let chosen = if spontaneous {
                    Candidate { branch: "spontaneous".into(), ..c }
                } else {
                    self.switch_branch(c, target)
                };
                crit.branch = if chosen.saddle() { "none".into() } else { chosen.branch.clone() };
                if !mode.is_empty() {
                    self.out.mode(&self.model, &lo.x, &mode, &crit)?;
                }
                let ev = Event::new("dcone", crit.force, crit.z, self.state.rows.len())
                    .with("force_lo", crit.force_lo)
                    .with("force_hi", crit.force_hi)
                    .with("z_lo", crit.z_lo)
                    .with("z_hi", crit.z_hi)
                    .with("lambda_lo", crit.lambda_lo)
                    .with("lambda_hi", crit.lambda_hi)
                    .with("wavenumber", crit.wavenumber)
                    .with("bisections", crit.bisections)
                    .with("branch", crit.branch.clone())
                    .with("asymmetry_before", self.state.asym_ref)
                    .with("asymmetry_after", chosen.spectrum.asymmetry())
                    .with("mode_snapshot", "critical_mode.snapshot.json");
                extra.push(ev);
                self.state.detector.dcone_seen = true;
                self.state.critical = Some(crit);
                chosen
            } else if c.saddle() {
                self.out.log(&format!("saddle at F = {} z = {} (lambda_min {:.4e}): switching branch", c.force, c.z, c.lambda()));
                self.switch_branch(c, target)
            } else {
                c
            };
            let iterations = c.report.iterations;
            let dz = (c.z - last.z).abs();
            // far from the predicted shape: a snap to another branch, or a
            // strongly curved one; shorter steps would not pay (measured at
            // R = 100, z = 7 to 21 sigma: halving after such steps took the
            // run to z = 12.4 in 1313 s, keeping them to z = 21.0 in 1465 s,
            // because every step also pays the second-order check)
            let jumped = c.moved > 0.5 * self.d;
            if jumped {
                self.out.log(&format!("  jump: the equilibrium is {:.3} from the predicted shape ({iterations} iterations)", c.moved));
            }
            // adapt: grow where the response is smooth and cheap, shrink where
            // it struggles (set before the checkpoint, which must hold it)
            let smooth = self.spec.control != Control::Force || dz < 0.5 * max_dz;
            self.state.h = if iterations <= 8 && smooth {
                (1.5 * h).min(max_step)
            } else if iterations > 25 && !jumped {
                (0.5 * h).max(min_step)
            } else {
                h
            };
            self.accept(c, extra)?;
        }
        Ok(())
    }
}
