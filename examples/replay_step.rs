//! Replays the next step of a run from its checkpoint with each given
//! minimizer, printing every iteration (a tool for choosing the
//! continuation's method):
//! `cargo run --release --example replay_step -- DIR METHOD [METHOD ...] [--h H] [--predictor tangent|secant|none]`.
use clap::ValueEnum;
use dcone::continuation::output::{read_checkpoint, Output};
use dcone::continuation::solve::{problem, solve_observed, tangent, Settings, Target};
use dcone::continuation::Runner;
use dcone::minimize::Method;
use dcone::scene::Control;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let h_arg = args.iter().position(|a| a == "--h").map(|i| {
        let v: f64 = args[i + 1].parse().expect("--h takes a number");
        args.drain(i..i + 2);
        v
    });
    let predictor = args.iter().position(|a| a == "--predictor").map(|i| {
        let v = args[i + 1].clone();
        args.drain(i..i + 2);
        v
    });
    anyhow::ensure!(args.len() >= 2, "usage: replay_step DIR METHOD [METHOD ...] [--h H] [--predictor tangent|secant|none]");
    let dir = PathBuf::from(&args[0]);
    let mut state = read_checkpoint(&dir.join("checkpoint.json"))?;
    let scene = state.scene.clone();
    let tmp = std::env::temp_dir().join(format!("replay_step_{}", std::process::id()));
    let mut out = Output::new(&tmp, false, false)?;
    for name in &args[1..] {
        let method = Method::from_str(name, true).map_err(|e| anyhow::anyhow!("{e}"))?;
        let model = dcone::scene::build::build_model(&scene);
        let mut settings = Settings::from_scene(&scene, &model);
        settings.method = method;
        match predictor.as_deref() {
            Some("secant") => state.tangent = None,
            Some("none") => {
                state.tangent = None;
                state.x_prev = None;
            }
            Some("tangent") if state.tangent.is_none() => {
                let mut model = dcone::scene::build::build_model(&scene);
                let last = state.rows.last().expect("a row");
                let target = match scene.run.control {
                    Control::Force => Target::Force(last.force),
                    _ => Target::Displacement(last.z),
                };
                model.set_force(if let Target::Force(f) = target { f } else { 0.0 });
                model.refresh(&state.x);
                let p = problem(&model, &settings, &target);
                let t0 = std::time::Instant::now();
                let (st, mut chol) = dcone::stability::analyze_factored(&p, &state.x, false).map_err(|e| anyhow::anyhow!(e))?;
                let t1 = t0.elapsed().as_secs_f64();
                state.tangent = tangent(&p, &mut chol, st.shift, &state.x, &target, st.is_neutral().then_some(st.mode.as_slice()));
                println!("stability {:.2} s (lambda_min {:.4e}, shift {:e}, {} Lanczos steps), tangent {:.2} s", t1, st.lambda_min, st.shift, st.steps, t0.elapsed().as_secs_f64() - t1);
            }
            _ => {}
        }
        let runner = Runner::new(scene.clone(), model, settings, Some(state.clone()), &mut out);
        let h = h_arg.unwrap_or(state.h);
        let target = runner.target(h);
        let anchor = runner.here_anchor();
        let start = runner.predictor(&anchor, h);
        // the soft mode the continuation's trial would hand over
        let predicted = dcone::minimize::problem::max_step(&start.iter().zip(&anchor.x).map(|(a, b)| a - b).collect::<Vec<f64>>());
        let soft = runner.soft_mode(&anchor, dcone::continuation::trial::reach(predicted, scene.sheet.spacing));
        println!("soft mode handed: {}", soft.is_some());
        *runner.settings.neutral.borrow_mut() = soft;
        let Runner { mut model, settings, .. } = runner;
        if let (Some(v), Some(row)) = (&state.mode, state.rows.get(state.here_row)) {
            let tz = 3 * model.tip() + 2;
            let mut x = start.clone();
            if let Target::Displacement(z) = target {
                x[tz] = settings.z_tip0 - z;
                model.set_force(0.0);
            }
            model.refresh(&x);
            let p = problem(&model, &settings, &target);
            let mut g = vec![0.0; x.len()];
            p.energy_gradient(&x, &mut g);
            let gv = dcone::minimize::problem::dot(&g, v);
            let tv = state.tangent.as_ref().map_or(f64::NAN, |t| dcone::minimize::problem::dot(t, v));
            let vmax = v.iter().fold(0.0f64, |m, a| m.max(a.abs()));
            println!(
                "at the prediction: lambda_min {:.3e}, g.v {gv:.3e} (max force {:.3e}), Newton's step along v {:.3e} (max vertex {:.3e}), tangent along v {tv:.3e} per unit h",
                row.lambda_min,
                dcone::minimize::problem::max_force(&g),
                -gv / row.lambda_min,
                (gv / row.lambda_min).abs() * vmax
            );
        }
        let mut last_x = start.clone();
        let solved = solve_observed(&mut model, &settings, &start, target, &mut |pr| {
            let moved = dcone::minimize::problem::max_step(&pr.x.iter().zip(&last_x).map(|(a, b)| a - b).collect::<Vec<f64>>());
            last_x = pr.x.to_vec();
            println!("{name:>12} it {:4} t {:8.2} s  evals {:5}  E {:.12e}  max_force {:.3e}  step {moved:.3}", pr.iteration, pr.seconds, pr.evaluations, pr.energy, pr.max_force);
        });
        let rep = solved.report;
        println!("{name}: {} after {} iterations, {} evaluations, {} factorizations, {:.1} s, E = {:.12e} ({})", rep.status.key(), rep.iterations, rep.evaluations, rep.factorizations, rep.seconds, rep.energy, rep.message);
    }
    let _ = std::fs::remove_dir_all(&tmp);
    Ok(())
}
