//! Truncated Newton: Newton-CG with a Steihaug-Toint trust region (Nocedal &
//! Wright, Alg. 7.2) on exact Hessian-vector products. Negative curvature
//! found by the inner CG is followed to the trust-region boundary, so saddles
//! are left. Near convergence the energy ratio test drowns in round-off, so a
//! step whose predicted decrease is below the energy's last digits is judged
//! by the force instead.
use super::driver::{Minimizer, State, Step, Termination};
use super::problem::{axpy, dot, norm, Problem};

pub struct NewtonCg {
    /// Trust-region radius (2-norm of the step, sigma).
    pub radius: f64,
    pub max_radius: f64,
    pub max_inner: usize,
    g0_norm: f64,
}

impl Default for NewtonCg {
    fn default() -> Self {
        NewtonCg { radius: 1.0, max_radius: 100.0, max_inner: 500, g0_norm: 0.0 }
    }
}

/// Largest `tau >= 0` with `|z + tau d| = radius`.
pub(crate) fn to_boundary(z: &[f64], d: &[f64], radius: f64) -> f64 {
    let (a, b, c) = (dot(d, d), 2.0 * dot(z, d), dot(z, z) - radius * radius);
    (-b + (b * b - 4.0 * a * c).max(0.0).sqrt()) / (2.0 * a)
}

impl Minimizer for NewtonCg {
    fn name(&self) -> &'static str {
        "newton-cg"
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        let n = s.x.len();
        let gnorm = norm(&s.g);
        if self.g0_norm == 0.0 {
            self.g0_norm = gnorm;
        }
        let eta = (0.5f64).min((gnorm / self.g0_norm).sqrt());
        // Steihaug CG on H z = -g within |z| <= radius; track H z for the model
        let mut z = vec![0.0; n];
        let mut hz = vec![0.0; n];
        let mut r = s.g.clone();
        let mut d: Vec<f64> = r.iter().map(|v| -v).collect();
        let mut hd = vec![0.0; n];
        let mut rr = dot(&r, &r);
        for _ in 0..self.max_inner {
            p.hvp(&s.x, &d, &mut hd);
            let kappa = dot(&d, &hd);
            if kappa <= 0.0 {
                let tau = to_boundary(&z, &d, self.radius);
                for i in 0..n {
                    z[i] += tau * d[i];
                    hz[i] += tau * hd[i];
                }
                break;
            }
            let alpha = rr / kappa;
            let z1 = axpy(&z, alpha, &d);
            if norm(&z1) >= self.radius {
                let tau = to_boundary(&z, &d, self.radius);
                for i in 0..n {
                    z[i] += tau * d[i];
                    hz[i] += tau * hd[i];
                }
                break;
            }
            z = z1;
            for i in 0..n {
                hz[i] += alpha * hd[i];
                r[i] += alpha * hd[i];
            }
            let rr1 = dot(&r, &r);
            if rr1.sqrt() <= eta * gnorm {
                break;
            }
            let beta = rr1 / rr;
            rr = rr1;
            for i in 0..n {
                d[i] = -r[i] + beta * d[i];
            }
        }
        // conservative advancement: the step is cut where it would close a contact pair too far
        let safe = p.advance(&s.x, &z);
        if safe < 1.0 {
            z.iter_mut().for_each(|v| *v *= safe);
            hz.iter_mut().for_each(|v| *v *= safe);
        }
        let pred = -(dot(&s.g, &z) + 0.5 * dot(&z, &hz));
        let xn = axpy(&s.x, 1.0, &z);
        let mut gn = vec![0.0; n];
        let en = p.energy_gradient(&xn, &mut gn);
        let actual = s.e - en;
        let round_off = pred.abs() < 1e-11 * s.e.abs().max(1.0);
        let rho = if round_off { if norm(&gn) < gnorm { 1.0 } else { 0.0 } } else { actual / pred };
        let znorm = norm(&z);
        if !(rho.is_finite()) || rho < 0.25 {
            self.radius = 0.25 * znorm.min(self.radius);
        } else if rho > 0.75 && znorm >= 0.99 * self.radius {
            self.radius = (2.0 * self.radius).min(self.max_radius);
        }
        if rho.is_finite() && rho > 1e-4 && en.is_finite() {
            s.x = xn;
            s.e = en;
            s.g = gn;
        }
        if self.radius < 1e-14 {
            return Step::Fail(Termination::Stalled, "trust region shrank below 1e-14 sigma; try --method newton".into());
        }
        Step::Continue
    }
}
