//! `dcone import-lammps`: LAMMPS runs made elsewhere (by `--engine lammps`,
//! by `export-lammps --protocol ...` under `mpirun`, on a cluster) into a
//! directory that every dcone analysis reads: an `in.md` log becomes an MD
//! `curve.csv` and `md.json`, an `in.force_steps` log a quasi-static
//! `curve.csv` (force, z per step), dumps are joined into `traj.dump`.
use super::cli::ImportArgs;
use super::md::{plot, rows_from_log, summary};
use crate::scene::MdSpec;
use crate::continuation::curve::{to_csv, Row};
use crate::dynamics::pull::md_csv;
use crate::io::lammps_md::{force_steps, input_value};
use crate::io::write_atomic;
use anyhow::{bail, Context};
use std::io::Write as _;

/// The quasi-static rows of a force-step log (the minimizer's equilibria;
/// what LAMMPS did not report is NaN).
pub fn rows_from_force_steps(log: &str, d: f64) -> Vec<Row> {
    force_steps(log)
        .into_iter()
        .enumerate()
        .map(|(k, (force, z))| Row {
            force,
            z,
            z_over_d: z / d,
            stretch: f64::NAN,
            bend: f64::NAN,
            self_avoid: f64::NAN,
            hole: f64::NAN,
            total: f64::NAN,
            max_force: f64::NAN,
            iterations: 0,
            lambda_min: f64::NAN,
            status: "converged".into(),
            lambda_rotation: f64::NAN,
            asymmetry: f64::NAN,
            wavenumber: 0,
            branch: "lammps".into(),
            step: k,
        })
        .collect()
}

pub fn run(a: ImportArgs) -> anyhow::Result<()> {
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut frames = 0usize;
    let mut dump: Option<std::fs::File> = None;
    let mut curves = 0;
    for p in &a.files {
        let text = std::fs::read_to_string(p).map_err(|e| crate::Error::io(p, e))?;
        if text.starts_with("ITEM: TIMESTEP") {
            let f = match dump.as_mut() {
                Some(f) => f,
                None => dump.insert(std::fs::File::create(a.out.join("traj.dump")).context("creating traj.dump")?),
            };
            f.write_all(text.as_bytes())?;
            frames += text.matches("ITEM: TIMESTEP").count();
            continue;
        }
        if curves > 0 {
            bail!("{}: a second log; import one run per --out directory", p.display());
        }
        curves += 1;
        let qs = rows_from_force_steps(&text, a.spacing);
        if !qs.is_empty() {
            write_atomic(&a.out.join("curve.csv"), &to_csv(&qs))?;
            println!("{}: {} force steps (quasi-static) -> {}/curve.csv", p.display(), qs.len(), a.out.display());
            continue;
        }
        let rows = rows_from_log(&text, a.spacing).with_context(|| format!("reading {}", p.display()))?;
        if rows.is_empty() {
            bail!("{}: no thermo rows", p.display());
        }
        write_atomic(&a.out.join("curve.csv"), &md_csv(&rows))?;
        let damp = input_value(&text, "fix thermostat", 6);
        let title = format!("{} (LAMMPS)", p.display());
        let seconds = crate::io::lammps_run::loop_time(&text).unwrap_or(f64::NAN);
        // the protocol as in.md wrote it, read back from the commands the log echoes
        let spec = MdSpec {
            velocity: input_value(&text, "fix pull tip move linear", 7).map_or(f64::NAN, |v| -v),
            dt: input_value(&text, "timestep", 1).unwrap_or(f64::NAN),
            temperature: input_value(&text, "fix thermostat", 4).unwrap_or(0.0),
            gamma: damp.map_or(0.0, |d| 1.0 / d),
            seed: input_value(&text, "fix thermostat", 7).map_or(0, |s| s as u64),
            ..MdSpec::default()
        };
        let summary = summary(&p.display().to_string(), "lammps", &spec, 0, &rows, seconds, &title);
        write_atomic(&a.out.join("md.json"), &serde_json::to_string_pretty(&summary)?)?;
        plot(&a.out, &rows, &title)?;
        println!("{}: {} MD rows (V = {}) -> {}/curve.csv, md.json, force_z.png", p.display(), rows.len(), summary.velocity, a.out.display());
    }
    if frames > 0 {
        println!("{frames} dump frames -> {}/traj.dump", a.out.display());
    }
    Ok(())
}
