//! Newton's method on the assembled sparse Hessian, factorized by faer's
//! sparse Cholesky (symbolic analysis once per sparsity pattern, numeric
//! every iteration). An indefinite Hessian (near or past an instability) is
//! shifted, `H + mu I`, with `mu` raised until the factorization succeeds
//! (a Levenberg-Marquardt safeguard that keeps the step a descent
//! direction); the step is capped in displacement and backtracked on the
//! energy, judged by the force once energy changes are round-off.
use super::driver::{Minimizer, State, Step, Termination};
use super::problem::{axpy, dot, max_force, max_step, norm, Problem};
use crate::sparse_cholesky::Cholesky;

pub struct Newton {
    pub mu: f64,
    pub max_displacement: f64,
    cholesky: Cholesky,
    failures: usize,
    /// consecutive full steps at the current shift
    full_steps: usize,
    /// smallest max force seen, and iterations since it last fell by 10 %
    best_force: f64,
    since_best: usize,
}

impl Default for Newton {
    fn default() -> Self {
        Newton { mu: 0.0, max_displacement: 0.5, cholesky: Cholesky::default(), failures: 0, full_steps: 0, best_force: f64::INFINITY, since_best: 0 }
    }
}

impl Minimizer for Newton {
    fn name(&self) -> &'static str {
        "newton"
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        // Newton converges quadratically until the force reaches the round-off
        // floor of the gradient (about k * 1e-16 * d per bond, ~1e-10 here);
        // below it, steps only shuffle noise (counted only once the force is
        // below 1e-6, far into the quadratic phase)
        let f = max_force(&s.g);
        if f < 0.9 * self.best_force {
            self.best_force = f;
            self.since_best = 0;
        } else if f < 1e-6 {
            self.since_best += 1;
            if self.since_best >= 10 {
                return Step::Fail(
                    Termination::Stalled,
                    format!("the max force stopped decreasing at {:.2e} (10 Newton steps without a 10 % gain): the round-off floor of the forces; ask for a larger ftol", self.best_force),
                );
            }
        }
        let h = p.hessian(&s.x, 0.0);
        let diag_scale = {
            let (cp, ri, v) = (h.symbolic().col_ptr(), h.symbolic().row_idx(), h.val());
            let mut sum = 0.0;
            for c in 0..cp.len() - 1 {
                for k in cp[c]..cp[c + 1] {
                    if ri[k] == c {
                        sum += v[k].abs();
                    }
                }
            }
            sum / s.x.len() as f64
        };
        let mu_min = 1e-9 * diag_scale;
        let mut mu = self.mu;
        let mut factored = false;
        for _ in 0..60 {
            p.count_factorization();
            if self.cholesky.factor(&h, mu, &s.x) {
                factored = true;
                break;
            }
            mu = (10.0 * mu).max(mu_min);
            self.full_steps = 0;
        }
        if !factored {
            return Step::Fail(Termination::Stalled, format!("no shift up to {mu:e} made the Hessian factorizable; try --method newton-cg"));
        }
        let mut d: Vec<f64> = s.g.iter().map(|v| -v).collect();
        self.cholesky.solve(&mut d);
        p.project(&mut d);
        if !(dot(&d, &s.g) < 0.0) {
            d = s.g.iter().map(|v| -v).collect();
        }
        let cap = max_step(&d);
        if cap > self.max_displacement {
            d.iter_mut().for_each(|v| *v *= self.max_displacement / cap);
        }
        let gd = dot(&d, &s.g);
        let gnorm = norm(&s.g);
        let mut alpha = 1.0;
        let mut gn = vec![0.0; d.len()];
        for _ in 0..40 {
            let xn = axpy(&s.x, alpha, &d);
            let en = p.energy_gradient(&xn, &mut gn);
            let round_off = (alpha * gd).abs() < 1e-11 * s.e.abs().max(1.0);
            let ok = en.is_finite() && (en <= s.e + 1e-4 * alpha * gd || (round_off && norm(&gn) < gnorm));
            if std::env::var_os("DCONE_TRACE").is_some() {
                eprintln!("newton it {} mu {mu:.3e} cap {cap:.3e} alpha {alpha} e {en:.10e} ok {ok} nnz(A) {} nnz(L) {}", s.iteration, h.val().len(), self.cholesky.factor_nnz());
            }
            if ok {
                let e_old = s.e;
                s.x = xn;
                s.e = en;
                s.g = gn;
                // two full steps in a row: try a smaller shift next time
                // (each failed try costs a factorization)
                let _ = e_old;
                self.full_steps = if alpha == 1.0 { self.full_steps + 1 } else { 0 };
                self.mu = mu;
                if self.full_steps >= 2 {
                    self.mu = if mu / 16.0 < mu_min { 0.0 } else { mu / 16.0 };
                    self.full_steps = 0;
                }
                self.failures = 0;
                return Step::Continue;
            }
            alpha *= 0.5;
        }
        // retry with a larger shift (a more gradient-like step) a few times
        self.mu = (16.0 * mu).max(1e3 * mu_min);
        self.failures += 1;
        if self.failures < 8 {
            return Step::Continue;
        }
        Step::Fail(Termination::LineSearchFailed, format!("no decrease along the Newton step after 40 halvings, 8 times (shift {mu:e})"))
    }
}
