//! Compressed sparse rows: for each vertex, a contiguous list of entries.
//!
//! Used for vertex adjacency (bonds, neighbour lists) and for gathering
//! per-element contributions onto vertices in a fixed order, which is what
//! makes the parallel loops give bit-identical results for any thread count.

/// Rows of `T` stored contiguously.
#[derive(Clone, Debug, Default)]
pub struct Csr<T> {
    pub start: Vec<usize>,
    pub items: Vec<T>,
}

impl<T: Clone> Csr<T> {
    /// Build from `(row, item)` pairs; within a row, items keep their input order.
    pub fn from_pairs(n_rows: usize, pairs: impl IntoIterator<Item = (usize, T)> + Clone) -> Self {
        let mut count = vec![0usize; n_rows + 1];
        for (r, _) in pairs.clone() {
            count[r + 1] += 1;
        }
        for r in 0..n_rows {
            count[r + 1] += count[r];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items: Vec<Option<T>> = vec![None; start[n_rows]];
        for (r, it) in pairs {
            items[fill[r]] = Some(it);
            fill[r] += 1;
        }
        Csr { start, items: items.into_iter().map(|x| x.expect("filled")).collect() }
    }

    /// Build from one vector per row.
    pub fn from_rows(rows: Vec<Vec<T>>) -> Self {
        let mut start = Vec::with_capacity(rows.len() + 1);
        start.push(0);
        let mut items = Vec::with_capacity(rows.iter().map(|r| r.len()).sum());
        for r in rows {
            items.extend(r);
            start.push(items.len());
        }
        Csr { start, items }
    }
}

impl<T> Csr<T> {
    pub fn n_rows(&self) -> usize {
        self.start.len().saturating_sub(1)
    }
    #[inline(always)]
    pub fn row(&self, r: usize) -> &[T] {
        &self.items[self.start[r]..self.start[r + 1]]
    }
    pub fn len(&self) -> usize {
        self.items.len()
    }
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}
