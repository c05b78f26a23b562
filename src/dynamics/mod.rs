//! Time integration: the velocity-Verlet pieces shared by FIRE and by
//! molecular dynamics.
pub mod verlet;
