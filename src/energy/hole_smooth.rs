//! The hole as a smooth ring: the WCA integrated along the circle of radius
//! `R_h` with the discrete ring's line density `lambda = n / (2 pi R_h)`,
//!     `U(x) = lambda R_h * integral over theta of phi(|x - c(theta)|)`.
//! It depends on a vertex only through `rho = sqrt(x^2 + y^2)` and `z`; the
//! integrand vanishes beyond the angle `theta_m` where the distance reaches the
//! cutoff, so `U = 2 lambda R_h * integral_0^theta_m phi d theta`, evaluated by
//! Gauss-Legendre quadrature on `[0, theta_m]`. Its first and second
//! derivatives in `(rho, z)` are those of the quadrature itself, computed
//! exactly with nested dual numbers (the moving end point included), then
//! mapped to Cartesian coordinates. It is exactly rotation invariant about z,
//! which the discrete ring is not.
use super::parallel;
use super::{push_block, BlockSink, Term, TermKind};
use crate::geometry::radial::Wca;
use crate::geometry::vec3::at;
use crate::geometry::{Dual, Real};

pub struct HoleSmooth {
    pub wca: Wca,
    pub radius: f64,
    /// Ring vertices per unit length.
    pub line_density: f64,
    nodes: Vec<(f64, f64)>,
}

/// Gauss-Legendre nodes and weights on `[-1, 1]`.
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let mut t = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 1.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, t);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * t * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (t * p1 - p0) / (t * t - 1.0);
            let dt = p1 / dp;
            t -= dt;
            if dt.abs() < 1e-16 {
                break;
            }
        }
        out.push((t, 2.0 / ((1.0 - t * t) * dp * dp)));
    }
    out
}

/// The derivatives of `U(rho, z)`.
#[derive(Copy, Clone, Debug, Default)]
struct Local {
    u: f64,
    ur: f64,
    uz: f64,
    urr: f64,
    urz: f64,
    uzz: f64,
}

impl HoleSmooth {
    pub fn new(radius: f64, line_density: f64, epsilon: f64, sigma: f64, quadrature: usize) -> Self {
        HoleSmooth { wca: Wca::new(epsilon, sigma), radius, line_density, nodes: gauss_legendre(quadrature) }
    }

    /// `U(rho, z)` over any scalar type.
    fn u<T: Real>(&self, rho: T, z: T) -> T {
        let rh = self.radius;
        let w = &self.wca;
        let base = rho * rho + z * z + T::cst(rh * rh);
        let cos_m = (base - T::cst(w.rc2)) / (rho * (2.0 * rh));
        if cos_m.re() >= 1.0 {
            return T::cst(0.0);
        }
        let th_m = if cos_m.re() <= -1.0 { T::cst(std::f64::consts::PI) } else { cos_m.acos() };
        let mut sum = T::cst(0.0);
        for &(t, wt) in &self.nodes {
            let th = th_m * (0.5 * (1.0 + t));
            let r2 = base - rho * th.cos() * (2.0 * rh);
            let s2 = T::cst(w.sigma * w.sigma) / r2;
            let s6 = s2 * s2 * s2;
            let phi = (s6 * s6 - s6) * (4.0 * w.epsilon) - T::cst(w.shift);
            sum += phi * wt;
        }
        // 2 lambda R_h * (theta_m / 2) * sum
        sum * th_m * (self.line_density * rh)
    }

    fn in_range(&self, p: [f64; 3]) -> Option<f64> {
        let rho = (p[0] * p[0] + p[1] * p[1]).sqrt();
        let rc = self.wca.rc;
        ((rho - self.radius).abs() < rc && p[2].abs() < rc).then_some(rho)
    }

    fn local(&self, rho: f64, z: f64, second: bool) -> Local {
        if !second {
            // first derivatives: one dual evaluation per variable
            let r = self.u(Dual::new(rho, 1.0), Dual::new(z, 0.0));
            let zz = self.u(Dual::new(rho, 0.0), Dual::new(z, 1.0));
            return Local { u: r.re, ur: r.eps, uz: zz.eps, ..Default::default() };
        }
        type D2 = Dual<Dual<f64>>;
        let hd = |a: f64, u1: f64, u2: f64| -> D2 { Dual::new(Dual::new(a, u1), Dual::new(u2, 0.0)) };
        let rr = self.u(hd(rho, 1.0, 1.0), hd(z, 0.0, 0.0));
        let rz = self.u(hd(rho, 1.0, 0.0), hd(z, 0.0, 1.0));
        let zz = self.u(hd(rho, 0.0, 0.0), hd(z, 1.0, 1.0));
        Local { u: rr.re.re, ur: rr.re.eps, uz: zz.re.eps, urr: rr.eps.eps, urz: rz.eps.eps, uzz: zz.eps.eps }
    }

