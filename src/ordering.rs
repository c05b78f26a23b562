//! A fill-reducing ordering for the sheet's Hessian: METIS' multilevel
//! nested dissection (`METIS_NodeND`) of the vertex graph, with a geometric
//! nested dissection on the vertex positions as its fallback and reference.
//!
//! The Hessian couples each vertex to its mesh neighbours (bonds, hinges) and
//! contacts, so the ordering works on vertices, each vertex's three
//! coordinates kept together. The geometric dissection splits the vertices at
//! the median of their widest coordinate and numbers the boundary layer (the
//! separator) last, recursively: on the flat R = 100 sheet 26.1M nonzeros in
//! the factor against 32.9M with faer's AMD. But on a folded sheet a cut
//! through space crosses several layers, and its separators multiply: at
//! R = 100, z = 16.84 sigma, 31.2M against METIS' 25.1M (1.95e10 flops
//! against 1.23e10); METIS partitions the graph itself (`examples/fill.rs`,
//! README, Where the time goes: METIS' ordering).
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

/// The fill-reducing order of the vertices (`order[new] = old vertex`):
/// [`metis_order`], or the geometric dissection of the positions `x` where
/// METIS fails.
pub fn vertex_order(pattern: SymbolicSparseColMatRef<'_, u32>, x: &[f64]) -> Vec<u32> {
    metis_order(pattern).unwrap_or_else(|| vertex_order_with(pattern, x, LEAF))
}

