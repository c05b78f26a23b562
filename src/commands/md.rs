//! `dcone md`: the paper's displacement-controlled pull as molecular
//! dynamics, on the native integrator or on LAMMPS (`--engine lammps`,
//! `--mpi N`), with rows in `curve.csv`, a LAMMPS dump trajectory,
//! checkpoints and `--resume`.
use super::cli::{Engine, MdArgs};
use super::run::scene_changes;
use crate::dynamics::pull::{md_csv, MdRow, Pull, PullState};
use crate::io::lammps_md::md_script;
use crate::io::lammps_run::thermo_rows;
use crate::io::snapshot::{dump_frame, Snapshot};
use crate::io::{lammps_data, lammps_run, lammps_script, write_atomic};
use crate::model::Model;
use crate::plot::{line_chart, Chart, Series};
use crate::scene::{build_model, build_model_from_lammps, MdSpec, Scene};
use anyhow::{bail, Context};
use serde::{Deserialize, Serialize};
use std::io::{IsTerminal, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub const FORMAT: &str = "dcone-md-1";

/// Everything a resumed MD run needs (`checkpoint.json`).
#[derive(Serialize, Deserialize)]
pub struct MdCheckpoint {
    pub format: String,
    pub scene: Scene,
    /// The scene's [md] with the command line's overrides.
    pub spec: MdSpec,
    pub steps: u64,
    pub state: PullState,
    pub rows: Vec<MdRow>,
    /// Length of traj.dump at the checkpoint (a resume truncates to it).
    pub dump_bytes: u64,
    pub seconds: f64,
}

/// `md.json`: what was run and how long it took.
#[derive(Serialize, Deserialize, Clone, Debug)]
pub struct MdSummary {
    pub scene: String,
    pub title: String,
    /// `native` or `lammps`.
    pub engine: String,
    pub velocity: f64,
    pub dt: f64,
    pub temperature: f64,
    pub gamma: f64,
    pub seed: u64,
    pub steps: u64,
    pub rows: usize,
    pub vertices: usize,
    pub last_z: f64,
    pub last_force_avg: f64,
    /// Wall-clock time of the dynamics, every invocation together.
    pub seconds: f64,
    /// Seconds per step.
    pub seconds_per_step: f64,
}

/// The scene's [md] with the command line's overrides, validated.
fn effective_spec(scene: &Scene, a: &MdArgs) -> anyhow::Result<MdSpec> {
    let mut s = scene.md.clone();
    if let Some(v) = a.velocity {
        s.velocity = v;
    }
    if let Some(n) = a.steps {
        s.steps = Some(n);
    }
    if let Some(n) = a.every {
        s.every = n;
    }
    if let Some(n) = a.dump_every {
        s.dump_every = n;
    }
    if let Some(n) = a.seed {
        s.seed = n;
    }
    if let Some(t) = a.temperature {
        s.temperature = t;
    }
    s.validate()?;
    if s.velocity == 0.0 && s.steps.is_none() {
        bail!("md.velocity = 0 needs md.steps (or --steps): the tip never reaches md.max_z");
    }
    Ok(s)
}

/// The scene of the pull: its physics without the tip load (the tip is
/// prescribed) and without `pin_rotation` (a quasi-static device; LAMMPS'
/// pull has none).
pub fn pull_scene(mut scene: Scene) -> Scene {
    scene.load.force = 0.0;
    scene.load.pin_rotation = false;
    scene
}

/// The model of the pull at the start's coordinates.
fn md_model(a: &MdArgs) -> anyhow::Result<(Scene, Model, Vec<f64>)> {
    let scene = pull_scene(Scene::from_file(&a.scene)?);
    let model = match &a.lammps_data {
        Some(p) => build_model_from_lammps(&scene, &lammps_data::LammpsData::read(p)?)?,
        None => build_model(&scene),
    };
    let x = match &a.from {
        Some(p) => Snapshot::read(p, model.n_vertices())?.x,
        None => model.mesh.positions.clone(),
    };
    model.check_finite(&x)?;
    Ok((scene, model, x))
}

pub fn run(a: MdArgs) -> anyhow::Result<()> {
    let (scene, model, x0) = md_model(&a)?;
    let spec = effective_spec(&scene, &a)?;
    let dir = a.out.clone().unwrap_or_else(|| PathBuf::from("out").join(format!("{}_md", a.scene.file_stem().unwrap_or_default().to_string_lossy())));
    std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
    let title = format!(
        "{}: MD pull, V = {}, T = {}, R = {}, R_h = {}",
        a.scene.display(),
        spec.velocity,
        spec.temperature,
        scene.sheet.radius,
        scene.hole.as_ref().map_or(0.0, |h| h.radius)
    );
    let summary = match a.engine {
        Engine::Native => native(&a, scene, spec, &model, &x0, &dir, &title)?,
        Engine::Lammps => lammps(&a, &scene, &spec, &model, &x0, &dir, &title)?,
    };
    write_atomic(&dir.join("md.json"), &serde_json::to_string_pretty(&summary)?)?;
    if a.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "{}: {} engine, {} steps ({} rows) to z = {:.4} sigma, force_avg {:.4}; {:.1} s ({:.3e} s per step)",
            summary.scene, summary.engine, summary.steps, summary.rows, summary.last_z, summary.last_force_avg, summary.seconds, summary.seconds_per_step
        );
        println!("  curve: {0}/curve.csv, trajectory: {0}/traj.dump, plot: {0}/force_z.png", dir.display());
    }
    Ok(())
}

