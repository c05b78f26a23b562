//! The linear plate (Kirchhoff) under a central point load, resting on a ring.
//!
//! A plate of bending modulus `B` and Poisson ratio `nu`, radius `R`, rests on
//! a line support (the hole's ring) of radius `a = R_h < R`; the overhang
//! `a < r < R` is free. With `f = F / (8 pi B)` the axisymmetric deflection is
//! - inside, `w = f r^2 ln r + A r^2 + C` (the point load's `r^2 ln r`),
//! - outside, `w = C2 ln(r / a) + C3 (r^2 - a^2)`: no load and a free edge
//!   leave no shear force there, which removes the `r^2 ln r` term.
//!
//! The conditions: `w(a) = 0`, slope and radial moment `M_r = -B (w'' +
//! nu w' / r)` continuous at `a` (the ring carries a force, no moment), and
//! `M_r(R) = 0`. They give `C2 = -f a^2`, `C3 = C2 (1 - nu) / (2 (1 + nu) R^2)`
//! and the tip's deflection
//!
//! `z = F a^2 / (8 pi B) [1 + (1 - nu) / (2 (1 + nu)) (a / R)^2]`.
//!
//! At `R = a` this is the simply supported plate, `(3 + nu) F a^2 /
//! (16 pi (1 + nu) B)`; as `R -> infinity` the overhang's rotational
//! restraint takes it to `F a^2 / (8 pi B)`, twice the clamped plate's
//! `F a^2 / (16 pi B)` (it removes the fraction (1 - nu) / 2 of the gap
//! between simply supported and clamped).
use std::f64::consts::PI;

/// `z / F` of the plate on a ring of radius `a` with a free overhang to `r`.
pub fn ring_compliance(a: f64, r: f64, b: f64, nu: f64) -> f64 {
    a * a / (8.0 * PI * b) * (1.0 + (1.0 - nu) / (2.0 * (1.0 + nu)) * (a / r).powi(2))
}

/// `z / F` of the plate of radius `a` clamped at its edge.
pub fn clamped_compliance(a: f64, b: f64) -> f64 {
    a * a / (16.0 * PI * b)
}

/// `z / F` of the plate of radius `a` simply supported at its edge.
pub fn simply_supported_compliance(a: f64, b: f64, nu: f64) -> f64 {
    (3.0 + nu) * a * a / (16.0 * PI * (1.0 + nu) * b)
}

/// The deflection `w(r)` (positive downward, `w(a) = 0`) for load `F`.
pub fn deflection(rr: f64, force: f64, a: f64, r: f64, b: f64, nu: f64) -> f64 {
    let f = force / (8.0 * PI * b);
    let c2 = -f * a * a;
    let c3 = c2 * (1.0 - nu) / (2.0 * (1.0 + nu) * r * r);
    // inside: w = f r^2 ln r + A r^2 + C with A = -f (1 + ln a) + C3
    let aa = -f * (1.0 + a.ln()) + c3;
    let w = |q: f64| if q < a { f * if q > 0.0 { q * q * q.ln() } else { 0.0 } + aa * q * q - (f * a * a * a.ln() + aa * a * a) } else { c2 * (q / a).ln() + c3 * (q * q - a * a) };
    // with these constants w is already positive downward: w(0) = z
    w(rr)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn between_clamped_and_simply_supported() {
        let (a, b, nu) = (5.0, 2468.0, 1.0 / 3.0);
        let ss = simply_supported_compliance(a, b, nu);
        let cl = clamped_compliance(a, b);
        assert!((ring_compliance(a, a, b, nu) / ss - 1.0).abs() < 1e-14);
        assert!((ring_compliance(a, 1e9, b, nu) / (2.0 * cl) - 1.0).abs() < 1e-12);
        for r in [1.5 * a, 4.0 * a, 10.0 * a] {
            let c = ring_compliance(a, r, b, nu);
            assert!(c > cl && c < ss);
        }
        // the closed form is the deflection at the tip
        let r = 4.0 * a;
        assert!((deflection(0.0, 1.0, a, r, b, nu) / ring_compliance(a, r, b, nu) - 1.0).abs() < 1e-12);
    }

    /// The closed-form deflection satisfies the conditions it was derived
    /// from, checked by finite differences: zero at the ring, slope and
    /// `w''` (hence the moment) continuous there, zero moment at the edge.
    #[test]
    fn conditions_hold() {
        let (a, r, b, nu, force) = (5.0, 20.0, 2468.0, 1.0 / 3.0, 100.0);
        let w = |q: f64| deflection(q, force, a, r, b, nu);
        let h = 1e-4;
        let d1 = |q: f64, s: f64| s * (w(q + s * h) - w(q)) / h;
        let d2 = |q: f64, s: f64| (w(q + 2.0 * s * h) - 2.0 * w(q + s * h) + w(q)) / (h * h);
        assert!(w(a).abs() < 1e-14);
        let scale = w(0.0).abs() / (a * a);
        assert!((d1(a, -1.0) - d1(a, 1.0)).abs() < 1e-3 * scale * a);
        assert!((d2(a, -1.0) - d2(a, 1.0)).abs() < 1e-2 * scale);
        let m = |q: f64| d2(q, -1.0) + nu * d1(q, -1.0) / q;
        assert!(m(r).abs() < 1e-2 * scale, "moment at the free edge {}", m(r));
        // the shear force: 2 pi r B d(lap w)/dr = F inside (the load), 0 outside
        let lap = |q: f64| {
            let (wp, wm, w0) = (w(q + h), w(q - h), w(q));
            (wp - 2.0 * w0 + wm) / (h * h) + (wp - wm) / (2.0 * h) / q
        };
        let shear = |q: f64| 2.0 * PI * q * b * (lap(q + 1e-2) - lap(q - 1e-2)) / 2e-2;
        assert!((shear(2.5) / force - 1.0).abs() < 1e-2, "inner shear {}", shear(2.5));
        assert!(shear(12.0).abs() < 1e-2 * force, "outer shear {}", shear(12.0));
    }
}
