//! The objective: the sheet's energy terms, its fixed vertices and the load.
use crate::energy::load::Load;
use crate::energy::{Term, TermKind};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use faer::sparse::SparseColMat;
use serde::Serialize;

/// Vertices closer than this (sigma) make a start that is rejected
/// ([`Model::check_start`]): the WCA there is above 1e13 epsilon.
pub const MIN_SEPARATION: f64 = 0.1;

/// The total energy of the sheet as a function of its `3 n` coordinates.
pub struct Model {
    pub mesh: Mesh,
    /// The terms the scene switched on, in a fixed order.
    pub terms: Vec<Box<dyn Term>>,
    /// The tip load `F z_tip` (F > 0 pulls towards -z).
    pub load: Load,
    /// Fixed ring vertices (for export; the hole term holds its own copy).
    pub ring: Vec<[f64; 3]>,
    /// Coordinates (indices into x, `3 vertex + axis`) held in place, e.g. a
    /// truss's supports, or the pin that fixes the rotation about z.
    pub held: Vec<usize>,
    /// The hole's interaction range (its WCA cutoff, sigma; 0 without a hole).
    pub hole_reach: f64,
}

/// Energies per term at one configuration.
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize, PartialEq)]
pub struct Energies {
    pub stretch: f64,
    pub bend: f64,
    pub self_avoid: f64,
    pub hole: f64,
    pub load: f64,
    pub total: f64,
}

impl Energies {
    pub fn get(&self, k: TermKind) -> f64 {
        match k {
            TermKind::Stretch => self.stretch,
            TermKind::Bend => self.bend,
            TermKind::SelfAvoid => self.self_avoid,
            TermKind::Hole => self.hole,
            TermKind::Load => self.load,
        }
    }
    pub(crate) fn slot(&mut self, k: TermKind) -> &mut f64 {
        match k {
            TermKind::Stretch => &mut self.stretch,
            TermKind::Bend => &mut self.bend,
            TermKind::SelfAvoid => &mut self.self_avoid,
            TermKind::Hole => &mut self.hole,
            TermKind::Load => &mut self.load,
        }
    }
}

impl Model {
    /// True when the tip is pulled (F > 0) and every sheet vertex lies below
    /// the ring's plane by more than the hole's reach: nothing holds the sheet
    /// any more, it has been pulled through the hole, and the energy has no
    /// lower bound (no equilibrium exists at this force).
    pub fn fell_through(&self, x: &[f64]) -> bool {
        if self.ring.is_empty() || !(self.load.force > 0.0) {
            return false;
        }
        let plane = self.ring.iter().map(|p| p[2]).fold(f64::INFINITY, f64::min) - self.hole_reach;
        x.chunks_exact(3).all(|c| c[2] < plane)
    }

    pub fn n_vertices(&self) -> usize {
        self.mesh.n_vertices()
    }
    pub fn n_dof(&self) -> usize {
        3 * self.n_vertices()
    }
    pub fn tip(&self) -> usize {
        self.mesh.tip
    }
    pub fn set_force(&mut self, force: f64) {
        self.load.force = force;
    }
    pub fn has(&self, kind: TermKind) -> bool {
        self.terms.iter().any(|t| t.kind() == kind)
    }
    pub fn term(&self, kind: TermKind) -> Option<&dyn Term> {
        self.terms.iter().find(|t| t.kind() == kind).map(|b| b.as_ref())
    }

