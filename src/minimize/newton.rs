//! Newton's method on the assembled sparse Hessian, factorized by faer's
//! sparse Cholesky (symbolic analysis once per sparsity pattern, numeric
//! every iteration). An indefinite Hessian (near or past an instability) is
//! shifted, `H + mu I`, with `mu` raised until the factorization succeeds
//! (a Levenberg-Marquardt safeguard that keeps the step a descent
//! direction); the step is capped in displacement and backtracked on the
//! energy, judged by the force once energy changes are round-off.
use super::driver::{Minimizer, State, Step, Termination};
use super::neutral::Neutral;
use super::problem::{axpy, dot, max_force, max_step, norm, Problem};
use crate::sparse_cholesky::Cholesky;

/// Factorizes `h + mu I` starting from `mu` and raising it tenfold (from
/// `mu_min`) until the factorization succeeds; returns the shift used.
pub(crate) fn factor_shifted(p: &Problem, chol: &mut Cholesky, h: &mut faer::sparse::SparseColMat<u32, f64>, mu: f64, mu_min: f64, x: &[f64]) -> Option<f64> {
    let mut mu = mu;
    for _ in 0..60 {
        p.count_factorization();
        if chol.factor(h, mu, x) {
            return Some(mu);
        }
        mu = (10.0 * mu).max(mu_min);
    }
    None
}

/// Mean absolute diagonal of a Hessian (its stiffness scale).
pub fn diagonal_scale(h: &faer::sparse::SparseColMat<u32, f64>) -> f64 {
    let (cp, ri, v) = (h.symbolic().col_ptr(), h.symbolic().row_idx(), h.val());
    let mut sum = 0.0;
    for c in 0..cp.len() - 1 {
        for k in cp[c] as usize..cp[c + 1] as usize {
            if ri[k] as usize == c {
                sum += v[k].abs();
            }
        }
    }
    sum / (cp.len() - 1).max(1) as f64
}

/// Backtracking along the descent direction `d` (capped to `max_disp` per
/// vertex, and to the conservative-advancement bound of the contacts,
/// [`Problem::advance`]): Armijo on the energy, or, once the decrease is
/// below round-off, a smaller force. Updates `s` and returns the step
/// length on success.
///
/// When the cap shortened `d` and the capped step was taken whole, the step
/// goes on along `d` in further increments of the cap, up to the uncapped
/// Newton step, as long as the energy keeps falling (energies only, one
/// gradient at the end): a sheet sliding or swinging tens of sigma then
/// moves several cap lengths per factorization instead of one. The path is
/// sampled every `max_disp`, so a layer pushed into another (or through the
/// ring) shows as a rise in energy at a sample and stops it, as the cap
/// alone would.
///
/// A direction of negative curvature (`negative`: `d.H.d < 0`, where the
/// quadratic model falls without bound) is first stretched to the cap and
/// then extended the same way as far as [`MAX_EXTENSION`] caps: near a
/// saddle the shifted Newton step is tiny (the force is), while the energy
/// falls fastest along it.
pub(crate) fn backtrack(p: &Problem, s: &mut State, mut d: Vec<f64>, max_disp: f64, negative: bool) -> Option<f64> {
    if !(dot(&d, &s.g) < 0.0) {
        d = s.g.iter().map(|v| -v).collect();
    }
    let cap = max_step(&d);
    // how many cap lengths the uncapped step holds
    let mut reach = 1.0;
    if negative && cap > 0.0 {
        reach = MAX_EXTENSION;
        d.iter_mut().for_each(|v| *v *= max_disp / cap);
    } else if cap > max_disp {
        reach = cap / max_disp;
        d.iter_mut().for_each(|v| *v *= max_disp / cap);
    }
    let gd = dot(&d, &s.g);
    let gnorm = norm(&s.g);
    // conservative advancement: no contact pair closes more than a fraction of its gap
    let mut alpha = p.advance(&s.x, &d).min(1.0);
    if alpha < 1.0 {
        reach = 1.0;
    }
    let mut gn = vec![0.0; d.len()];
    for _ in 0..40 {
        let xn = axpy(&s.x, alpha, &d);
        let en = p.energy_gradient(&xn, &mut gn);
        let round_off = (alpha * gd).abs() < 1e-11 * s.e.abs().max(1.0);
        if en.is_finite() && (en <= s.e + 1e-4 * alpha * gd || (round_off && norm(&gn) < gnorm)) {
            if alpha == 1.0 && reach > 1.0 && !round_off {
                let (t, et) = extend(p, &s.x, &d, en, reach);
                if t > 1.0 {
                    let xt = axpy(&s.x, t, &d);
                    let e2 = p.energy_gradient(&xt, &mut gn);
                    debug_assert!((e2 - et).abs() <= 1e-9 * et.abs().max(1.0));
                    s.x = xt;
                    s.e = e2;
                    s.g = gn;
                    return Some(t);
                }
            }
            s.x = xn;
            s.e = en;
            s.g = gn;
            return Some(alpha);
        }
        alpha *= 0.5;
    }
    None
}

