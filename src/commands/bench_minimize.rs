//! `dcone bench minimize`: every method from the same start on a few scenes,
//! time and evaluations to reach max force 1e-1 ... 1e-8, the error in energy
//! and tip z against a Newton reference converged to 1e-10, with LAMMPS'
//! `minimize` (cg and fire) on the identical exported scene and start as
//! baselines measured in the same run. Writes a CSV and a chart per scene
//! (error against time, one line per method; failures shown failing).
use super::cli::BenchMinimizeArgs;
use super::export::export;
use super::load_model;
use crate::io::lammps_run::run_lmp_keep_log;
use crate::io::write_atomic;
use crate::minimize::{minimize, Method, Params, Problem, TipMode};
use crate::plot::{line_chart, Chart, Series};
use crate::scene::Scene;
use anyhow::Context;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// One record along a run.
#[derive(Clone, Copy)]
struct Sample {
    seconds: f64,
    evaluations: usize,
    energy: f64,
    max_force: f64,
    tip_z: f64,
}

struct Run {
    label: String,
    samples: Vec<Sample>,
    status: String,
    converged: bool,
}

const THRESHOLDS: [f64; 8] = [1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8];

fn default_scenes() -> Vec<PathBuf> {
    ["minimize_below_fc", "minimize_large_load", "minimize_fold"].iter().map(|s| PathBuf::from(format!("problems/bench/{s}.toml"))).collect()
}

/// LAMMPS `minimize` with thermo rows `cpu pe fmax` every few steps.
fn lammps_run(scene: &Scene, model: &crate::Model, x0: &[f64], style: &str, time_limit: f64, dir: &Path) -> anyhow::Result<Run> {
    export(scene, model, x0, dir, "dcone bench minimize")?;
    let script = format!(
        "include in.model\nfix freeze ring setforce 0.0 0.0 0.0\nfix pull tip addforce 0.0 0.0 {:?}\nfix_modify pull energy yes\n\
         fix axis tip setforce 0.0 0.0 NULL\nthermo_style custom step cpu pe fmax fnorm\nthermo_modify format float %.17g norm no\n\
         thermo 20\ntimer timeout {time_limit}\nmin_style {style}\nminimize 0.0 1e-8 10000000 100000000\n",
        -model.load.force
    );
    write_atomic(&dir.join("in.bench_min"), &script)?;
    let (log, error) = run_lmp_keep_log(dir, "in.bench_min")?;
    let mut samples = Vec::new();
    let mut cols: Vec<String> = Vec::new();
    for line in log.lines() {
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.first() == Some(&"Step") {
            cols = t.iter().map(|s| s.to_string()).collect();
            continue;
        }
        if !cols.is_empty() && t.len() == cols.len() {
            let v: Vec<f64> = t.iter().filter_map(|s| s.parse().ok()).collect();
            if v.len() == cols.len() {
                let get = |k: &str| v[cols.iter().position(|c| c == k).expect("column")];
                samples.push(Sample { seconds: get("CPU"), evaluations: get("Step") as usize, energy: get("PotEng"), max_force: get("Fmax"), tip_z: f64::NAN });
                continue;
            }
        }
        // warnings interleave with the thermo rows; only the loop summary ends them
        if line.starts_with("Loop time") {
            cols.clear();
        }
    }
    let stop = match (&error, log.lines().find(|l| l.contains("Stopping criterion"))) {
        (Some(_), _) => {
            let line = log.lines().find(|l| l.contains("ERROR")).unwrap_or("ERROR");
            format!("LAMMPS error: {}", line.trim_start_matches("ERROR:").trim().chars().take(60).collect::<String>())
        }
        (None, Some(l)) => l.split('=').nth(1).unwrap_or("").trim().to_string(),
        (None, None) => "no stopping line".into(),
    };
    let converged = stop == "force tolerance";
    Ok(Run { label: format!("LAMMPS {style}"), samples, status: stop, converged })
}