    /// Rejects coordinates that are NaN or infinite, naming the vertex.
    pub fn check_finite(&self, x: &[f64]) -> Result<()> {
        match x.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(k) => Err(Error::NonFinite {
                vertex: k / 3,
                id: self.mesh.ids.get(k / 3).copied().unwrap_or(k / 3 + 1),
                component: ['x', 'y', 'z'][k % 3],
                value: x[k],
            }),
        }
    }

    /// Rebuilds every cache that depends on the path taken to `x` (the
    /// self-avoidance neighbour list), so that what follows depends on `x`
    /// alone: a resumed run then repeats the original bit for bit.
    pub fn refresh(&self, x: &[f64]) {
        for t in &self.terms {
            t.refresh(x);
        }
    }

    /// The largest fraction of the step `d` from `x` that keeps every guarded
    /// contact pair (sheet-sheet, sheet-ring) from closing more than
    /// [`crate::contact::FRACTION`] of its distance: 1 when the step is safe whole.
    pub fn advance(&self, x: &[f64], d: &[f64]) -> f64 {
        self.terms.iter().map(|t| t.advance(x, d, crate::contact::FRACTION)).fold(1.0, f64::min)
    }

    /// The first term whose energy or gradient is not finite at `x`, and the
    /// first vertex (id) with a non-finite gradient of it (None: all finite).
    pub fn first_non_finite(&self, x: &[f64]) -> Option<(TermKind, Option<usize>)> {
        let mut g = vec![0.0; x.len()];
        for t in &self.terms {
            g.iter_mut().for_each(|v| *v = 0.0);
            let e = t.energy_gradient(x, &mut g);
            let vertex = g.iter().position(|v| !v.is_finite()).map(|k| self.mesh.ids.get(k / 3).copied().unwrap_or(k / 3 + 1));
            if !e.is_finite() || vertex.is_some() {
                return Some((t.kind(), vertex));
            }
        }
        None
    }

    /// A sentence naming the first non-finite term at `x`, for messages.
    pub fn describe_non_finite(&self, x: &[f64]) -> String {
        match self.first_non_finite(x) {
            Some((k, Some(id))) => format!("the {} term is not finite (first at vertex id {id})", k.key()),
            Some((k, None)) => format!("the {} energy is not finite", k.key()),
            None => "every term is finite here".into(),
        }
    }

    /// Rejects a start that no minimizer can work from: non-finite
    /// coordinates, two non-bonded sheet vertices (or a sheet vertex and a
    /// ring vertex) closer than [`MIN_SEPARATION`] sigma, or a degenerate
    /// triangle (an edge shorter than that, or no area), naming them by id.
    pub fn check_start(&self, x: &[f64]) -> Result<()> {
        self.check_finite(x)?;
        let id = |i: usize| self.mesh.ids.get(i).copied().unwrap_or(i + 1);
        let p = |i: usize| [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
        let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        let len = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        for t in &self.mesh.topology.triangles {
            let (a, b, c) = (p(t[0]), p(t[1]), p(t[2]));
            let (u, v) = (sub(b, a), sub(c, a));
            let area = 0.5 * len([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]);
            let shortest = len(u).min(len(v)).min(len(sub(c, b)));
            if shortest < MIN_SEPARATION || !(area > 1e-6 * shortest * shortest) {
                return Err(Error::invalid(
                    "start",
                    format!("triangle of vertex ids {} {} {} (shortest edge {shortest:.3e}, area {area:.3e})", id(t[0]), id(t[1]), id(t[2])),
                    format!("triangles with edges of at least {MIN_SEPARATION} sigma and a nonzero area"),
                ));
            }
        }
        let n = x.len() / 3;
        let bonded = |i: usize, j: usize| self.mesh.topology.bonds.iter().any(|b| (b[0] == i && b[1] == j) || (b[0] == j && b[1] == i));
        let grid = crate::neighbor::cells::CellGrid::new(x, MIN_SEPARATION);
        for i in 0..n {
            let mut close: Option<(usize, f64)> = None;
            grid.for_each_near(p(i), |j| {
                if close.is_none() && j > i {
                    let r = len(sub(p(i), p(j)));
                    if r < MIN_SEPARATION && !bonded(i, j) {
                        close = Some((j, r));
                    }
                }
            });
            if let Some((j, r)) = close {
                return Err(Error::invalid(
                    "start",
                    format!("vertices with ids {} and {} are {r:.3e} sigma apart", id(i), id(j)),
                    format!("non-bonded sheet vertices at least {MIN_SEPARATION} sigma apart"),
                ));
            }
        }
        if !self.ring.is_empty() {
            let flat: Vec<f64> = self.ring.iter().flatten().copied().collect();
            let ring = crate::neighbor::cells::CellGrid::new(&flat, MIN_SEPARATION);
            for i in 0..n {
                let mut close: Option<(usize, f64)> = None;
                ring.for_each_near(p(i), |k| {
                    let r = len(sub(p(i), self.ring[k]));
                    if close.is_none() && r < MIN_SEPARATION {
                        close = Some((k, r));
                    }
                });
                if let Some((k, r)) = close {
                    return Err(Error::invalid(
                        "start",
                        format!("sheet vertex id {} is {r:.3e} sigma from ring vertex {k}", id(i)),
                        format!("sheet vertices at least {MIN_SEPARATION} sigma from the ring"),
                    ));
                }
            }
        }
        Ok(())
    }

    /// Err when the sheet at `x` passes through itself (two triangles that
    /// share no vertex intersect) or through the ring, naming them by their
    /// vertex ids; `context` says where (a step, a load).
    pub fn check_intersections(&self, x: &[f64], context: &str) -> Result<()> {
        use crate::contact::Intersection;
        let ids = |t: [usize; 3]| t.map(|i| self.mesh.ids.get(i).copied().unwrap_or(i + 1));
        // the ring as a closed polygon around the axis (a data file may list its points in any order)
        let mut ring = self.ring.clone();
        ring.sort_by(|a, b| a[1].atan2(a[0]).total_cmp(&b[1].atan2(b[0])));
        match crate::contact::first_intersection(x, &self.mesh.topology.triangles, &ring) {
            None => Ok(()),
            Some(Intersection::Sheet { a, b }) => {
                Err(Error::Intersection { what: format!("itself: triangles with vertex ids {:?} and {:?} intersect", ids(a), ids(b)), context: context.into() })
            }
            Some(Intersection::Ring { triangle, segment }) => Err(Error::Intersection {
                what: format!("the ring: triangle with vertex ids {:?} meets the ring segment between ring points {} and {}", ids(triangle), segment[0], segment[1]),
                context: context.into(),
            }),
        }
    }

    pub fn energy(&self, x: &[f64]) -> f64 {
        crate::profile::timed(crate::profile::Phase::Evaluate, || self.terms.iter().map(|t| t.energy(x)).sum::<f64>() + self.load.energy(x))
    }

    /// Total energy; `grad` is overwritten with its gradient.
    pub fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        crate::profile::timed(crate::profile::Phase::Evaluate, || {
            grad.iter_mut().for_each(|g| *g = 0.0);
            let mut e = 0.0;
            for t in &self.terms {
                e += t.energy_gradient(x, grad);
            }
            e + self.load.energy_gradient(x, grad)
        })
    }

    /// `out` is overwritten with the Hessian at `x` times `v` (exact).
    pub fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        crate::profile::timed(crate::profile::Phase::Hvp, || {
            out.iter_mut().for_each(|o| *o = 0.0);
            for t in &self.terms {
                t.hvp(x, v, out);
            }
        })
    }

    /// The assembled sparse Hessian (full, symmetric).
    pub fn hessian(&self, x: &[f64]) -> SparseColMat<u32, f64> {
        self.assemble_hessian(x, None)
    }

    /// The assembled sparse Hessian, the terms' blocks scattered into it as
    /// they are emitted (this thread's plan of the last assembly,
    /// [`crate::energy::hessian`]); coordinates with `free[k] == false` get
    /// an identity row and column.
    pub fn assemble_hessian(&self, x: &[f64], free: Option<&[bool]>) -> SparseColMat<u32, f64> {
        crate::profile::timed(crate::profile::Phase::Assembly, || {
            crate::energy::hessian::assemble_cached(self.n_vertices(), free, &|sink| {
                for t in &self.terms {
                    t.hessian_blocks(x, sink);
                }
            })
        })
    }

    /// Energies of every term; with `grad`, also the gradient of the elastic
    /// and contact terms alone (the tip load excluded, as LAMMPS' `run 0`).
    pub fn energies(&self, x: &[f64], grad: Option<&mut [f64]>) -> Energies {
        crate::profile::timed(crate::profile::Phase::Evaluate, || self.energies_untimed(x, grad))
    }

    /// Each term's per-vertex energy shares at `x` ([`Term::vertex_energies`]),
    /// in the order of `terms`; the tip load is left out.
    pub fn vertex_energies(&self, x: &[f64]) -> Vec<(TermKind, Vec<f64>)> {
        self.terms
            .iter()
            .map(|t| {
                let mut v = vec![0.0; self.n_vertices()];
                t.vertex_energies(x, &mut v);
                (t.kind(), v)
            })
            .collect()
    }

    fn energies_untimed(&self, x: &[f64], grad: Option<&mut [f64]>) -> Energies {
        let mut e = Energies::default();
        match grad {
            Some(g) => {
                g.iter_mut().for_each(|v| *v = 0.0);
                for t in &self.terms {
                    *e.slot(t.kind()) += t.energy_gradient(x, g);
                }
            }
            None => {
                for t in &self.terms {
                    *e.slot(t.kind()) += t.energy(x);
                }
            }
        }
        e.load = self.load.energy(x);
        e.total = e.stretch + e.bend + e.self_avoid + e.hole + e.load;
        e
    }
}

