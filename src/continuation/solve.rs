//! One equilibrium of the continuation at a prescribed value of its control:
//! the tip force (a minimization with the tip free along z), the tip
//! displacement (a minimization with the tip's z held), or a point on a
//! pseudo-arclength hyperplane in (z, F) (the bordered Newton corrector of
//! [`super::arclength`]).
use super::arclength;
use crate::minimize::{minimize, Method, Params, Problem, Progress, Report, TipMode};
use crate::model::Model;

/// What a step prescribes.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Target {
    /// Tip force F along -z.
    Force(f64),
    /// Tip displacement z (downward from the start).
    Displacement(f64),
    /// The equilibrium on the hyperplane through `(z0, F0) + h t` normal to
    /// the unit tangent `t = (tz, tf)`, F measured in units of `f_scale`.
    Arclength { z0: f64, f0: f64, tz: f64, tf: f64, h: f64, f_scale: f64 },
}

/// The solver settings shared by every step.
pub struct Settings {
    pub tip: TipMode,
    pub method: Method,
    pub params: Params,
    /// The tip's z at the start: z = z_tip0 - z_tip.
    pub z_tip0: f64,
    /// The run's sparse Cholesky, handed from each minimization to the
    /// second-order check and from the check to the next trial's
    /// minimization: one symbolic analysis per sparsity pattern, the check's
    /// factor as the first Newton step's chord (or `newton-pcg`'s lagged
    /// factor). At a checkpoint it is kept only when it is the check's
    /// factor at the current state (see `Runner::checkpoint`).
    pub factor: std::cell::RefCell<Option<crate::sparse_cholesky::Cholesky>>,
    /// A soft mode of the anchor a trial steps from (its check's
    /// eigenvector where lambda_min is neutral, `Runner::soft_mode`), handed
    /// to that trial's minimizer ([`crate::minimize::neutral`]); set by
    /// `Runner::trial` for one solve.
    pub neutral: std::cell::RefCell<Option<crate::minimize::neutral::Neutral>>,
    /// The solves run Newton-Raphson to the nearest stationary point
    /// ([`crate::minimize::newton_raphson`]) instead of the method: set by
    /// `Runner::correct` for a bracket's trials, whose question is whether the
    /// branch's state at the trial's control is a minimum or a saddle.
    pub stationary: std::cell::Cell<bool>,
    /// The sheet's mirror about the x axis where the scene keeps it
    /// (`run.keep_mirror`; [`Settings::kept_mirror`]).
    pub mirror: Option<crate::mesh::mirror::Mirror>,
}

/// A state whose largest per-coordinate distance from its mirror image is
/// at most this (sigma) counts as mirror-symmetric for `run.keep_mirror`:
/// the reference lattice's round-off, far below any branch that left the
/// mirror (its first state is pushed by `run.perturbation`, 1e-2).
pub const MIRROR_TOLERANCE: f64 = 1e-9;

/// Where the mirror is kept (`run.keep_mirror`), an antisymmetric lowest
/// mode with an eigenvalue between this and `-SADDLE_TOLERANCE` does not
/// make the state a saddle: the branch's stability is then the symmetric
/// fields' lowest eigenvalue ([`crate::stability::restricted_lowest`]). On
/// the paper's sheet the wrinkle's orientation against the lattice is such
/// a mode: -2.7e-9 at z = 0.357 sigma, -8.6e-9 at 0.442, -1.8e-8 at 0.526,
/// a barrier of the lattice's, far below the thermal energy of the
/// paper's MD; an antisymmetric instability proper crosses zero at a slope
/// of 1e-4 per sigma of z (the symmetry breakings) and passes this within
/// 0.01 sigma.
pub const ANTISYMMETRIC_NEUTRAL: f64 = 1e-6;

pub struct Solved {
    pub x: Vec<f64>,
    /// Tip force: the prescribed one, or the sheet's reaction.
    pub force: f64,
    pub z: f64,
    pub report: Report,
}

