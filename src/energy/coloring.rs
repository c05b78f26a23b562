//! Deterministic parallel scatter through element colouring.
//!
//! Elements (bonds, triangles), numbered in vertex order, are cut into blocks
//! of [`BLOCK`] consecutive elements, and the blocks are split into classes in
//! which no two blocks share a vertex (greedy colouring, once per topology;
//! with vertex-ordered elements, alternate blocks rarely touch, so two or
//! three classes suffice). Classes run one after the other; inside a class,
//! blocks run in parallel, each sequentially, adding their contributions
//! straight into the gradient, since no two blocks touch the same entry.
//! Every vertex therefore receives its contributions in a fixed order
//! whatever the number of threads, so results are bit-identical; and because
//! blocks are contiguous, memory is walked nearly sequentially (colouring
//! single elements instead costs a full sweep of the mesh per class).
use rayon::prelude::*;

/// Elements per block.
pub const BLOCK: usize = 1024;

/// Blocks of elements in class order.
#[derive(Clone, Debug, Default)]
pub struct Coloring {
    n_elements: usize,
    /// Block indices, class by class.
    order: Vec<u32>,
    class_start: Vec<usize>,
}

impl Coloring {
    /// Greedy colouring of blocks: each block takes the first class none of
    /// its vertices is in yet.
    pub fn new<const M: usize>(n_vertices: usize, elements: &[[usize; M]]) -> Self {
        let mut used: Vec<u128> = vec![0; n_vertices];
        let n_blocks = elements.len().div_ceil(BLOCK);
        let mut class = Vec::with_capacity(n_blocks);
        let mut n_classes = 0;
        for block in elements.chunks(BLOCK) {
            let mask = block.iter().flatten().fold(0u128, |m, &v| m | used[v]);
            let c = (!mask).trailing_zeros() as usize;
            assert!(c < 128, "more than 128 colour classes");
            for &v in block.iter().flatten() {
                used[v] |= 1 << c;
            }
            class.push(c);
            n_classes = n_classes.max(c + 1);
        }
        let mut class_start = vec![0usize; n_classes + 1];
        for &c in &class {
            class_start[c + 1] += 1;
        }
        for c in 0..n_classes {
            class_start[c + 1] += class_start[c];
        }
        let mut fill = class_start.clone();
        let mut order = vec![0u32; n_blocks];
        for (b, &c) in class.iter().enumerate() {
            order[fill[c]] = b as u32;
            fill[c] += 1;
        }
        Coloring { n_elements: elements.len(), order, class_start }
    }

    /// The elements of block `b`.
    fn block(&self, b: u32) -> std::ops::Range<usize> {
        let s = b as usize * BLOCK;
        s..(s + BLOCK).min(self.n_elements)
    }

    pub fn n_classes(&self) -> usize {
        self.class_start.len().saturating_sub(1)
    }

    /// Runs `f(element, sink)` over all elements, class by class; returns the
    /// deterministic sum of the values `f` returns. `f` may add to the sink
    /// only at the vertices of its own element.
    pub fn scatter(&self, out: &mut [f64], f: impl Fn(usize, &Sink) -> f64 + Sync) -> f64 {
        let sink = Sink { ptr: out.as_mut_ptr(), len: out.len() };
        let mut total = 0.0;
        for c in 0..self.n_classes() {
            let blocks = &self.order[self.class_start[c]..self.class_start[c + 1]];
            let parts: Vec<f64> = blocks.par_iter().map(|&b| self.block(b).map(|e| f(e, &sink)).sum::<f64>()).collect();
            total += parts.iter().sum::<f64>();
        }
        total
    }
}

/// Write access to the output vector during [`Coloring::scatter`].
pub struct Sink {
    ptr: *mut f64,
    len: usize,
}

// SAFETY: within one colour class no two blocks share a vertex, a block runs
// on one thread, and a closure adds only at its own element's vertices, so
// concurrent adds never touch the same entry; classes are separated by the
// join of `collect`.
unsafe impl Sync for Sink {}

impl Sink {
    /// Adds `d` to the three entries of vertex `v`. Must only be called for a
    /// vertex of the element being processed.
    #[inline(always)]
    pub fn add(&self, v: usize, d: [f64; 3]) {
        assert!(3 * v + 2 < self.len);
        // SAFETY: in bounds (checked); no other thread writes vertex `v` in
        // this class (see the `Sync` impl).
        unsafe {
            *self.ptr.add(3 * v) += d[0];
            *self.ptr.add(3 * v + 1) += d[1];
            *self.ptr.add(3 * v + 2) += d[2];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::disk::lattice_disk;

    #[test]
    fn blocks_of_a_class_share_no_vertex_and_cover_every_element() {
        let t = lattice_disk(60.0, 1.0).topology();
        let bonds: Vec<Vec<usize>> = t.bonds.iter().map(|b| b.to_vec()).collect();
        let tris: Vec<Vec<usize>> = t.triangles.iter().map(|b| b.to_vec()).collect();
        for (col, elems) in [(Coloring::new(t.n_vertices, &t.bonds), bonds), (Coloring::new(t.n_vertices, &t.triangles), tris)] {
            let mut seen = vec![false; elems.len()];
            assert!(col.order.len() > 4);
            for c in 0..col.n_classes() {
                let mut owner = std::collections::HashMap::new();
                for &b in &col.order[col.class_start[c]..col.class_start[c + 1]] {
                    for e in col.block(b) {
                        seen[e] = true;
                        for &v in &elems[e] {
                            let o = *owner.entry(v).or_insert(b);
                            assert_eq!(o, b, "class {c}: blocks {o} and {b} share vertex {v}");
                        }
                    }
                }
            }
            assert!(seen.iter().all(|&s| s));
            assert!(col.n_classes() <= 4, "{} classes", col.n_classes());
        }
    }
}
