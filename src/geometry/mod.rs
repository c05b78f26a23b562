//! Per-element kernels: pure functions of a few vertex positions.
//!
//! Nothing here knows about meshes or loops; the energy terms in
//! [`crate::energy`] lift these kernels over bonds, hinges and pairs.
pub mod dual;
pub mod hinge;
pub mod radial;
pub mod vec3;

pub use dual::{Dual, Real};
pub use vec3::V3;
