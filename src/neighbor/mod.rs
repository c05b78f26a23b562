//! Neighbour search for the sheet's self-avoidance: a cell list builds a
//! Verlet list with a skin, rebuilt by an explicit rule.
//!
//! Rule (LAMMPS' `neigh_modify check yes`): the list holds every non-excluded
//! pair closer than `cutoff + skin` at build time; it stays valid while no
//! vertex has moved more than `skin / 2` since, because then no pair outside
//! `cutoff + skin` can have come within `cutoff`. Rows are sorted by index, so
//! a list built at another moment gives the same sums in the same order.
pub mod cells;

use crate::csr::Csr;
use cells::CellGrid;
use rayon::prelude::*;

#[derive(Clone, Debug)]
pub struct VerletList {
    pub cutoff: f64,
    pub skin: f64,
    /// Full list: for each vertex, its neighbours `j != i` (both directions).
    pub neighbors: Csr<usize>,
    /// Positions at the last build.
    reference: Vec<f64>,
    /// Number of builds so far.
    pub builds: usize,
}

impl VerletList {
    /// An empty list that will be built on first use.
    pub fn new(cutoff: f64, skin: f64) -> Self {
        VerletList { cutoff, skin, neighbors: Csr::default(), reference: Vec::new(), builds: 0 }
    }

    /// True when `x` may contain a pair within `cutoff` that the list lacks.
    pub fn is_stale(&self, x: &[f64]) -> bool {
        if self.reference.len() != x.len() {
            return true;
        }
        let lim = 0.25 * self.skin * self.skin;
        let moved = |c: &[f64], r: &[f64]| {
            let d = [c[0] - r[0], c[1] - r[1], c[2] - r[2]];
            d[0] * d[0] + d[1] * d[1] + d[2] * d[2] > lim
        };
        x.par_chunks(3 * 1024).zip(self.reference.par_chunks(3 * 1024)).any(|(a, b)| {
            a.chunks_exact(3).zip(b.chunks_exact(3)).any(|(c, r)| moved(c, r) || !c.iter().all(|v| v.is_finite()))
        })
    }

    /// Rebuilds from `x`; `excluded[i]` lists (sorted) the partners of `i` that
    /// never interact (its bonded neighbours).
    pub fn build(&mut self, x: &[f64], excluded: &Csr<usize>) {
        let n = x.len() / 3;
        let range = self.cutoff + self.skin;
        let r2 = range * range;
        let grid = CellGrid::new(x, range);
        let rows: Vec<Vec<usize>> = (0..n)
            .into_par_iter()
            .map(|i| {
                let p = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
                let mut row = Vec::new();
                grid.for_each_near(p, |j| {
                    if j != i {
                        let d = [x[3 * j] - p[0], x[3 * j + 1] - p[1], x[3 * j + 2] - p[2]];
                        if d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < r2 && excluded.row(i).binary_search(&j).is_err() {
                            row.push(j);
                        }
                    }
                });
                row.sort_unstable();
                row
            })
            .collect();
        self.neighbors = Csr::from_rows(rows);
        self.reference = x.to_vec();
        self.builds += 1;
    }

    /// Number of distinct pairs in the list.
    pub fn n_pairs(&self) -> usize {
        self.neighbors.len() / 2
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::SplitMix64;

    #[test]
    fn list_matches_brute_force_and_rebuild_rule() {
        let mut rng = SplitMix64::new(7);
        let n = 400;
        let x: Vec<f64> = (0..3 * n).map(|_| 6.0 * rng.uniform()).collect();
        let excluded = Csr::from_rows((0..n).map(|i| if i + 1 < n { vec![i + 1] } else { vec![] }).collect());
        let mut list = VerletList::new(1.0, 0.3);
        assert!(list.is_stale(&x));
        list.build(&x, &excluded);
        for i in 0..n {
            let mut brute: Vec<usize> = (0..n)
                .filter(|&j| {
                    j != i
                        && j != i + 1
                        && (0..3).map(|a| (x[3 * i + a] - x[3 * j + a]).powi(2)).sum::<f64>() < 1.69
                })
                .collect();
            brute.sort_unstable();
            assert_eq!(list.neighbors.row(i), &brute[..], "vertex {i}");
        }
        let mut y = x.clone();
        y[0] += 0.149;
        assert!(!list.is_stale(&y));
        y[0] += 0.002;
        assert!(list.is_stale(&y));
        y[0] = f64::NAN;
        assert!(list.is_stale(&y));
    }
}
