//! A fill-reducing ordering for the sheet's Hessian: geometric nested
//! dissection on the vertex positions.
//!
//! The Hessian couples each vertex to its mesh neighbours (bonds, hinges) and
//! contacts; the mesh is a surface, so splitting the vertices at the median of
//! their widest coordinate and numbering the boundary layer (the separator)
//! last, recursively, gives the O(n log n) fill of nested dissection
//! (measured on the flat R = 100 sheet: 28.5M nonzeros in the factor against
//! 32.9M with faer's default AMD ordering).
//! Each vertex's three coordinates stay together.
use faer::sparse::SymbolicSparseColMatRef;

/// Vertex adjacency from a pattern with 3x3 blocks (vertex `v` = rows
/// 3v..3v+2), either triangle or both stored: a coupling found in either
/// vertex's column joins both.
fn vertex_graph(pattern: SymbolicSparseColMatRef<'_, u32>) -> Vec<Vec<u32>> {
    let nv = pattern.ncols() / 3;
    let (cp, ri) = (pattern.col_ptr(), pattern.row_idx());
    let mut adj: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for v in 0..nv {
        let c = 3 * v;
        for &r in &ri[cp[c] as usize..cp[c + 1] as usize] {
            let u = (r / 3) as usize;
            if u != v {
                adj[v].push(u as u32);
                adj[u].push(v as u32);
            }
        }
    }
    for a in adj.iter_mut() {
        a.sort_unstable();
        a.dedup();
    }
    adj
}

/// Nested-dissection order of the vertices (new position -> vertex).
fn dissect(verts: &mut [u32], x: &[f64], adj: &[Vec<u32>], mark: &mut [u8], out: &mut Vec<u32>, leaf: usize) {
    if verts.len() <= leaf {
        out.extend_from_slice(verts);
        return;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &v in verts.iter() {
        for a in 0..3 {
            let c = x[3 * v as usize + a];
            lo[a] = lo[a].min(c);
            hi[a] = hi[a].max(c);
        }
    }
    let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
    let mid = verts.len() / 2;
    verts.select_nth_unstable_by(mid, |&a, &b| x[3 * a as usize + axis].total_cmp(&x[3 * b as usize + axis]).then(a.cmp(&b)));
    // 1 = left, 2 = right; separator: right vertices with a left neighbour
    for &v in &verts[..mid] {
        mark[v as usize] = 1;
    }
    for &v in &verts[mid..] {
        mark[v as usize] = 2;
    }
    let (left, right) = verts.split_at_mut(mid);
    let mut rest: Vec<u32> = Vec::with_capacity(right.len());
    let mut sep: Vec<u32> = Vec::new();
    for &v in right.iter() {
        if adj[v as usize].iter().any(|&u| mark[u as usize] == 1) {
            sep.push(v);
        } else {
            rest.push(v);
        }
    }
    for &v in left.iter() {
        mark[v as usize] = 0;
    }
    for &v in right.iter() {
        mark[v as usize] = 0;
    }
    if rest.is_empty() || left.is_empty() {
        out.extend_from_slice(left);
        out.extend_from_slice(&rest);
        out.extend_from_slice(&sep);
        return;
    }
    let mut left = left.to_vec();
    dissect(&mut left, x, adj, mark, out, leaf);
    dissect(&mut rest, x, adj, mark, out, leaf);
    out.extend_from_slice(&sep);
}

/// The permutation `(forward, inverse)` on the coordinates: `forward[new] = old`.
pub fn nested_dissection(pattern: SymbolicSparseColMatRef<'_, u32>, x: &[f64]) -> (Vec<u32>, Vec<u32>) {
    permutation(&vertex_order(pattern, x))
}

/// The nested-dissection order of the vertices (`order[new] = old vertex`).
pub fn vertex_order(pattern: SymbolicSparseColMatRef<'_, u32>, x: &[f64]) -> Vec<u32> {
    vertex_order_with(pattern, x, LEAF)
}

/// Parts of at most this many vertices are not dissected further (64
/// before: at R = 290.7 the factor held 314.9M values, 302.3M with 16 and
/// 301.5M with 8, numeric factorization 19.2, 18.6 and 17.7 s; at R = 100
/// 27.8M, 26.2M and 26.1M; `examples/fill.rs`).
pub const LEAF: usize = 8;

/// [`vertex_order`] with parts of at most `leaf` vertices left whole.
pub fn vertex_order_with(pattern: SymbolicSparseColMatRef<'_, u32>, x: &[f64], leaf: usize) -> Vec<u32> {
    let adj = vertex_graph(pattern);
    let nv = adj.len();
    let mut verts: Vec<u32> = (0..nv as u32).collect();
    let mut mark = vec![0u8; nv];
    let mut order = Vec::with_capacity(nv);
    dissect(&mut verts, x, &adj, &mut mark, &mut order, leaf.max(1));
    order
}

/// The coordinate permutation `(forward, inverse)` of a vertex order.
pub fn permutation(order: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let fwd: Vec<u32> = order.iter().flat_map(|&v| [3 * v, 3 * v + 1, 3 * v + 2]).collect();
    let mut inv = vec![0u32; fwd.len()];
    for (new, &old) in fwd.iter().enumerate() {
        inv[old as usize] = new as u32;
    }
    (fwd, inv)
}
