//! What a run remembers between steps (`checkpoint.json`): the current
//! point of the continuation, the branch it follows, the rows and events so
//! far, and the located instabilities.
use super::curve::Row;
use super::events::{Detector, Event};
use crate::scene::Scene;
use serde::{Deserialize, Serialize};

pub const FORMAT: &str = "dcone-run-2";

/// A point of the curve: the tip force and displacement.
#[derive(Clone, Copy, Debug, Serialize, Deserialize, PartialEq)]
pub struct Point {
    #[serde(with = "crate::io::nan_as_null")]
    pub force: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub z: f64,
}

/// Everything needed to continue a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct RunState {
    pub format: String,
    pub scene: Scene,
    /// The current equilibrium (where the next step starts) and its point.
    pub x: Vec<f64>,
    pub here: Point,
    /// The equilibrium before it on the same branch (the secant predictor
    /// of arclength control), and its point.
    pub x_prev: Option<Vec<f64>>,
    pub before: Option<Point>,
    /// The branch's tangent at `x` (dx per unit of the control), when it
    /// could be computed there ([`super::solve::tangent`]).
    #[serde(default)]
    pub tangent: Option<Vec<f64>>,
    /// dF/dz along the branch at `x` (NaN when unknown).
    #[serde(with = "crate::io::nan_as_null")]
    pub slope: f64,
    /// Where the current branch was born at a pitchfork (the symmetry
    /// breaking, supercritical): its name and the symmetric state the run
    /// left at the same control, kept while `x` is the branch's first state,
    /// whose first step [`super::pitchfork`] predicts.
    #[serde(default)]
    pub origin: Option<(String, Vec<f64>)>,
    /// The lowest eigenvector at `x` (the critical mode where a branch ends there).
    pub mode: Option<Vec<f64>>,
    /// The row of `x` in `rows`.
    pub here_row: usize,
    /// Where the row's `lambda_min` is not what a bracket starting at `x`
    /// gives its regula falsi ([`super::trial::Candidate::falsi_lambda`]:
    /// a kept mirror's antisymmetric lowest mode), that value.
    #[serde(default)]
    pub here_falsi: Option<f64>,
    /// The same for the state before `x` on its branch (`before`).
    #[serde(default)]
    pub before_falsi: Option<f64>,
    /// The next step's size (always positive; see `direction`).
    pub h: f64,
    /// +1 while the control increases, -1 while a branch is traced back.
    pub direction: f64,
    /// Arclength control: the unit of F that makes it comparable to z.
    pub f_scale: Option<f64>,
    /// The branch being followed (the `branch` column).
    pub branch: String,
    /// Branches entered so far (names the next one).
    pub branches: usize,
    /// The largest force of the current branch where dF/dz changed sign
    /// (a located `limit_point`), for the d-cone of displacement control.
    pub branch_limit: Option<Critical>,
    pub rows: Vec<Row>,
    pub events: Vec<Event>,
    pub detector: Detector,
    /// Why the run ended (None while it runs).
    pub finished: Option<String>,
    /// True when it ended because a step failed at the smallest step size.
    pub failed: bool,
    /// The first loss of stability of the axisymmetric branch.
    pub symmetry_breaking: Option<Critical>,
    /// The paper's d-cone: where the stretched branch ends.
    pub dcone: Option<Critical>,
    /// While the d-cone branch is traced back: where the forward run resumes.
    pub trace_back: Option<Resume>,
    /// Wall-clock seconds of every invocation so far (resumes included).
    #[serde(default)]
    pub seconds: f64,
    /// Where each row's time went (`profile.csv`), row by row.
    #[serde(default)]
    pub profile: Vec<crate::profile::Breakdown>,
    /// The vertex order of the sparse Cholesky the run holds for its next
    /// step (the second-order check's at `x`), so that a resumed run
    /// rebuilds the identical factor; None when it holds none.
    #[serde(default)]
    pub ordering: Option<Vec<u32>>,
    /// A located end not yet left: written with the bracket's last state
    /// (the current point) before the branch switch or the snap, so that a
    /// run killed while it leaves the end closes the bracket again with one
    /// trial instead of all of them. Cleared by the next checkpoint.
    #[serde(default)]
    pub pending_end: Option<PendingEnd>,
}

/// The bracket of a located end, as seen from its last state on the branch.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PendingEnd {
    /// Its trials, h measured from the current point (`Search::rebased`).
    pub search: super::instability::Search,
    /// The step size the run goes on with once the end is left.
    pub h: f64,
    /// The verdict of the trial at the far end (`Verdict::key`).
    pub verdict: String,
}

impl RunState {
    /// A run before its first point: the sheet at `x`, the first step
    /// `step`, on the `symmetric` branch (the first point, at the scene's
    /// `run.start`, is minimized from `x`).
    pub fn start(scene: Scene, x: Vec<f64>, step: f64, f_scale: Option<f64>) -> Self {
        RunState {
            format: FORMAT.into(),
            scene,
            x,
            here: Point { force: 0.0, z: 0.0 },
            x_prev: None,
            origin: None,
            before: None,
            tangent: None,
            slope: f64::NAN,
            mode: None,
            here_row: 0,
            here_falsi: None,
            before_falsi: None,
            h: step,
            direction: 1.0,
            f_scale,
            branch: "symmetric".into(),
            branches: 1,
            branch_limit: None,
            rows: Vec::new(),
            events: Vec::new(),
            detector: Default::default(),
            finished: None,
            failed: false,
            symmetry_breaking: None,
            dcone: None,
            trace_back: None,
            seconds: 0.0,
            profile: Vec::new(),
            ordering: None,
            pending_end: None,
        }
    }
}

/// The forward continuation from the d-cone's snapped state, put aside
/// while the d-cone branch is traced back to its end.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Resume {
    pub x: Vec<f64>,
    pub here: Point,
    pub tangent: Option<Vec<f64>>,
    #[serde(with = "crate::io::nan_as_null")]
    pub slope: f64,
    pub mode: Option<Vec<f64>>,
    pub h: f64,
    pub branch: String,
    /// Row of the snapped state (the first of the d-cone branch).
    pub row: usize,
    /// The branch that ended at the d-cone (for the Maxwell point).
    pub stretched_branch: String,
}

/// A located loss of stability (or limit point): the bracket and what it is.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Critical {
    /// `symmetry_breaking`, `dcone`, `limit_point`, `bifurcation`, `dcone_end`.
    pub kind: String,
    #[serde(with = "crate::io::nan_as_null")]
    pub force: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub z: f64,
    /// Last stable and first unstable points of the bracket.
    #[serde(with = "crate::io::nan_as_null")]
    pub force_lo: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub force_hi: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub z_lo: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub z_hi: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_lo: f64,
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_hi: f64,
    /// `symmetry_breaking`, `fold` (a limit point: the critical mode along
    /// the branch's tangent) or `subcritical_bifurcation` (a crossing whose
    /// mode is orthogonal to it).
    pub mechanism: String,
    /// |cos| of the angle between the critical mode and the branch's tangent.
    #[serde(with = "crate::io::nan_as_null")]
    pub overlap: f64,
    /// Dominant azimuthal wavenumber of the critical mode's z component.
    pub wavenumber: usize,
    /// Trials that located it (bisection or regula falsi; the name is kept
    /// for the scripts that read it).
    pub bisections: usize,
    /// How the branch was left: `+mode`, `-mode`, `random`, `snap`, or `none`.
    pub branch: String,
}
