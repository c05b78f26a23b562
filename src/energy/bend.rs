//! Bending: `sum over hinges of J (1 + cos phi) = J (1 - n1 . n2)`
//! (Seung & Nelson 1988; zero for a flat sheet). LAMMPS: `dihedral_style
//! harmonic` with `K = J, d = +1, n = 1`. The kernel is
//! [`crate::geometry::hinge`]; the Hessian-vector product runs the same
//! gradient kernel on dual numbers, so it is exact.
//!
//! Each hinge writes its four vertex gradients into a slot buffer, and every
//! vertex then sums its slots in a fixed order (deterministic, no atomics).
use super::parallel::{self, CHUNK};
use super::{push_block, Entry, Term, TermKind};
use crate::csr::Csr;
use crate::geometry::hinge;
use crate::geometry::vec3::at;
use crate::geometry::Dual;
use rayon::prelude::*;

pub struct Bend {
    pub j: f64,
    pub hinges: Vec<[usize; 4]>,
    /// For each vertex, its slots `4 h + s` in the per-hinge buffer.
    slots: Csr<usize>,
}

impl Bend {
    pub fn new(n_vertices: usize, hinges: Vec<[usize; 4]>, j: f64) -> Self {
        let pairs: Vec<(usize, usize)> =
            hinges.iter().enumerate().flat_map(|(h, q)| (0..4).map(move |s| (q[s], 4 * h + s))).collect();
        Bend { j, slots: Csr::from_pairs(n_vertices, pairs), hinges }
    }

    fn quad(&self, x: &[f64], h: usize) -> [[f64; 3]; 4] {
        self.hinges[h].map(|v| at(x, v))
    }

    /// Runs `f` on every hinge in parallel, storing its 4 vertex vectors in
    /// a slot buffer; returns the deterministic sum of the scalars and the buffer.
    fn scatter(&self, f: impl Fn(usize) -> (f64, [[f64; 3]; 4]) + Sync) -> (f64, Vec<[f64; 3]>) {
        let mut buf = vec![[0.0; 3]; 4 * self.hinges.len()];
        let parts: Vec<f64> = buf
            .par_chunks_mut(4 * CHUNK)
            .enumerate()
            .map(|(c, b)| {
                let mut e = 0.0;
                for (k, slot) in b.chunks_exact_mut(4).enumerate() {
                    let (eh, g) = f(c * CHUNK + k);
                    e += eh;
                    slot.copy_from_slice(&g);
                }
                e
            })
            .collect();
        (parts.iter().sum(), buf)
    }

    fn gather(&self, buf: &[[f64; 3]], out: &mut [f64]) {
        parallel::per_vertex_add(out, |i| {
            let mut s = [0.0; 3];
            for &k in self.slots.row(i) {
                for a in 0..3 {
                    s[a] += buf[k][a];
                }
            }
            s
        });
    }
}

impl Term for Bend {
    fn kind(&self) -> TermKind {
        TermKind::Bend
    }

    fn energy(&self, x: &[f64]) -> f64 {
        parallel::sum(self.hinges.len(), |h| hinge::energy(self.j, self.quad(x, h)))
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        let (e, buf) = self.scatter(|h| hinge::energy_gradient(self.j, self.quad(x, h)));
        self.gather(&buf, grad);
        e
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        let (_, buf) = self.scatter(|h| {
            let q = self.hinges[h];
            let p = q.map(|i| {
                let (xi, vi) = (at(x, i), at(v, i));
                [Dual::new(xi[0], vi[0]), Dual::new(xi[1], vi[1]), Dual::new(xi[2], vi[2])]
            });
            let (_, g) = hinge::energy_gradient(self.j, p);
            (0.0, g.map(|gv| gv.map(|c| c.eps)))
        });
        self.gather(&buf, out);
    }

    fn hessian_triplets(&self, x: &[f64], out: &mut Vec<Entry>) {
        parallel::triplets(self.hinges.len(), out, |h, out| {
            let q = self.hinges[h];
            let p = self.quad(x, h);
            // column (s, a) of the 12x12 element Hessian: gradient along e_(s,a)
            let mut hm = [[[[0.0; 3]; 3]; 4]; 4]; // hm[row vertex][col vertex][r][c]
            for s in 0..4 {
                for a in 0..3 {
                    let mut pd = p.map(|v| v.map(Dual::konst));
                    pd[s][a].eps = 1.0;
                    let (_, g) = hinge::energy_gradient(self.j, pd);
                    for (t, gt) in g.iter().enumerate() {
                        for r in 0..3 {
                            hm[t][s][r][a] = gt[r].eps;
                        }
                    }
                }
            }
            for t in 0..4 {
                for s in 0..4 {
                    push_block(out, q[t], q[s], &hm[t][s]);
                }
            }
        });
    }
}
