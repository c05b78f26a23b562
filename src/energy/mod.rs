//! Energy terms, one file each, behind the [`Term`] trait.
//!
//! Every term provides its energy, its gradient (accumulated into a buffer),
//! an exact Hessian-vector product and its Hessian as triplets. Loops are
//! parallel over vertices or elements with a fixed chunking and a sequential
//! final sum, so results are bit-identical for any number of threads.
pub mod bend;
pub mod coloring;
pub mod hole;
pub mod hole_smooth;
pub mod load;
pub mod parallel;
pub mod self_avoid;
pub mod stretch;

use faer::sparse::Triplet;

/// Which physical term a [`Term`] is (the keys of `dcone eval --json`).
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum TermKind {
    Stretch,
    Bend,
    SelfAvoid,
    Hole,
    Load,
}

impl TermKind {
    pub const ALL: [TermKind; 5] =
        [TermKind::Stretch, TermKind::Bend, TermKind::SelfAvoid, TermKind::Hole, TermKind::Load];
    pub fn key(self) -> &'static str {
        match self {
            TermKind::Stretch => "stretch",
            TermKind::Bend => "bend",
            TermKind::SelfAvoid => "self_avoid",
            TermKind::Hole => "hole",
            TermKind::Load => "load",
        }
    }
}

/// One Hessian entry.
pub type Entry = Triplet<usize, usize, f64>;

/// An energy term of the sheet. `x` holds the `3 n` coordinates of the sheet
/// vertices (fixed vertices, such as the ring, belong to the term itself).
pub trait Term: Send + Sync {
    fn kind(&self) -> TermKind;
    /// The energy at `x`.
    fn energy(&self, x: &[f64]) -> f64;
    /// The energy at `x`; adds its gradient to `grad`.
    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64;
    /// Adds the exact Hessian at `x` times `v` to `out`.
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]);
    /// Appends the Hessian at `x` as triplets (duplicates are summed).
    fn hessian_triplets(&self, x: &[f64], out: &mut Vec<Entry>);
    /// For pair terms with a neighbour list: (list builds so far, pairs in the
    /// list, pairs within the cutoff) at `x`.
    fn pair_stats(&self, _x: &[f64]) -> Option<(usize, usize, usize)> {
        None
    }
}

/// Appends a 3x3 block at vertex pair `(a, b)`.
#[inline]
pub(crate) fn push_block(out: &mut Vec<Entry>, a: usize, b: usize, m: &[[f64; 3]; 3]) {
    for (r, row) in m.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            out.push(Triplet::new(3 * a + r, 3 * b + c, v));
        }
    }
}
