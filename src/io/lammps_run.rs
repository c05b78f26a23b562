//! Running `lmp` on an exported directory and reading back what it printed.
use crate::error::{Error, Result};
use std::collections::HashMap;
use std::path::Path;
use std::process::Command;

/// The name of the LAMMPS binary (`DCONE_LMP` overrides `lmp`).
pub fn lmp_binary() -> String {
    std::env::var("DCONE_LMP").unwrap_or_else(|_| "lmp".to_string())
}

/// True when the LAMMPS binary can be started.
pub fn lmp_available() -> bool {
    Command::new(lmp_binary()).arg("-h").output().map(|o| o.status.success()).unwrap_or(false)
}

/// Runs `lmp -in script` in `dir` on one rank; returns the log text.
pub fn run_lmp(dir: &Path, script: &str) -> Result<String> {
    let (log, err) = run_lmp_keep_log(dir, script)?;
    match err {
        Some(e) => Err(e),
        None => Ok(log),
    }
}

/// `lmp -in script` in `dir`, on `ranks` MPI ranks (`mpirun -np N lmp`;
/// `DCONE_MPIRUN` overrides `mpirun`) or on one; returns the log text.
pub fn run_lmp_ranks(dir: &Path, script: &str, ranks: Option<usize>) -> Result<String> {
    let Some(n) = ranks else { return run_lmp(dir, script) };
    let mpirun = std::env::var("DCONE_MPIRUN").unwrap_or_else(|_| "mpirun".to_string());
    let (log, err) = launch(dir, script, &mpirun, &["-np".to_string(), n.to_string(), lmp_binary()], "install an MPI (Debian: openmpi-bin) or set DCONE_MPIRUN")?;
    match err {
        Some(e) => Err(e),
        None => Ok(log),
    }
}

/// As [`run_lmp`], but a run that LAMMPS ended with an error still returns
/// its log, with the error beside it (a failing baseline is shown failing).
pub fn run_lmp_keep_log(dir: &Path, script: &str) -> Result<(String, Option<Error>)> {
    launch(dir, script, &lmp_binary(), &[], "install LAMMPS (Debian: apt-get install lammps) or set DCONE_LMP")
}

/// `program prefix... -in script` in `dir` with LAMMPS' log in `log.lammps`;
/// the log, and the error when the run failed: LAMMPS' first ERROR line, or
/// the launcher's own complaint on stderr (mpirun writes it between lines of dashes).
fn launch(dir: &Path, script: &str, program: &str, prefix: &[String], install: &str) -> Result<(String, Option<Error>)> {
    let out = Command::new(program)
        .args(prefix)
        .args(["-in", script, "-log", "log.lammps", "-screen", "none", "-nocite"])
        .current_dir(dir)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .map_err(|e| Error::External { program: program.to_string(), message: format!("cannot start ({e}); {install}") })?;
    let log = std::fs::read_to_string(dir.join("log.lammps")).unwrap_or_default();
    if !out.status.success() || log.contains("ERROR") {
        let what = log.lines().find(|l| l.contains("ERROR")).map(str::to_string).unwrap_or_else(|| {
            let err = String::from_utf8_lossy(&out.stderr);
            let text: Vec<&str> = err.lines().map(str::trim).filter(|l| !l.is_empty() && !l.starts_with("---")).take(3).collect();
            if text.is_empty() { "no ERROR line; see the log".to_string() } else { text.join(" ") }
        });
        let e = Error::External { program: program.to_string(), message: format!("{script} failed in {}: {what}", dir.display()) };
        return Ok((log, Some(e)));
    }
    Ok((log, None))
}

/// Every thermo row of a log, as (header, rows): the blocks of one header
/// joined (WARNING lines between rows skipped), a new header starting over.
pub fn thermo_rows(log: &str) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut header: Vec<String> = Vec::new();
    let mut rows = Vec::new();
    let mut in_block = false;
    for line in log.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.first() == Some(&"Step") {
            let h: Vec<String> = t.iter().map(|s| s.to_string()).collect();
            if header != h {
                // a table with other columns starts over
                rows.clear();
            }
            header = h;
            in_block = true;
            continue;
        }
        if in_block {
            if line.starts_with("WARNING") {
                // LAMMPS prints warnings between thermo rows
                continue;
            }
            if t.len() == header.len() && t.iter().all(|v| v.parse::<f64>().is_ok()) {
                let r: Vec<f64> = t.iter().map(|v| v.parse().expect("number")).collect();
                // a run's first row repeats the previous run's last step: the newer stands
                if rows.last().map(|p: &Vec<f64>| p[0]) == Some(r[0]) {
                    rows.pop();
                }
                rows.push(r);
            } else {
                in_block = false;
            }
        }
    }
    (header, rows)
}

/// The last thermo row of a log, keyed by the column names of its header.
pub fn last_thermo(log: &str) -> HashMap<String, f64> {
    let (header, rows) = thermo_rows(log);
    rows.last().map(|r| header.iter().cloned().zip(r.iter().copied()).collect()).unwrap_or_default()
}

/// The loop time (seconds) of the last run in a log.
pub fn loop_time(log: &str) -> Option<f64> {
    log.lines().filter(|l| l.starts_with("Loop time of")).last()?.split_whitespace().nth(3)?.parse().ok()
}

/// A LAMMPS dump `id type x y z fx fy fz`: id -> (position, force).
pub fn read_force_dump(path: &Path) -> Result<HashMap<usize, ([f64; 3], [f64; 3])>> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut out = HashMap::new();
    let mut in_atoms = false;
    for line in text.lines() {
        if line.starts_with("ITEM: ATOMS") {
            in_atoms = true;
            out.clear();
            continue;
        }
        if line.starts_with("ITEM:") {
            in_atoms = false;
            continue;
        }
        if in_atoms {
            let v: Vec<f64> = line.split_whitespace().filter_map(|t| t.parse().ok()).collect();
            if v.len() >= 8 {
                out.insert(v[0] as usize, ([v[2], v[3], v[4]], [v[5], v[6], v[7]]));
            }
        }
    }
    Ok(out)
}
