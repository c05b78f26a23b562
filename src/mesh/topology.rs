//! Bonds and hinges derived from triangles.
use std::collections::HashMap;

/// Connectivity of a triangulated surface.
#[derive(Clone, Debug, Default)]
pub struct Topology {
    pub n_vertices: usize,
    /// Triangles, counter-clockwise in the reference plane (may be empty when
    /// the topology was read from a LAMMPS file, which has no triangles).
    pub triangles: Vec<[usize; 3]>,
    /// Bonds `(a, b)` with `a < b`, sorted.
    pub bonds: Vec<[usize; 2]>,
    /// Hinges `(i, j, k, l)`: `j-k` the shared edge, `i` and `l` opposite.
    pub hinges: Vec<[usize; 4]>,
}

impl Topology {
    /// Every triangle edge is a bond; every edge shared by two triangles is a
    /// hinge. Panics if an edge is shared by more than two triangles (not a
    /// surface).
    pub fn from_triangles(n_vertices: usize, triangles: Vec<[usize; 3]>) -> Self {
        let mut opposite: HashMap<(usize, usize), Vec<usize>> = HashMap::new();
        for t in &triangles {
            for e in 0..3 {
                let (a, b, o) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                opposite.entry((a.min(b), a.max(b))).or_default().push(o);
            }
        }
        let mut bonds: Vec<[usize; 2]> = opposite.keys().map(|&(a, b)| [a, b]).collect();
        bonds.sort_unstable();
        let mut hinges = Vec::new();
        for b in &bonds {
            let opp = &opposite[&(b[0], b[1])];
            assert!(opp.len() <= 2, "edge {:?} is shared by {} triangles", b, opp.len());
            if opp.len() == 2 {
                hinges.push([opp[0], b[0], b[1], opp[1]]);
            }
        }
        Topology { n_vertices, triangles, bonds, hinges }
    }

    /// V - E + F (1 for a disk, and for a cone, which is a disk topologically).
    pub fn euler_characteristic(&self) -> i64 {
        self.n_vertices as i64 - self.bonds.len() as i64 + self.triangles.len() as i64
    }

    /// Number of triangles containing each edge (1 on the boundary, 2 inside).
    pub fn edge_triangle_counts(&self) -> HashMap<(usize, usize), usize> {
        let mut m = HashMap::new();
        for t in &self.triangles {
            for e in 0..3 {
                let (a, b) = (t[e], t[(e + 1) % 3]);
                *m.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            }
        }
        m
    }
}
