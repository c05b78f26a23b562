//! Stretching: `sum over bonds of 1/2 k (r - r0)^2` (Seung & Nelson 1988).
//!
//! Rest lengths are per bond (the lattice spacing `d` for the flat disk, the
//! sector metric for a cone). LAMMPS: `bond_style harmonic` with `K = k/2`.
//! Bonds are visited once each, in colour classes ([`Coloring`]), adding their
//! forces straight into the gradient.
use super::coloring::Coloring;
use super::parallel;
use super::{push_block, BlockSink, Term, TermKind};
use crate::geometry::radial::{harmonic, PairDerivs};
use crate::geometry::vec3::at;
use super::kept::KeptAt;
use rayon::prelude::*;

pub struct Stretch {
    /// Fixed at construction: the kept coefficients hold it.
    k: f64,
    bonds: Vec<[usize; 2]>,
    rest: Vec<f64>,
    coloring: Coloring,
    /// Per bond, its block's `d1` and `c` at the last product's state.
    linearization: KeptAt<Vec<[f64; 2]>>,
}

impl Stretch {
    pub fn new(n_vertices: usize, bonds: &[[usize; 2]], rest: &[f64], k: f64) -> Self {
        Stretch { k, bonds: bonds.to_vec(), rest: rest.to_vec(), coloring: Coloring::new(n_vertices, bonds), linearization: KeptAt::default() }
    }

    /// `x_i - x_j` of bond `b`.
    #[inline(always)]
    fn separation(&self, x: &[f64], b: usize) -> [f64; 3] {
        let [i, j] = self.bonds[b];
        let (p, q) = (at(x, i), at(x, j));
        [p[0] - q[0], p[1] - q[1], p[2] - q[2]]
    }

    #[inline(always)]
    fn bond(&self, x: &[f64], b: usize) -> ([f64; 3], PairDerivs) {
        let d = self.separation(x, b);
        (d, harmonic(d[0] * d[0] + d[1] * d[1] + d[2] * d[2], self.k, self.rest[b]))
    }
}

impl Term for Stretch {
    fn kind(&self) -> TermKind {
        TermKind::Stretch
    }

    fn energy(&self, x: &[f64]) -> f64 {
        parallel::sum(self.bonds.len(), |b| self.bond(x, b).1.e)
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        self.coloring.scatter(grad, |b, sink| {
            let (d, p) = self.bond(x, b);
            let f = [p.d1 * d[0], p.d1 * d[1], p.d1 * d[2]];
            let [i, j] = self.bonds[b];
            sink.add(i, f);
            sink.add(j, [-f[0], -f[1], -f[2]]);
            p.e
        })
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        // NOTE: the blocks' coefficients are kept per state, so that a
        // repeated product costs no square root or division
        let refresh = |coef: &mut Vec<[f64; 2]>| {
            coef.resize(self.bonds.len(), [0.0; 2]);
            coef.par_chunks_mut(parallel::CHUNK).enumerate().for_each(|(c, chunk)| {
                for (k, slot) in chunk.iter_mut().enumerate() {
                    let p = self.bond(x, c * parallel::CHUNK + k).1;
                    *slot = [p.d1, p.c];
                }
            });
        };
        self.linearization.with(x, refresh, |coef| {
            self.coloring.scatter(out, |b, sink| {
                let [i, j] = self.bonds[b];
                let [d1, c] = coef[b];
                let (vi, vj) = (at(v, i), at(v, j));
                let hv = PairDerivs { e: 0.0, d1, c }.block_times(self.separation(x, b), [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]]);
                sink.add(i, hv);
                sink.add(j, [-hv[0], -hv[1], -hv[2]]);
                0.0
            });
        });
    }

    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        for (b, &[i, j]) in self.bonds.iter().enumerate() {
            let e = self.bond(x, b).1.e;
            out[i] += 0.5 * e;
            out[j] += 0.5 * e;
        }
    }

    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink) {
        parallel::blocks(self.bonds.len(), out, |b, out| {
            let (d, p) = self.bond(x, b);
            let [i, j] = self.bonds[b];
            let m = p.block(d);
            let neg = m.map(|r| r.map(|v| -v));
            push_block(out, i, i, &m);
            push_block(out, j, j, &m);
            push_block(out, i, j, &neg);
            push_block(out, j, i, &neg);
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::disk::lattice_disk;
    use crate::rng::SplitMix64;

    /// `H v` from the term's own Hessian blocks.
    fn blocks_times(s: &Stretch, x: &[f64], v: &[f64]) -> Vec<f64> {
        let mut blocks: Vec<crate::energy::Block> = Vec::new();
        s.hessian_blocks(x, &mut blocks);
        let mut out = vec![0.0; x.len()];
        for b in &blocks {
            let (r, c) = (b.row as usize, b.col as usize);
            for a in 0..3 {
                out[3 * r + a] += (0..3).map(|k| b.m[a][k] * v[3 * c + k]).sum::<f64>();
            }
        }
        out
    }

    #[test]
    fn the_kept_coefficients_follow_the_state() {
        let disk = lattice_disk(5.0, 1.0);
        let t = disk.topology();
        let rest = vec![1.0; t.bonds.len()];
        let s = Stretch::new(disk.sites.len(), &t.bonds, &rest, 5.7e5);
        let mut rng = SplitMix64::new(5);
        let flat: Vec<f64> = disk.sites.iter().flat_map(|p| [p[0], p[1], 0.0]).collect();
        let x1: Vec<f64> = flat.iter().map(|c| c + 0.2 * rng.uniform_pm1()).collect();
        let x2: Vec<f64> = flat.iter().map(|c| c + 0.2 * rng.uniform_pm1()).collect();
        for x in [&x1, &x1, &x2, &x1] {
            let v: Vec<f64> = (0..x.len()).map(|_| rng.uniform_pm1()).collect();
            let mut h = vec![0.0; x.len()];
            s.hvp(x, &v, &mut h);
            let h_ref = blocks_times(&s, x, &v);
            let scale = h_ref.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in h.iter().zip(&h_ref) {
                assert!((a - b).abs() < 1e-12 * scale, "{a} against {b}");
            }
        }
    }
}
