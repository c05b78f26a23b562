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

pub struct Stretch {
    pub k: f64,
    bonds: Vec<[usize; 2]>,
    rest: Vec<f64>,
    coloring: Coloring,
}

impl Stretch {
    pub fn new(n_vertices: usize, bonds: &[[usize; 2]], rest: &[f64], k: f64) -> Self {
        Stretch { k, bonds: bonds.to_vec(), rest: rest.to_vec(), coloring: Coloring::new(n_vertices, bonds) }
    }

    #[inline(always)]
    fn bond(&self, x: &[f64], b: usize) -> ([f64; 3], PairDerivs) {
        let [i, j] = self.bonds[b];
        let (p, q) = (at(x, i), at(x, j));
        let d = [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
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
        self.coloring.scatter(out, |b, sink| {
            let (d, p) = self.bond(x, b);
            let [i, j] = self.bonds[b];
            let (vi, vj) = (at(v, i), at(v, j));
            let hv = p.block_times(d, [vi[0] - vj[0], vi[1] - vj[1], vi[2] - vj[2]]);
            sink.add(i, hv);
            sink.add(j, [-hv[0], -hv[1], -hv[2]]);
            0.0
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
