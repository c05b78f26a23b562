//! A disk cut from a triangular lattice.
//!
//! Sites `i a1 + j a2` with `a1 = d (1, 0)`, `a2 = d (1/2, sqrt(3)/2)`; every site
//! with `|r| <= R` is kept. Triangles are the lattice triangles with all three
//! corners kept. The centre site is the tip and gets index 0; the others follow
//! row by row (increasing `j`, then `i`), matching the LAMMPS reference files.
use super::topology::Topology;
use std::collections::HashMap;

/// Lattice sites of the disk in the plane, `(x, y)`, tip first, and its triangles.
pub struct DiskLattice {
    pub sites: Vec<[f64; 2]>,
    pub triangles: Vec<[usize; 3]>,
}

/// Build the lattice disk of radius `radius` and spacing `d`.
pub fn lattice_disk(radius: f64, d: f64) -> DiskLattice {
    let h = d * 3f64.sqrt() / 2.0;
    let jmax = (radius / h).floor() as i64 + 1;
    let imax = (radius / d).ceil() as i64 + jmax + 1;
    let r2max = radius * radius * (1.0 + 1e-12);
    let pos = |i: i64, j: i64| [d * (i as f64 + 0.5 * j as f64), h * j as f64];
    let mut keys: Vec<(i64, i64)> = Vec::new();
    for j in -jmax..=jmax {
        for i in -imax..=imax {
            let p = pos(i, j);
            if p[0] * p[0] + p[1] * p[1] <= r2max {
                keys.push((i, j));
            }
        }
    }
    // tip first, then row-major
    keys.sort_by_key(|&(i, j)| ((i, j) != (0, 0), j, i));
    let index: HashMap<(i64, i64), usize> = keys.iter().enumerate().map(|(n, &k)| (k, n)).collect();
    let mut triangles = Vec::new();
    for &(i, j) in &keys {
        let a = index[&(i, j)];
        if let (Some(&b), Some(&c)) = (index.get(&(i + 1, j)), index.get(&(i, j + 1))) {
            triangles.push([a, b, c]); // up triangle
        }
        if let (Some(&b), Some(&c)) = (index.get(&(i + 1, j - 1)), index.get(&(i + 1, j))) {
            triangles.push([a, b, c]); // down triangle below-right of a
        }
    }
    let sites = keys.iter().map(|&(i, j)| pos(i, j)).collect();
    DiskLattice { sites, triangles }
}

impl DiskLattice {
    pub fn topology(&self) -> Topology {
        Topology::from_triangles(self.sites.len(), self.triangles.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_match_the_lammps_reference_disk() {
        // data/lammps-cases: R = 20: 1159 vertices, 3354 bonds, 3234 dihedrals
        let disk = lattice_disk(20.0, 2f64.powf(1.0 / 6.0));
        let t = disk.topology();
        assert_eq!(disk.sites.len(), 1159);
        assert_eq!(t.bonds.len(), 3354);
        assert_eq!(t.hinges.len(), 3234);
        assert_eq!(t.euler_characteristic(), 1);
        assert_eq!(disk.sites[0], [0.0, 0.0]);
        // triangles are counter-clockwise and equilateral
        let d = 2f64.powf(1.0 / 6.0);
        for tri in &t.triangles {
            let [a, b, c] = tri.map(|v| disk.sites[v]);
            let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            assert!((area2 - d * d * 3f64.sqrt() / 2.0).abs() < 1e-12);
        }
    }
}
