//! The paper's analysis of a curve: power-law fits and local exponents
//! ([`fit`]), the linear plate on a ring ([`plate`]) and the moderate-packing
//! model of its Eqs. (e1)-(e7) ([`packing`]). Pure functions, no I/O: the
//! figures of `dcone figures` are drawn from them.
pub mod fit;
pub mod packing;
pub mod plate;
