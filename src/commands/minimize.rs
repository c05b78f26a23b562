//! `dcone minimize`: one equilibrium at a tip force, with its second-order check.
use super::cli::MinimizeArgs;
use super::load_model;
use crate::io::snapshot::{lammps_dump, Snapshot};
use crate::minimize::{minimize, Params, Problem, Report};
use crate::stability::{analyze, Stability};
use anyhow::Context;
use serde::Serialize;
use std::io::IsTerminal;
use std::time::Duration;

#[derive(Serialize)]
pub struct MinimizeOutput {
    #[serde(flatten)]
    pub report: Report,
    /// Tip force F along -z.
    pub force: f64,
    /// `axis` or `free`.
    pub tip: crate::minimize::TipMode,
    /// Lowest Hessian eigenvalue orthogonal to the rigid rotation about z
    /// (null when the check was skipped or failed).
    pub lambda_min: Option<f64>,
    pub lambda_min_all: Option<f64>,
    pub lambda_rotation: Option<f64>,
    /// `minimum`, `saddle`, or `unknown`.
    pub stationary_point: String,
    pub stability_seconds: f64,
}

pub fn run(a: MinimizeArgs) -> anyhow::Result<()> {
    let (scene, model, mut x) = load_model(&a.config.scene, a.config.lammps_data.as_deref(), a.config.force)?;
    if let Some(from) = &a.from {
        if a.config.lammps_data.is_some() {
            anyhow::bail!("--from and --lammps-data both give a start; use one");
        }
        x = Snapshot::read(from, model.n_vertices())?.x;
    }
    // a start no minimizer can work from is refused before any work
    model.check_start(&x)?;
    let tip = a.tip.unwrap_or(scene.load.tip);
    let method = a.method.unwrap_or(scene.minimize.method);
    let ftol = a.ftol.unwrap_or(scene.minimize.ftol);
    if !(ftol.is_finite() && ftol > 0.0) {
        return Err(crate::Error::invalid("--ftol", ftol, "a finite number > 0").into());
    }
    let time_limit = a.time_limit.or((scene.minimize.time_limit > 0.0).then_some(scene.minimize.time_limit));
    let params = Params {
        ftol,
        max_iterations: a.max_iterations.unwrap_or(scene.minimize.max_iterations),
        time_limit: time_limit.map(Duration::from_secs_f64),
        ..Default::default()
    };
    // the output directory must take the results before any work is done
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating --out {}", dir.display()))?;
        let probe = dir.join(".dcone-write-test");
        std::fs::write(&probe, b"").with_context(|| format!("--out {} is not writable", dir.display()))?;
        let _ = std::fs::remove_file(&probe);
    }
    let p = Problem::new(&model, tip);
    let mut m = method.build();
    let terminal = std::io::stderr().is_terminal() && !a.json;
    let mut last_print = std::time::Instant::now();
    let mut observer = |pr: &crate::minimize::Progress| {
        if last_print.elapsed().as_secs_f64() > if terminal { 0.2 } else { 5.0 } {
            last_print = std::time::Instant::now();
            let line = format!(
                "{}: iteration {} evaluations {} energy {:.12e} max force {:.3e} ({:.1} s)",
                method.key(),
                pr.iteration,
                pr.evaluations,
                pr.energy,
                pr.max_force,
                pr.seconds
            );
            if terminal {
                eprint!("\r{line}   ");
            } else {
                eprintln!("{line}");
            }
        }
    };
    let (x, report) = minimize(&p, m.as_mut(), x, &params, &mut observer);
    if terminal {
        eprintln!();
    }
    let t = std::time::Instant::now();
    let stab: Option<Stability> = if a.no_stability { None } else { analyze(&p, &x).map_err(|e| eprintln!("second-order check failed: {e}")).ok() };
    let stability_seconds = t.elapsed().as_secs_f64();
    // a stationary point only where the minimization converged
    let converged = report.status == crate::minimize::Termination::Converged;
    let kind = match &stab {
        _ if !converged => "unknown",
        Some(s) if s.is_saddle(crate::stability::SADDLE_TOLERANCE) => "saddle",
        Some(_) => "minimum",
        None => "unknown",
    };
    let out = MinimizeOutput {
        force: model.load.force,
        tip,
        lambda_min: stab.as_ref().map(|s| s.lambda_min),
        lambda_min_all: stab.as_ref().map(|s| s.lambda_min_all),
        lambda_rotation: stab.as_ref().map(|s| s.lambda_rotation),
        stationary_point: kind.into(),
        stability_seconds,
        report,
    };
    if let Some(dir) = &a.out {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        let note = format!("{} {} status {}", a.config.scene.display(), out.report.method, out.report.status.key());
        Snapshot::new(&x, model.load.force, note).write(&dir.join("final.snapshot.json"))?;
        let mut g = vec![0.0; x.len()];
        model.energies(&x, Some(&mut g));
        let f: Vec<f64> = g.iter().map(|v| -v).collect();
        crate::io::write_atomic(&dir.join("final.dump"), &lammps_dump(&model.mesh.ids, &x, &f, &model.ring, out.report.iterations))?;
        crate::io::write_atomic(&dir.join("report.json"), &serde_json::to_string_pretty(&out)?)?;
        if let Some(s) = &stab {
            Snapshot::new(&s.mode, model.load.force, "lowest eigenvector (unit norm)".into()).write(&dir.join("mode.snapshot.json"))?;
        }
    }
    if a.json {
        println!("{}", serde_json::to_string(&out)?);
    } else {
        let r = &out.report;
        println!("{} with {} at F = {} (tip {:?}): {}", a.config.scene.display(), r.method, out.force, tip, r.status.key());
        if !r.message.is_empty() {
            println!("  {}", r.message);
        }
        println!(
            "  {} iterations, {} evaluations, {} Hessian-vector products, {} factorizations, {:.3} s",
            r.iterations, r.evaluations, r.hvps, r.factorizations, r.seconds
        );
        println!("  energy {:.15e}  max force {:.3e}  force 2-norm {:.3e}  tip z {:.12}", r.energy, r.max_force, r.force_norm, r.tip_z);
        match &stab {
            Some(s) => println!(
                "  {}: lambda_min {:.6e} (rotation about z projected out), lambda_rotation {:.6e}, lambda_min_all {:.6e}",
                kind, s.lambda_min, s.lambda_rotation, s.lambda_min_all
            ),
            None => println!("  second-order check skipped"),
        }
    }
    if out.report.status != crate::minimize::Termination::Converged {
        std::process::exit(3);
    }
    Ok(())
}
