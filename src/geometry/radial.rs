//! Central (radial) pair potentials and their exact derivatives.
//!
//! For a pair with separation `d = x_i - x_j`, `r = |d|`, a potential `phi(r)`
//! gives the gradient on `i` as `phi'(r)/r * d` and the Hessian block
//! `H_ii = (phi'' - phi'/r)/r^2 * d d^T + phi'/r * I`, with `H_ij = -H_ii`.

/// Energy and derivatives of one pair, in the form the loops need.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct PairDerivs {
    /// phi(r)
    pub e: f64,
    /// phi'(r) / r: the gradient on `i` is `d1 * d`.
    pub d1: f64,
    /// (phi''(r) - phi'(r)/r) / r^2: the Hessian block is `c * d d^T + d1 * I`.
    pub c: f64,
}

impl PairDerivs {
    /// The Hessian block `H_ii` applied to a vector `u`.
    #[inline(always)]
    pub fn block_times(&self, d: [f64; 3], u: [f64; 3]) -> [f64; 3] {
        let s = self.c * (d[0] * u[0] + d[1] * u[1] + d[2] * u[2]);
        [s * d[0] + self.d1 * u[0], s * d[1] + self.d1 * u[1], s * d[2] + self.d1 * u[2]]
    }
    /// The Hessian block `H_ii` as a row-major 3x3 matrix.
    #[inline(always)]
    pub fn block(&self, d: [f64; 3]) -> [[f64; 3]; 3] {
        let mut m = [[0.0; 3]; 3];
        for a in 0..3 {
            for b in 0..3 {
                m[a][b] = self.c * d[a] * d[b] + if a == b { self.d1 } else { 0.0 };
            }
        }
        m
    }
}

/// Harmonic spring `1/2 k (r - r0)^2`.
#[inline(always)]
pub fn harmonic(r2: f64, k: f64, r0: f64) -> PairDerivs {
    let r = r2.sqrt();
    let inv = 1.0 / r;
    // c = (k - d1) / r^2 = k r0 / r^3: one division for both
    PairDerivs { e: 0.5 * k * (r - r0) * (r - r0), d1: k * (r - r0) * inv, c: k * r0 * inv * inv * inv }
}

/// The WCA potential: Lennard-Jones truncated at `2^(1/6) sigma` and shifted to
/// zero there, `4 eps [(s/r)^12 - (s/r)^6] - shift`.
#[derive(Copy, Clone, Debug, PartialEq)]
pub struct Wca {
    pub epsilon: f64,
    pub sigma: f64,
    /// Cutoff radius, `2^(1/6) sigma`.
    pub rc: f64,
    pub rc2: f64,
    /// `4 eps [(s/rc)^12 - (s/rc)^6]`, subtracted so that `phi(rc) = 0`
    /// (LAMMPS `pair_modify shift yes`); equals `-eps` up to rounding.
    pub shift: f64,
}

impl Wca {
    pub fn new(epsilon: f64, sigma: f64) -> Self {
        let rc = 2f64.powf(1.0 / 6.0) * sigma;
        let sr6 = (sigma / rc).powi(6);
        Wca { epsilon, sigma, rc, rc2: rc * rc, shift: 4.0 * epsilon * (sr6 * sr6 - sr6) }
    }

    /// The second derivative in r just inside the cutoff, `72 eps / rc^2`
    /// (zero beyond it: the Hessian jumps where a pair crosses the cutoff).
    pub fn cutoff_curvature(&self) -> f64 {
        let s6 = (self.sigma / self.rc).powi(6);
        4.0 * self.epsilon * (156.0 * s6 * s6 - 42.0 * s6) / self.rc2
    }

    /// Energy and derivatives at squared distance `r2`; `None` beyond the cutoff.
    #[inline(always)]
    pub fn eval(&self, r2: f64) -> Option<PairDerivs> {
        if r2 >= self.rc2 {
            return None;
        }
        let inv2 = 1.0 / r2;
        let s2 = self.sigma * self.sigma * inv2;
        let s6 = s2 * s2 * s2;
        let s12 = s6 * s6;
        let e4 = 4.0 * self.epsilon;
        let d1 = e4 * (-12.0 * s12 + 6.0 * s6) * inv2;
        let d2 = e4 * (156.0 * s12 - 42.0 * s6) * inv2;
        Some(PairDerivs { e: e4 * (s12 - s6) - self.shift, d1, c: (d2 - d1) * inv2 })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_fd(f: impl Fn(f64) -> PairDerivs, r: f64) {
        let h = 1e-6 * r;
        let p = f(r * r);
        let ep = f((r + h) * (r + h)).e;
        let em = f((r - h) * (r - h)).e;
        let dphi = (ep - em) / (2.0 * h);
        assert!((p.d1 * r - dphi).abs() <= 1e-6 * (1.0 + dphi.abs()), "phi' {} vs {}", p.d1 * r, dphi);
        let d1p = f((r + h) * (r + h)).d1 * (r + h);
        let d1m = f((r - h) * (r - h)).d1 * (r - h);
        let d2 = (d1p - d1m) / (2.0 * h);
        let d2_kernel = p.c * r * r + p.d1;
        assert!((d2_kernel - d2).abs() <= 1e-5 * (1.0 + d2.abs()), "phi'' {} vs {}", d2_kernel, d2);
    }

    #[test]
    fn harmonic_derivatives() {
        for r in [0.7, 1.1, 1.5] {
            check_fd(|r2| harmonic(r2, 5.7e5, 1.122), r);
        }
    }

    #[test]
    fn wca_derivatives_and_cutoff() {
        let w = Wca::new(100.0, 1.0);
        for r in [0.85, 0.95, 1.05, 1.12] {
            check_fd(|r2| w.eval(r2).unwrap(), r);
        }
        assert!(w.eval(w.rc2).is_none());
        assert!((w.shift + 100.0).abs() < 1e-12);
        // continuous at the cutoff: energy and force vanish
        let p = w.eval(w.rc2 * (1.0 - 1e-12)).unwrap();
        assert!(p.e.abs() < 1e-8 && p.d1.abs() < 1e-6);
    }
}
