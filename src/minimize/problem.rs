//! The minimization problem: a model, the force on the tip, and which
//! coordinates may move. The ring is not part of the unknowns; the tip's x and
//! y are held on the axis unless the tip is free. Every evaluation is counted.
use crate::model::Model;
use faer::sparse::SparseColMat;
use serde::{Deserialize, Serialize};
use std::sync::atomic::{AtomicUsize, Ordering};

/// How the tip is held.
#[derive(Copy, Clone, Debug, Default, Deserialize, Serialize, PartialEq, Eq, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum TipMode {
    /// x and y held on the axis (the experiment's wire; LAMMPS `fix move` in the paper).
    #[default]
    Axis,
    /// All three coordinates free (LAMMPS `fix addforce`): the symmetric state is a saddle.
    Free,
}

pub struct Problem<'a> {
    pub model: &'a Model,
    pub tip_mode: TipMode,
    /// `true` for every coordinate the minimizer may move.
    pub free: Vec<bool>,
    /// Where set, the minimization keeps the sheet's mirror symmetry about
    /// the x axis (`run.keep_mirror`): the gradient, the Hessian's products
    /// and every method's steps are restricted to the symmetric fields
    /// ([`Problem::restrict`]), so a symmetric start stays symmetric to the
    /// last bit and no step has a component along an antisymmetric mode
    /// (the paper sheet's wrinkle orientation, of curvature 1e-8, whose
    /// round-off components a Newton step divides by that curvature). The
    /// second-order check builds its own Problem without it and sees every
    /// mode.
    pub mirror: Option<&'a crate::mesh::mirror::Mirror>,
    evals: AtomicUsize,
    hvps: AtomicUsize,
    factorizations: AtomicUsize,
}

impl<'a> Problem<'a> {
    /// Force control: the tip load acts on the tip, whose z is free.
    pub fn new(model: &'a Model, tip_mode: TipMode) -> Self {
        Self::with_tip_z(model, tip_mode, false)
    }

    /// Displacement control: the tip's z is held where `x` puts it (the load
    /// term then acts on a held coordinate only and does nothing).
    pub fn displacement(model: &'a Model, tip_mode: TipMode) -> Self {
        Self::with_tip_z(model, tip_mode, true)
    }

    fn with_tip_z(model: &'a Model, tip_mode: TipMode, hold_tip_z: bool) -> Self {
        let mut free = vec![true; model.n_dof()];
        let t = model.tip();
        if tip_mode == TipMode::Axis {
            free[3 * t] = false;
            free[3 * t + 1] = false;
        }
        if hold_tip_z {
            free[3 * t + 2] = false;
        }
        for &c in &model.held {
            free[c] = false;
        }
        Problem {
            model,
            tip_mode,
            free,
            mirror: None,
            evals: AtomicUsize::new(0),
            hvps: AtomicUsize::new(0),
            factorizations: AtomicUsize::new(0),
        }
    }

    pub fn n(&self) -> usize {
        self.free.len()
    }

    /// Zeroes the held coordinates of `v`.
    pub fn project(&self, v: &mut [f64]) {
        for (c, &f) in v.iter_mut().zip(&self.free) {
            if !f {
                *c = 0.0;
            }
        }
    }

    /// [`Problem::project`], then, where the problem keeps the mirror, the
    /// symmetric part: what a step or a search direction may be.
    pub fn restrict(&self, v: &mut [f64]) {
        self.project(v);
        if let Some(m) = self.mirror {
            m.symmetrize(v);
        }
    }

    pub fn energy(&self, x: &[f64]) -> f64 {
        self.evals.fetch_add(1, Ordering::Relaxed);
        self.model.energy(x)
    }

    /// Energy; `g` receives the gradient with held coordinates zeroed.
    pub fn energy_gradient(&self, x: &[f64], g: &mut [f64]) -> f64 {
        self.evals.fetch_add(1, Ordering::Relaxed);
        let e = self.model.energy_gradient(x, g);
        self.restrict(g);
        e
    }

    /// The safe fraction of the step `d` from `x` ([`Model::advance`]), held coordinates ignored.
    pub fn advance(&self, x: &[f64], d: &[f64]) -> f64 {
        let mut dp = d.to_vec();
        self.project(&mut dp);
        self.model.advance(x, &dp)
    }

    /// The Hessian on the free coordinates times `v`.
    pub fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.hvps.fetch_add(1, Ordering::Relaxed);
        let mut vp = v.to_vec();
        self.restrict(&mut vp);
        self.model.hvp(x, &vp, out);
        self.restrict(out);
    }

    /// The assembled Hessian with held rows and columns replaced by the identity
    /// (shifts are applied by [`crate::sparse_cholesky::Cholesky::factor`]).
    pub fn hessian(&self, x: &[f64]) -> SparseColMat<u32, f64> {
        self.model.assemble_hessian(x, Some(&self.free))
    }

    pub fn count_factorization(&self) {
        self.factorizations.fetch_add(1, Ordering::Relaxed);
    }
    pub fn evaluations(&self) -> usize {
        self.evals.load(Ordering::Relaxed)
    }
    pub fn hvp_count(&self) -> usize {
        self.hvps.load(Ordering::Relaxed)
    }
    pub fn factorization_count(&self) -> usize {
        self.factorizations.load(Ordering::Relaxed)
    }
}

/// Largest per-vertex norm of a gradient; NaN if any entry is NaN (a
/// non-finite state never shows a finite largest force).
pub fn max_force(g: &[f64]) -> f64 {
    g.chunks_exact(3).map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()).fold(0.0, |m: f64, v| if v.is_nan() || m.is_nan() { f64::NAN } else { m.max(v) })
}

pub fn norm(v: &[f64]) -> f64 {
    dot(v, v).sqrt()
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// `x + t d`
pub fn axpy(x: &[f64], t: f64, d: &[f64]) -> Vec<f64> {
    x.iter().zip(d).map(|(a, b)| a + t * b).collect()
}

/// Largest per-vertex displacement of a step.
pub fn max_step(d: &[f64]) -> f64 {
    max_force(d)
}

/// Largest per-vertex distance between two states.
pub fn max_distance(a: &[f64], b: &[f64]) -> f64 {
    max_step(&a.iter().zip(b).map(|(x, y)| x - y).collect::<Vec<f64>>())
}
