//! The library's error type.
use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A parameter outside its allowed range.
    #[error("invalid value for `{field}`: {value} (allowed: {allowed})")]
    InvalidParameter { field: String, value: String, allowed: String },
    /// A file that could not be read or written.
    #[error("{path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    /// A scene file that is not valid TOML or has unknown or mistyped keys.
    #[error("scene {path}: {message}")]
    Scene { path: PathBuf, message: String },
    /// A malformed LAMMPS data file.
    #[error("LAMMPS data file {path}, {}: {message}", if *line == 0 { "header".to_string() } else { format!("line {line}") })]
    LammpsData { path: PathBuf, line: usize, message: String },
    /// Positions that are not finite numbers.
    #[error("non-finite coordinate {value} at vertex {vertex} (id {id}), component {component}")]
    NonFinite { vertex: usize, id: usize, component: char, value: f64 },
    /// A configuration in which the sheet passes through itself or the ring.
    #[error("the sheet passes through {what} ({context})")]
    Intersection { what: String, context: String },
    /// An external program (LAMMPS) that failed.
    #[error("{program}: {message}")]
    External { program: String, message: String },
}

pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub fn invalid(field: &str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Self {
        Error::InvalidParameter { field: field.to_string(), value: value.to_string(), allowed: allowed.into() }
    }
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }
}
