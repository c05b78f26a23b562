//! The Seung-Nelson bending hinge: `J (1 + cos phi) = J (1 - n1 . n2)`.
//!
//! A hinge is the quad `(i, j, k, l)` with `j-k` the shared edge and `i`, `l`
//! the opposite vertices (the LAMMPS dihedral order). The unit normals are
//! `n1 ~ (x_j - x_i) x (x_k - x_i)` and `n2 ~ (x_k - x_l) x (x_j - x_l)`: the two
//! triangles `(i, j, k)` and `(l, k, j)` traverse the shared edge in opposite
//! senses, so a flat quad has `n1 = n2` and zero energy, and the expression is
//! unchanged by swapping `i <-> l` or `j <-> k`. LAMMPS' `dihedral_style
//! harmonic` with `K = J, d = +1, n = 1` gives the same energy, since its
//! `cos phi = -n1 . n2` (planar trans quad: phi = 180 degrees).
//!
//! The gradient is written once over [`Real`]; evaluated on dual numbers it
//! yields the exact Hessian-vector product (see [`super::dual`]).
use super::dual::Real;
use super::vec3::{add, cross, dot, neg, scale, sub, V3};

/// Energy and gradient (with respect to `x_i, x_j, x_k, x_l`) of one hinge.
#[inline(always)]
pub fn energy_gradient<T: Real>(j_bend: f64, p: [V3<T>; 4]) -> (T, [V3<T>; 4]) {
    let [xi, xj, xk, xl] = p;
    // triangle 1: origin i, edges to j and k
    let e1 = sub(xj, xi);
    let e2 = sub(xk, xi);
    let a1 = cross(e1, e2);
    // triangle 2: origin l, edges to k and j
    let f1 = sub(xk, xl);
    let f2 = sub(xj, xl);
    let a2 = cross(f1, f2);
    let inv1 = T::cst(1.0) / dot(a1, a1).sqrt();
    let inv2 = T::cst(1.0) / dot(a2, a2).sqrt();
    let n1 = scale(a1, inv1);
    let n2 = scale(a2, inv2);
    let c = dot(n1, n2);
    let e = (T::cst(1.0) - c) * j_bend;
    // dE/da1 = -J (n2 - c n1) / |a1|, dE/da2 = -J (n1 - c n2) / |a2|
    let g1 = scale(sub(n2, scale(n1, c)), -(inv1 * j_bend));
    let g2 = scale(sub(n1, scale(n2, c)), -(inv2 * j_bend));
    // a = e1 x e2: d(a.g)/de1 = e2 x g, d(a.g)/de2 = g x e1
    let gj1 = cross(e2, g1);
    let gk1 = cross(g1, e1);
    let gk2 = cross(f2, g2);
    let gj2 = cross(g2, f1);
    let gi = neg(add(gj1, gk1));
    let gl = neg(add(gk2, gj2));
    (e, [gi, add(gj1, gj2), add(gk1, gk2), gl])
}

/// Energy only.
#[inline(always)]
pub fn energy(j_bend: f64, p: [V3<f64>; 4]) -> f64 {
    let [xi, xj, xk, xl] = p;
    let a1 = cross(sub(xj, xi), sub(xk, xi));
    let a2 = cross(sub(xk, xl), sub(xj, xl));
    let c = dot(a1, a2) / (dot(a1, a1) * dot(a2, a2)).sqrt();
    j_bend * (1.0 - c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Dual;

    fn quad() -> [V3<f64>; 4] {
        [[0.4, 1.0, 0.2], [0.0, 0.0, 0.0], [1.1, 0.05, -0.1], [0.6, -0.9, 0.5]]
    }

    #[test]
    fn flat_quad_has_zero_energy_and_labels_are_symmetric() {
        let flat = [[0.5, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, -1.0, 0.0]];
        assert!(energy(2850.0, flat).abs() < 1e-12);
        let p = quad();
        let e = energy(1.0, p);
        assert!((energy(1.0, [p[3], p[1], p[2], p[0]]) - e).abs() < 1e-14);
        assert!((energy(1.0, [p[0], p[2], p[1], p[3]]) - e).abs() < 1e-14);
        // a right-angle fold: phi = 90 degrees, energy J
        let fold = [[0.5, 1.0, 0.0], [0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.5, 0.0, 1.0]];
        assert!((energy(1.0, fold) - 1.0).abs() < 1e-14);
    }

    #[test]
    fn gradient_and_hvp_match_finite_differences() {
        let p = quad();
        let (e0, g) = energy_gradient(1.0, p);
        assert!((e0 - energy(1.0, p)).abs() < 1e-14);
        let h = 1e-6;
        for v in 0..4 {
            for a in 0..3 {
                let mut pp = p;
                let mut pm = p;
                pp[v][a] += h;
                pm[v][a] -= h;
                let fd = (energy(1.0, pp) - energy(1.0, pm)) / (2.0 * h);
                assert!((fd - g[v][a]).abs() < 1e-8, "{v} {a}: {fd} {}", g[v][a]);
            }
        }
        // directional derivative of the gradient
        let dir = [[0.3, -0.2, 0.5], [0.1, 0.7, -0.4], [-0.6, 0.2, 0.3], [0.2, 0.1, -0.9]];
        let mut pd = [[Dual::konst(0.0); 3]; 4];
        for v in 0..4 {
            for a in 0..3 {
                pd[v][a] = Dual::new(p[v][a], dir[v][a]);
            }
        }
        let (_, gd) = energy_gradient(1.0, pd);
        let mut pp = p;
        let mut pm = p;
        for v in 0..4 {
            for a in 0..3 {
                pp[v][a] += h * dir[v][a];
                pm[v][a] -= h * dir[v][a];
            }
        }
        let (_, gp) = energy_gradient(1.0, pp);
        let (_, gm) = energy_gradient(1.0, pm);
        for v in 0..4 {
            for a in 0..3 {
                let fd = (gp[v][a] - gm[v][a]) / (2.0 * h);
                assert!((fd - gd[v][a].eps).abs() < 1e-7, "{fd} {}", gd[v][a].eps);
            }
        }
    }
}
