//! Continuation: the force-displacement curve as a sequence of equilibria.
//! [`runner`] owns the loop; [`solve`] computes one equilibrium per control
//! (force, displacement, or the [`arclength`] corrector); [`azimuthal`]
//! measures how far a shape is from axisymmetric; [`events`] finds events in
//! the accepted rows ([`curve`]); [`output`] writes files and progress;
//! [`plots`] draws the curve.
pub mod arclength;
pub mod azimuthal;
pub mod curve;
pub mod events;
pub mod output;
pub mod plots;
pub mod runner;
pub mod solve;

pub use runner::{Critical, RunState, Runner};
