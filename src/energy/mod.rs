//! Energy terms, one file each, behind the [`Term`] trait.
//!
//! Every term provides its energy, its gradient (accumulated into a buffer),
//! an exact Hessian-vector product and its Hessian as triplets. Loops are
//! parallel over vertices or elements with a fixed chunking and a sequential
//! final sum, so results are bit-identical for any number of threads.
pub mod bend;
pub mod coloring;
pub mod hessian;
pub mod hole;
pub mod hole_smooth;
pub mod kept;
pub mod load;
pub mod parallel;
pub mod self_avoid;
pub mod stretch;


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

/// A 3x3 block of the Hessian at vertex pair `(row, col)`; duplicates are summed
/// by [`hessian::assemble`].
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Block {
    pub row: u32,
    pub col: u32,
    pub m: [[f64; 3]; 3],
}

/// Where a term's Hessian blocks go, a chunk at a time in emission order: a
/// `Vec<Block>` collects them, the assembly ([`hessian::assemble_streamed`])
/// scatters them into the matrix without keeping them.
pub trait BlockSink {
    fn put(&mut self, blocks: &[Block]);
}

impl BlockSink for Vec<Block> {
    fn put(&mut self, blocks: &[Block]) {
        self.extend_from_slice(blocks);
    }
}

/// An energy term of the sheet. `x` holds the `3 n` coordinates of the sheet
/// vertices (fixed vertices, such as the ring, belong to the term itself).
pub trait Term: Send + Sync {
    fn kind(&self) -> TermKind;
    /// The energy at `x`.
    fn energy(&self, x: &[f64]) -> f64;
    /// The energy at `x`; adds its gradient to `grad`.
    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64;
    /// Rebuilds caches (neighbour lists) from `x`; most terms have none.
    fn refresh(&self, _x: &[f64]) {}
    /// Adds the exact Hessian at `x` times `v` to `out`.
    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]);
    /// Sends the Hessian at `x` to `out` as 3x3 vertex blocks (duplicates are
    /// summed), the same blocks in the same order on every call at the same `x`.
    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink);
    /// Adds each vertex's share of the energy at `x` to `out` (length `n`):
    /// an element's energy split evenly between the vertices it belongs to
    /// (a bond's two ends, a hinge's shared edge, a WCA pair; a contact with
    /// the ring goes to its sheet vertex). The shares sum to [`Term::energy`].
    /// The energy density maps of `dcone figures` (the paper's Fig. 5).
    fn vertex_energies(&self, x: &[f64], out: &mut [f64]);
    /// For pair terms with a neighbour list: (list builds so far, pairs in the
    /// list, pairs within the cutoff) at `x`.
    fn pair_stats(&self, _x: &[f64]) -> Option<(usize, usize, usize)> {
        None
    }
    /// Contact terms: the largest fraction `s <= 1` of the step `d` from `x`
    /// along which none of the vertex pairs this term guards closes more
    /// than `fraction` of its distance ([`crate::contact::advance`]); other terms: 1.
    fn advance(&self, _x: &[f64], _d: &[f64], _fraction: f64) -> f64 {
        1.0
    }
    /// Pair terms with a cutoff (WCA): the pairs within the cutoff at `x`,
    /// each as a key unique within the term, appended to `out`. Where a pair
    /// enters or leaves the cutoff the Hessian jumps (WCA's curvature at its
    /// cutoff is `72 epsilon / rc^2`, zero beyond):
    /// [`crate::continuation::contacts`].
    fn contacts(&self, _x: &[f64], _out: &mut Vec<u64>) {}
    /// The pair `key` of [`Term::contacts`] at `x`, its motion along the
    /// field `t` and its weight for the field `v` ([`PairAt`]); NaN for
    /// terms without pairs.
    fn contact_pair(&self, _x: &[f64], _key: u64, _t: Option<&[f64]>, _v: Option<&[f64]>) -> PairAt {
        PairAt { gap: f64::NAN, rate: f64::NAN, jump: f64::NAN }
    }
}

/// A pair of a cutoff term at a state ([`Term::contact_pair`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PairAt {
    /// Squared distance less the squared cutoff (negative within it).
    pub gap: f64,
    /// Its rate along a motion `t` of the sheet (NaN without one).
    pub rate: f64,
    /// The jump of the Rayleigh quotient of a unit field `v` where the pair
    /// crosses the cutoff: the curvature there times the square of `v`'s
    /// relative motion along the pair's axis (NaN without one).
    pub jump: f64,
}

impl PairAt {
    /// The pair whose separation is `d` (sheet minus partner) and whose
    /// relative motions along `t` and `v` are given by `rel`, for a
    /// potential of curvature `curvature` at its cutoff `rc2` (squared).
    pub fn of(d: [f64; 3], rc2: f64, curvature: f64, rel: impl Fn(&[f64]) -> [f64; 3], t: Option<&[f64]>, v: Option<&[f64]>) -> PairAt {
        let r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
        let dot = |w: &[f64]| {
            let m = rel(w);
            m[0] * d[0] + m[1] * d[1] + m[2] * d[2]
        };
        let rate = t.map_or(f64::NAN, |t| 2.0 * dot(t));
        let jump = v.map_or(f64::NAN, |v| {
            let along = dot(v);
            curvature * along * along / r2
        });
        PairAt { gap: r2 - rc2, rate, jump }
    }
}

/// Appends a 3x3 block at vertex pair `(a, b)`.
#[inline]
pub(crate) fn push_block(out: &mut Vec<Block>, a: usize, b: usize, m: &[[f64; 3]; 3]) {
    out.push(Block { row: a as u32, col: b as u32, m: *m });
}