/// A chord step (on a handed-over factor) is taken only when no vertex moves
/// farther than this (sigma): a tangent prediction's first correction is of
/// second order in the step, far smaller; a larger one means the factor's
/// state was near an instability.
pub const CHORD_CAP: f64 = 0.05;

/// The most cap lengths one extended step may take.
pub const MAX_EXTENSION: f64 = 32.0;

/// The farthest of the samples `x + k d`, `k = 2, 3, ... <= reach`, up to
/// which the energy falls at every sample (`e1` at `k = 1`), at most
/// [`MAX_EXTENSION`]: the multiple `k` and its energy (`1` when the first
/// extension already rises).
fn extend(p: &Problem, x: &[f64], d: &[f64], e1: f64, reach: f64) -> (f64, f64) {
    let (mut best, mut e_best) = (1.0, e1);
    let mut k = 2.0;
    while k <= reach.floor().min(MAX_EXTENSION) {
        // each further cap length only where it is safe whole from the last sample
        if p.advance(&axpy(x, k - 1.0, d), d) < 1.0 {
            break;
        }
        let e = p.energy(&axpy(x, k, d));
        if !(e < e_best) {
            break;
        }
        (best, e_best) = (k, e);
        k += 1.0;
    }
    (best, e_best)
}

/// Newton-type methods converge quadratically until the force reaches the
/// round-off floor of the gradient (about k * 1e-16 * d per bond, ~4e-9 at
/// R = 20); below it, steps only shuffle noise. Counted only once the force
/// is below 1e-6, far into the quadratic phase.
pub(crate) struct StallWatch {
    best: f64,
    since: usize,
}

impl Default for StallWatch {
    fn default() -> Self {
        StallWatch { best: f64::INFINITY, since: 0 }
    }
}

impl StallWatch {
    pub(crate) fn check(&mut self, g: &[f64]) -> Option<Step> {
        let f = max_force(g);
        if f < 0.9 * self.best {
            self.best = f;
            self.since = 0;
        } else if f < 1e-6 {
            self.since += 1;
            if self.since >= 10 {
                return Some(Step::Fail(
                    Termination::Stalled,
                    format!("the max force stopped decreasing at {:.2e} (10 steps without a 10 % gain): the round-off floor of the forces; ask for a larger ftol", self.best),
                ));
            }
        }
        None
    }
}

pub struct Newton {
    pub mu: f64,
    pub max_displacement: f64,
    cholesky: Cholesky,
    failures: usize,
    /// consecutive full steps at the current shift
    full_steps: usize,
    stall: StallWatch,
    /// The factor holds an unshifted (definite) Hessian of this minimization
    /// whose last step was full and, if it was a chord step, contracted the
    /// force by [`CHORD_CONTRACTION`]: the next step may reuse it.
    reuse: bool,
    /// A soft mode the steps leave out or cap apart ([`super::neutral`]), fitted to each factor.
    neutral: Option<Neutral>,
}

impl Default for Newton {
    fn default() -> Self {
        Newton { mu: 0.0, max_displacement: 0.5, cholesky: Cholesky::default(), failures: 0, full_steps: 0, stall: StallWatch::default(), reuse: false, neutral: None }
    }
}

/// A chord step (on the factor of an earlier iterate) must cut the largest
/// force by at least this factor for the next step to reuse the factor again;
/// Newton's own steps near convergence cut it by far more.
pub const CHORD_CONTRACTION: f64 = 0.25;

impl Newton {
    /// The step with a soft mode left out or capped apart ([`Neutral::limit`]), if one is held.
    fn limit(&self, d: &mut [f64], g: &[f64]) {
        if let Some(nm) = &self.neutral {
            nm.limit(d, g, self.max_displacement);
        }
    }
}