pub fn run(a: BenchMinimizeArgs) -> anyhow::Result<()> {
    let scenes = if a.scenes.is_empty() { default_scenes() } else { a.scenes.clone() };
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let mut csv = String::from("scene,method,threshold,seconds,evaluations,energy_error,tip_z_error,status\n");
    let methods: Vec<Method> = if a.methods.is_empty() { Method::ALL.to_vec() } else { a.methods.clone() };
    for path in &scenes {
        let name = path.file_stem().and_then(|s| s.to_str()).unwrap_or("scene").to_string();
        let (scene, model, x0) = load_model(path, None, None)?;
        model.check_start(&x0)?;
        let p = Problem::new(&model, TipMode::Axis);
        eprintln!("{name}: reference (newton to 1e-10)");
        let mut m = Method::Newton.build();
        let (xr, rr) = minimize(&p, m.as_mut(), x0.clone(), &Params { ftol: 1e-10, time_limit: Some(Duration::from_secs(600)), ..Default::default() }, &mut |_| {});
        let (e_ref, z_ref) = (rr.energy, xr[3 * model.tip() + 2]);
        eprintln!("  reference {}: E = {e_ref:.15e}, tip z = {z_ref:.12}, max force {:.2e}", rr.status.key(), rr.max_force);
        let mut runs: Vec<Run> = Vec::new();
        for &method in &methods {
            eprintln!("{name}: {}", method.key());
            let mut samples = Vec::new();
            let tip = 3 * model.tip() + 2;
            let params = Params { ftol: 1e-8, time_limit: Some(Duration::from_secs_f64(a.time_limit)), ..Default::default() };
            let p = Problem::new(&model, TipMode::Axis);
            let mut m = method.build();
            let (_, r) = minimize(&p, m.as_mut(), x0.clone(), &params, &mut |pr| {
                samples.push(Sample { seconds: pr.seconds, evaluations: pr.evaluations + pr.hvps, energy: pr.energy, max_force: pr.max_force, tip_z: pr.x[tip] })
            });
            eprintln!("  {} after {:.2} s, {} iterations", r.status.key(), r.seconds, r.iterations);
            runs.push(Run { label: method.key().to_string(), samples, status: r.status.key().to_string(), converged: r.status == crate::minimize::Termination::Converged });
        }
        if !a.no_lammps {
            for style in ["cg", "fire"] {
                eprintln!("{name}: LAMMPS {style}");
                let dir = std::env::temp_dir().join(format!("dcone-bench-min-{}-{name}-{style}", std::process::id()));
                match lammps_run(&scene, &model, &x0, style, a.time_limit, &dir) {
                    Ok(r) => {
                        eprintln!("  {}", r.status);
                        runs.push(r)
                    }
                    Err(e) => eprintln!("  LAMMPS {style} failed to run: {e}"),
                }
                let _ = std::fs::remove_dir_all(&dir);
            }
        }
        let mut series = Vec::new();
        for r in &runs {
            for &thr in &THRESHOLDS {
                match r.samples.iter().find(|s| s.max_force <= thr) {
                    Some(s) => {
                        let _ = writeln!(
                            csv,
                            "{name},{},{thr:e},{:.6},{},{:e},{:e},{}",
                            r.label,
                            s.seconds,
                            s.evaluations,
                            ((s.energy - e_ref) / e_ref).abs(),
                            (s.tip_z - z_ref).abs(),
                            r.status
                        );
                    }
                    None => {
                        let _ = writeln!(csv, "{name},{},{thr:e},,,,,{}", r.label, r.status);
                    }
                }
            }
            let stride = (r.samples.len() / 2000).max(1);
            let points: Vec<(f64, f64)> = r
                .samples
                .iter()
                .step_by(stride)
                .chain(r.samples.last())
                .filter(|s| s.seconds > 0.0)
                .map(|s| (s.seconds, (((s.energy - e_ref) / e_ref).abs()).max(1e-16)))
                .collect();
            series.push(Series { name: r.label.clone(), points, failed: (!r.converged).then(|| r.status.clone()), dashed: false, baseline: r.label.starts_with("LAMMPS"), markers: false, labels: Vec::new() });
        }
        let title = format!("{name}: R = {}, F = {}, {} vertices", scene.sheet.radius, model.load.force, model.n_vertices());
        line_chart(&a.out.join(&name), &Chart { title: &title, x_label: "seconds (one core)", y_label: "relative energy error", log_x: true, log_y: true, legend_upper: false, x_twin: None }, &series)?;
    }
    write_atomic(&a.out.join("minimize_bench.csv"), &csv)?;
    println!("{csv}");
    eprintln!("wrote {}/minimize_bench.csv and a chart per scene (.png, .svg)", a.out.display());
    Ok(())
}