/// The sheet's reaction at the tip, `-dE_el/dz_tip` (the force that holds it there).
pub fn reaction(model: &Model, x: &[f64]) -> f64 {
    let mut g = vec![0.0; x.len()];
    model.energies(x, Some(&mut g));
    -g[3 * model.tip() + 2]
}

/// The Problem whose Hessian decides stability under this target: the tip's
/// z is free under force control and held otherwise.
pub fn problem<'a>(model: &'a Model, s: &Settings, target: &Target) -> Problem<'a> {
    match target {
        Target::Force(_) => Problem::new(model, s.tip),
        _ => Problem::displacement(model, s.tip),
    }
}

pub fn solve(model: &mut Model, s: &Settings, start: &[f64], target: Target) -> Solved {
    solve_observed(model, s, start, target, &mut |_| {})
}

/// As [`solve`], with `observer` called after every iteration of the
/// minimizer (not under arclength control, whose corrector has its own loop).
pub fn solve_observed(model: &mut Model, s: &Settings, start: &[f64], target: Target, observer: &mut dyn FnMut(&Progress)) -> Solved {
    let tz = 3 * model.tip() + 2;
    let mut x = start.to_vec();
    match target {
        Target::Force(f) => model.set_force(f),
        Target::Displacement(z) => {
            x[tz] = s.z_tip0 - z;
            model.set_force(0.0);
        }
        Target::Arclength { .. } => model.set_force(0.0),
    }
    // a symmetric start of a scene that keeps the mirror: made symmetric to
    // the last bit, and the minimization restricted to symmetric fields
    let kept = s.kept_mirror(&x);
    if let Some(m) = kept {
        m.symmetrize(&mut x);
    }
    model.refresh(&x);
    let (x, report) = match target {
        Target::Arclength { z0, f0, tz: t_z, tf, h, f_scale } => {
            let plane = arclength::Plane { z: z0 + h * t_z, f: f0 + h * tf * f_scale, tz: t_z, tf, f_scale };
            arclength::correct(model, s, x, &plane)
        }
        _ => {
            let mut p = problem(model, s, &target);
            p.mirror = kept;
            let mut m: Box<dyn crate::minimize::Minimizer> =
                if s.stationary.get() { Box::new(crate::minimize::newton_raphson::NewtonRaphson::default()) } else { s.method.build() };
            if let Some(f) = s.factor.borrow_mut().take() {
                m.warm(f);
            }
            if !s.stationary.get() {
                // where the mirror is kept, a soft mode mostly antisymmetric
                // is left out by the restriction already and is not handed
                // on, and a mostly symmetric one is handed on symmetric
                let handed = s.neutral.borrow_mut().take();
                let handed = match kept {
                    None => handed,
                    Some(mm) => handed.filter(|v| mostly_symmetric(mm, v.mode())).map(|v| v.restricted(|w| mm.symmetrize(w))),
                };
                if let Some(v) = handed {
                    m.neutral(v);
                }
            }
            let r = minimize(&p, m.as_mut(), x, &s.params, observer);
            if let Some(f) = m.take_factor() {
                *s.factor.borrow_mut() = Some(f);
            }
            r
        }
    };
    let force = match target {
        Target::Force(f) => f,
        _ => reaction(model, &x),
    };
    let z = s.z_tip0 - x[tz];
    Solved { x, force, z, report }
}

/// Whether at least half of `v`'s norm is its mirror-symmetric part.
pub fn mostly_symmetric(m: &crate::mesh::mirror::Mirror, v: &[f64]) -> bool {
    use crate::minimize::problem::norm;
    norm(&m.symmetric_part(v)) >= 0.5 * norm(v)
}

impl Settings {
    /// The mirror a minimization from `x` keeps: the scene's
    /// (`run.keep_mirror`) where `x` is symmetric to [`MIRROR_TOLERANCE`].
    pub fn kept_mirror(&self, x: &[f64]) -> Option<&crate::mesh::mirror::Mirror> {
        self.mirror.as_ref().filter(|m| m.asymmetry(x) <= MIRROR_TOLERANCE)
    }