/// `md.json` of a run of `scene` (a path, or the log it was imported from).
pub fn summary(scene: &str, engine: &str, spec: &MdSpec, n: usize, rows: &[MdRow], seconds: f64, title: &str) -> MdSummary {
    let last = rows.last();
    let steps = last.map_or(0, |r| r.step);
    MdSummary {
        scene: scene.to_string(),
        title: title.to_string(),
        engine: engine.into(),
        velocity: spec.velocity,
        dt: spec.dt,
        temperature: spec.temperature,
        gamma: spec.gamma,
        seed: spec.seed,
        steps,
        rows: rows.len(),
        vertices: n,
        last_z: last.map_or(f64::NAN, |r| r.z),
        last_force_avg: last.map_or(f64::NAN, |r| r.force_avg),
        seconds,
        seconds_per_step: if steps > 0 { seconds / steps as f64 } else { f64::NAN },
    }
}

fn native(a: &MdArgs, scene: Scene, spec: MdSpec, model: &Model, x0: &[f64], dir: &Path, title: &str) -> anyhow::Result<MdSummary> {
    let t0 = Instant::now();
    let ck_path = dir.join("checkpoint.json");
    let pull = Pull::new(model, &spec, scene.sheet.spacing);
    let steps = spec.total_steps()?;
    let (mut state, mut rows, dump_bytes, seconds_before) = if a.resume {
        let text = std::fs::read_to_string(&ck_path).with_context(|| format!("--resume: there is no {} to continue; run without --resume to start", ck_path.display()))?;
        let ck: MdCheckpoint = serde_json::from_str(&text).with_context(|| format!("reading {}", ck_path.display()))?;
        if ck.format != FORMAT {
            bail!("{}: format {:?}, expected {FORMAT:?} (is this a `dcone run` directory?)", ck_path.display(), ck.format);
        }
        let mut changed: Vec<String> = scene_changes(&ck.scene, &scene).into_iter().filter(|c| !c.starts_with("run.") && !c.starts_with("minimize.")).collect();
        let mut old = ck.spec.clone();
        old.steps = spec.steps;
        old.max_z = spec.max_z;
        if old != spec {
            changed.push(format!("md: {:?} -> {:?}", ck.spec, spec));
        }
        if !changed.is_empty() {
            bail!("--resume: the run in {} was made with another scene or [md]: changed since: {}; only md.steps and md.max_z may change (to extend a run)", dir.display(), changed.join("; "));
        }
        if ck.state.x.len() != model.n_dof() {
            bail!("--resume: the checkpoint holds {} coordinates, the model {}", ck.state.x.len(), model.n_dof());
        }
        (ck.state, ck.rows, ck.dump_bytes, ck.seconds)
    } else {
        if ck_path.exists() {
            bail!("{} already holds an MD run (checkpoint.json): pass --resume to continue it, or choose another --out", dir.display());
        }
        model.check_start(x0)?;
        (pull.start(x0), Vec::new(), 0, 0.0)
    };
    let dump_path = dir.join("traj.dump");
    let mut dump = std::fs::OpenOptions::new().create(true).write(true).truncate(false).open(&dump_path).with_context(|| format!("opening {}", dump_path.display()))?;
    dump.set_len(dump_bytes).with_context(|| format!("truncating {}", dump_path.display()))?;
    use std::io::Seek as _;
    dump.seek(std::io::SeekFrom::End(0))?;
    let mut f = vec![0.0; model.n_dof()];
    let m0 = pull.refresh(&state, &mut f);
    if rows.is_empty() {
        rows.push(pull.row(&mut state, &m0));
        if spec.dump_every > 0 {
            dump.write_all(dump_frame(&model.mesh.ids, &state.x, None, &model.ring, 0).as_bytes())?;
        }
    }
    let terminal = std::io::stderr().is_terminal() && !a.quiet;
    let bar = terminal.then(|| {
        let b = indicatif::ProgressBar::new(steps);
        b.set_style(indicatif::ProgressStyle::with_template("{elapsed_precise} [{bar:40.cyan/blue}] {pos}/{len} steps {msg} (eta {eta})").expect("template").progress_chars("=> "));
        b.set_position(state.step.min(steps));
        b
    });
    if !a.quiet {
        eprintln!("dcone md {} ({} vertices, V = {}, dt = {}, T = {}, gamma = {}, {} steps){} -> {}", a.scene.display(), model.n_vertices(), spec.velocity, spec.dt, spec.temperature, spec.gamma, steps, if a.resume { ", resumed" } else { "" }, dir.display());
    }
    let mut last_ck = Instant::now();
    let mut last_log = Instant::now();
    let save = |state: &PullState, rows: &[MdRow], dump: &mut std::fs::File, seconds: f64| -> anyhow::Result<()> {
        dump.flush()?;
        let bytes = dump.metadata()?.len();
        write_atomic(&dir.join("curve.csv"), &md_csv(rows))?;
        let ck = MdCheckpoint { format: FORMAT.into(), scene: scene.clone(), spec: spec.clone(), steps, state: state.clone(), rows: rows.to_vec(), dump_bytes: bytes, seconds };
        write_atomic(&ck_path, &serde_json::to_string(&ck)?)?;
        Ok(())
    };
    while state.step < steps {
        let m = pull.step(&mut state, &mut f);
        if !m.force.is_finite() || !m.energies.total.is_finite() {
            save(&state, &rows, &mut dump, seconds_before + t0.elapsed().as_secs_f64())?;
            bail!(
                "the dynamics blew up at step {} (z = {:.4}): {}; try a smaller md.dt (now {})",
                state.step,
                spec.velocity * state.step as f64 * spec.dt,
                model.describe_non_finite(&state.x),
                spec.dt
            );
        }
        if spec.dump_every > 0 && state.step % spec.dump_every as u64 == 0 {
            dump.write_all(dump_frame(&model.mesh.ids, &state.x, None, &model.ring, state.step).as_bytes())?;
        }
        if state.step % spec.every as u64 == 0 || state.step == steps {
            let r = pull.row(&mut state, &m);
            let msg = format!("z {:.4} ({:.3} d) force_avg {:.4} T {:.3e}", r.z, r.z_over_d, r.force_avg, r.temperature);
            rows.push(r);
            match &bar {
                Some(b) => {
                    b.set_position(state.step);
                    b.set_message(msg);
                }
                None if !a.quiet && last_log.elapsed().as_secs_f64() > 10.0 => {
                    eprintln!("[{:.1} s] step {}/{} {msg}", t0.elapsed().as_secs_f64(), state.step, steps);
                    last_log = Instant::now();
                }
                None => {}
            }
            // every row starts from caches and forces that depend on the
            // state alone: a run resumed from any row repeats the original
            pull.refresh(&state, &mut f);
            if last_ck.elapsed().as_secs_f64() > spec.checkpoint_seconds {
                save(&state, &rows, &mut dump, seconds_before + t0.elapsed().as_secs_f64())?;
                last_ck = Instant::now();
            }
        }
    }
    let seconds = seconds_before + t0.elapsed().as_secs_f64();
    save(&state, &rows, &mut dump, seconds)?;
    if let Some(b) = bar {
        b.finish();
    }
    plot(dir, &rows, title)?;
    Ok(summary(&a.scene.display().to_string(), "native", &spec, model.n_vertices(), &rows, seconds, title))
}

