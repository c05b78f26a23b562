//! Continuation: the force-displacement curve as a sequence of equilibria.
//! [`runner`] owns the loop and [`state`] what it remembers; [`trial`]
//! judges whether a step followed its branch; [`instability`] locates,
//! classifies and leaves the ends of branches; [`hysteresis`] finds the
//! Maxwell point of coexisting branches; [`solve`] computes one equilibrium
//! per control (force, displacement, or the [`arclength`] corrector);
//! [`azimuthal`] measures how far a shape is from axisymmetric; [`contacts`]
//! where pairs cross the WCA cutoff between two states (lambda_min jumps there); [`events`]
//! finds events in the accepted rows ([`curve`]); [`output`] writes files
//! and progress; [`plots`] draws the curve; [`pitchfork`] predicts the
//! first step of a branch born at a pitchfork and [`parabola`] the steps
//! past the d-cone where the scene asks; [`journal`] keeps the
//! evaluations since the last checkpoint for a resumed run to replay.
pub mod arclength;
pub mod azimuthal;
pub mod contacts;
pub mod curve;
pub mod events;
pub mod hysteresis;
pub mod instability;
pub mod journal;
pub mod output;
pub mod parabola;
pub mod pitchfork;
pub mod plots;
pub mod runner;
pub mod solve;
pub mod state;
pub mod trial;

pub use runner::Runner;
pub use state::{Critical, RunState};

/// Runs (or, with `resume`, continues) the continuation of `scene` on
/// `model`, writing into `dir`; log lines go to stderr when `verbose`.
pub fn run(scene: crate::scene::Scene, model: crate::model::Model, dir: &std::path::Path, resume: Option<RunState>, progress_bar: bool, verbose: bool) -> crate::error::Result<RunState> {
    let settings = solve::Settings::from_scene(&scene, &model);
    if scene.run.keep_mirror && settings.mirror.is_none() {
        return Err(crate::error::Error::invalid(
            "run.keep_mirror",
            true,
            "false for this sheet: its lattice has no mirror symmetry about the x axis (a row along x through the tip, every vertex's image a vertex)",
        ));
    }
    let mut out = output::Output::new(dir, progress_bar, verbose)?;
    if let Some(s) = &resume {
        out.log(&format!(
            "=== resumed after {} rows at F = {} z = {} ({}; {:.1} s so far) ===",
            s.rows.len(),
            s.here.force,
            s.here.z,
            if s.trace_back.is_some() { "tracing the d-cone branch back" } else { "forward" },
            s.seconds
        ));
    }
    let mut runner = Runner::new(scene, model, settings, resume, &mut out);
    runner.run()?;
    // the time of the whole invocation into the final checkpoint
    runner.checkpoint()?;
    let state = runner.state.clone();
    out.finish();
    Ok(state)
}
