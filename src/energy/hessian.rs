//! Assembling 3x3 vertex blocks into a faer `SparseColMat`, without keeping
//! the blocks.
//!
//! The terms send their blocks to a [`BlockSink`] a chunk at a time, in
//! emission order. A [`Plan`] of the emission (each block's (row, column)
//! pair and where its nine entries go in the compressed columns) lets the
//! assembly scatter every block straight into the values as it arrives:
//! memory holds the matrix, not the blocks (at R = 290.7 the blocks of one
//! Hessian, 15M of 80 bytes, would take 1.2 GB; the plan takes 16 bytes a
//! block). When the emission differs from the plan's (a contact came or
//! went), the pass records the new (row, column) pairs instead, a new plan
//! is built from them (counting sort by column, then by (row, emission
//! index) within each short column: every vertex also gets a diagonal
//! block, so the pattern always holds the diagonal) and the blocks are
//! emitted again into it. Duplicates are summed in emission order, so the
//! values are the same bit for bit whichever pass made the plan.
//!
//! Only the lower triangle of blocks is stored (a block's row vertex at or
//! after its column vertex; diagonal blocks whole): the factorization reads
//! no other, and the terms emit both halves of a symmetric Hessian, so the
//! other half's blocks are passed over (at R = 100: 1.80M stored values
//! instead of 3.34M). [`crate::model::sparse_matvec`] multiplies by the
//! symmetric matrix.
use super::{Block, BlockSink};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// The target of a block above the diagonal (not stored).
const SKIPPED: u32 = u32::MAX;

/// Where each block of an emission goes (see the module docs).
#[derive(Default)]
pub struct Plan {
    keys: Vec<(u32, u32)>,
    /// Offset of each block's (0, 0) entry in the values.
    targets: Vec<u32>,
    /// Distance between the block's columns in the values (3 x its column's block count).
    strides: Vec<u16>,
    symbolic: Option<SymbolicSparseColMat<u32>>,
}

thread_local! {
    /// This thread's last plan ([`assemble_cached`]).
    static PLAN: std::cell::RefCell<Plan> = std::cell::RefCell::new(Plan::default());
}

/// As [`assemble_streamed`], with this thread's plan of the last assembly: a
/// run's Hessians along a branch reuse one plan.
pub fn assemble_cached(n_vertices: usize, free: Option<&[bool]>, emit: &dyn Fn(&mut dyn BlockSink)) -> SparseColMat<u32, f64> {
    PLAN.with(|p| assemble_streamed(n_vertices, free, &mut p.borrow_mut(), emit))
}

/// The Hessian on `n_vertices` vertices whose blocks `emit` sends to its
/// sink (called once when `plan` fits the emission, twice when it does not;
/// it must emit the same blocks each time). Coordinates with
/// `free[k] == false` get an identity row and column (held coordinates).
pub fn assemble_streamed(n_vertices: usize, free: Option<&[bool]>, plan: &mut Plan, emit: &dyn Fn(&mut dyn BlockSink)) -> SparseColMat<u32, f64> {
    let fits = plan.symbolic.as_ref().is_some_and(|s| s.ncols() == 3 * n_vertices);
    let keys = if fits {
        let mut sink = Scatter::new(plan);
        emit(&mut sink);
        match sink.finish() {
            Ok(val) => return finish(plan, val, free),
            Err(keys) => keys,
        }
    } else {
        let mut keys = Keys(Vec::new());
        emit(&mut keys);
        keys.0
    };
    plan.rebuild(n_vertices, keys);
    let mut sink = Scatter::new(plan);
    emit(&mut sink);
    let val = sink.finish().unwrap_or_else(|_| panic!("the Hessian's terms emitted different blocks on a second pass over the same state"));
    finish(plan, val, free)
}

/// The Hessian from `blocks` on `n_vertices` vertices, with a fresh plan.
pub fn assemble(n_vertices: usize, blocks: &[Block], free: Option<&[bool]>) -> SparseColMat<u32, f64> {
    assemble_streamed(n_vertices, free, &mut Plan::default(), &|s| s.put(blocks))
}

fn finish(plan: &Plan, mut val: Vec<f64>, free: Option<&[bool]>) -> SparseColMat<u32, f64> {
    let symbolic = plan.symbolic.as_ref().expect("plan");
    if let Some(f) = free {
        hold(symbolic.col_ptr(), symbolic.row_idx(), &mut val, f);
    }
    SparseColMat::new(symbolic.clone(), val)
}

/// Collects the (row, column) pairs of an emission.
struct Keys(Vec<(u32, u32)>);

impl BlockSink for Keys {
    fn put(&mut self, blocks: &[Block]) {
        self.0.extend(blocks.iter().map(|b| (b.row, b.col)));
    }
}

