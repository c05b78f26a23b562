//! The sheet's state turned about the tip's axis, on the lattice:
//! `x'(X) = R x(R^-1 X)` with `R` the rotation by an angle about z,
//! `x(R^-1 X)` interpolated linearly in the lattice triangle around
//! `R^-1 X` (`R^-1 X` is no vertex unless the angle is a multiple of 60
//! degrees), and the field that turns a pattern against the lattice.
//!
//! A wrinkle of wavenumber m turned by 180/m degrees has its sign
//! reversed; on the six-fold lattice that is the other of its two
//! orientations symmetric about the x axis (for m = 2, 0 and 30 degrees
//! against a lattice row: 90 is 30 modulo the lattice's 60). Where a
//! branch that keeps the mirror ends along the orientation mode,
//! antisymmetric about the x axis (the wrinkle sits at the maximum of its
//! orientation energy), that valley descends to the other orientation: the
//! turned state, made symmetric, is the start to minimize from
//! (`run.keep_mirror`, [`crate::continuation`]'s branch switch). A state
//! symmetric about the x axis and under the turn by 360/m degrees turns
//! into a state symmetric about the x axis again, to the interpolation's
//! error.
use std::collections::HashMap;

#[derive(Clone, Debug)]
pub struct Turn {
    /// Per vertex, the three vertices of the triangle whose linear
    /// interpolation gives `x(R^-1 X)`, with their weights (summing to 1;
    /// one may be negative at the rim, where the triangle around `R^-1 X`
    /// leaves the disk and the nearest one is extrapolated from).
    stencil: Vec<[(usize, f64); 3]>,
    /// Per vertex, its lattice neighbours `(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)` where kept.
    neighbours: Vec<[Option<usize>; 4]>,
    /// The reference positions and the spacing.
    x0: Vec<f64>,
    d: f64,
    /// The turn's sine and cosine.
    sin: f64,
    cos: f64,
}

impl Turn {
    /// The turn by `angle` (radians, counter-clockwise) of the reference
    /// sheet `x0` (positions, the lattice of spacing `d` with a row along x
    /// through the origin, [`crate::mesh::disk`]); None when some vertex is
    /// off that lattice.
    pub fn of(x0: &[f64], d: f64, angle: f64) -> Option<Turn> {
        let (sin, cos) = angle.sin_cos();
        let h = d * 3f64.sqrt() / 2.0;
        // lattice coordinates (a, b) of a point: (x, y) = (d (a + b / 2), h b)
        let coords = |x: f64, y: f64| {
            let b = y / h;
            (x / d - 0.5 * b, b)
        };
        // each vertex's site (i, j)
        let mut sites: Vec<(i64, i64)> = Vec::with_capacity(x0.len() / 3);
        for c in x0.chunks_exact(3) {
            let (a, b) = coords(c[0], c[1]);
            let (i, j) = (a.round(), b.round());
            if (a - i).abs() > 1e-6 || (b - j).abs() > 1e-6 {
                return None;
            }
            sites.push((i as i64, j as i64));
        }
        let index: HashMap<(i64, i64), usize> = sites.iter().enumerate().map(|(n, &k)| (k, n)).collect();
        // the two triangles of the cell (i, j): up (i,j) (i+1,j) (i,j+1),
        // down (i+1,j) (i+1,j+1) (i,j+1); barycentric weights of the point
        // at fractional offsets (fa, fb) from the cell's corner (i, j)
        let triangle = |i: i64, j: i64, up: bool, fa: f64, fb: f64| -> Option<[(usize, f64); 3]> {
            let corner = |di: i64, dj: i64| index.get(&(i + di, j + dj)).copied();
            if up {
                Some([(corner(0, 0)?, 1.0 - fa - fb), (corner(1, 0)?, fa), (corner(0, 1)?, fb)])
            } else {
                Some([(corner(1, 0)?, 1.0 - fb), (corner(1, 1)?, fa + fb - 1.0), (corner(0, 1)?, 1.0 - fa)])
            }
        };
        let neighbours = sites.iter().map(|&(i, j)| [(i - 1, j), (i + 1, j), (i, j - 1), (i, j + 1)].map(|k| index.get(&k).copied())).collect();
        let mut stencil = Vec::with_capacity(x0.len() / 3);
        for c in x0.chunks_exact(3) {
            // R^-1 X
            let (a, b) = coords(cos * c[0] + sin * c[1], -sin * c[0] + cos * c[1]);
            let (i, j) = (a.floor() as i64, b.floor() as i64);
            let (fa, fb) = (a - i as f64, b - j as f64);
            let found = triangle(i, j, fa + fb <= 1.0, fa, fb).or_else(|| {
                // at the rim: the kept triangle of the nearby cells whose
                // centroid is nearest, extrapolated linearly
                let mut best: Option<(f64, [(usize, f64); 3])> = None;
                for di in -1..=1 {
                    for dj in -1..=1 {
                        for up in [true, false] {
                            let (ga, gb) = (a - (i + di) as f64, b - (j + dj) as f64);
                            if let Some(t) = triangle(i + di, j + dj, up, ga, gb) {
                                let (ca, cb) = if up { (1.0 / 3.0, 1.0 / 3.0) } else { (2.0 / 3.0, 2.0 / 3.0) };
                                let dist = (ga - ca).powi(2) + (gb - cb).powi(2);
                                if best.as_ref().is_none_or(|b| dist < b.0) {
                                    best = Some((dist, t));
                                }
                            }
                        }
                    }
                }
                best.map(|b| b.1)
            })?;
            stencil.push(found);
        }
        Some(Turn { stencil, neighbours, x0: x0.to_vec(), d, sin, cos })
    }

