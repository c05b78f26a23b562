//! What a run writes to its directory: `curve.csv`, `events.json` and
//! `checkpoint.json` after every accepted step (each atomically: written,
//! then renamed), snapshots (dcone JSON, VTK, LAMMPS dump) at events and
//! every N steps, the critical mode, `run.log`; and its progress on the terminal.
use super::curve::{to_csv, Row};
use super::state::{Critical, RunState};
use crate::error::{Error, Result};
use crate::io::snapshot::{lammps_dump, Snapshot};
use crate::io::{vtk, write_atomic};
use crate::model::Model;
use crate::scene::{Control, RunSpec};
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

pub struct Output {
    pub dir: PathBuf,
    bar: Option<indicatif::ProgressBar>,
    log_file: Mutex<Option<std::fs::File>>,
    /// echo log lines to stderr
    pub verbose: bool,
    started: std::time::Instant,
}

impl Output {
    /// `progress_bar`: draw a bar (a terminal) instead of a log line per step.
    pub fn new(dir: &Path, progress_bar: bool, verbose: bool) -> Result<Output> {
        std::fs::create_dir_all(dir.join("snapshots")).map_err(|e| Error::io(dir, e))?;
        let log = std::fs::OpenOptions::new().create(true).append(true).open(dir.join("run.log")).map_err(|e| Error::io(&dir.join("run.log"), e))?;
        let bar = progress_bar.then(|| {
            let b = indicatif::ProgressBar::new(1000);
            b.set_style(
                indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40.cyan/blue}] {percent:>3}% {msg}")
                    .expect("valid template")
                    .progress_chars("=> "),
            );
            b
        });
        Ok(Output { dir: dir.to_path_buf(), bar, log_file: Mutex::new(Some(log)), verbose, started: std::time::Instant::now() })
    }

    pub fn log(&self, line: &str) {
        if let Ok(mut f) = self.log_file.lock() {
            if let Some(f) = f.as_mut() {
                let _ = writeln!(f, "{line}");
            }
        }
        if self.verbose {
            match &self.bar {
                Some(b) => b.println(line),
                None => eprintln!("{line}"),
            }
        }
    }

    pub fn progress(&self, spec: &RunSpec, row: &Row) {
        let mut frac: f64 = 0.0;
        if let (Some(f), Control::Force | Control::Arclength) = (spec.max_force, spec.control) {
            frac = frac.max((row.force - spec.start) / (f - spec.start));
        }
        if let Some(z) = spec.max_z {
            frac = frac.max(row.z / z);
        }
        let msg = format!(
            "step {} F {:.4} z {:.4} ({:.3} d) lambda_min {:.3e} {} {} it",
            row.step, row.force, row.z, row.z_over_d, row.lambda_min, row.status, row.iterations
        );
        match &self.bar {
            Some(b) => {
                b.set_position((1000.0 * frac.clamp(0.0, 1.0)) as u64);
                b.set_message(msg.clone());
            }
            None => self.log(&format!("[{:.1} s] {msg}", self.started.elapsed().as_secs_f64())),
        }
        if self.bar.is_some() {
            if let Ok(mut f) = self.log_file.lock() {
                if let Some(f) = f.as_mut() {
                    let _ = writeln!(f, "{msg}");
                }
            }
        }
    }

    pub fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish();
        }
    }

    /// A configuration as `snapshots/STEM.snapshot.json`, `.vtk` and `.dump`.
    pub fn snapshot(&self, model: &Model, x: &[f64], row: &Row, stem: &str) -> Result<()> {
        let base = self.dir.join("snapshots").join(stem);
        let note = format!("step {} F {} z {} {} branch {}", row.step, row.force, row.z, row.status, row.branch);
        Snapshot::new(x, row.force, note.clone()).write(&base.with_extension("snapshot.json"))?;
        let mut g = vec![0.0; x.len()];
        model.energies(x, Some(&mut g));
        let f: Vec<f64> = g.iter().map(|v| -v).collect();
        write_atomic(&base.with_extension("vtk"), &vtk::polydata(&note, x, &model.mesh.positions, &model.mesh.topology.triangles, Some(("force", &f))))?;
        write_atomic(&base.with_extension("dump"), &lammps_dump(&model.mesh.ids, x, &f, &model.ring, row.step))
    }

    /// The last stable configuration before a located instability and its
    /// critical mode: `STEM.snapshot.json`, `STEM_mode.snapshot.json`, `STEM_mode.vtk`.
    pub fn mode(&self, model: &Model, x: &[f64], mode: &[f64], crit: &Critical, stem: &str) -> Result<()> {
        let note = format!("{}: F {} z {} wavenumber {} ({})", crit.kind, crit.force, crit.z, crit.wavenumber, crit.mechanism);
        Snapshot::new(x, crit.force_lo, note.clone()).write(&self.dir.join(format!("{stem}.snapshot.json")))?;
        Snapshot::new(mode, crit.force, format!("critical mode (unit norm), wavenumber {}", crit.wavenumber)).write(&self.dir.join(format!("{stem}_mode.snapshot.json")))?;
        write_atomic(&self.dir.join(format!("{stem}_mode.vtk")), &vtk::polydata(&note, x, &model.mesh.positions, &model.mesh.topology.triangles, Some(("mode", mode))))
    }

    /// curve.csv, events.json, then checkpoint.json (the last rename commits the step).
    pub fn checkpoint(&self, s: &RunState) -> Result<()> {
        write_outputs(&self.dir, s)?;
        write_atomic(&self.dir.join("checkpoint.json"), &serde_json::to_string(s).expect("state serializes"))
    }
}

/// The human-readable outputs derived from a state.
pub fn write_outputs(dir: &Path, s: &RunState) -> Result<()> {
    write_atomic(&dir.join("curve.csv"), &to_csv(&s.rows))?;
    let mut profile = crate::profile::Breakdown::csv_header() + "\n";
    // (a run resumed from a checkpoint older than the profile has fewer profiles than rows)
    let first = s.rows.len().saturating_sub(s.profile.len());
    for (i, b) in s.profile.iter().enumerate() {
        profile += &b.csv_row(first + i);
        profile.push('\n');
    }
    write_atomic(&dir.join("profile.csv"), &profile)?;
    write_atomic(&dir.join("events.json"), &serde_json::to_string_pretty(&s.events).expect("events serialize"))
}

/// Reads a checkpoint written by [`Output::checkpoint`].
pub fn read_checkpoint(path: &Path) -> Result<RunState> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let s: RunState = serde_json::from_str(&text).map_err(|e| Error::invalid("--resume", path.display(), format!("a checkpoint written by dcone run: {e}")))?;
    if s.format != super::state::FORMAT {
        return Err(Error::invalid("checkpoint format", &s.format, super::state::FORMAT));
    }
    Ok(s)
}
