//! Self-avoidance: the WCA potential between every pair of sheet vertices
//! that are not directly bonded (LAMMPS `pair_style lj/cut 2^(1/6) sigma`,
//! `pair_modify shift yes`, `special_bonds lj 0.0 1.0 1.0`).
//!
//! Pairs come from a [`VerletList`] that the term keeps valid itself: every
//! evaluation first checks the rebuild rule and rebuilds when needed, so a
//! caller can never evaluate with a stale list.
use super::parallel;
use super::{push_block, BlockSink, PairAt, Term, TermKind};
use crate::csr::Csr;
use crate::geometry::radial::Wca;
use crate::geometry::vec3::at;
use crate::neighbor::VerletList;
use std::sync::RwLock;

pub struct SelfAvoid {
    pub wca: Wca,
    /// Bonded partners of each vertex (sorted): never interact.
    excluded: Csr<usize>,
    list: RwLock<VerletList>,
}

impl SelfAvoid {
    pub fn new(n_vertices: usize, bonds: &[[usize; 2]], epsilon: f64, sigma: f64, skin: f64) -> Self {
        let mut rows = vec![Vec::new(); n_vertices];
        for b in bonds {
            rows[b[0]].push(b[1]);
            rows[b[1]].push(b[0]);
        }
        for r in &mut rows {
            r.sort_unstable();
        }
        let wca = Wca::new(epsilon, sigma);
        SelfAvoid { wca, excluded: Csr::from_rows(rows), list: RwLock::new(VerletList::new(wca.rc, skin)) }
    }

    /// Runs `f` with a neighbour list valid at `x`.
    fn with_list<R>(&self, x: &[f64], f: impl FnOnce(&VerletList) -> R) -> R {
        {
            let list = self.list.read().expect("neighbour list lock");
            if !list.is_stale(x) {
                return f(&list);
            }
        }
        let mut list = self.list.write().expect("neighbour list lock");
        if list.is_stale(x) {
            list.build(x, &self.excluded);
        }
        f(&list)
    }

    /// (number of list builds, pairs in the list, pairs within the cutoff) at `x`.
    pub fn stats(&self, x: &[f64]) -> (usize, usize, usize) {
        self.with_list(x, |list| {
            let mut within = 0;
            self.for_each_within(list, x, |_, _| within += 1);
            (list.builds, list.n_pairs(), within)
        })
    }

    /// Calls `f(i, j)` for every pair `i < j` of `list` within the cutoff at `x`.
    fn for_each_within(&self, list: &VerletList, x: &[f64], mut f: impl FnMut(usize, usize)) {
        for i in 0..x.len() / 3 {
            for &j in list.neighbors.row(i) {
                if i < j && Self::sep(x, i, j).1 < self.wca.rc2 {
                    f(i, j);
                }
            }
        }
    }

    #[inline(always)]
    fn sep(x: &[f64], i: usize, j: usize) -> ([f64; 3], f64) {
        let (p, q) = (at(x, i), at(x, j));
        let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
        (d, d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    }
}

impl Term for SelfAvoid {
    fn contacts(&self, x: &[f64], out: &mut Vec<u64>) {
        let key = |i: usize, j: usize| ((i as u64) << 32) | j as u64;
        // the term's own list where it serves `x`, else one of its own: the
        // list the evaluations use (and when it is rebuilt) stays as it was
        let list = self.list.read().expect("neighbour list lock");
        if list.is_stale(x) {
            let mut own = VerletList::new(list.cutoff, list.skin);
            drop(list);
            own.build(x, &self.excluded);
            self.for_each_within(&own, x, |i, j| out.push(key(i, j)));
        } else {
            self.for_each_within(&list, x, |i, j| out.push(key(i, j)));
        }
    }
    fn contact_pair(&self, x: &[f64], key: u64, t: Option<&[f64]>, v: Option<&[f64]>) -> PairAt {
        let (i, j) = ((key >> 32) as usize, (key & 0xffff_ffff) as usize);
        let rel = |w: &[f64]| {
            let (a, b) = (at(w, i), at(w, j));
            [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
        };
        PairAt::of(Self::sep(x, i, j).0, self.wca.rc2, self.wca.cutoff_curvature(), rel, t, v)
    }
    fn refresh(&self, x: &[f64]) {
        self.list.write().expect("neighbour list lock").build(x, &self.excluded);
    }
    fn kind(&self) -> TermKind {
        TermKind::SelfAvoid
    }

    fn energy(&self, x: &[f64]) -> f64 {
        self.with_list(x, |list| {
            0.5 * parallel::sum(x.len() / 3, |i| {
                list.neighbors.row(i).iter().filter_map(|&j| self.wca.eval(Self::sep(x, i, j).1)).map(|p| p.e).sum()
            })
        })
    }

    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        self.with_list(x, |list| {
            // each pair is in both vertices' rows: half of it to each
            for (i, o) in out.iter_mut().enumerate() {
                *o += 0.5 * list.neighbors.row(i).iter().filter_map(|&j| self.wca.eval(Self::sep(x, i, j).1)).map(|p| p.e).sum::<f64>();
            }
        })
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        self.with_list(x, |list| {
            0.5 * parallel::per_vertex(grad, |i| {
                let mut e = 0.0;
                let mut g = [0.0; 3];
                for &j in list.neighbors.row(i) {
                    let (d, r2) = Self::sep(x, i, j);
                    if let Some(p) = self.wca.eval(r2) {
                        e += p.e;
                        for a in 0..3 {
                            g[a] += p.d1 * d[a];
                        }
                    }
                }
                (e, g)
            })
        })
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        self.with_list(x, |list| {
            parallel::per_vertex_add(out, |i| {
                let mut o = [0.0; 3];
                let vi = at(v, i);
                for &j in list.neighbors.row(i) {
                    let (d, r2) = Self::sep(x, i, j);
                    if let Some(p) = self.wca.eval(r2) {
                        let vj = at(v, j);
                        let hv = p.block_times(d, [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]]);
                        for a in 0..3 {
                            o[a] += hv[a];
                        }
                    }
                }
                o
            })
        })
    }

    fn pair_stats(&self, x: &[f64]) -> Option<(usize, usize, usize)> {
        Some(self.stats(x))
    }

    fn advance(&self, x: &[f64], d: &[f64], fraction: f64) -> f64 {
        crate::contact::advance::sheet_pairs(x, d, &self.excluded, fraction)
    }

    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink) {
        self.with_list(x, |list| {
            parallel::blocks(x.len() / 3, out, |i, out| {
                let mut diag = [[0.0; 3]; 3];
                let mut any = false;
                for &j in list.neighbors.row(i) {
                    let (d, r2) = Self::sep(x, i, j);
                    if let Some(p) = self.wca.eval(r2) {
                        let m = p.block(d);
                        push_block(out, i, j, &m.map(|r| r.map(|v| -v)));
                        for a in 0..3 {
                            for b in 0..3 {
                                diag[a][b] += m[a][b];
                            }
                        }
                        any = true;
                    }
                }
                if any {
                    push_block(out, i, i, &diag);
                }
            })
        })
    }
}