    /// `x'`: the positions `x` turned.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; x.len()];
        for (v, st) in self.stencil.iter().enumerate() {
            let mut p = [0.0; 3];
            for &(k, w) in st {
                for c in 0..3 {
                    p[c] += w * x[3 * k + c];
                }
            }
            out[3 * v] = self.cos * p[0] - self.sin * p[1];
            out[3 * v + 1] = self.sin * p[0] + self.cos * p[1];
            out[3 * v + 2] = p[2];
        }
        out
    }

    /// The field that turns the state `x`'s pattern against the lattice,
    /// per radian: `d/dphi [R_phi x(R_-phi X)]` at 0, which is
    /// `z^ x u - d u / d theta` for the displacement `u = x - x0` (the
    /// sheet's rigid rotation `z^ x x` less the material's own turn, so
    /// zero on an axisymmetric state). Lattice derivatives by central
    /// differences (one-sided at the rim). The wrinkle's orientation mode
    /// is this field, to the lattice's pull on it.
    pub fn generator(&self, x: &[f64]) -> Vec<f64> {
        let h = self.d * 3f64.sqrt() / 2.0;
        let u = |k: usize, c: usize| x[3 * k + c] - self.x0[3 * k + c];
        let mut g = vec![0.0; x.len()];
        for (v, nb) in self.neighbours.iter().enumerate() {
            // d u / d a and d u / d b (lattice coordinates)
            let diff = |lo: Option<usize>, hi: Option<usize>, c: usize| match (lo, hi) {
                (Some(l), Some(r)) => 0.5 * (u(r, c) - u(l, c)),
                (None, Some(r)) => u(r, c) - u(v, c),
                (Some(l), None) => u(v, c) - u(l, c),
                (None, None) => 0.0,
            };
            let (px, py) = (self.x0[3 * v], self.x0[3 * v + 1]);
            for c in 0..3 {
                let (da, db) = (diff(nb[0], nb[1], c), diff(nb[2], nb[3], c));
                // a = x / d - y / (2 h), b = y / h
                let (dx, dy) = (da / self.d, -da / (2.0 * h) + db / h);
                g[3 * v + c] = -(-py * dx + px * dy);
            }
            g[3 * v] -= u(v, 1);
            g[3 * v + 1] += u(v, 0);
        }
        g
    }
}

#[cfg(test)]
mod tests {
    use super::Turn;
    use crate::mesh::disk::lattice_disk;

    fn positions(radius: f64, d: f64, field: impl Fn(f64, f64) -> [f64; 3]) -> Vec<f64> {
        lattice_disk(radius, d).sites.iter().flat_map(|s| field(s[0], s[1])).collect()
    }

    #[test]
    fn a_linear_field_turns_exactly_and_a_wrinkle_turned_by_half_its_period_reverses() {
        let (radius, d) = (12.0, 1.0);
        let x0 = positions(radius, d, |x, y| [x, y, 0.0]);
        let turn = Turn::of(&x0, d, std::f64::consts::FRAC_PI_2).expect("the lattice disk");
        // the reference sheet (a linear field) is its own turn, to round-off
        let turned = turn.apply(&x0);
        let err = turned.iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "flat sheet turned off by {err:e}");
        // z = r^2 cos 2 theta / R^2 (smooth): its turn is -z, to the
        // interpolation's error (d^2 times the curvature 2 / R^2)
        let wrinkle = positions(radius, d, |x, y| [x, y, (x * x - y * y) / (radius * radius)]);
        let turned = turn.apply(&wrinkle);
        let err = turned.chunks_exact(3).zip(wrinkle.chunks_exact(3)).map(|(a, b)| (a[2] + b[2]).abs()).fold(0.0, f64::max);
        assert!(err < 2.0 * d * d / (radius * radius), "the wrinkle's turn is not its reverse: {err:e}");
        assert!(err > 0.0);
        // the generator of the wrinkle z = A r^2 cos 2 theta: -dz/dtheta =
        // 2 A r^2 sin 2 theta = 4 A x y (exact for the central differences
        // of a quadratic, one-sided at the rim)
        let g = turn.generator(&wrinkle);
        let a = 1.0 / (radius * radius);
        let inner = |v: &usize| x0[3 * v].hypot(x0[3 * v + 1]) < radius - 2.0 * d;
        let err = (0..x0.len() / 3).filter(inner).map(|v| (g[3 * v + 2] - 4.0 * a * x0[3 * v] * x0[3 * v + 1]).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "generator off by {err:e}");
        assert!(turn.generator(&x0).iter().all(|v| v.abs() < 1e-12), "the flat sheet has no orientation");
        // off the lattice: none
        let mut off = x0.clone();
        off[3] += 0.1;
        assert!(Turn::of(&off, d, 1.0).is_none());
        // wavenumber 4 turned by 45 degrees: z = r^4 cos 4 theta / R^4 reversed
        let eighth = Turn::of(&x0, d, std::f64::consts::FRAC_PI_4).unwrap();
        let w4 = |x: f64, y: f64| (x.powi(4) - 6.0 * x * x * y * y + y.powi(4)) / radius.powi(4);
        let wrinkle = positions(radius, d, |x, y| [x, y, w4(x, y)]);
        let turned = eighth.apply(&wrinkle);
        let err = turned.chunks_exact(3).zip(wrinkle.chunks_exact(3)).map(|(a, b)| (a[2] + b[2]).abs()).fold(0.0, f64::max);
        assert!(err < 12.0 * d * d / (radius * radius), "the wavenumber-4 wrinkle's turn is not its reverse: {err:e}");
        // and the flat sheet turned by any angle is itself
        let err = eighth.apply(&x0).iter().zip(&x0).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 1e-12, "{err:e}");
    }
}
