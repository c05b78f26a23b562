//! Velocity Verlet with unit masses, split into its kick and drift so that
//! FIRE can mix velocities between them:
//! `v += dt/2 F(x); x += dt v; v += dt/2 F(x)`.

/// `v += (dt / 2) f`
pub fn half_kick(v: &mut [f64], f: &[f64], dt: f64) {
    for (vi, fi) in v.iter_mut().zip(f) {
        *vi += 0.5 * dt * fi;
    }
}

/// `x += dt v`
pub fn drift(x: &mut [f64], v: &[f64], dt: f64) {
    for (xi, vi) in x.iter_mut().zip(v) {
        *xi += dt * vi;
    }
}

/// One full step; `force(x, f)` overwrites `f` with the force at `x` and
/// returns the potential energy.
pub fn step(x: &mut [f64], v: &mut [f64], f: &mut [f64], dt: f64, force: &mut impl FnMut(&[f64], &mut [f64]) -> f64) -> f64 {
    half_kick(v, f, dt);
    drift(x, v, dt);
    let e = force(x, f);
    half_kick(v, f, dt);
    e
}

#[cfg(test)]
mod tests {
    #[test]
    fn harmonic_oscillator_conserves_energy() {
        let (mut x, mut v, mut f) = (vec![1.0], vec![0.0], vec![-1.0]);
        let mut force = |x: &[f64], f: &mut [f64]| {
            f[0] = -x[0];
            0.5 * x[0] * x[0]
        };
        let dt = 0.01;
        let mut e = 0.0;
        for _ in 0..(2.0 * std::f64::consts::PI / dt) as usize {
            e = super::step(&mut x, &mut v, &mut f, dt, &mut force) + 0.5 * v[0] * v[0];
        }
        assert!((e - 0.5).abs() < 1e-4, "{e}");
        assert!((x[0] - 1.0).abs() < 1e-3);
    }
}
