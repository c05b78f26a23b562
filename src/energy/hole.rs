//! The hole as a discrete ring: WCA between every sheet vertex and every
//! fixed ring vertex (the paper's model: spacing 0.05 d on a circle of radius
//! `R_h` in the plane `z = 0`). The ring never moves, so its cell grid is
//! built once.
use super::parallel;
use super::{push_block, BlockSink, PairAt, Term, TermKind};
use crate::geometry::radial::{PairDerivs, Wca};
use crate::geometry::vec3::at;
use crate::neighbor::cells::CellGrid;

pub struct HoleRing {
    pub wca: Wca,
    /// Fixed ring vertex positions.
    pub points: Vec<[f64; 3]>,
    flat: Vec<f64>,
    grid: CellGrid,
    /// Bounding box of the ring grown by the cutoff: vertices outside it
    /// cannot touch the ring (the quick test that spares most of the sheet).
    lo: [f64; 3],
    hi: [f64; 3],
}

impl HoleRing {
    pub fn new(points: Vec<[f64; 3]>, epsilon: f64, sigma: f64) -> Self {
        let wca = Wca::new(epsilon, sigma);
        let flat: Vec<f64> = points.iter().flatten().copied().collect();
        let grid = CellGrid::new(&flat, wca.rc);
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in &points {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a] - wca.rc);
                hi[a] = hi[a].max(p[a] + wca.rc);
            }
        }
        HoleRing { wca, points, flat, grid, lo, hi }
    }

    /// Calls `f(k, d, derivs)` for every ring vertex `k` within the cutoff
    /// of `p`, `d = p - ring vertex`.
    #[inline]
    fn for_each_contact(&self, p: [f64; 3], mut f: impl FnMut(usize, [f64; 3], PairDerivs)) {
        if (0..3).any(|a| !(p[a] > self.lo[a] && p[a] < self.hi[a])) {
            return;
        }
        self.grid.for_each_near(p, |k| {
            let q = at(&self.flat, k);
            let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
            if let Some(pd) = self.wca.eval(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]) {
                f(k, d, pd);
            }
        });
    }

    /// Total force of the ring on the sheet at `x` (minus the gradient sum).
    pub fn force_on_sheet(&self, x: &[f64]) -> [f64; 3] {
        let mut g = vec![0.0; x.len()];
        self.energy_gradient(x, &mut g);
        let mut f = [0.0; 3];
        for c in g.chunks_exact(3) {
            for a in 0..3 {
                f[a] -= c[a];
            }
        }
        f
    }
}

impl Term for HoleRing {
    fn contacts(&self, x: &[f64], out: &mut Vec<u64>) {
        for i in 0..x.len() / 3 {
            self.for_each_contact(at(x, i), |k, _, _| out.push(((i as u64) << 32) | k as u64));
        }
    }
    fn contact_pair(&self, x: &[f64], key: u64, t: Option<&[f64]>, v: Option<&[f64]>) -> PairAt {
        let i = (key >> 32) as usize;
        let (p, q) = (at(x, i), at(&self.flat, (key & 0xffff_ffff) as usize));
        // the ring does not move
        PairAt::of([p[0] - q[0], p[1] - q[1], p[2] - q[2]], self.wca.rc2, self.wca.cutoff_curvature(), |w| at(w, i), t, v)
    }
    fn kind(&self) -> TermKind {
        TermKind::Hole
    }

    fn advance(&self, x: &[f64], d: &[f64], fraction: f64) -> f64 {
        crate::contact::advance::fixed_points(x, d, &self.points, fraction)
    }

    fn energy(&self, x: &[f64]) -> f64 {
        parallel::sum(x.len() / 3, |i| {
            let mut e = 0.0;
            self.for_each_contact(at(x, i), |_, _, p| e += p.e);
            e
        })
    }

    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            self.for_each_contact(at(x, i), |_, _, p| *o += p.e);
        }
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        parallel::per_vertex(grad, |i| {
            let mut e = 0.0;
            let mut g = [0.0; 3];
            self.for_each_contact(at(x, i), |_, d, p| {
                e += p.e;
                for a in 0..3 {
                    g[a] += p.d1 * d[a];
                }
            });
            (e, g)
        })
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        parallel::per_vertex_add(out, |i| {
            let mut o = [0.0; 3];
            let vi = at(v, i);
            self.for_each_contact(at(x, i), |_, d, p| {
                let hv = p.block_times(d, vi);
                for a in 0..3 {
                    o[a] += hv[a];
                }
            });
            o
        });
    }

    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink) {
        parallel::blocks(x.len() / 3, out, |i, out| {
            let mut m = [[0.0; 3]; 3];
            let mut any = false;
            self.for_each_contact(at(x, i), |_, d, p| {
                let b = p.block(d);
                for r in 0..3 {
                    for c in 0..3 {
                        m[r][c] += b[r][c];
                    }
                }
                any = true;
            });
            if any {
                push_block(out, i, i, &m);
            }
        });
    }
}
