//! Assembling 3x3 vertex blocks into a faer `SparseColMat`.
//!
//! Blocks are sorted by (column, row) vertex pair (counting sort by column,
//! then a stable sort of each short column, so duplicates are summed in
//! emission order: deterministic), merged, and
//! expanded straight into compressed columns; every vertex gets a diagonal
//! block, so the pattern always holds the diagonal. This is far cheaper than
//! sorting nine scalar triplets per block.
use super::Block;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// The Hessian from `blocks` on `n_vertices` vertices. Coordinates with
/// `free[k] == false` get an identity row and column (held coordinates).
pub fn assemble(n_vertices: usize, blocks: &mut Vec<Block>, free: Option<&[bool]>) -> SparseColMat<usize, f64> {
    for v in 0..n_vertices as u32 {
        blocks.push(Block { row: v, col: v, m: [[0.0; 3]; 3] });
    }
    // counting sort by column (stable), then by row within each short column
    let mut start = vec![0usize; n_vertices + 1];
    for b in blocks.iter() {
        start[b.col as usize + 1] += 1;
    }
    for v in 0..n_vertices {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut perm = vec![0u32; blocks.len()];
    for (k, b) in blocks.iter().enumerate() {
        perm[fill[b.col as usize]] = k as u32;
        fill[b.col as usize] += 1;
    }
    for v in 0..n_vertices {
        perm[start[v]..start[v + 1]].sort_by_key(|&k| blocks[k as usize].row);
    }
    let mut merged: Vec<Block> = Vec::with_capacity(blocks.len());
    for &k in &perm {
        let b = blocks[k as usize];
        match merged.last_mut() {
            Some(l) if l.row == b.row && l.col == b.col => {
                for r in 0..3 {
                    for c in 0..3 {
                        l.m[r][c] += b.m[r][c];
                    }
                }
            }
            _ => merged.push(b),
        }
    }
    let n = 3 * n_vertices;
    let mut per_col = vec![0usize; n_vertices + 1];
    for b in &merged {
        per_col[b.col as usize + 1] += 1;
    }
    for v in 0..n_vertices {
        per_col[v + 1] += per_col[v];
    }
    let nnz = 9 * merged.len();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = vec![0usize; nnz];
    let mut val = vec![0.0; nnz];
    col_ptr.push(0);
    for v in 0..n_vertices {
        let blocks_v = &merged[per_col[v]..per_col[v + 1]];
        for c in 0..3 {
            let start = *col_ptr.last().expect("col_ptr");
            let col = 3 * v + c;
            for (k, b) in blocks_v.iter().enumerate() {
                for r in 0..3 {
                    let row = 3 * b.row as usize + r;
                    let at = start + 3 * k + r;
                    row_idx[at] = row;
                    let held = free.is_some_and(|f| !f[row] || !f[col]);
                    val[at] = if !held {
                        b.m[r][c]
                    } else if row == col {
                        1.0
                    } else {
                        0.0
                    };
                }
            }
            col_ptr.push(start + 3 * blocks_v.len());
        }
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, val)
}
