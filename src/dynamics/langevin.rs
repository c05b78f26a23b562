//! The Langevin integrator of `dcone md`: BAOAB (Leimkuhler and Matthews
//! 2013) with unit masses and k_B = 1,
//! `v += dt/2 f; x += dt/2 v; v = c1 v + c2 xi; x += dt/2 v; f = f(x); v += dt/2 f`,
//! `c1 = exp(-gamma dt)`, `c2 = sqrt((1 - c1^2) T)`, `xi` of unit variance
//! (see [`ornstein_uhlenbeck`]).
//! Without the thermostat (`gamma = 0`) the two half drifts are one drift and
//! the step is velocity Verlet exactly as LAMMPS' `fix nve` performs it.
//! The kernel knows nothing of the sheet: `frozen` vertices (the tip, whose
//! motion is prescribed) are left to the caller.
use super::verlet::{drift, half_kick};
use crate::rng::SplitMix64;

/// Coefficients of the O step.
#[derive(Clone, Copy, Debug)]
pub struct Thermostat {
    pub c1: f64,
    pub c2: f64,
}

impl Thermostat {
    /// `None` when the dynamics is Hamiltonian (gamma = 0).
    pub fn new(gamma: f64, temperature: f64, dt: f64) -> Option<Thermostat> {
        (gamma > 0.0).then(|| {
            let c1 = (-gamma * dt).exp();
            Thermostat { c1, c2: ((1.0 - c1 * c1) * temperature).sqrt() }
        })
    }
}

/// The O step on every coordinate: `v = c1 v + c2 xi`. As in LAMMPS'
/// `fix langevin`, `xi` is uniform with the unit variance of a standard
/// normal (`sqrt(3) (2u - 1)`): one draw per coordinate instead of a
/// logarithm and a sine, a quarter of a small sheet's step; over the
/// `1 / (gamma dt)` steps of a friction time (2e4 at the paper's values)
/// the summed noise is Gaussian. The noise is drawn in coordinate order, so
/// a seed gives the same trajectory on any thread count.
pub fn ornstein_uhlenbeck(v: &mut [f64], t: &Thermostat, rng: &mut SplitMix64) {
    let scale = t.c2 * 3f64.sqrt();
    for vi in v.iter_mut() {
        *vi = t.c1 * *vi + scale * rng.uniform_pm1();
    }
}

/// The first half of a step, up to the new positions (B A O A, or B A with
/// no thermostat); `constrain` fixes prescribed coordinates in `x` and `v`
/// before the forces are evaluated there.
pub fn first_half(x: &mut [f64], v: &mut [f64], f: &[f64], dt: f64, thermostat: Option<&Thermostat>, rng: &mut SplitMix64) {
    half_kick(v, f, dt);
    match thermostat {
        None => drift(x, v, dt),
        Some(t) => {
            drift(x, v, 0.5 * dt);
            ornstein_uhlenbeck(v, t, rng);
            drift(x, v, 0.5 * dt);
        }
    }
}

/// The second half: the kick with the forces at the new positions.
pub fn second_half(v: &mut [f64], f: &[f64], dt: f64) {
    half_kick(v, f, dt);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A harmonic oscillator under BAOAB samples x^2 exactly at T (BAOAB's
    /// configurational marginal is exact for a harmonic force).
    #[test]
    fn harmonic_oscillator_samples_the_temperature() {
        let (temperature, dt, omega2) = (0.5, 0.1, 4.0);
        let t = Thermostat::new(1.0, temperature, dt).expect("thermostat");
        let mut rng = SplitMix64::new(7);
        let (mut x, mut v) = (vec![0.0; 64], vec![0.0; 64]);
        let mut f: Vec<f64> = x.iter().map(|q| -omega2 * q).collect();
        let (mut sum, mut count) = (0.0, 0);
        for step in 0..40_000 {
            first_half(&mut x, &mut v, &f, dt, Some(&t), &mut rng);
            f.iter_mut().zip(&x).for_each(|(fi, q)| *fi = -omega2 * q);
            second_half(&mut v, &f, dt);
            if step > 1000 {
                sum += x.iter().map(|q| omega2 * q * q).sum::<f64>() / x.len() as f64;
                count += 1;
            }
        }
        let measured = sum / count as f64;
        // 64 oscillators x 39,000 steps, correlation time ~1/gamma = 10 steps: error ~ 0.5 %
        assert!((measured / temperature - 1.0).abs() < 0.03, "<omega^2 x^2> = {measured}, T = {temperature}");
    }

    #[test]
    fn no_thermostat_is_velocity_verlet() {
        let (mut x, mut v) = (vec![1.0, -0.5], vec![0.2, 0.0]);
        let (mut x2, mut v2) = (x.clone(), v.clone());
        let f = vec![-1.0, 0.5];
        let mut rng = SplitMix64::new(1);
        first_half(&mut x, &mut v, &f, 0.01, None, &mut rng);
        crate::dynamics::verlet::half_kick(&mut v2, &f, 0.01);
        crate::dynamics::verlet::drift(&mut x2, &v2, 0.01);
        assert_eq!((x, v), (x2, v2));
    }
}
