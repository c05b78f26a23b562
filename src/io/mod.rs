//! Reading and writing files: LAMMPS data files and input scripts, force
//! listings.
pub mod lammps_data;
pub mod lammps_md;
pub mod lammps_script;
pub mod lammps_run;
pub mod snapshot;
pub mod vtk;

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `text` (or any bytes) to `path` atomically (a temporary file, then a rename).
pub fn write_atomic(path: &Path, text: impl AsRef<[u8]>) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, text.as_ref()).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}

/// Bounding box `(lo, hi)` of the sheet coordinates `x` and the ring vertices.
pub fn bounds(x: &[f64], ring: &[[f64; 3]]) -> ([f64; 3], [f64; 3]) {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in x.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).chain(ring.iter().copied()) {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

/// serde for a list of `(h, value)` pairs whose values may be NaN or
/// infinite (JSON null; read back as NaN).
pub mod nan_as_null_pairs {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer>(v: &[(f64, f64)], s: S) -> Result<S::Ok, S::Error> {
        v.iter().map(|&(h, l)| (h, l.is_finite().then_some(l))).collect::<Vec<_>>().serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<(f64, f64)>, D::Error> {
        Ok(Vec::<(f64, Option<f64>)>::deserialize(d)?.into_iter().map(|(h, l)| (h, l.unwrap_or(f64::NAN))).collect())
    }
}

/// serde for an `f64` that may be NaN (not checked, not defined): NaN is
/// written as `null` and read back from it (JSON has no NaN).
pub mod nan_as_null {
    use serde::{Deserialize, Deserializer, Serializer};
    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_nan() {
            s.serialize_none()
        } else {
            s.serialize_f64(*v)
        }
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}