/// Held while METIS runs ([`metis_order`]).
static METIS: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// METIS' nested dissection of the vertex graph (`METIS_NodeND`, default
/// options: its fixed seed makes the order a function of the pattern
/// alone); None where METIS reports an error.
pub fn metis_order(pattern: SymbolicSparseColMatRef<'_, u32>) -> Option<Vec<u32>> {
    let adj = vertex_graph(pattern);
    let nv = adj.len();
    if nv == 0 {
        return Some(Vec::new());
    }
    let mut xadj: Vec<metis_sys::idx_t> = Vec::with_capacity(nv + 1);
    let mut adjncy: Vec<metis_sys::idx_t> = Vec::with_capacity(adj.iter().map(Vec::len).sum());
    xadj.push(0);
    for a in &adj {
        adjncy.extend(a.iter().map(|&u| u as metis_sys::idx_t));
        xadj.push(metis_sys::idx_t::try_from(adjncy.len()).ok()?);
    }
    let mut n = metis_sys::idx_t::try_from(nv).ok()?;
    let (mut perm, mut iperm) = (vec![0 as metis_sys::idx_t; nv], vec![0 as metis_sys::idx_t; nv]);
    let mut options = [0 as metis_sys::idx_t; metis_sys::METIS_NOPTIONS as usize];
    // one call at a time in the process: METIS draws from GKlib's random
    // generator, whose state is a process-wide static (GKlib/random.c), and
    // re-seeds it at each call; two calls at once (the test harness's
    // threads, a library user's) raced on it and each got an order that
    // depended on the other's draws
    let _one_at_a_time = METIS.lock().unwrap_or_else(|e| e.into_inner());
    // SAFETY: the arrays have the lengths METIS_NodeND reads and writes (n + 1
    // offsets, their adjacency, n entries of each permutation, METIS_NOPTIONS
    // options), and no vertex weights are passed; no other METIS call runs.
    let status = unsafe {
        metis_sys::METIS_SetDefaultOptions(options.as_mut_ptr());
        metis_sys::METIS_NodeND(&mut n, xadj.as_mut_ptr(), adjncy.as_mut_ptr(), std::ptr::null_mut(), options.as_mut_ptr(), perm.as_mut_ptr(), iperm.as_mut_ptr())
    };
    if status != metis_sys::rstatus_et_METIS_OK {
        return None;
    }
    // perm[new] = old: the order itself, checked to be a permutation
    let order: Vec<u32> = perm.iter().map(|&v| v as u32).collect();
    let mut seen = vec![false; nv];
    for &v in &order {
        if (v as usize) >= nv || std::mem::replace(&mut seen[v as usize], true) {
            return None;
        }
    }
    Some(order)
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

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, SymmetricOrdering};
    use faer::sparse::{SparseColMat, Triplet};
    use faer::Side;

    /// An `m x m` grid of 3-dof vertices coupled to their first and second
    /// neighbours (as bonds and hinges couple a lattice), lower triangle.
    fn grid(m: usize) -> SparseColMat<u32, f64> {
        let id = |i: usize, j: usize| i * m + j;
        let mut t = Vec::new();
        for i in 0..m {
            for j in 0..m {
                let v = id(i, j);
                for a in 0..3 {
                    t.push(Triplet::new((3 * v + a) as u32, (3 * v + a) as u32, 1.0));
                }
                for (p, q) in [(i + 1, j), (i, j + 1), (i + 1, j + 1), (i + 2, j), (i, j + 2)] {
                    if p < m && q < m {
                        let u = id(p, q);
                        for a in 0..3 {
                            for b in 0..3 {
                                t.push(Triplet::new((3 * u + a) as u32, (3 * v + b) as u32, 0.1));
                            }
                        }
                    }
                }
            }
        }
        SparseColMat::try_new_from_triplets(3 * m * m, 3 * m * m, &t).unwrap()
    }

    fn factor_values(h: &SparseColMat<u32, f64>, order: &[u32]) -> usize {
        let (fwd, inv) = permutation(order);
        let perm = faer::perm::PermRef::new_checked(&fwd, &inv, fwd.len());
        factorize_symbolic_cholesky(h.symbolic(), Side::Lower, SymmetricOrdering::Custom(perm), Default::default()).unwrap().len_val()
    }

    #[test]
    fn metis_orders_a_folded_sheet_with_less_fill_than_a_cut_through_space() {
        let m = 40;
        let h = grid(m);
        // the sheet folded in two along its middle row: the halves lie 0.5
        // apart, one above the other, so a plane cut crosses both layers
        // (METIS 693,276 values in the factor, the geometric cut 977,265)
        let x: Vec<f64> = (0..m * m)
            .flat_map(|v| {
                let (i, j) = ((v / m) as f64, (v % m) as f64);
                let c = (m as f64 - 1.0) / 2.0;
                if i <= c { [i, j, 0.0] } else { [2.0 * c - i, j, 0.5] }
            })
            .collect();
        let order = metis_order(h.symbolic()).expect("METIS orders the grid");
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..(m * m) as u32).collect::<Vec<_>>(), "a permutation of the vertices");
        assert_eq!(metis_order(h.symbolic()).unwrap(), order, "the same order for the same pattern");
        assert_eq!(vertex_order(h.symbolic(), &x), order, "the solver's order is METIS'");
        let (metis, geometric) = (factor_values(&h, &order), factor_values(&h, &vertex_order_with(h.symbolic(), &x, LEAF)));
        assert!((metis as f64) < 0.8 * geometric as f64, "METIS {metis} values in the factor against the geometric dissection's {geometric}");
    }

    #[test]
    fn metis_gives_the_same_order_when_called_from_many_threads_at_once() {
        // GKlib's random state is one per process: without the lock the
        // threads' calls drew from each other's sequences
        let (small, large) = (grid(12), grid(30));
        let expected = [metis_order(small.symbolic()).unwrap(), metis_order(large.symbolic()).unwrap()];
        std::thread::scope(|s| {
            let calls: Vec<_> = (0..8)
                .map(|k| {
                    let h = if k % 2 == 0 { &small } else { &large };
                    s.spawn(move || (0..6).map(|_| metis_order(h.symbolic()).unwrap()).collect::<Vec<_>>())
                })
                .collect();
            for (k, c) in calls.into_iter().enumerate() {
                for order in c.join().unwrap() {
                    assert_eq!(order, expected[k % 2], "thread {k}: another order for the same pattern");
                }
            }
        });
    }
}
