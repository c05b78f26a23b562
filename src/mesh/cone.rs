//! A cone of deficit angle `delta` meshed without a seam.
//!
//! The stress-free state of a cone is the flat sector of angle `2 pi - delta`
//! with its two cut edges joined. Instead of cutting a lattice sector and
//! stitching mismatched cut edges, dcone meshes the cone with the disk's own
//! lattice topology and gives it the sector's metric: a vertex at polar
//! coordinates `(r, theta)` of the lattice disk sits at `(r, c theta)` in the
//! sector, `c = 1 - delta / (2 pi)`, and a bond's rest length is the distance in
//! the glued sector,
//!     `l0^2 = r_a^2 + r_b^2 - 2 r_a r_b cos(c * wrap(theta_b - theta_a))`,
//! with `wrap` to `(-pi, pi]`. This metric is the same all the way round: the
//! join of the cut edges is nowhere in particular, so there is no seam row of
//! odd triangles, the mesh is the disk's (Euler characteristic 1, every inner
//! edge shared by two triangles), and the rest shape is flat everywhere except
//! at the apex (the tip), which carries the whole deficit. Triangles are
//! compressed azimuthally by `c` (anisotropic away from the lattice values),
//! which is the price of no seam.
use super::disk::lattice_disk;
use super::topology::Topology;
use std::f64::consts::PI;

pub struct ConeLattice {
    /// Lattice-disk sites in polar form `(r, theta)`.
    pub polar: Vec<[f64; 2]>,
    pub topology: Topology,
    /// Rest length of each bond in the sector metric.
    pub rest_lengths: Vec<f64>,
    /// `c = 1 - delta / (2 pi)`.
    pub c: f64,
}

fn wrap(a: f64) -> f64 {
    let mut a = a % (2.0 * PI);
    if a > PI {
        a -= 2.0 * PI;
    } else if a <= -PI {
        a += 2.0 * PI;
    }
    a
}

/// Rest length between `(r_a, th_a)` and `(r_b, th_b)` in the glued sector.
pub fn sector_distance(c: f64, a: [f64; 2], b: [f64; 2]) -> f64 {
    let dth = c * wrap(b[1] - a[1]);
    (a[0] * a[0] + b[0] * b[0] - 2.0 * a[0] * b[0] * dth.cos()).max(0.0).sqrt()
}

pub fn lattice_cone(radius: f64, d: f64, deficit_deg: f64) -> ConeLattice {
    let disk = lattice_disk(radius, d);
    let topology = disk.topology();
    let c = 1.0 - deficit_deg.to_radians() / (2.0 * PI);
    let polar: Vec<[f64; 2]> =
        disk.sites.iter().map(|p| [(p[0] * p[0] + p[1] * p[1]).sqrt(), p[1].atan2(p[0])]).collect();
    let rest_lengths = topology.bonds.iter().map(|b| sector_distance(c, polar[b[0]], polar[b[1]])).collect();
    ConeLattice { polar, topology, rest_lengths, c }
}

impl ConeLattice {
    /// The cone embedded in space, apex at `(0, 0, z0)` and opening upwards:
    /// a vertex at sector radius `r` sits at height `z0 + sqrt(1 - c^2) r` and
    /// at distance `c r` from the axis. Edges are chords, so bonds are
    /// shortened by a relative `O((d/r)^2)`.
    pub fn embedded(&self, z0: f64) -> Vec<f64> {
        let s = (1.0 - self.c * self.c).max(0.0).sqrt();
        let mut x = Vec::with_capacity(3 * self.polar.len());
        for &[r, th] in &self.polar {
            x.extend_from_slice(&[self.c * r * th.cos(), self.c * r * th.sin(), z0 + s * r]);
        }
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cone_mesh_is_a_closed_seam_surface() {
        let cone = lattice_cone(12.0, 1.0, 135.0);
        let t = &cone.topology;
        assert_eq!(t.euler_characteristic(), 1);
        let counts = t.edge_triangle_counts();
        // every edge has one or two triangles; inner edges (both ends off the
        // rim) have exactly two, so each is a hinge
        let rim = |v: usize| cone.polar[v][0] > 12.0 - 1.01;
        for (&(a, b), &n) in &counts {
            assert!(n == 1 || n == 2);
            if !rim(a) || !rim(b) {
                assert_eq!(n, 2, "inner edge {a}-{b} with {n} triangles");
            }
        }
        assert_eq!(t.hinges.len(), counts.values().filter(|&&n| n == 2).count());
    }

    #[test]
    fn sector_metric_is_a_cone() {
        // a ring of bonds at generator radius r has circumference 2 pi c r
        let c = 1.0 - 135f64.to_radians() / (2.0 * PI);
        let r = 50.0;
        let n = 2000;
        let mut sum = 0.0;
        for k in 0..n {
            let a = [r, -PI + 2.0 * PI * k as f64 / n as f64];
            let b = [r, -PI + 2.0 * PI * (k + 1) as f64 / n as f64];
            sum += sector_distance(c, a, b);
        }
        assert!((sum - 2.0 * PI * c * r).abs() < 1e-4 * r);
        // across the join (theta = pi <-> -pi) the distance stays small
        let dd = sector_distance(c, [r, PI - 0.001], [r, -PI + 0.001]);
        assert!((dd - 2.0 * r * (c * 0.001)).abs() < 1e-6);
        // the embedded cone has the rest lengths up to the chord error
        let cone = lattice_cone(10.0, 1.0, 135.0);
        let x = cone.embedded(0.0);
        for (b, &l0) in cone.topology.bonds.iter().zip(&cone.rest_lengths) {
            let d: f64 = (0..3).map(|a| (x[3 * b[0] + a] - x[3 * b[1] + a]).powi(2)).sum::<f64>().sqrt();
            assert!((d - l0).abs() < 0.05 * l0, "{d} {l0}");
        }
    }
}