/// `force_z.png` / `.svg`: the pulling force (each row and its average) and the ring's force against z.
pub fn plot(dir: &Path, rows: &[MdRow], title: &str) -> anyhow::Result<()> {
    let series = vec![
        Series::line("force (row)", rows.iter().map(|r| (r.z, r.force)).collect()),
        Series::line("force_avg", rows.iter().map(|r| (r.z, r.force_avg)).collect()),
        Series::line("hole_force_avg", rows.iter().map(|r| (r.z, r.hole_force_avg)).collect()),
    ];
    let chart = Chart { title, x_label: "z (sigma)", y_label: "F (epsilon/sigma)", log_x: false, log_y: false, legend_upper: true, x_twin: None };
    line_chart(&dir.join("force_z"), &chart, &series)?;
    Ok(())
}

/// The rows of a LAMMPS log written by `in.md`.
pub fn rows_from_log(log: &str, d: f64) -> anyhow::Result<Vec<MdRow>> {
    let (header, table) = thermo_rows(log);
    let idx = crate::io::lammps_md::md_columns(&header)?;
    let get = |r: &[f64], k: usize| idx[k].map_or(f64::NAN, |i| r[i]);
    Ok(table
        .iter()
        .map(|r| {
            let z = get(r, 2);
            MdRow {
                step: get(r, 0) as u64,
                time: get(r, 1),
                z,
                z_over_d: z / d,
                force: get(r, 3),
                force_avg: get(r, 4),
                hole_force_z: get(r, 5),
                hole_force_avg: get(r, 6),
                temperature: get(r, 7),
                stretch: get(r, 8),
                bend: get(r, 9),
                self_avoid: get(r, 10),
                hole: get(r, 11),
                kinetic: get(r, 12),
            }
        })
        .collect())
}

