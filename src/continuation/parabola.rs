//! The second-order predictor past the d-cone (`run.predictor =
//! "parabola"`): the parabola `x(s) = x0 + s t + s^2 a` through the current
//! equilibrium `x0`, with its tangent `t`, and through the previous
//! equilibrium of its branch `xp`, a control `u` away (`x(u) = xp`):
//! `a = (xp - x0 - u t) / u^2`. Past the d-cone the folded sheet's flap
//! moves 12 to 25 sigma per sigma of tip z along a curved path, and the
//! tangent's straight line misses its equilibria by 0.02 to 0.07 sigma a
//! step, which costs Newton iterations and so step size.

/// The second-order term `s^2 a` of the parabola for a step `s` of the
/// control from `x0`; None where the previous equilibrium is at the same
/// control (`u = 0`).
pub fn term(x0: &[f64], t: &[f64], xp: &[f64], u: f64, s: f64) -> Option<Vec<f64>> {
    if !(u.abs() > 0.0) {
        return None;
    }
    let r = (s / u) * (s / u);
    Some(xp.iter().zip(x0).zip(t).map(|((p, x), ti)| r * (p - x - u * ti)).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_parabola_is_exact_on_a_quadratic_path_and_the_tangent_is_not() {
        // x(z) = c + b z + k z^2 per coordinate, the current point at z0 = 2,
        // the previous one at z0 - 0.3; the step to z0 + 0.5
        let (c, b, k) = ([1.0, -2.0, 0.5], [0.3, 4.0, -1.0], [2.0, -0.7, 0.05]);
        let x = |z: f64| -> Vec<f64> { (0..3).map(|i| c[i] + b[i] * z + k[i] * z * z).collect() };
        let (z0, u, s) = (2.0, -0.3, 0.5);
        let t: Vec<f64> = (0..3).map(|i| b[i] + 2.0 * k[i] * z0).collect();
        let q = term(&x(z0), &t, &x(z0 + u), u, s).unwrap();
        let want = x(z0 + s);
        for i in 0..3 {
            let linear = x(z0)[i] + s * t[i];
            assert!((linear + q[i] - want[i]).abs() < 1e-12, "{i}: {} against {}", linear + q[i], want[i]);
            assert!((linear - want[i]).abs() > 1e-3 * k[i].abs());
        }
        assert!(term(&x(z0), &t, &x(z0), 0.0, s).is_none());
    }
}
