//! Assembling 3x3 vertex blocks into a faer `SparseColMat`.
//!
//! Blocks are sorted by (column, row) vertex pair (counting sort by column,
//! then a sort of each short column by (row, emission index), so duplicates
//! are summed in emission order: deterministic) and summed straight into
//! compressed columns; every vertex gets a diagonal block, so the pattern
//! always holds the diagonal. This is far cheaper than
//! sorting nine scalar triplets per block. Where the terms emit the same
//! blocks as last time, a [`Plan`] of the last assembly scatters them
//! without sorting.
use super::Block;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// Where each block of the last assembly went: while the terms emit the
/// same sequence of (row, column) blocks (the sparsity pattern and the
/// emission order unchanged, as along a branch without new contacts), the
/// next assembly scatters each block straight to its place, with no
/// sorting, in emission order (the sums are bitwise those of a fresh assembly).
#[derive(Default)]
pub struct Plan {
    keys: Vec<(u32, u32)>,
    /// Offset of each block's (0, 0) entry in the values.
    targets: Vec<u32>,
    /// Distance between the block's columns in the values (3 x its column's block count).
    strides: Vec<u32>,
    free: Option<Vec<bool>>,
    symbolic: Option<SymbolicSparseColMat<usize>>,
}

thread_local! {
    /// This thread's last plan ([`assemble_cached`]).
    static PLAN: std::cell::RefCell<Plan> = std::cell::RefCell::new(Plan::default());
}

/// As [`assemble`], with this thread's plan of the last assembly: a run's
/// Hessians along a branch reuse one plan (its keys decide whether it fits).
pub fn assemble_cached(n_vertices: usize, blocks: &mut Vec<Block>, free: Option<&[bool]>) -> SparseColMat<usize, f64> {
    PLAN.with(|p| assemble_planned(n_vertices, blocks, free, &mut p.borrow_mut()))
}

/// As [`assemble`], reusing (and refreshing) `plan`.
pub fn assemble_planned(n_vertices: usize, blocks: &mut Vec<Block>, free: Option<&[bool]>, plan: &mut Plan) -> SparseColMat<usize, f64> {
    push_diagonal(n_vertices, blocks);
    let same = plan.symbolic.is_some()
        && plan.keys.len() == blocks.len()
        && plan.free.as_deref() == free
        && plan.keys.iter().zip(blocks.iter()).all(|(k, b)| *k == (b.row, b.col));
    if !same {
        let h = assemble_fresh(n_vertices, blocks, free, Some(plan));
        plan.keys = blocks.iter().map(|b| (b.row, b.col)).collect();
        plan.free = free.map(|f| f.to_vec());
        plan.symbolic = Some(h.symbolic().to_owned().expect("pattern"));
        return h;
    }
    let symbolic = plan.symbolic.as_ref().expect("plan");
    let mut val = vec![0.0; symbolic.row_idx().len()];
    for ((b, &t), &s) in blocks.iter().zip(&plan.targets).zip(&plan.strides) {
        let (t, s) = (t as usize, s as usize);
        for c in 0..3 {
            for r in 0..3 {
                val[t + c * s + r] += b.m[r][c];
            }
        }
    }
    if let Some(f) = free {
        hold(symbolic.col_ptr(), symbolic.row_idx(), &mut val, f);
    }
    SparseColMat::new(symbolic.clone(), val)
}

/// The Hessian from `blocks` on `n_vertices` vertices. Coordinates with
/// `free[k] == false` get an identity row and column (held coordinates).
pub fn assemble(n_vertices: usize, blocks: &mut Vec<Block>, free: Option<&[bool]>) -> SparseColMat<usize, f64> {
    push_diagonal(n_vertices, blocks);
    assemble_fresh(n_vertices, blocks, free, None)
}

