//! `dcone bench md`: MD steps per second of the native engine against
//! LAMMPS (`fix move` + `fix nve` + `fix langevin`, the same in.md that
//! `--engine lammps` runs) on the same scene, one core each, in the same
//! run; and, given a `dcone run` directory, its wall time against the MD
//! pull at V = 0.002 over the same z range (the MD time extrapolated from
//! the measured time per step).
use super::cli::BenchMdArgs;
use super::md::write_lammps_pull;
use crate::dynamics::pull::Pull;
use crate::io::{lammps_run, write_atomic};
use crate::scene::{build_model, Scene};
use anyhow::Context;
use std::path::PathBuf;
use std::time::Instant;

pub fn run(a: BenchMdArgs) -> anyhow::Result<()> {
    let scenes = if a.scenes.is_empty() { vec![PathBuf::from("problems/bench/md_r50.toml")] } else { a.scenes.clone() };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut csv = String::from("scene,vertices,steps,native_s_per_step,lammps_s_per_step,native_speedup\n");
    let mut per_step = f64::NAN;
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
        per_step = native;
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
        let dt = Scene::from_file(&scenes[scenes.len() - 1])?.md.dt;
        let md_steps = z / (0.002 * dt);
        let md_seconds = md_steps * per_step;
        println!(
            "quasi-static run {}: {:.1} s to z = {:.3}; MD pull at V = 0.002 over the same z: {:.3e} steps x {:.3e} s = {:.1} s: the quasi-static curve is {:.1}x cheaper",
            dir.display(),
            seconds,
            z,
            md_steps,
            per_step,
            md_seconds,
            md_seconds / seconds
        );
        csv.push_str(&format!("# quasi-static {} s to z = {z}; MD at V = 0.002: {md_seconds} s (extrapolated); ratio {}\n", seconds, md_seconds / seconds));
    }
    write_atomic(&a.out.join("md_bench.csv"), &csv)?;
    println!("wrote {}/md_bench.csv", a.out.display());
    Ok(())
}