/// Scatters blocks into the values while the emission follows the plan;
/// from the first block that does not, records the pairs instead.
struct Scatter<'a> {
    plan: &'a Plan,
    val: Vec<f64>,
    at: usize,
    diverged: Option<Vec<(u32, u32)>>,
}

impl<'a> Scatter<'a> {
    fn new(plan: &'a Plan) -> Scatter<'a> {
        let nnz = plan.symbolic.as_ref().map_or(0, |s| s.row_idx().len());
        Scatter { plan, val: vec![0.0; nnz], at: 0, diverged: None }
    }

    /// The values, or the emission's pairs when it left the plan.
    fn finish(self) -> Result<Vec<f64>, Vec<(u32, u32)>> {
        match self.diverged {
            None if self.at == self.plan.keys.len() => Ok(self.val),
            None => Err(self.plan.keys[..self.at].to_vec()),
            Some(keys) => Err(keys),
        }
    }
}

impl BlockSink for Scatter<'_> {
    fn put(&mut self, blocks: &[Block]) {
        for b in blocks {
            let key = (b.row, b.col);
            if let Some(keys) = &mut self.diverged {
                keys.push(key);
                continue;
            }
            if self.plan.keys.get(self.at) != Some(&key) {
                let mut keys = Vec::with_capacity(self.plan.keys.len() + self.plan.keys.len() / 16);
                keys.extend_from_slice(&self.plan.keys[..self.at]);
                keys.push(key);
                self.diverged = Some(keys);
                continue;
            }
            let (t, s) = (self.plan.targets[self.at], self.plan.strides[self.at] as usize);
            self.at += 1;
            if t == SKIPPED {
                continue;
            }
            let t = t as usize;
            for c in 0..3 {
                for r in 0..3 {
                    self.val[t + c * s + r] += b.m[r][c];
                }
            }
        }
    }
}

/// Held coordinates: identity rows and columns.
fn hold(col_ptr: &[u32], row_idx: &[u32], val: &mut [f64], f: &[bool]) {
    for col in 0..col_ptr.len() - 1 {
        for at in col_ptr[col] as usize..col_ptr[col + 1] as usize {
            let row = row_idx[at] as usize;
            if !f[row] || !f[col] {
                val[at] = if row == col { 1.0 } else { 0.0 };
            }
        }
    }
}

