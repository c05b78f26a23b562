//! FIRE 2.0 (Guenole et al., Comput. Mater. Sci. 175, 109584 (2020)), the
//! variant of LAMMPS' `min_style fire`, on the velocity-Verlet step of
//! [`crate::dynamics::verlet`], unit masses. Parameters are LAMMPS'
//! defaults relative to the time step (the paper's MD step, 5e-4 tau), except
//! the largest step: velocity Verlet is stable only below `2 / omega_max`,
//! and the stiffest lattice mode has `omega_max^2 ~ 9 k / m`, so
//! `dt < 2 / sqrt(9 * 5.7e5) = 8.8e-4 tau`; LAMMPS' default `tmax = 10`
//! (10 dt) lies beyond it, and FIRE then blows up (measured: non-finite after
//! ~150 steps), which is why LAMMPS' FIRE fails on this model.
use super::driver::{Minimizer, State, Step};
use super::problem::{dot, Problem};
use crate::dynamics::verlet::{drift, half_kick};

pub struct Fire {
    pub dt0: f64,
    pub dtmax: f64,
    pub dtmin: f64,
    pub n_delay: usize,
    pub finc: f64,
    pub fdec: f64,
    pub alpha0: f64,
    pub falpha: f64,
    pub halfstepback: bool,
    v: Vec<f64>,
    dt: f64,
    alpha: f64,
    n_positive: usize,
}

impl Default for Fire {
    fn default() -> Self {
        let dt0 = 5e-4;
        Fire {
            dt0,
            dtmax: 1.6 * dt0,
            dtmin: 0.02 * dt0,
            n_delay: 20,
            finc: 1.1,
            fdec: 0.5,
            alpha0: 0.25,
            falpha: 0.99,
            halfstepback: true,
            v: Vec::new(),
            dt: dt0,
            alpha: 0.25,
            n_positive: 0,
        }
    }
}

impl Minimizer for Fire {
    fn name(&self) -> &'static str {
        "fire"
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        if self.v.is_empty() {
            self.v = vec![0.0; s.x.len()];
            self.dt = self.dt0;
            self.alpha = self.alpha0;
        }
        let f: Vec<f64> = s.g.iter().map(|g| -g).collect();
        let power = dot(&f, &self.v);
        if power > 0.0 {
            self.n_positive += 1;
            if self.n_positive > self.n_delay {
                self.dt = (self.dt * self.finc).min(self.dtmax);
                self.alpha *= self.falpha;
            }
        } else {
            self.n_positive = 0;
            if s.iteration > 0 {
                self.dt = (self.dt * self.fdec).max(self.dtmin);
            }
            self.alpha = self.alpha0;
            if self.halfstepback {
                drift(&mut s.x, &self.v, -0.5 * self.dt);
            }
            self.v.iter_mut().for_each(|v| *v = 0.0);
        }
        half_kick(&mut self.v, &f, self.dt);
        // FIRE mixing: v = (1 - a) v + a |v| F / |F|
        let (vn, fnorm) = (dot(&self.v, &self.v).sqrt(), dot(&f, &f).sqrt());
        if fnorm > 0.0 {
            let c = self.alpha * vn / fnorm;
            for (v, fi) in self.v.iter_mut().zip(&f) {
                *v = (1.0 - self.alpha) * *v + c * fi;
            }
        }
        p.restrict(&mut self.v);
        // conservative advancement: a step that would close a contact pair
        // by more than a fraction of its gap is cut, and the velocity with it
        let dx: Vec<f64> = self.v.iter().map(|v| self.dt * v).collect();
        let safe = p.advance(&s.x, &dx);
        if safe < 1.0 {
            self.v.iter_mut().for_each(|v| *v *= safe);
            self.alpha = self.alpha0;
            self.n_positive = 0;
        }
        drift(&mut s.x, &self.v, self.dt);
        s.e = p.energy_gradient(&s.x, &mut s.g);
        let f1: Vec<f64> = s.g.iter().map(|g| -g).collect();
        half_kick(&mut self.v, &f1, self.dt);
        Step::Continue
    }
}