    /// Cartesian gradient and Hessian of one vertex.
    fn cartesian(&self, p: [f64; 3], rho: f64, second: bool) -> (f64, [f64; 3], [[f64; 3]; 3]) {
        let l = self.local(rho, p[2], second);
        let n = [p[0] / rho, p[1] / rho, 0.0];
        let t = [-n[1], n[0], 0.0];
        let g = [l.ur * n[0], l.ur * n[1], l.uz];
        let mut h = [[0.0; 3]; 3];
        if second {
            let ez = [0.0, 0.0, 1.0];
            for a in 0..3 {
                for b in 0..3 {
                    h[a][b] = l.urr * n[a] * n[b]
                        + l.ur / rho * t[a] * t[b]
                        + l.urz * (n[a] * ez[b] + ez[a] * n[b])
                        + l.uzz * ez[a] * ez[b];
                }
            }
        }
        (l.u, g, h)
    }
}

impl Term for HoleSmooth {
    fn kind(&self) -> TermKind {
        TermKind::Hole
    }

    fn advance(&self, x: &[f64], d: &[f64], fraction: f64) -> f64 {
        crate::contact::advance::circle(x, d, self.radius, fraction)
    }

    fn energy(&self, x: &[f64]) -> f64 {
        parallel::sum(x.len() / 3, |i| {
            let p = at(x, i);
            self.in_range(p).map_or(0.0, |rho| self.u(rho, p[2]))
        })
    }

    fn vertex_energies(&self, x: &[f64], out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            let p = at(x, i);
            *o += self.in_range(p).map_or(0.0, |rho| self.u(rho, p[2]));
        }
    }

    fn energy_gradient(&self, x: &[f64], grad: &mut [f64]) -> f64 {
        parallel::per_vertex(grad, |i| {
            let p = at(x, i);
            match self.in_range(p) {
                Some(rho) => {
                    let (e, g, _) = self.cartesian(p, rho, false);
                    (e, g)
                }
                None => (0.0, [0.0; 3]),
            }
        })
    }

    fn hvp(&self, x: &[f64], v: &[f64], out: &mut [f64]) {
        parallel::per_vertex_add(out, |i| {
            let p = at(x, i);
            let Some(rho) = self.in_range(p) else { return [0.0; 3] };
            let (_, _, h) = self.cartesian(p, rho, true);
            let vi = at(v, i);
            [0, 1, 2].map(|a| h[a][0] * vi[0] + h[a][1] * vi[1] + h[a][2] * vi[2])
        });
    }

    fn hessian_blocks(&self, x: &[f64], out: &mut dyn BlockSink) {
        parallel::blocks(x.len() / 3, out, |i, out| {
            let p = at(x, i);
            if let Some(rho) = self.in_range(p) {
                let (_, _, h) = self.cartesian(p, rho, true);
                push_block(out, i, i, &h);
            }
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::energy::hole::HoleRing;
    use crate::mesh::ring::ring_positions;

    #[test]
    fn gauss_legendre_integrates_polynomials() {
        let q = gauss_legendre(12);
        let s: f64 = q.iter().map(|&(t, w)| w * t.powi(10)).sum();
        assert!((s - 2.0 / 11.0).abs() < 1e-14);
        assert!((q.iter().map(|&(_, w)| w).sum::<f64>() - 2.0).abs() < 1e-14);
    }

    #[test]
    fn smooth_ring_is_the_limit_of_the_discrete_ring() {
        // a dense discrete ring and the smooth ring of the same line density agree
        let rh = 10.0;
        let n = 20000;
        let ring = HoleRing::new(ring_positions(rh, n), 100.0, 1.0);
        let smooth = HoleSmooth::new(rh, n as f64 / (2.0 * std::f64::consts::PI * rh), 100.0, 1.0, 32);
        for p in [[10.3, 0.4, 0.7], [9.2, 1.0, -0.3], [0.0, 10.0, 0.95]] {
            let ed = ring.energy(&p);
            let es = smooth.energy(&p);
            assert!((ed - es).abs() < 1e-6 * ed.abs().max(1.0), "{p:?}: {ed} {es}");
        }
    }
}
