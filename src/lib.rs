//! # dcone
//!
//! A quasi-static energy-minimization solver for a self-avoiding elastic
//! membrane (Seung-Nelson springs and dihedral bending, WCA self-avoidance)
//! pulled by its centre through a circular hole (Mellado, Cheng, Concha,
//! Phys. Rev. E 83, 036607 (2011)).
//!
//! The data path reads left to right: [`scene`] -> [`mesh`] -> [`model`]
//! (the [`energy`] terms over [`geometry`] kernels and the [`neighbor`]
//! lists) -> commands and writers ([`io`]).
pub mod analysis;
pub mod commands;
pub mod contact;
pub mod continuation;
pub mod csr;
pub mod energy;
pub mod error;
pub mod geometry;
pub mod io;
pub mod mesh;
pub mod model;
pub mod neighbor;
pub mod rng;
pub mod minimize;
pub mod mixed_solve;
pub mod ordering;
pub mod plot;
pub mod profile;
pub mod scene;
pub mod sparse_cholesky;
pub mod stability;
pub mod dynamics;
pub mod testing;

pub use error::{Error, Result};
pub use model::Model;
pub use scene::Scene;
