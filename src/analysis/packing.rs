//! The paper's model of the moderate-packing regime (its Eqs. (e1)-(e7)):
//! past the first d-cone the energy is bending only, of a core fold and of
//! an Archimedean spiral,
//!
//! `U = B [alpha pi (1 + xi^2) ln(1 + (R - r_c) / (r_c - t (1 + xi^2)))
//!       + sqrt(pi) (1 + xi^2) ln((1 + R/t + xi^2) / (1 + r_c/t + xi^2))]`,
//!
//! `xi = z / R_h` (the paper's `xi sqrt((1 + xi^-2)(1 + xi^2))` is `1 + xi^2`),
//! and `F = dU/dz`. The core term diverges at `r_c = t (1 + xi^2)`, that is at
//! `z_c = R_h sqrt(r_c / t - 1)`. The paper fits `B` and `alpha` (with
//! `r_c = 7 d`) to its bending energy: `B = 2.463e3`, `alpha = 3.26`.
use serde::Serialize;
use std::f64::consts::PI;

/// The model's geometry: sheet radius `r`, hole radius `r_h`, core radius
/// `r_c`, thickness `t` (all in sigma).
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct Packing {
    pub r: f64,
    pub r_h: f64,
    pub r_c: f64,
    pub t: f64,
}

impl Packing {
    /// Where the core term diverges: `R_h sqrt(r_c / t - 1)`.
    pub fn z_c(&self) -> f64 {
        self.r_h * (self.r_c / self.t - 1.0).max(0.0).sqrt()
    }

    /// (core, spiral) bending energies per unit `B` at `z` (`alpha` not
    /// applied), and their z-derivatives; NaN at and past `z_c`.
    pub fn parts(&self, z: f64) -> ([f64; 2], [f64; 2]) {
        let xi = z / self.r_h;
        let g = 1.0 + xi * xi;
        let dg = 2.0 * xi / self.r_h;
        let den = self.r_c - self.t * g;
        if den <= 0.0 {
            return ([f64::NAN; 2], [f64::NAN; 2]);
        }
        let num = den + self.r - self.r_c;
        let l1 = (num / den).ln();
        // d/dz of ln(num) - ln(den), with d(den)/dz = d(num)/dz = -t dg
        let dl1 = -self.t * dg / num + self.t * dg / den;
        let (p, q) = (1.0 + self.r / self.t + xi * xi, 1.0 + self.r_c / self.t + xi * xi);
        let l2 = (p / q).ln();
        let dl2 = dg / p - dg / q;
        let core = PI * g * l1;
        let spiral = PI.sqrt() * g * l2;
        ([core, spiral], [PI * (dg * l1 + g * dl1), PI.sqrt() * (dg * l2 + g * dl2)])
    }

    /// `U(z)` for bending modulus `b` and core weight `alpha`.
    pub fn energy(&self, z: f64, b: f64, alpha: f64) -> f64 {
        let ([c, s], _) = self.parts(z);
        b * (alpha * c + s)
    }

    /// `F(z) = dU/dz`.
    pub fn force(&self, z: f64, b: f64, alpha: f64) -> f64 {
        let (_, [c, s]) = self.parts(z);
        b * (alpha * c + s)
    }

    /// `B` by least squares of `U(z)` against `u` with `alpha` given.
    pub fn fit_b(&self, z: &[f64], u: &[f64], alpha: f64) -> Option<f64> {
        let (mut gg, mut gu) = (0.0, 0.0);
        for (&z, &u) in z.iter().zip(u) {
            let ([c, s], _) = self.parts(z);
            let g = alpha * c + s;
            if g.is_finite() {
                gg += g * g;
                gu += g * u;
            }
        }
        (gg > 0.0).then(|| gu / gg)
    }

    /// The cosine of the angle between the core and the spiral terms over the
    /// points `z` (1: proportional, and then `fit` cannot tell B from alpha).
    pub fn collinearity(&self, z: &[f64]) -> f64 {
        let (mut cc, mut cs, mut ss) = (0.0, 0.0, 0.0);
        for &z in z {
            let ([c, s], _) = self.parts(z);
            if c.is_finite() && s.is_finite() {
                cc += c * c;
                cs += c * s;
                ss += s * s;
            }
        }
        cs / (cc * ss).sqrt()
    }

    /// `(B, alpha)` by least squares of `U(z)` against the energies `u`
    /// (linear in `B alpha` and `B`); `None` if fewer than 2 points lie
    /// below `z_c` or the system is singular.
    pub fn fit(&self, z: &[f64], u: &[f64]) -> Option<(f64, f64)> {
        let (mut a11, mut a12, mut a22, mut b1, mut b2, mut n) = (0.0, 0.0, 0.0, 0.0, 0.0, 0);
        for (&z, &u) in z.iter().zip(u) {
            let ([c, s], _) = self.parts(z);
            if !(c.is_finite() && s.is_finite()) {
                continue;
            }
            a11 += c * c;
            a12 += c * s;
            a22 += s * s;
            b1 += c * u;
            b2 += s * u;
            n += 1;
        }
        let det = a11 * a22 - a12 * a12;
        if n < 2 || det.abs() <= 1e-14 * a11 * a22 {
            return None;
        }
        // unknowns p = B alpha, q = B
        let p = (b1 * a22 - b2 * a12) / det;
        let q = (a11 * b2 - a12 * b1) / det;
        Some((q, p / q))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::spec::TWO_SIXTH;

    fn paper() -> Packing {
        Packing { r: 290.7, r_h: 25.0, r_c: 7.0 * TWO_SIXTH, t: 0.2 }
    }

    #[test]
    fn force_is_the_derivative_of_the_energy() {
        let m = paper();
        for z in [1.0, 10.0, 60.0, 140.0] {
            let h = 1e-4 * z;
            let fd = (m.energy(z + h, 2463.0, 3.26) - m.energy(z - h, 2463.0, 3.26)) / (2.0 * h);
            let f = m.force(z, 2463.0, 3.26);
            assert!((fd / f - 1.0).abs() < 1e-6, "z = {z}: {fd} vs {f}");
        }
    }

    #[test]
    fn diverges_at_z_c() {
        let m = paper();
        let zc = m.z_c();
        // R_h sqrt(r_c / t - 1) with r_c = 7 d, t = 0.2 sigma
        assert!((zc - 25.0 * (7.0 * TWO_SIXTH / 0.2 - 1.0f64).sqrt()).abs() < 1e-12);
        assert!(m.force(0.999 * zc, 2463.0, 3.26) > 10.0 * m.force(0.9 * zc, 2463.0, 3.26));
        assert!(m.force(1.001 * zc, 2463.0, 3.26).is_nan());
    }

    #[test]
    fn fit_recovers_its_parameters() {
        let m = paper();
        let z: Vec<f64> = (1..60).map(|k| 2.0 * k as f64).collect();
        let u: Vec<f64> = z.iter().map(|&z| m.energy(z, 2463.0, 3.26)).collect();
        let (b, alpha) = m.fit(&z, &u).unwrap();
        assert!((b / 2463.0 - 1.0).abs() < 1e-9 && (alpha / 3.26 - 1.0).abs() < 1e-9, "{b} {alpha}");
        assert!((m.fit_b(&z, &u, 3.26).unwrap() / 2463.0 - 1.0).abs() < 1e-12);
    }
}
