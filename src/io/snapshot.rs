//! dcone's own snapshot: the sheet's coordinates with enough context to be
//! read back (`--from`), as JSON; coordinates round-trip exactly (serde_json
//! with `float_roundtrip`: its default parser may be off by one ulp).
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Snapshot {
    /// Always `dcone-snapshot-1`.
    pub format: String,
    pub n_vertices: usize,
    /// Tip force F at which this configuration was produced.
    pub force: f64,
    /// Sheet coordinates, `3 n_vertices` values.
    pub x: Vec<f64>,
    /// Free-form provenance (scene, method, status).
    #[serde(default)]
    pub note: String,
}

pub const FORMAT: &str = "dcone-snapshot-1";

impl Snapshot {
    pub fn new(x: &[f64], force: f64, note: String) -> Self {
        Snapshot { format: FORMAT.into(), n_vertices: x.len() / 3, force, x: x.to_vec(), note }
    }

    pub fn write(&self, path: &Path) -> Result<()> {
        let text = serde_json::to_string(self).expect("snapshot serializes");
        super::write_atomic(path, &text)
    }

    /// Reads a snapshot and checks it has `n_vertices` finite vertices.
    pub fn read(path: &Path, n_vertices: usize) -> Result<Snapshot> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let s: Snapshot = serde_json::from_str(&text)
            .map_err(|e| Error::invalid("--from", path.display(), format!("a dcone snapshot (JSON): {e}")))?;
        if s.format != FORMAT {
            return Err(Error::invalid("--from format", &s.format, FORMAT));
        }
        if s.x.len() != 3 * n_vertices || s.n_vertices != n_vertices {
            return Err(Error::invalid(
                "--from n_vertices",
                s.n_vertices,
                format!("{n_vertices} (the scene's sheet) with 3 coordinates each"),
            ));
        }
        Ok(s)
    }
}

/// A LAMMPS text dump (`id type x y z fx fy fz`) of the sheet and ring, for
/// OVITO and for comparison with LAMMPS' own dumps. `force` is `-dE/dx` of
/// the sheet (ring forces are written as 0).
pub fn lammps_dump(ids: &[usize], x: &[f64], force: &[f64], ring: &[[f64; 3]], step: usize) -> String {
    dump_frame(ids, x, Some(force), ring, step as u64)
}

/// One frame of a LAMMPS text dump of the sheet and ring: `id type x y z`,
/// with `fx fy fz` when `force` is given (ring forces written as 0).
pub fn dump_frame(ids: &[usize], x: &[f64], force: Option<&[f64]>, ring: &[[f64; 3]], step: u64) -> String {
    use std::fmt::Write as _;
    let n = x.len() / 3;
    let (lo, hi) = super::bounds(x, ring);
    let mut s = String::with_capacity(90 * (n + ring.len()));
    let _ = writeln!(s, "ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{}\nITEM: BOX BOUNDS ss ss ss", n + ring.len());
    for a in 0..3 {
        let _ = writeln!(s, "{:?} {:?}", lo[a], hi[a]);
    }
    let _ = writeln!(s, "ITEM: ATOMS id type x y z{}", if force.is_some() { " fx fy fz" } else { "" });
    for v in 0..n {
        let _ = write!(s, "{} 1 {:?} {:?} {:?}", ids[v], x[3 * v], x[3 * v + 1], x[3 * v + 2]);
        if let Some(f) = force {
            let _ = write!(s, " {:?} {:?} {:?}", f[3 * v], f[3 * v + 1], f[3 * v + 2]);
        }
        s.push('\n');
    }
    let max_id = ids.iter().copied().max().unwrap_or(0);
    for (r, p) in ring.iter().enumerate() {
        let _ = writeln!(s, "{} 2 {:?} {:?} {:?}{}", max_id + 1 + r, p[0], p[1], p[2], if force.is_some() { " 0 0 0" } else { "" });
    }
    s
}