impl Minimizer for Newton {
    fn name(&self) -> &'static str {
        "newton"
    }

    // the symbolic analysis and buffers only: every iteration factorizes its own Hessian
    fn warm(&mut self, factor: Cholesky) {
        self.cholesky = factor;
    }

    fn take_factor(&mut self) -> Option<Cholesky> {
        Some(std::mem::take(&mut self.cholesky))
    }

    fn neutral(&mut self, mode: Neutral) {
        self.neutral = Some(mode);
    }

    fn step(&mut self, p: &Problem, s: &mut State) -> Step {
        if let Some(fail) = self.stall.check(&s.g) {
            return fail;
        }
        // the first step may be a chord step on a handed-over factor of a
        // nearby state's Hessian (the continuation's last second-order check),
        // when it is an unshifted definite factor for this problem's coordinates;
        // a later one on this minimization's own last factor, while chord
        // steps keep contracting the force (a Shamanskii-type Newton: the
        // convergence test is the same, only the factorizations are fewer)
        let handed = s.iteration == 0 && self.cholesky.tag.is_some_and(|(_, free)| free == crate::sparse_cholesky::free_fingerprint(&p.free));
        let own = s.iteration > 0 && self.reuse;
        let mut chord = (handed || own) && self.cholesky.factored_shift() == Some(0.0);
        self.reuse = false;
        let force_before = max_force(&s.g);
        self.cholesky.tag = None;
        let mut d: Vec<f64> = s.g.iter().map(|v| -v).collect();
        if chord {
            if s.iteration == 0 {
                if let Some(nm) = self.neutral.as_mut() {
                    nm.refresh(p, &s.x, &mut self.cholesky);
                }
            }
            self.cholesky.solve(&mut d);
            p.restrict(&mut d);
            self.limit(&mut d, &s.g);
            if !(max_step(&d) <= CHORD_CAP) {
                // near an instability the stale factor amplifies the force's
                // component along the softening mode: not a correction, refactorize
                chord = false;
                d.iter_mut().zip(&s.g).for_each(|(di, gi)| *di = -gi);
            }
        }
        let (mu, mu_min) = if chord {
            (0.0, 0.0)
        } else {
            let mut h = p.hessian(&s.x);
            if h.val().iter().any(|v| !v.is_finite()) {
                return Step::Fail(Termination::NonFinite, format!("the Hessian is not finite: {}; check the start for overlapping vertices", p.model.describe_non_finite(&s.x)));
            }
            let diag_scale = diagonal_scale(&h);
            let mu_min = 1e-12 * diag_scale;
            let Some(mu) = factor_shifted(p, &mut self.cholesky, &mut h, self.mu, mu_min, &s.x) else {
                return Step::Fail(Termination::Stalled, "no shift made the Hessian factorizable; try --method newton-cg".into());
            };
            if let Some(nm) = self.neutral.as_mut() {
                nm.refresh(p, &s.x, &mut self.cholesky);
            }
            self.cholesky.solve(&mut d);
            p.restrict(&mut d);
            self.limit(&mut d, &s.g);
            (mu, mu_min)
        };
        if mu != self.mu {
            self.full_steps = 0;
        }
        // shifted (the Hessian is indefinite): is the step a direction of
        // negative curvature? (one Hessian-vector product)
        let negative = mu > 0.0 && {
            let mut hd = vec![0.0; d.len()];
            p.hvp(&s.x, &d, &mut hd);
            dot(&d, &hd) < 0.0
        };
        let trace = std::env::var_os("DCONE_TRACE_NEWTON").is_some();
        let dlen = max_step(&d);
        if let Some(alpha) = backtrack(p, s, d, self.max_displacement, negative) {
            if trace {
                eprintln!("newton: mu {mu:.3e} (mu_min {mu_min:.1e}) |d| {dlen:.3e} alpha {alpha} negative {negative}");
            }
            // the factor may serve the next step: an unshifted one whose step
            // was full, and, for a chord step, one that contracted the force
            self.reuse = mu == 0.0 && alpha >= 1.0 && (!chord || max_force(&s.g) <= CHORD_CONTRACTION * force_before);
            // two full steps in a row: try a smaller shift next time
            // (each failed try costs a factorization)
            self.full_steps = if alpha >= 1.0 { self.full_steps + 1 } else { 0 };
            self.mu = mu;
            if self.full_steps >= 2 {
                self.mu = if mu / 16.0 < mu_min { 0.0 } else { mu / 16.0 };
                self.full_steps = 0;
            }
            self.failures = 0;
            return Step::Continue;
        }
        if chord {
            // the handed-over factor did not serve: factorize here next
            return Step::Continue;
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
