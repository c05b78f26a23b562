//! Reading and writing files: LAMMPS data files and input scripts, force
//! listings.
pub mod lammps_data;
pub mod lammps_script;
pub mod lammps_run;
pub mod snapshot;

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `text` to `path` atomically (a temporary file, then a rename).
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    std::fs::write(&tmp, text).map_err(|e| Error::io(&tmp, e))?;
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))
}
