//! `dcone bench md`: MD steps per second of the native engine against
//! LAMMPS (`fix move` + `fix nve` + `fix langevin`, the same in.md that
//! `--engine lammps` runs) on the same scene, one core each, in the same
//! run; and, given a `dcone run` directory, its wall time against the MD
//! pull over the same z range at each of the paper's three speeds (the MD
//! time extrapolated from each engine's measured time per step:
//! `md_vs_run.csv`).
use super::cli::BenchMdArgs;
use super::md::write_lammps_pull;
use crate::dynamics::pull::Pull;
use crate::io::{lammps_run, write_atomic};
use crate::scene::{build_model, Scene};
use anyhow::Context;
use std::path::PathBuf;
use std::time::Instant;

/// The tip speeds of the paper's displacement-controlled MD (sigma / tau).
pub const PAPER_SPEEDS: [f64; 3] = [0.002, 0.005, 0.01];

pub fn run(a: BenchMdArgs) -> anyhow::Result<()> {
    let scenes = if a.scenes.is_empty() { vec![PathBuf::from("problems/bench/md_r50.toml")] } else { a.scenes.clone() };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut csv = String::from("scene,vertices,steps,native_s_per_step,lammps_s_per_step,native_speedup\n");
    // the last scene's time per step of each engine (NaN: not measured)
    let mut per_step = [f64::NAN; 2];
    let mut last_vertices = 0;
    for path in &scenes {
        let scene = super::md::pull_scene(Scene::from_file(path)?);
        let model = build_model(&scene);
        let x0 = model.mesh.positions.clone();
        let pull = Pull::new(&model, &scene.md, scene.sheet.spacing);
        let mut s = pull.start(&x0);
        let mut f = vec![0.0; x0.len()];
        pull.refresh(&s, &mut f);
        for _ in 0..a.steps.min(50) {
            pull.step(&mut s, &mut f);
        }
        let t0 = Instant::now();
        for _ in 0..a.steps {
            pull.step(&mut s, &mut f);
        }
        let native = t0.elapsed().as_secs_f64() / a.steps as f64;
        let lammps = if a.no_lammps || !lammps_run::lmp_available() {
            f64::NAN
        } else {
            let dir = a.out.join(path.file_stem().unwrap_or_default()).join("lammps");
            let mut spec = scene.md.clone();
            spec.dump_every = 0;
            spec.every = a.steps;
            write_lammps_pull(&scene, &spec, &model, &x0, &dir, a.steps as u64, "dcone bench md")?;
            let log = lammps_run::run_lmp(&dir, "in.md")?;
            lammps_run::loop_time(&log).map_or(f64::NAN, |t| t / a.steps as f64)
        };
        per_step = [native, lammps];
        last_vertices = model.n_vertices();
        let ratio = lammps / native;
        println!(
            "{}: {} vertices, {} steps: native {:.3e} s/step, LAMMPS {:.3e} s/step: {}",
            path.display(),
            model.n_vertices(),
            a.steps,
            native,
            lammps,
            crate::commands::bench::speed_words(ratio)
        );
        csv.push_str(&format!("{},{},{},{:.6e},{:.6e},{:.4}\n", path.display(), model.n_vertices(), a.steps, native, lammps, ratio));
    }
    if let Some(dir) = &a.run {
        let text = std::fs::read_to_string(dir.join("run.json")).map_err(|e| crate::Error::io(dir.join("run.json"), e))?;
        let v: serde_json::Value = serde_json::from_str(&text)?;
        let (seconds, z) = (v["seconds_total"].as_f64().unwrap_or(f64::NAN), v["last_z"].as_f64().unwrap_or(f64::NAN));
        anyhow::ensure!(seconds > 0.0 && z > 0.0, "{}: run.json has seconds_total {seconds} and last_z {z}; a run that went down in z (last_z > 0) is needed", dir.display());
        let last = &scenes[scenes.len() - 1];
        if let Some(v) = v["vertices"].as_u64().filter(|&v| v as usize != last_vertices) {
            anyhow::bail!(
                "--run {}: the run's sheet has {v} vertices and the last scene {} has {last_vertices}: time the MD on the run's own sheet (for problems/bench/run_r100.toml, problems/bench/md_r100.toml)",
                dir.display(),
                last.display()
            );
        }
        let dt = Scene::from_file(last)?.md.dt;
        let mut table = String::from("engine,speed,md_steps,md_s_per_step,md_seconds,run_seconds,run_z,cheaper\n");
        for (engine, &t) in ["native", "lammps"].iter().zip(&per_step) {
            if !t.is_finite() {
                continue;
            }
            for speed in PAPER_SPEEDS {
                let md_steps = z / (speed * dt);
                let md_seconds = md_steps * t;
                println!(
                    "quasi-static run {}: {seconds:.1} s to z = {z:.3}; {engine} MD pull at V = {speed} over the same z: {md_steps:.3e} steps x {t:.3e} s = {md_seconds:.1} s: the quasi-static curve is {:.1}x cheaper",
                    dir.display(),
                    md_seconds / seconds
                );
                table.push_str(&format!("{engine},{speed},{md_steps:.6e},{t:.6e},{md_seconds:.6e},{seconds},{z},{:.6}\n", md_seconds / seconds));
            }
        }
        // the line md_bench.csv has always ended with: the native engine at the slowest speed
        let (speed, md_seconds) = (PAPER_SPEEDS[0], z / (PAPER_SPEEDS[0] * dt) * per_step[0]);
        csv.push_str(&format!("# quasi-static {seconds} s to z = {z}; MD at V = {speed}: {md_seconds} s (extrapolated); ratio {}\n", md_seconds / seconds));
        write_atomic(&a.out.join("md_vs_run.csv"), &table)?;
        println!("wrote {}/md_vs_run.csv", a.out.display());
    }
    write_atomic(&a.out.join("md_bench.csv"), &csv)?;
    println!("wrote {}/md_bench.csv", a.out.display());
    Ok(())
}
