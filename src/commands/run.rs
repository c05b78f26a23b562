//! `dcone run`: the continuation of a scene's [run] schedule, with resume.
use super::cli::RunArgs;
use crate::continuation::output::{read_checkpoint, write_outputs};
use crate::continuation::{plots, Critical};
use crate::scene::{build_model, Scene};
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;

#[derive(Serialize)]
pub struct RunSummary {
    pub scene: String,
    /// The plots' title (`dcone plot` keeps it).
    pub title: String,
    pub out: String,
    /// `finished` or `failed`.
    pub status: String,
    pub reason: String,
    pub steps: usize,
    pub events: usize,
    /// The first loss of axisymmetry (null if none was found).
    pub symmetry_breaking: Option<Critical>,
    /// The paper's d-cone: where the stretched branch ends (null if none was found).
    pub dcone: Option<Critical>,
    pub last_force: f64,
    pub last_z: f64,
    pub vertices: usize,
    /// Wall-clock time of this invocation.
    pub seconds: f64,
    /// Wall-clock time of the run, every invocation together.
    pub seconds_total: f64,
    /// Where the time of the run's rows went, summed over the rows
    /// (`profile.csv` has one row per step; see `dcone::profile`).
    pub profile: crate::profile::Breakdown,
}

pub fn run(a: RunArgs) -> anyhow::Result<()> {
    let t0 = std::time::Instant::now();
    let scene = Scene::from_file(&a.scene)?;
    scene.run.check_ends()?;
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(a.scene.file_stem().unwrap_or_default()));
    let ck = dir.join("checkpoint.json");
    let resume = if a.resume {
        if !ck.exists() {
            anyhow::bail!("--resume: there is no {} to continue; run without --resume to start", ck.display());
        }
        let mut s = read_checkpoint(&ck)?;
        if s.scene != scene {
            let changed = scene_changes(&s.scene, &scene);
            // a finished run may be extended: a larger run.max_force or run.max_z;
            // and the tolerances of the brackets still to come may change
            let larger = |old: Option<f64>, new: Option<f64>| matches!((old, new), (Some(o), Some(n)) if n > o);
            let grows = |old: Option<f64>, new: Option<f64>| old == new || larger(old, new);
            let resumable = ["run.max_force:", "run.max_z:", "run.bifurcation_tolerance:", "run.slide_tolerance:", "run.predictor:"];
            let only_ends = changed.iter().all(|c| resumable.iter().any(|k| c.starts_with(k)))
                && grows(s.scene.run.max_force, scene.run.max_force)
                && grows(s.scene.run.max_z, scene.run.max_z);
            if !only_ends {
                anyhow::bail!(
                    "--resume: {} is not the scene of the run in {}: changed since: {}; only a larger run.max_force or run.max_z (extending a run), run.bifurcation_tolerance, run.slide_tolerance and run.predictor may change; restore the rest or start a new run with another --out",
                    a.scene.display(),
                    dir.display(),
                    changed.join("; ")
                );
            }
            // the run goes on to the new end, where the end it stopped at
            // grew (a finished run resumed with only a tolerance changed
            // stays finished)
            let (o, n) = (&s.scene.run, &scene.run);
            if s.finished.as_deref().is_some_and(|w| (w.starts_with("max_force") && larger(o.max_force, n.max_force)) || (w.starts_with("max_z") && larger(o.max_z, n.max_z))) {
                s.finished = None;
            }
            s.scene = scene.clone();
        }
        write_outputs(&dir, &s)?;
        Some(s)
    } else {
        if ck.exists() {
            anyhow::bail!("{} already holds a run (checkpoint.json): pass --resume to continue it, or choose another --out", dir.display());
        }
        None
    };
    let model = build_model(&scene);
    if resume.is_none() {
        model.check_start(&model.mesh.positions)?;
    }
    let n = model.n_vertices();
    let terminal = std::io::stderr().is_terminal() && !a.quiet;
    let title = format!("{}: R = {}, R_h = {}", a.scene.display(), scene.sheet.radius, scene.hole.as_ref().map_or(0.0, |h| h.radius));
    if !a.quiet {
    eprintln!(
        "dcone run {} ({} vertices, control {:?}, method {}){} -> {}",
        a.scene.display(),
        n,
        scene.run.control,
        scene.minimize.method.key(),
        if resume.is_some() { ", resumed" } else { "" },
        dir.display()
    );
    }
    let state = crate::continuation::run(scene, model, &dir, resume, terminal, !a.quiet)?;
    plots::write(&dir, &state.rows, &state.events, &title)?;
    let last = state.rows.last();
    let summary = RunSummary {
        scene: a.scene.display().to_string(),
        title: title.clone(),
        out: dir.display().to_string(),
        status: if state.failed { "failed" } else { "finished" }.into(),
        reason: state.finished.clone().unwrap_or_default(),
        steps: state.rows.len(),
        events: state.events.len(),
        symmetry_breaking: state.symmetry_breaking.clone(),
        dcone: state.dcone.clone(),
        last_force: last.map_or(f64::NAN, |r| r.force),
        last_z: last.map_or(f64::NAN, |r| r.z),
        vertices: n,
        seconds: t0.elapsed().as_secs_f64(),
        seconds_total: state.seconds,
        profile: state.profile.iter().fold(crate::profile::Breakdown::default(), |mut a, b| {
            a.add(b);
            a
        }),
    };
    crate::io::write_atomic(&dir.join("run.json"), &serde_json::to_string_pretty(&summary)?)?;
    if a.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!("{}: {} after {} steps ({}), {:.1} s ({:.1} s in all invocations)", summary.scene, summary.status, summary.steps, summary.reason, summary.seconds, summary.seconds_total);
        println!("  time: {}", summary.profile.line());
        let d = state.scene.sheet.spacing;
        // the bracket in the control's own variable
        let bracket = |c: &Critical| match state.scene.run.control {
            crate::scene::Control::Force => format!("F in {:.6} .. {:.6}", c.force_lo, c.force_hi),
            _ => format!("z in {:.6} .. {:.6}", c.z_lo, c.z_hi),
        };
        match &summary.symmetry_breaking {
            Some(c) => println!(
                "  symmetry breaking: F = {:.6} ({}), z = {:.6} sigma = {:.4} d, wavenumber {}, {}, branch {}",
                c.force,
                bracket(c),
                c.z,
                c.z / d,
                c.wavenumber,
                c.mechanism,
                c.branch
            ),
            None => println!("  no symmetry breaking found"),
        }
        match &summary.dcone {
            Some(c) => println!("  d-cone: F_c = {:.6} ({}), z_c = {:.6} sigma = {:.4} d, {}, wavenumber {}", c.force, bracket(c), c.z, c.z / d, c.mechanism, c.wavenumber),
            None => println!("  no d-cone found"),
        }
        for e in &state.events {
            println!("  event {:<16} step {:>5}  F {:>14.6}  z {:>10.6}", e.kind, e.step, e.force, e.z);
        }
        println!("  curve: {}/curve.csv, events: {}/events.json, plots: {}/force_z.png", summary.out, summary.out, summary.out);
    }
    if state.failed {
        std::process::exit(3);
    }
    Ok(())
}

/// The fields that differ between two scenes, as `section.field: old -> new`.
pub fn scene_changes(old: &Scene, new: &Scene) -> Vec<String> {
    fn walk(prefix: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
        match (a, b) {
            (toml::Value::Table(ta), toml::Value::Table(tb)) => {
                let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
                keys.sort();
                keys.dedup();
                for k in keys {
                    let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                    match (ta.get(k), tb.get(k)) {
                        (Some(x), Some(y)) => walk(&name, x, y, out),
                        (Some(x), None) => out.push(format!("{name}: {x} -> (absent)")),
                        (None, Some(y)) => out.push(format!("{name}: (absent) -> {y}")),
                        (None, None) => {}
                    }
                }
            }
            (x, y) if x != y => out.push(format!("{prefix}: {x} -> {y}")),
            _ => {}
        }
    }
    let (Ok(a), Ok(b)) = (toml::Value::try_from(old), toml::Value::try_from(new)) else { return vec!["(the scenes differ)".into()] };
    let mut out = Vec::new();
    walk("", &a, &b, &mut out);
    out
}
