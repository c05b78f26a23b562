//! A uniform grid of cells over the bounding box of a point set.
use crate::csr::Csr;

#[derive(Clone, Debug)]
pub struct CellGrid {
    origin: [f64; 3],
    cell: f64,
    dims: [usize; 3],
    /// Points of each cell, in increasing index order.
    cells: Csr<usize>,
}

impl CellGrid {
    /// Cells of edge at least `min_cell`, enlarged if the box would need far
    /// more cells than points (a stray vertex must not allocate a huge grid).
    pub fn new(x: &[f64], min_cell: f64) -> Self {
        let n = x.len() / 3;
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in x.chunks_exact(3) {
            for a in 0..3 {
                if p[a].is_finite() {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
        }
        if n == 0 || !lo[0].is_finite() {
            lo = [0.0; 3];
            hi = [0.0; 3];
        }
        let mut cell = min_cell;
        let max_cells = 8 * n + 1024;
        let dims = loop {
            let d = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / cell).floor() as usize + 1).max(1));
            if (d[0] as f64) * (d[1] as f64) * (d[2] as f64) <= max_cells as f64 {
                break d;
            }
            cell *= 1.5;
        };
        let mut grid = CellGrid { origin: lo, cell, dims, cells: Csr::default() };
        let pairs: Vec<(usize, usize)> =
            x.chunks_exact(3).enumerate().filter_map(|(i, p)| grid.cell_of(p).map(|c| (c, i))).collect();
        grid.cells = Csr::from_pairs(dims[0] * dims[1] * dims[2], pairs);
        grid
    }

    fn coords(&self, p: &[f64]) -> Option<[i64; 3]> {
        let mut c = [0i64; 3];
        for a in 0..3 {
            let v = ((p[a] - self.origin[a]) / self.cell).floor();
            if !v.is_finite() {
                return None;
            }
            c[a] = v as i64;
        }
        Some(c)
    }

    fn cell_of(&self, p: &[f64]) -> Option<usize> {
        let c = self.coords(p)?;
        for a in 0..3 {
            if c[a] < 0 || c[a] >= self.dims[a] as i64 {
                return None;
            }
        }
        Some(((c[2] as usize * self.dims[1]) + c[1] as usize) * self.dims[0] + c[0] as usize)
    }

    /// Calls `f` for every point in the 27 cells around `p` (a superset of the
    /// points within one cell edge of `p`).
    #[inline]
    pub fn for_each_near(&self, p: [f64; 3], mut f: impl FnMut(usize)) {
        let Some(c) = self.coords(&p) else { return };
        let lo = c.map(|v| v - 1);
        for z in lo[2].max(0)..=(c[2] + 1).min(self.dims[2] as i64 - 1) {
            for y in lo[1].max(0)..=(c[1] + 1).min(self.dims[1] as i64 - 1) {
                for x in lo[0].max(0)..=(c[0] + 1).min(self.dims[0] as i64 - 1) {
                    let k = ((z as usize * self.dims[1]) + y as usize) * self.dims[0] + x as usize;
                    for &j in self.cells.row(k) {
                        f(j);
                    }
                }
            }
        }
    }
}
