//! Sheet geometry: the lattice disk, the cone, the ring of the hole, and the
//! topology (bonds, triangles, hinges) derived from triangles.
pub mod cone;
pub mod disk;
pub mod mirror;
pub mod turn;
pub mod placement;
pub mod ring;
pub mod topology;

pub use topology::Topology;

/// A triangulated sheet: topology, rest lengths and positions.
#[derive(Clone, Debug)]
pub struct Mesh {
    /// Vertex positions, `3 * n` values.
    pub positions: Vec<f64>,
    pub topology: Topology,
    /// Rest length of each bond, in the order of `topology.bonds`.
    pub rest_lengths: Vec<f64>,
    /// Index of the tip (the pulled centre vertex).
    pub tip: usize,
    /// External (LAMMPS) atom id of each vertex.
    pub ids: Vec<usize>,
}

impl Mesh {
    pub fn n_vertices(&self) -> usize {
        self.positions.len() / 3
    }
}
