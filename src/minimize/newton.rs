//! Newton's method on the assembled sparse Hessian, factorized by faer's
//! sparse Cholesky (symbolic analysis once per sparsity pattern, numeric
//! every iteration). An indefinite Hessian (near or past an instability) is
//! shifted, `H + mu I`, with `mu` raised until the factorization succeeds
//! (a Levenberg-Marquardt safeguard that keeps the step a descent
//! direction); the step is capped in displacement and backtracked on the
//! energy, judged by the force once energy changes are round-off.
use super::driver::{Minimizer, State, Step, Termination};
use super::problem::{axpy, dot, max_step, norm, Problem};
use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::{Llt, SymbolicLlt};
use faer::sparse::SparseColMat;
use faer::Side;

/// A reusable symbolic Cholesky for one sparsity pattern.
pub struct CholeskyCache {
    pattern: (Vec<usize>, Vec<usize>),
    symbolic: Option<SymbolicLlt<usize>>,
}

impl Default for CholeskyCache {
    fn default() -> Self {
        CholeskyCache { pattern: (Vec::new(), Vec::new()), symbolic: None }
    }
}

impl CholeskyCache {
    /// Factorizes `h + shift I` (only the lower triangle is read); `None` if
    /// not positive definite.
    pub fn factor(&mut self, h: &SparseColMat<usize, f64>, shift: f64) -> Option<Llt<usize, f64>> {
        let s = h.symbolic();
        if self.symbolic.is_none() || self.pattern.0 != s.col_ptr() || self.pattern.1 != s.row_idx() {
            self.symbolic = Some(SymbolicLlt::try_new(s, Side::Lower).ok()?);
            self.pattern = (s.col_ptr().to_vec(), s.row_idx().to_vec());
        }
        let mut hs = h.clone();
        if shift != 0.0 {
            add_diagonal(&mut hs, shift);
        }
        Llt::try_new_with_symbolic(self.symbolic.clone().expect("symbolic"), hs.as_ref(), Side::Lower).ok()
    }
}

/// Adds `shift` to every stored diagonal entry.
pub fn add_diagonal(h: &mut SparseColMat<usize, f64>, shift: f64) {
    let (cp, ri) = (h.symbolic().col_ptr().to_vec(), h.symbolic().row_idx().to_vec());
    let val = h.val_mut();
    for c in 0..cp.len() - 1 {
        for k in cp[c]..cp[c + 1] {
            if ri[k] == c {
                val[k] += shift;
            }
        }
    }
}

/// Solves `L L^T x = b` in place.
pub fn solve(llt: &Llt<usize, f64>, b: &mut [f64]) {
    let n = b.len();
    llt.solve_in_place(faer::MatMut::from_column_major_slice_mut(b, n, 1));
}

pub struct Newton {
    pub mu: f64,
    pub max_displacement: f64,
    cache: CholeskyCache,
    failures: usize,
}

impl Default for Newton {
    fn default() -> Self {
        Newton { mu: 0.0, max_displacement: 0.5, cache: CholeskyCache::default(), failures: 0 }
    }
}

impl Minimizer for Newton {
    fn name(&self) -> &'static str {
        "newton"
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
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
        let mut llt = None;
        for _ in 0..60 {
            p.count_factorization();
            if let Some(f) = self.cache.factor(&h, mu) {
                llt = Some(f);
                break;
            }
            mu = (4.0 * mu).max(mu_min);
        }
        let Some(llt) = llt else {
            return Step::Fail(Termination::Stalled, format!("no shift up to {mu:e} made the Hessian factorizable; try --method newton-cg"));
        };
        let mut d: Vec<f64> = s.g.iter().map(|v| -v).collect();
        solve(&llt, &mut d);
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
            if ok {
                s.x = xn;
                s.e = en;
                s.g = gn;
                // a full step: trust the model more next time
                self.mu = if alpha == 1.0 { mu / 4.0 } else { mu };
                if self.mu < mu_min {
                    self.mu = 0.0;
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
