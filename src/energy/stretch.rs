//! Stretching: `sum over bonds of 1/2 k (r - r0)^2` (Seung & Nelson 1988).
//!
//! Rest lengths are per bond (the lattice spacing `d` for the flat disk, the
//! sector metric for a cone). LAMMPS: `bond_style harmonic` with `K = k/2`.
//! Loops run over vertices with a full adjacency (each bond seen from both
//! ends, energy halved), so no scatter buffer is needed.
use super::parallel;
use super::{push_block, Entry, Term, TermKind};
use crate::csr::Csr;
use crate::geometry::radial::{harmonic, PairDerivs};
use crate::geometry::vec3::at;

pub struct Stretch {
    pub k: f64,
    /// For each vertex, `(neighbour, rest length)`.
    adjacency: Csr<(usize, f64)>,
}

impl Stretch {
    pub fn new(n_vertices: usize, bonds: &[[usize; 2]], rest: &[f64], k: f64) -> Self {
        let pairs: Vec<(usize, (usize, f64))> = bonds
            .iter()
            .zip(rest)
            .flat_map(|(b, &r0)| [(b[0], (b[1], r0)), (b[1], (b[0], r0))])
            .collect();
        Stretch { k, adjacency: Csr::from_pairs(n_vertices, pairs) }
    }

    #[inline(always)]
    fn pair(&self, x: &[f64], i: usize, j: usize, r0: f64) -> ([f64; 3], PairDerivs) {
        let (a, b) = (at(x, i), at(x, j));
        let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
        (d, harmonic(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], self.k, r0))
    }
}

impl Term for Stretch {
    fn kind(&self) -> TermKind {
        TermKind::Stretch
    }

    fn energy(&self, x: &[f64]) -> f64 {
        0.5 * parallel::sum(x.len() / 3, |i| {
            self.adjacency.row(i).iter().map(|&(j, r0)| self.pair(x, i, j, r0).1.e).sum()
        })
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        0.5 * parallel::per_vertex(grad, |i| {
            let mut e = 0.0;
            let mut g = [0.0; 3];
            for &(j, r0) in self.adjacency.row(i) {
                let (d, p) = self.pair(x, i, j, r0);
                e += p.e;
                for a in 0..3 {
                    g[a] += p.d1 * d[a];
                }
            }
            (e, g)
        })
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        parallel::per_vertex_add(out, |i| {
            let mut o = [0.0; 3];
            let vi = at(v, i);
            for &(j, r0) in self.adjacency.row(i) {
                let (d, p) = self.pair(x, i, j, r0);
                let vj = at(v, j);
                let hv = p.block_times(d, [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]]);
                for a in 0..3 {
                    o[a] += hv[a];
                }
            }
            o
        });
    }

    fn hessian_triplets(&self, x: &[f64], out: &mut Vec<Entry>) {
        parallel::triplets(x.len() / 3, out, |i, out| {
            let mut diag = [[0.0; 3]; 3];
            for &(j, r0) in self.adjacency.row(i) {
                let (d, p) = self.pair(x, i, j, r0);
                let m = p.block(d);
                let mut neg = m;
                for a in 0..3 {
                    for b in 0..3 {
                        diag[a][b] += m[a][b];
                        neg[a][b] = -m[a][b];
                    }
                }
                push_block(out, i, j, &neg);
            }
            push_block(out, i, i, &diag);
        });
    }
}