impl Plan {
    /// The pattern of the emission `keys` (plus a diagonal block per vertex)
    /// and where each of its blocks goes.
    fn rebuild(&mut self, n_vertices: usize, keys: Vec<(u32, u32)>) {
        // counting sort by column, then by (row, emission index) within each
        // short column (the diagonal blocks count as emitted last)
        let n_blocks = keys.len() + n_vertices;
        let key = |k: usize| if k < keys.len() { keys[k] } else { let v = (k - keys.len()) as u32; (v, v) };
        // the lower triangle of blocks is stored (row >= column; faer reads
        // no other); a block above it gets no target and is skipped
        let stored = |k: usize| key(k).0 >= key(k).1;
        let mut start = vec![0usize; n_vertices + 1];
        for k in (0..n_blocks).filter(|&k| stored(k)) {
            start[key(k).1 as usize + 1] += 1;
        }
        for v in 0..n_vertices {
            start[v + 1] += start[v];
        }
        let mut fill = start.clone();
        let mut order = vec![(0u32, 0u32); start[n_vertices]]; // (row, block index)
        for k in (0..n_blocks).filter(|&k| stored(k)) {
            let (row, col) = key(k);
            order[fill[col as usize]] = (row, k as u32);
            fill[col as usize] += 1;
        }
        drop(fill);
        // distinct rows per column: the compressed columns' lengths
        let mut distinct = vec![0usize; n_vertices];
        for v in 0..n_vertices {
            let col = &mut order[start[v]..start[v + 1]];
            col.sort_unstable();
            distinct[v] = 1 + col.windows(2).filter(|w| w[0].0 != w[1].0).count();
        }
        let n = 3 * n_vertices;
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0usize);
        for &d in &distinct {
            for _ in 0..3 {
                col_ptr.push(col_ptr.last().expect("col_ptr") + 3 * d);
            }
        }
        let nnz = *col_ptr.last().expect("col_ptr");
        assert!(nnz <= u32::MAX as usize, "the Hessian has {nnz} nonzeros, more than its 32-bit indices hold");
        let mut row_idx = vec![0u32; nnz];
        let (mut targets, mut strides) = (vec![SKIPPED; keys.len()], vec![0u16; keys.len()]);
        for v in 0..n_vertices {
            let base = col_ptr[3 * v];
            let stride = 3 * distinct[v];
            assert!(stride <= u16::MAX as usize, "vertex {v} is coupled to {} others, more than a plan's 16-bit strides hold", distinct[v]);
            let mut slot = usize::MAX; // the current distinct row's rank in the column
            let mut last_row = u32::MAX;
            for &(row, k) in &order[start[v]..start[v + 1]] {
                if row != last_row {
                    slot = slot.wrapping_add(1);
                    last_row = row;
                    for c in 0..3 {
                        for r in 0..3 {
                            row_idx[base + c * stride + 3 * slot + r] = 3 * row + r as u32;
                        }
                    }
                }
                if (k as usize) < keys.len() {
                    targets[k as usize] = (base + 3 * slot) as u32;
                    strides[k as usize] = stride as u16;
                }
            }
        }
        self.keys = keys;
        self.targets = targets;
        self.strides = strides;
        let col_ptr = col_ptr.into_iter().map(|c| c as u32).collect();
        self.symbolic = Some(SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    fn random_blocks(rng: &mut SplitMix64, nv: u32, count: usize) -> Vec<Block> {
        (0..count)
            .map(|_| {
                let (a, b) = ((rng.uniform_pm1().abs() * nv as f64) as u32 % nv, (rng.uniform_pm1().abs() * nv as f64) as u32 % nv);
                Block { row: a, col: b, m: std::array::from_fn(|_| std::array::from_fn(|_| rng.uniform_pm1())) }
            })
            .collect()
    }

    fn same(a: &SparseColMat<u32, f64>, b: &SparseColMat<u32, f64>) -> bool {
        a.symbolic().col_ptr() == b.symbolic().col_ptr()
            && a.symbolic().row_idx() == b.symbolic().row_idx()
            && a.val().iter().zip(b.val()).all(|(x, y)| x.to_bits() == y.to_bits() || (*x == 0.0 && *y == 0.0))
    }

    #[test]
    fn a_planned_assembly_equals_a_fresh_one_bitwise() {
        let mut rng = SplitMix64::new(9);
        let nv = 40;
        let base = random_blocks(&mut rng, nv, 400);
        let free: Vec<bool> = (0..3 * nv as usize).map(|i| i % 7 != 3).collect();
        let (mut plan, mut plan_all) = (Plan::default(), Plan::default());
        for round in 0..6 {
            // same keys, new values (rounds 1, 2), then blocks added (3),
            // blocks removed (4), one block moved in the middle (5)
            let mut blocks: Vec<Block> = base.iter().map(|b| Block { m: b.m.map(|r| r.map(|v| v * (1.0 + round as f64))), ..*b }).collect();
            match round {
                3 => blocks.extend(random_blocks(&mut rng, nv, 10)),
                4 => blocks.truncate(350),
                5 => blocks[200].row = (blocks[200].row + 1) % nv,
                _ => {}
            }
            let fresh = assemble(nv as usize, &blocks, Some(&free));
            let passes = std::cell::Cell::new(0);
            let planned = assemble_streamed(nv as usize, Some(&free), &mut plan, &|s| {
                passes.set(passes.get() + 1);
                s.put(&blocks)
            });
            assert!(same(&fresh, &planned), "round {round}");
            assert_eq!(plan.keys.len(), blocks.len());
            // rounds 1 and 2 follow the plan of round 0: one pass
            assert_eq!(passes.get(), if round == 1 || round == 2 { 1 } else { 2 }, "round {round}");
            // the emission in uneven chunks, nothing held
            let unheld = assemble_streamed(nv as usize, None, &mut plan_all, &|s| {
                for c in blocks.chunks(37) {
                    s.put(c);
                }
            });
            assert!(same(&assemble(nv as usize, &blocks, None), &unheld), "round {round}, nothing held");
        }
    }

    #[test]
    fn every_vertex_has_a_diagonal_duplicates_add_and_the_upper_triangle_is_left_out() {
        let m = |v: f64| [[v, 1.0, 0.0], [1.0, v, 0.0], [0.0, 0.0, v]];
        let blocks = [Block { row: 1, col: 0, m: m(2.0) }, Block { row: 0, col: 1, m: m(7.0) }, Block { row: 1, col: 0, m: m(3.0) }];
        let h = assemble(3, &blocks, None);
        let dense = crate::model::symmetric_dense(&h);
        assert_eq!(dense[(3, 0)], 5.0);
        assert_eq!(dense[(4, 0)], 2.0);
        // the (0, 1) block is the transpose of the stored (1, 0) one
        assert_eq!(dense[(0, 3)], 5.0);
        // column 0 holds vertex 0's diagonal block and the (1, 0) block;
        // vertex 1's columns only its diagonal, as vertex 2's (no block)
        let cp = h.symbolic().col_ptr();
        assert_eq!(cp[1] - cp[0], 6);
        assert_eq!(cp[4] - cp[3], 3);
        assert_eq!(cp[7] - cp[6], 3);
        assert_eq!(dense[(6, 6)], 0.0);
    }
}
