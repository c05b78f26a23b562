//! The sparse Cholesky factor of a recent Hessian, `M = H(x_k) + mu I`, used as
//! a preconditioner by first-order methods (`cg-chol`, `lbfgs-chol`) and
//! refreshed every `refresh_every` iterations (positive definite by the
//! shift of [`super::newton::factor_shifted`]).
use super::newton::{diagonal_scale, factor_shifted};
use super::problem::Problem;
use crate::sparse_cholesky::Cholesky;

pub struct LaggedCholesky {
    pub refresh_every: usize,
    cholesky: Cholesky,
    mu: f64,
    age: usize,
    ready: bool,
}

impl LaggedCholesky {
    pub fn new(refresh_every: usize) -> Self {
        LaggedCholesky { refresh_every, cholesky: Cholesky::default(), mu: 0.0, age: 0, ready: false }
    }

    /// True unless the factor was computed at the last application.
    pub fn is_stale(&self) -> bool {
        !self.ready || self.age > 1
    }

    /// Forces a refresh at the next application.
    pub fn invalidate(&mut self) {
        self.ready = false;
    }

    /// `M^-1 g` (held coordinates zeroed); refactors at `x` when due. `None`
    /// when no shift makes the Hessian factorizable.
    pub fn apply(&mut self, p: &Problem, x: &[f64], g: &[f64]) -> Option<Vec<f64>> {
        if !self.ready || self.age >= self.refresh_every {
            let mut h = p.hessian(x);
            let mu_min = 1e-9 * diagonal_scale(&h);
            // a small positive shift keeps M definite along the near-zero rotation mode
            self.mu = factor_shifted(p, &mut self.cholesky, &mut h, (self.mu / 16.0).max(mu_min), mu_min, x)?;
            self.ready = true;
            self.age = 0;
        }
        self.age += 1;
        let mut z = g.to_vec();
        self.cholesky.solve(&mut z);
        p.restrict(&mut z);
        Some(z)
    }
}
