//! Scene files (`problems/*.toml`): what the sheet is, where it starts, and
//! which physics is switched on. A section that is absent is a term that is
//! off and costs nothing. Unknown keys are rejected; every value is checked
//! with an error that names the field, the value and the allowed range.
pub mod build;
pub mod spec;
pub mod validate;

pub use build::{build_model, build_model_from_lammps};
pub use spec::*;

use crate::error::{Error, Result};
use std::path::Path;

impl Scene {
    /// Reads and validates a scene file.
    pub fn from_file(path: &Path) -> Result<Scene> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        // every error names the file
        let scene = Scene::from_toml(&text).map_err(|e| match e {
            Error::Scene { message, .. } => Error::Scene { path: path.to_path_buf(), message },
            other => Error::Scene { path: path.to_path_buf(), message: other.to_string() },
        })?;
        Ok(scene)
    }

    /// Parses and validates a scene from TOML text.
    pub fn from_toml(text: &str) -> Result<Scene> {
        let scene: Scene =
            toml::from_str(text).map_err(|e| Error::Scene { path: "<text>".into(), message: e.to_string() })?;
        scene.validate()?;
        Ok(scene)
    }
}
