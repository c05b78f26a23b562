//! Limited-memory BFGS (Nocedal 1980, two-loop recursion) with the Wolfe line
//! search; the first step is the Newton step along -g from one exact
//! Hessian-vector product, later ones start at alpha = 1.
use super::driver::{Minimizer, State, Step, Termination};
use super::line_search::{wolfe, LsParams};
use super::preconditioner::LaggedCholesky;
use super::problem::{dot, Problem};
use std::collections::VecDeque;

pub struct Lbfgs {
    pub memory: usize,
    pairs: VecDeque<(Vec<f64>, Vec<f64>, f64)>,
    pub ls: LsParams,
    /// `lbfgs-chol`: the initial inverse Hessian of the two-loop recursion is
    /// a lagged sparse Cholesky factor instead of a scaled identity.
    pub preconditioner: Option<LaggedCholesky>,
}

impl Default for Lbfgs {
    fn default() -> Self {
        Lbfgs { memory: 10, pairs: VecDeque::new(), ls: LsParams::default(), preconditioner: None }
    }
}

impl Lbfgs {
    /// L-BFGS with `H0 = (H(x_k) + mu I)^-1`, refreshed every `every` iterations.
    pub fn preconditioned(every: usize) -> Self {
        Lbfgs { preconditioner: Some(LaggedCholesky::new(every)), ..Default::default() }
    }
}

impl Lbfgs {
    fn direction(&mut self, p: &Problem, x: &[f64], g: &[f64]) -> Vec<f64> {
        let mut q = g.to_vec();
        let mut alphas = Vec::with_capacity(self.pairs.len());
        for (s, y, rho) in self.pairs.iter().rev() {
            let a = rho * dot(s, &q);
            for (qi, yi) in q.iter_mut().zip(y) {
                *qi -= a * yi;
            }
            alphas.push(a);
        }
        match self.preconditioner.as_mut() {
            Some(m) => {
                if let Some(z) = m.apply(p, x, &q) {
                    q = z;
                }
            }
            None => {
                if let Some((s, y, _)) = self.pairs.back() {
                    let gamma = dot(s, y) / dot(y, y);
                    q.iter_mut().for_each(|v| *v *= gamma);
                }
            }
        }
        for ((s, y, rho), a) in self.pairs.iter().zip(alphas.iter().rev()) {
            let b = rho * dot(y, &q);
            for (qi, si) in q.iter_mut().zip(s) {
                *qi += (a - b) * si;
            }
        }
        q.iter_mut().for_each(|v| *v = -*v);
        q
    }
}

impl Minimizer for Lbfgs {
    fn name(&self) -> &'static str {
        if self.preconditioner.is_some() { "lbfgs-chol" } else { "lbfgs" }
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        let mut d = self.direction(p, &s.x, &s.g);
        if dot(&d, &s.g) >= 0.0 {
            self.pairs.clear();
            d = s.g.iter().map(|v| -v).collect();
        }
        let alpha0 = if self.pairs.is_empty() && self.preconditioner.is_none() {
            let mut hd = vec![0.0; d.len()];
            p.hvp(&s.x, &d, &mut hd);
            let c = dot(&d, &hd);
            if c > 0.0 { -dot(&s.g, &d) / c } else { 1e-6 }
        } else {
            1.0
        };
        match wolfe(p, &s.x, s.e, &s.g, &d, alpha0, &self.ls) {
            Ok(pt) => {
                let sv: Vec<f64> = pt.x.iter().zip(&s.x).map(|(a, b)| a - b).collect();
                let yv: Vec<f64> = pt.g.iter().zip(&s.g).map(|(a, b)| a - b).collect();
                let sy = dot(&sv, &yv);
                if sy > 1e-12 * dot(&sv, &sv).sqrt() * dot(&yv, &yv).sqrt() {
                    if self.pairs.len() == self.memory {
                        self.pairs.pop_front();
                    }
                    self.pairs.push_back((sv, yv, 1.0 / sy));
                }
                s.x = pt.x;
                s.e = pt.e;
                s.g = pt.g;
                Step::Continue
            }
            Err(_) if !self.pairs.is_empty() || self.preconditioner.as_ref().is_some_and(|m| m.is_stale()) => {
                // retry from (preconditioned) steepest descent, with a fresh factor
                self.pairs.clear();
                if let Some(m) = self.preconditioner.as_mut() {
                    m.invalidate();
                }
                Step::Continue
            }
            Err(why) => Step::Fail(Termination::LineSearchFailed, format!("{} line search failed along the steepest-descent direction: {why}; try --method newton", self.name())),
        }
    }
}
