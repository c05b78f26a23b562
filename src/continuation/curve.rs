//! One row of `curve.csv` per accepted step, and reading the file back (`dcone plot`).
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// An accepted equilibrium of the continuation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Row {
    /// Tip force F along -z (epsilon/sigma): prescribed under force control,
    /// the reaction of the sheet otherwise.
    pub force: f64,
    /// Tip displacement from the start (sigma), positive downward.
    pub z: f64,
    pub z_over_d: f64,
    pub stretch: f64,
    pub bend: f64,
    pub self_avoid: f64,
    pub hole: f64,
    /// stretch + bend + self_avoid + hole (the tip load's potential excluded).
    pub total: f64,
    /// Largest per-vertex force left by the minimizer.
    pub max_force: f64,
    pub iterations: usize,
    /// Lowest Hessian eigenvalue with the rotation about z projected out (NaN when not checked).
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_min: f64,
    /// `minimum`, `saddle`, or `converged` (stability not checked).
    pub status: String,
    #[serde(with = "crate::io::nan_as_null")]
    pub lambda_rotation: f64,
    /// Non-axisymmetric height harmonics (sigma), see `continuation::azimuthal`.
    pub asymmetry: f64,
    /// Dominant azimuthal wavenumber of the height.
    pub wavenumber: usize,
    /// The branch being followed: `symmetric`, `+mode`, `-mode`, `random`, `spontaneous`.
    pub branch: String,
    pub step: usize,
}

pub const COLUMNS: [&str; 17] = [
    "force", "z", "z_over_d", "stretch", "bend", "self_avoid", "hole", "total", "max_force", "iterations", "lambda_min", "status",
    "lambda_rotation", "asymmetry", "wavenumber", "branch", "step",
];

fn num(v: f64) -> String {
    if v.is_nan() {
        "nan".into()
    } else {
        format!("{v:.17e}")
    }
}

pub fn to_csv(rows: &[Row]) -> String {
    let mut s = COLUMNS.join(",");
    s.push('\n');
    for r in rows {
        let f = [
            num(r.force),
            num(r.z),
            num(r.z_over_d),
            num(r.stretch),
            num(r.bend),
            num(r.self_avoid),
            num(r.hole),
            num(r.total),
            num(r.max_force),
            r.iterations.to_string(),
            num(r.lambda_min),
            r.status.clone(),
            num(r.lambda_rotation),
            num(r.asymmetry),
            r.wavenumber.to_string(),
            r.branch.clone(),
            r.step.to_string(),
        ];
        s.push_str(&f.join(","));
        s.push('\n');
    }
    s
}

/// Reads `curve.csv` back.
pub fn read_csv(path: &Path) -> Result<Vec<Row>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    if header != COLUMNS {
        return Err(Error::invalid("curve.csv header", header.join(","), COLUMNS.join(",")));
    }
    let bad = |line: usize, what: &str| Error::invalid(&format!("{} line {line}", path.display()), what, "a row written by dcone run");
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let c: Vec<&str> = l.split(',').collect();
        if c.len() != 17 {
            return Err(bad(k + 2, l));
        }
        let f = |i: usize| c[i].parse::<f64>().map_err(|_| bad(k + 2, c[i]));
        let u = |i: usize| c[i].parse::<usize>().map_err(|_| bad(k + 2, c[i]));
        rows.push(Row {
            force: f(0)?,
            z: f(1)?,
            z_over_d: f(2)?,
            stretch: f(3)?,
            bend: f(4)?,
            self_avoid: f(5)?,
            hole: f(6)?,
            total: f(7)?,
            max_force: f(8)?,
            iterations: u(9)?,
            lambda_min: f(10)?,
            status: c[11].to_string(),
            lambda_rotation: f(12)?,
            asymmetry: f(13)?,
            wavenumber: u(14)?,
            branch: c[15].to_string(),
            step: u(16)?,
        });
    }
    Ok(rows)
}