    /// From the scene's `[load]` (tip mode) and `[minimize]` (method, ftol, limits).
    pub fn from_scene(scene: &crate::scene::Scene, model: &Model) -> Self {
        let m = &scene.minimize;
        Settings {
            tip: scene.load.tip,
            method: m.method,
            params: Params {
                ftol: m.ftol,
                max_iterations: m.max_iterations,
                time_limit: (m.time_limit > 0.0).then(|| std::time::Duration::from_secs_f64(m.time_limit)),
                ..Default::default()
            },
            z_tip0: model.mesh.positions[3 * model.tip() + 2],
            factor: Default::default(),
            neutral: Default::default(),
            stationary: Default::default(),
            mirror: scene.run.keep_mirror.then(|| crate::mesh::mirror::Mirror::of(&model.mesh.positions, scene.sheet.spacing)).flatten(),
        }
    }
}

/// From an unstable equilibrium `x`, the lowest energy along `x + s v`,
/// `s0 <= s <= s_max` (doubling, then a parabola through the three points
/// around the lowest). Leaving a shallow saddle this way reaches the next
/// basin in a few dozen energy evaluations, where shifted Newton steps
/// along the nearly flat mode would each grow it by a few per cent only.
pub fn descend_along(model: &mut Model, target: &Target, x: &[f64], v: &[f64], s0: f64, s_max: f64) -> (Vec<f64>, f64) {
    model.set_force(match target {
        Target::Force(f) => *f,
        _ => 0.0,
    });
    model.refresh(x);
    let at = |s: f64| -> Vec<f64> { x.iter().zip(v).map(|(a, b)| a + s * b).collect() };
    // conservative advancement: never farther than the contacts allow
    let s_max = s_max * model.advance(x, &v.iter().map(|b| s_max * b).collect::<Vec<f64>>());
    let s0 = s0.min(s_max);
    let mut pts = vec![(0.0, model.energy(x))];
    let mut s = s0;
    while s <= s_max {
        let e = model.energy(&at(s));
        if !e.is_finite() {
            break;
        }
        pts.push((s, e));
        if e > pts[pts.len() - 2].1 {
            break;
        }
        s *= 2.0;
    }
    let m = pts.iter().enumerate().fold(0, |b, (i, p)| if p.1 < pts[b].1 { i } else { b });
    if m == 0 {
        let e = pts.get(1).map_or(f64::INFINITY, |p| p.1);
        return (at(s0), e);
    }
    if m + 1 == pts.len() {
        return (at(pts[m].0), pts[m].1);
    }
    let ((a, fa), (b, fb), (c, fc)) = (pts[m - 1], pts[m], pts[m + 1]);
    let den = (b - a) * (fb - fc) - (b - c) * (fb - fa);
    let s_star = if den.abs() > 0.0 { b - 0.5 * ((b - a).powi(2) * (fb - fc) - (b - c).powi(2) * (fb - fa)) / den } else { b };
    let s_star = s_star.clamp(a, c);
    let e_star = model.energy(&at(s_star));
    if e_star < fb {
        (at(s_star), e_star)
    } else {
        (at(b), fb)
    }
}

