//! Nonlinear conjugate gradients, Polak-Ribiere+ with restarts. The first
//! trial step is the Newton step along the search direction,
//! `alpha = -g.d / d.H.d` from one exact Hessian-vector product, then
//! safeguarded by the Wolfe line search.
use super::driver::{Minimizer, State, Step, Termination};
use super::line_search::{wolfe, LsParams};
use super::preconditioner::LaggedCholesky;
use super::problem::{dot, Problem};

pub struct Cg {
    d: Vec<f64>,
    g_prev: Vec<f64>,
    /// preconditioned gradient at the previous iterate
    z_prev: Vec<f64>,
    alpha_prev: f64,
    pub restart_every: usize,
    pub ls: LsParams,
    /// `cg-chol`: preconditioned by a lagged sparse Cholesky of the Hessian.
    pub preconditioner: Option<LaggedCholesky>,
}

impl Default for Cg {
    fn default() -> Self {
        Cg {
            d: Vec::new(),
            g_prev: Vec::new(),
            z_prev: Vec::new(),
            alpha_prev: 1e-6,
            restart_every: 1000,
            ls: LsParams { c2: 0.1, ..Default::default() },
            preconditioner: None,
        }
    }
}

impl Cg {
    /// CG preconditioned by the Cholesky factor of a Hessian refreshed every `every` iterations.
    pub fn preconditioned(every: usize) -> Self {
        Cg { preconditioner: Some(LaggedCholesky::new(every)), restart_every: every, ..Default::default() }
    }
}

impl Minimizer for Cg {
    fn name(&self) -> &'static str {
        if self.preconditioner.is_some() { "cg-chol" } else { "cg" }
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        let restart = self.d.is_empty() || s.iteration % self.restart_every == 0;
        // z = M^-1 g (M = I without a preconditioner)
        let z = match self.preconditioner.as_mut() {
            Some(m) => match m.apply(p, &s.x, &s.g) {
                Some(z) => z,
                None => return Step::Fail(Termination::Stalled, "the preconditioner could not be factorized; try --method cg".into()),
            },
            None => s.g.clone(),
        };
        if restart {
            self.d = z.iter().map(|v| -v).collect();
        } else {
            // PR+: beta = max(0, z.(g - g_prev) / z_prev.g_prev)
            let num: f64 = z.iter().zip(s.g.iter().zip(&self.g_prev)).map(|(zi, (a, b))| zi * (a - b)).sum();
            let beta = (num / dot(&self.z_prev, &self.g_prev)).max(0.0);
            for (d, zi) in self.d.iter_mut().zip(&z) {
                *d = -zi + beta * *d;
            }
            if dot(&self.d, &s.g) >= 0.0 {
                self.d = z.iter().map(|v| -v).collect();
            }
        }
        self.z_prev = z;
        let mut hd = vec![0.0; s.x.len()];
        p.hvp(&s.x, &self.d, &mut hd);
        let curv = dot(&self.d, &hd);
        let gd = dot(&s.g, &self.d);
        let alpha0 = if curv > 0.0 { -gd / curv } else { 2.0 * self.alpha_prev };
        match wolfe(p, &s.x, s.e, &s.g, &self.d, alpha0, &self.ls) {
            Ok(pt) => {
                self.alpha_prev = pt.alpha;
                self.g_prev = std::mem::replace(&mut s.g, pt.g);
                s.x = pt.x;
                s.e = pt.e;
                Step::Continue
            }
            Err(why) if !restart => {
                // one retry along (preconditioned) steepest descent before giving up
                self.d.clear();
                if let Some(m) = self.preconditioner.as_mut() {
                    m.invalidate();
                }
                let _ = why;
                Step::Continue
            }
            Err(why) => Step::Fail(Termination::LineSearchFailed, format!("cg line search failed along -g: {why}; try --method newton")),
        }
    }
}
