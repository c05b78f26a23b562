//! The tip load: a point force `F` along `-z` on the tip, energy `F z_tip`.
use super::{BlockSink, Term, TermKind};

pub struct Load {
    pub force: f64,
    pub tip: usize,
}

impl Term for Load {
    fn kind(&self) -> TermKind {
        TermKind::Load
    }
    fn energy(&self, x: &[f64]) -> f64 {
        self.force * x[3 * self.tip + 2]
    }
    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        grad[3 * self.tip + 2] += self.force;
        self.energy(x)
    }
    fn hvp(&self, _x: &[f64], _v: &[f64], _out: &mut [f64]) {}
    fn hessian_blocks(&self, _x: &[f64], _out: &mut dyn BlockSink) {}
    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        out[self.tip] += self.energy(x);
    }
}