/// A zero diagonal block per vertex (the pattern always holds the diagonal).
fn push_diagonal(n_vertices: usize, blocks: &mut Vec<Block>) {
    blocks.extend((0..n_vertices as u32).map(|v| Block { row: v, col: v, m: [[0.0; 3]; 3] }));
}

/// Held coordinates: identity rows and columns.
fn hold(col_ptr: &[usize], row_idx: &[usize], val: &mut [f64], f: &[bool]) {
    for col in 0..col_ptr.len() - 1 {
        for at in col_ptr[col]..col_ptr[col + 1] {
            let row = row_idx[at];
            if !f[row] || !f[col] {
                val[at] = if row == col { 1.0 } else { 0.0 };
            }
        }
    }
}

/// Sorts and sums `blocks` (the diagonal ones included) into compressed
/// columns; records where each block went in `plan`.
fn assemble_fresh(n_vertices: usize, blocks: &[Block], free: Option<&[bool]>, mut plan: Option<&mut Plan>) -> SparseColMat<usize, f64> {
    // counting sort by column, then by (row, emission index) within each
    // short column: duplicates meet in emission order (deterministic sums)
    let mut start = vec![0usize; n_vertices + 1];
    for b in blocks.iter() {
        start[b.col as usize + 1] += 1;
    }
    for v in 0..n_vertices {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut order = vec![(0u32, 0u32); blocks.len()]; // (row, block index)
    for (k, b) in blocks.iter().enumerate() {
        order[fill[b.col as usize]] = (b.row, k as u32);
        fill[b.col as usize] += 1;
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
    let mut row_idx = vec![0usize; nnz];
    let mut val = vec![0.0; nnz];
    if let Some(p) = plan.as_deref_mut() {
        p.targets.clear();
        p.targets.resize(blocks.len(), 0);
        p.strides.clear();
        p.strides.resize(blocks.len(), 0);
    }
    for v in 0..n_vertices {
        let base = col_ptr[3 * v];
        let stride = 3 * distinct[v];
        let mut slot = usize::MAX; // the current distinct row's rank in the column
        let mut last_row = u32::MAX;
        for &(row, k) in &order[start[v]..start[v + 1]] {
            let m = &blocks[k as usize].m;
            let first = row != last_row;
            if first {
                slot = slot.wrapping_add(1);
                last_row = row;
            }
            if let Some(p) = plan.as_deref_mut() {
                p.targets[k as usize] = (base + 3 * slot) as u32;
                p.strides[k as usize] = stride as u32;
            }
            for c in 0..3 {
                for r in 0..3 {
                    let at = base + c * stride + 3 * slot + r;
                    if first {
                        row_idx[at] = 3 * row as usize + r;
                        val[at] = m[r][c];
                    } else {
                        val[at] += m[r][c];
                    }
                }
            }
        }
    }
    if let Some(f) = free {
        hold(&col_ptr, &row_idx, &mut val, f);
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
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

    fn same(a: &SparseColMat<usize, f64>, b: &SparseColMat<usize, f64>) -> bool {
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
        for round in 0..4 {
            // same keys, new values (rounds 1, 2), then new keys (round 3)
            let mut blocks: Vec<Block> = base.iter().map(|b| Block { m: b.m.map(|r| r.map(|v| v * (1.0 + round as f64))), ..*b }).collect();
            if round == 3 {
                blocks.extend(random_blocks(&mut rng, nv, 10));
            }
            let fresh = assemble(nv as usize, &mut blocks.clone(), Some(&free));
            let planned = assemble_planned(nv as usize, &mut blocks.clone(), Some(&free), &mut plan);
            assert!(same(&fresh, &planned), "round {round}");
            // rounds 1 and 2 take the planned path (the keys are those of round 0)
            assert_eq!(plan.keys.len() == blocks.len() + nv as usize, true);
            let unheld = assemble_planned(nv as usize, &mut blocks.clone(), None, &mut plan_all);
            assert!(same(&assemble(nv as usize, &mut blocks, None), &unheld), "round {round}, nothing held");
        }
    }
}