/// The pull as LAMMPS input in `dir`: `model.data`, `in.model`, `in.md`.
pub fn write_lammps_pull(scene: &Scene, spec: &MdSpec, model: &Model, x0: &[f64], dir: &Path, steps: u64, title: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let k = scene.stretch.as_ref().map_or(0.0, |s| s.k);
    write_atomic(&dir.join("model.data"), &lammps_data::write_data(&model.mesh, x0, &model.ring, k, title))?;
    write_atomic(&dir.join("in.model"), &lammps_script::model_script(scene, "model.data"))?;
    write_atomic(&dir.join("in.md"), &md_script(spec, x0[3 * model.tip() + 2], steps))?;
    Ok(())
}

fn lammps(a: &MdArgs, scene: &Scene, spec: &MdSpec, model: &Model, x0: &[f64], dir: &Path, title: &str) -> anyhow::Result<MdSummary> {
    if a.resume {
        bail!("--resume works with the native engine; LAMMPS runs restart with its own `read_restart` (see in.md)");
    }
    model.check_start(x0)?;
    let steps = spec.total_steps()?;
    let ldir = dir.join("lammps");
    write_lammps_pull(scene, spec, model, x0, &ldir, steps, title)?;
    if !a.quiet {
        eprintln!("dcone md {} on LAMMPS ({} steps{}) in {}", a.scene.display(), steps, a.mpi.map_or(String::new(), |n| format!(", mpirun -np {n}")), ldir.display());
    }
    let t0 = Instant::now();
    let log = lammps_run::run_lmp_ranks(&ldir, "in.md", a.mpi)?;
    let seconds = lammps_run::loop_time(&log).unwrap_or(t0.elapsed().as_secs_f64());
    let rows = rows_from_log(&log, scene.sheet.spacing)?;
    write_atomic(&dir.join("curve.csv"), &md_csv(&rows))?;
    if ldir.join("traj.dump").exists() {
        std::fs::copy(ldir.join("traj.dump"), dir.join("traj.dump")).context("copying traj.dump")?;
    }
    plot(dir, &rows, title)?;
    Ok(summary(&a.scene.display().to_string(), "lammps", spec, model.n_vertices(), &rows, seconds, title))
}