/// The branch's tangent at the equilibrium `x`: `dx/dF` under force control,
/// `dx/dz` under displacement control (the tip's z moves by -1), from the
/// implicit function theorem on `g(x) = 0`, `H t = b`. `chol` is the factor
/// of `H + shift I` (held coordinates as identity) that the stability check
/// computed: with `shift = 0` it solves the system directly; with a shift
/// (the Hessian is indefinite only along the near-symmetry of rotation about
/// z, as on the quickstart branch) it preconditions conjugate gradients on
/// the complement of that rotation; with the `L D L^T` of an indefinite
/// Hessian ([`crate::stability::analyze_reusing`]) it solves directly. With
/// `neutral`, the check's eigenvector of a numerically neutral eigenvalue
/// ([`crate::stability::Stability::is_neutral`]), the tangent is taken on its
/// complement: its component along it is the round-off of `1/lambda`
/// (on the paper's wrinkled branch it put the prediction 0.05 to 0.24 sigma
/// off). `None` under arclength control (whose
/// predictor is the secant), or when CG meets negative curvature or does not
/// converge.
pub fn tangent(p: &Problem, chol: &mut crate::sparse_cholesky::Cholesky, shift: f64, x: &[f64], target: &Target, neutral: Option<&[f64]>) -> Option<Vec<f64>> {
    use crate::minimize::problem::{dot, norm};
    let model = p.model;
    let tz = 3 * model.tip() + 2;
    let n = x.len();
    let mut b = vec![0.0; n];
    match target {
        // H dx = -dg/dF, and the load's gradient is F at the tip's z
        Target::Force(_) => b[tz] = -1.0,
        // H_ff dx_f = -H_fz dx_z with dx_z = -1
        Target::Displacement(_) => {
            let mut e = vec![0.0; n];
            e[tz] = 1.0;
            model.hvp(x, &e, &mut b);
        }
        Target::Arclength { .. } => return None,
    }
    let rotation = (shift > 0.0).then(|| crate::stability::rotation_mode(p, x));
    let project = |v: &mut [f64]| {
        p.project(v);
        for r in rotation.iter().map(Vec::as_slice).chain(neutral) {
            let c = dot(v, r);
            v.iter_mut().zip(r).for_each(|(vi, ri)| *vi -= c * ri);
        }
    };
    let precondition = |chol: &mut crate::sparse_cholesky::Cholesky, v: &[f64]| {
        let mut z = v.to_vec();
        chol.solve(&mut z);
        project(&mut z);
        z
    };
    project(&mut b);
    let b_norm = norm(&b);
    let mut t = vec![0.0; n];
    if b_norm > 0.0 && chol.is_indefinite() {
        // an indefinite Hessian's exact L D L^T (a saddle's branch): solve directly, one refinement
        let residual = |t: &[f64]| -> Vec<f64> {
            let mut ht = vec![0.0; n];
            p.hvp(x, t, &mut ht);
            project(&mut ht);
            b.iter().zip(&ht).map(|(bi, hi)| bi - hi).collect()
        };
        t = precondition(chol, &b);
        let dt = precondition(chol, &residual(&t));
        t.iter_mut().zip(&dt).for_each(|(ti, di)| *ti += di);
        if !(norm(&residual(&t)) <= 1e-8 * b_norm) {
            return None;
        }
    } else if b_norm > 0.0 {
        // preconditioned CG from t = 0 (one iteration when the factor is exact)
        let mut r = b.clone();
        let mut z = precondition(chol, &r);
        let mut d = z.clone();
        let mut rz = dot(&r, &z);
        let mut hd = vec![0.0; n];
        let mut converged = false;
        for _ in 0..100 {
            p.hvp(x, &d, &mut hd);
            project(&mut hd);
            let curvature = dot(&d, &hd);
            if !(curvature > 0.0) {
                return None;
            }
            let alpha = rz / curvature;
            t.iter_mut().zip(&d).for_each(|(ti, di)| *ti += alpha * di);
            r.iter_mut().zip(&hd).for_each(|(ri, hi)| *ri -= alpha * hi);
            if norm(&r) <= 1e-10 * b_norm {
                converged = true;
                break;
            }
            z = precondition(chol, &r);
            let rz_new = dot(&r, &z);
            let beta = rz_new / rz;
            rz = rz_new;
            d.iter_mut().zip(&z).for_each(|(di, zi)| *di = zi + beta * *di);
        }
        if !converged {
            return None;
        }
    }
    if let Target::Displacement(_) = target {
        t[tz] = -1.0;
    }
    t.iter().all(|v| v.is_finite()).then_some(t)
}
