//! Keeping the sheet from passing through itself or the ring: the
//! conservative-advancement bound on every trial step ([`advance`]) and the
//! exact check of every accepted equilibrium for intersecting triangles
//! ([`intersect`]).
pub mod advance;
pub mod intersect;

pub use advance::FRACTION;
pub use intersect::{first_intersection, Intersection};
