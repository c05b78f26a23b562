//! Conservative advancement (the step bound of contact solvers such as
//! IPC's): the largest fraction `s` of a step `d` from `x` along which no
//! guarded vertex pair closes more than [`FRACTION`] of its distance at `x`.
//!
//! A pair `(i, j)` at distance `r` closes by at most `t |d_i - d_j|` over
//! the part `t` of the step (at most `t |d_i|` against a fixed point), so
//! `s = min(1, min over pairs of FRACTION r / |d_i - d_j|)`. Only pairs closer
//! than `2 max|d| / FRACTION` can bind; they are found on a cell grid. A step
//! longer than [`MAX_REACH`] per vertex is bounded as if it were that long
//! (the search would otherwise cover the whole sheet): such steps are
//! always cut to at most `MAX_REACH`.
//!
//! With the WCA between non-bonded vertices and between the sheet and the
//! ring, a layer can only reach the other side of another one by bringing
//! some of its vertices close to the other layer's vertices; a step that
//! keeps every pair at more than half its distance cannot jump across in
//! one go, and the energy at its end sees the approach.
use crate::csr::Csr;
use crate::neighbor::cells::CellGrid;
use rayon::prelude::*;

/// No guarded pair closes more than this fraction of its distance in one step.
pub const FRACTION: f64 = 0.5;

/// Steps longer than this per vertex (sigma) are bounded as if this long.
pub const MAX_REACH: f64 = 1.0;

fn largest(d: &[f64]) -> f64 {
    d.chunks_exact(3).map(|c| (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt()).fold(0.0, f64::max)
}

/// The step cut to `MAX_REACH` per vertex (and the factor applied).
fn limited(d: &[f64]) -> (f64, f64) {
    let m = largest(d);
    if m > MAX_REACH {
        (MAX_REACH / m, MAX_REACH)
    } else {
        (1.0, m)
    }
}

/// The bound over the non-bonded pairs of the sheet (`excluded[i]`, sorted:
/// the partners of `i` that are never guarded).
pub fn sheet_pairs(x: &[f64], d: &[f64], excluded: &Csr<usize>, fraction: f64) -> f64 {
    let (cut, m) = limited(d);
    if m == 0.0 || !m.is_finite() {
        return if m == 0.0 { 1.0 } else { 0.0 };
    }
    let range = 2.0 * m / fraction;
    let grid = CellGrid::new(x, range);
    let n = x.len() / 3;
    let s = (0..n)
        .into_par_iter()
        .map(|i| {
            let (p, di) = ([x[3 * i], x[3 * i + 1], x[3 * i + 2]], [cut * d[3 * i], cut * d[3 * i + 1], cut * d[3 * i + 2]]);
            let mut s = 1.0f64;
            grid.for_each_near(p, |j| {
                if j <= i || excluded.row(i).binary_search(&j).is_ok() {
                    return;
                }
                let r = ((x[3 * j] - p[0]).powi(2) + (x[3 * j + 1] - p[1]).powi(2) + (x[3 * j + 2] - p[2]).powi(2)).sqrt();
                if r >= range {
                    return;
                }
                let rel = ((cut * d[3 * j] - di[0]).powi(2) + (cut * d[3 * j + 1] - di[1]).powi(2) + (cut * d[3 * j + 2] - di[2]).powi(2)).sqrt();
                if rel > 0.0 {
                    s = s.min(fraction * r / rel);
                }
            });
            s
        })
        .reduce(|| 1.0, f64::min);
    (s * cut).min(1.0)
}

/// The bound against fixed points (the ring), found on `grid` (built over
/// `points` with cells at least `2 MAX_REACH / fraction` wide... or any
/// size: the range is searched cell by cell).
pub fn fixed_points(x: &[f64], d: &[f64], points: &[[f64; 3]], fraction: f64) -> f64 {
    let (cut, m) = limited(d);
    if m == 0.0 || !m.is_finite() {
        return if m == 0.0 { 1.0 } else { 0.0 };
    }
    let range = m / fraction;
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    let grid = CellGrid::new(&flat, range);
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a] - range);
            hi[a] = hi[a].max(p[a] + range);
        }
    }
    let n = x.len() / 3;
    let s = (0..n)
        .into_par_iter()
        .map(|i| {
            let p = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            if (0..3).any(|a| !(p[a] > lo[a] && p[a] < hi[a])) {
                return 1.0;
            }
            let di = cut * (d[3 * i].powi(2) + d[3 * i + 1].powi(2) + d[3 * i + 2].powi(2)).sqrt();
            if di == 0.0 {
                return 1.0;
            }
            let mut s = 1.0f64;
            grid.for_each_near(p, |k| {
                let q = points[k];
                let r = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2)).sqrt();
                if r < range {
                    s = s.min(fraction * r / di);
                }
            });
            s
        })
        .reduce(|| 1.0, f64::min);
    (s * cut).min(1.0)
}

/// The bound against a circle of radius `radius` in the plane z = 0 (the
/// smooth ring): the distance of each vertex to the circle.
pub fn circle(x: &[f64], d: &[f64], radius: f64, fraction: f64) -> f64 {
    let (cut, m) = limited(d);
    if m == 0.0 || !m.is_finite() {
        return if m == 0.0 { 1.0 } else { 0.0 };
    }
    let range = m / fraction;
    let s = x
        .par_chunks_exact(3)
        .zip(d.par_chunks_exact(3))
        .map(|(p, di)| {
            let r = (p[0].hypot(p[1]) - radius).hypot(p[2]);
            let step = cut * (di[0] * di[0] + di[1] * di[1] + di[2] * di[2]).sqrt();
            if r < range && step > 0.0 {
                fraction * r / step
            } else {
                1.0
            }
        })
        .reduce(|| 1.0, f64::min);
    (s * cut).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_points_approaching_may_close_half_their_gap() {
        let x = [0.0, 0.0, 0.0, 2.0, 0.0, 0.0];
        let none = Csr::from_rows(vec![vec![], vec![]]);
        // they approach at relative speed 1 (0.5 each): half the gap of 2 is a step of 1
        let d = [0.5, 0.0, 0.0, -0.5, 0.0, 0.0];
        assert!((sheet_pairs(&x, &d, &none, 0.5) - 1.0).abs() < 1e-15);
        let d4: Vec<f64> = d.iter().map(|v| 4.0 * v).collect();
        assert!((sheet_pairs(&x, &d4, &none, 0.5) - 0.25).abs() < 1e-15);
        // bonded: not guarded (the step is only cut to MAX_REACH per vertex);
        // moving in parallel: not bounded
        let bonded = Csr::from_rows(vec![vec![1], vec![0]]);
        assert_eq!(sheet_pairs(&x, &d4, &bonded, 0.5), MAX_REACH / 2.0);
        assert_eq!(sheet_pairs(&x, &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0], &none, 0.5), 1.0);
        // a fixed point at 1 from a vertex moving 4 toward it: 1/8
        assert!((fixed_points(&x[..3], &[4.0, 0.0, 0.0], &[[1.0, 0.0, 0.0]], 0.5) - 0.125).abs() < 1e-15);
        // the circle of radius 3 is 1 from (2, 0, 0)
        assert!((circle(&x[3..], &[4.0, 0.0, 0.0], 3.0, 0.5) - 0.125).abs() < 1e-15);
    }
}