/// Calls `f(row, col, value)` for each entry of a symmetric matrix stored
/// as its lower triangle, as the assembled Hessians are
/// ([`crate::energy::hessian`]): the entries on and below the diagonal (one
/// above it, inside a diagonal block, is not part of the matrix).
pub fn for_each_lower(a: &SparseColMat<u32, f64>, mut f: impl FnMut(usize, usize, f64)) {
    let s = a.symbolic();
    let (cp, ri, val) = (s.col_ptr(), s.row_idx(), a.val());
    for c in 0..a.ncols() {
        for k in cp[c] as usize..cp[c + 1] as usize {
            let r = ri[k] as usize;
            if r >= c {
                f(r, c, val[k]);
            }
        }
    }
}

/// `y = H x` for a symmetric matrix stored as its lower triangle (see
/// [`for_each_lower`]): an entry below the diagonal counts twice.
pub fn sparse_matvec(a: &SparseColMat<u32, f64>, x: &[f64]) -> Vec<f64> {
    let mut y = vec![0.0; a.nrows()];
    for_each_lower(a, |r, c, v| {
        y[r] += v * x[c];
        if r != c {
            y[c] += v * x[r];
        }
    });
    y
}

/// The largest absolute column sum (the 1-norm) of a symmetric matrix
/// stored as its lower triangle.
pub fn symmetric_norm1(a: &SparseColMat<u32, f64>) -> f64 {
    let mut sums = vec![0.0; a.ncols()];
    for_each_lower(a, |r, c, v| {
        sums[c] += v.abs();
        if r != c {
            sums[r] += v.abs();
        }
    });
    sums.into_iter().fold(0.0, f64::max)
}

/// The dense symmetric matrix of one stored as its lower triangle (tests and small checks).
pub fn symmetric_dense(a: &SparseColMat<u32, f64>) -> faer::Mat<f64> {
    let n = a.ncols();
    let mut d = faer::Mat::<f64>::zeros(n, n);
    for_each_lower(a, |r, c, v| {
        d[(r, c)] += v;
        if r != c {
            d[(c, r)] += v;
        }
    });
    d
}
