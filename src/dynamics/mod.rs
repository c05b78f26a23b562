//! Time integration: the velocity-Verlet pieces shared by FIRE and by
//! molecular dynamics, the Langevin integrator, and the pulling protocol of
//! `dcone md` (the tip at constant speed through the hole).
pub mod langevin;
pub mod pull;
pub mod verlet;
