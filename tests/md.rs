//! `dcone md`: the integrator against its invariants (energy without the
//! thermostat, equipartition with it), the protocol's force balance at low
//! speed, the native engine against LAMMPS on the same start, the exported
//! force-step protocol against dcone's quasi-static equilibria, and a
//! stopped run resumed to the identical curve.
mod common;
use dcone::commands::md::write_lammps_pull;
use dcone::dynamics::pull::Pull;
use dcone::io::lammps_run::{lmp_available, lmp_binary, read_force_dump, run_lmp};
use dcone::scene::{build_model, Scene};
use std::path::PathBuf;
use std::process::Command;

/// R = 5 (the paper's physics) over a hole of R_h = 2, started with noise.
fn small_text() -> String {
    format!("[sheet]\nradius = 5.0\n[initial]\nnoise = 0.01\nseed = 3\n{}\n[hole]\nradius = 2.0\n", common::PAPER_PHYSICS)
}

fn small(md: &str) -> Scene {
    Scene::from_toml(&format!("{}\n[md]\n{md}\n", small_text())).expect("scene")
}

fn require_lmp() {
    assert!(lmp_available(), "LAMMPS binary `{}` not found (Debian: apt-get install -y lammps; .ci/run installs it) or set DCONE_LMP", lmp_binary());
}

fn tmp(label: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-md-{label}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Largest |E - E0| / E0 over `steps` of Hamiltonian dynamics at `dt`, and
/// the change of the mean energy between the first and the last tenth.
fn energy_history(dt: f64, steps: usize) -> (f64, f64) {
    let scene = small(&format!("temperature = 0.0\ngamma = 0.0\nvelocity = 0.0\ndt = {dt:?}"));
    let model = build_model(&scene);
    let pull = Pull::new(&model, &scene.md, scene.sheet.spacing);
    let mut s = pull.start(&model.mesh.positions);
    let mut f = vec![0.0; s.x.len()];
    let e0 = pull.refresh(&s, &mut f).energies.total;
    let window = steps / 10;
    let (mut first, mut last, mut swing) = (0.0, 0.0, 0.0f64);
    for k in 0..steps {
        let m = pull.step(&mut s, &mut f);
        let e = m.energies.total + pull.kinetic(&s).0;
        swing = swing.max((e - e0).abs());
        if k < window {
            first += e / window as f64;
        }
        if k >= steps - window {
            last += e / window as f64;
        }
    }
    println!("dt {dt:e}, {steps} steps: E0 = {e0:.6e}; mean over the first and last tenth {first:.9e} {last:.9e}; largest |E - E0| {:.3e} of E0", swing / e0);
    (swing / e0, (last - first).abs() / e0)
}

/// Without the thermostat and with the tip at rest the dynamics is
/// Hamiltonian: velocity Verlet keeps the total energy within its O(dt^2)
/// oscillation (the paper's dt = 5e-4 resolves the stiffest bond mode with
/// omega dt ~ 1, so the oscillation is some percent) and does not drift over
/// 1e5 steps; halving dt divides the oscillation by about 4.
#[test]
fn without_the_thermostat_the_energy_does_not_drift() {
    let (swing, drift) = energy_history(5e-4, 100_000);
    assert!(drift < 5e-3, "energy drift {drift:e} of E0 over 1e5 steps");
    assert!(swing < 0.15, "energy oscillation {swing:e} of E0");
    let (half, _) = energy_history(2.5e-4, 40_000);
    println!("oscillation ratio dt / (dt/2): {:.2}", swing / half);
    assert!((2.5..6.0).contains(&(swing / half)), "second order: the oscillation ratio is {}", swing / half);
}

/// With the thermostat and the tip at rest the mobile vertices reach the
/// set temperature: the mean kinetic temperature over independent blocks
/// agrees with T within four standard errors plus BAOAB's O((omega dt)^2)
/// kinetic bias (a softer sheet than the paper's keeps omega dt < 0.2).
#[test]
fn the_thermostat_gives_the_set_temperature() {
    let scene = Scene::from_toml(&format!(
        "{}\n[md]\ntemperature = 0.01\ngamma = 2.0\nvelocity = 0.0\ndt = 5e-4\n",
        small_text().replace("k = 5.7e5", "k = 5.7e3").replace("J = 2850.0", "J = 28.5").replace("noise = 0.01", "noise = 0.0")
    ))
    .expect("scene");
    let model = build_model(&scene);
    let pull = Pull::new(&model, &scene.md, scene.sheet.spacing);
    let mut s = pull.start(&model.mesh.positions);
    let mut f = vec![0.0; s.x.len()];
    pull.refresh(&s, &mut f);
    for _ in 0..20_000 {
        pull.step(&mut s, &mut f);
    }
    // blocks of 5,000 steps = 2.5 tau = 5 friction times
    let mut blocks = Vec::new();
    for _ in 0..40 {
        let mut sum = 0.0;
        for _ in 0..5000 {
            pull.step(&mut s, &mut f);
            sum += pull.kinetic(&s).1;
        }
        blocks.push(sum / 5000.0);
    }
    let n = blocks.len() as f64;
    let mean = blocks.iter().sum::<f64>() / n;
    let err = (blocks.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt() / n.sqrt();
    println!("T set 0.01, measured {mean:.6} +- {err:.6} ({} blocks)", blocks.len());
    assert!((mean - 0.01).abs() < 4.0 * err + 0.01 * 0.01, "temperature {mean} +- {err}, set 0.01");
}

/// At the paper's lowest speeds inertia is negligible: the pulling force
/// balances the ring's force on the sheet within the thermal noise.
#[test]
fn at_low_speed_the_tip_force_balances_the_ring() {
    let scene = small("velocity = 0.01\nevery = 1000");
    let model = build_model(&scene);
    let pull = Pull::new(&model, &scene.md, scene.sheet.spacing);
    let mut s = pull.start(&model.mesh.positions);
    let mut f = vec![0.0; s.x.len()];
    pull.refresh(&s, &mut f);
    let mut rows = Vec::new();
    for k in 1..=pull.steps_for(0.6) {
        let m = pull.step(&mut s, &mut f);
        if k % 1000 == 0 {
            rows.push(pull.row(&mut s, &m));
        }
    }
    let late: Vec<_> = rows.iter().filter(|r| r.z > 0.3).collect();
    let tip = late.iter().map(|r| r.force_avg).sum::<f64>() / late.len() as f64;
    let ring = late.iter().map(|r| r.hole_force_avg).sum::<f64>() / late.len() as f64;
    let noise = (late.iter().map(|r| (r.force_avg - r.hole_force_avg).powi(2)).sum::<f64>() / late.len() as f64).sqrt();
    println!("z 0.3..0.6: tip force {tip:.4}, ring force {ring:.4}, rms difference per row {noise:.4}, {} rows", late.len());
    assert!(tip > 10.0, "the sheet is loaded: {tip}");
    assert!((tip - ring).abs() < 0.02 * tip + noise, "tip {tip} ring {ring} noise {noise}");
}

/// From the same start without the thermostat the native integrator and
/// LAMMPS (`fix move` + `fix nve`, its in.md) keep the same trajectory.
#[test]
fn native_and_lammps_keep_the_same_trajectory() {
    require_lmp();
    let scene = small("temperature = 0.0\ngamma = 0.0\nvelocity = 0.01\nevery = 100\ndump_every = 0");
    let model = build_model(&scene);
    let x0 = model.mesh.positions.clone();
    let steps = 1000;
    let dir = tmp("traj");
    write_lammps_pull(&scene, &scene.md, &model, &x0, &dir, steps, "trajectory test").unwrap();
    run_lmp(&dir, "in.md").unwrap();
    let theirs = read_force_dump(&dir.join("final.dump")).unwrap();
    let pull = Pull::new(&model, &scene.md, scene.sheet.spacing);
    let mut s = pull.start(&x0);
    let mut f = vec![0.0; x0.len()];
    pull.refresh(&s, &mut f);
    for _ in 0..steps {
        pull.step(&mut s, &mut f);
    }
    let mut worst = 0.0f64;
    let mut moved = 0.0f64;
    for (v, id) in model.mesh.ids.iter().enumerate() {
        let (p, vel) = theirs[id];
        for a in 0..3 {
            worst = worst.max((s.x[3 * v + a] - p[a]).abs());
            moved = moved.max((s.x[3 * v + a] - x0[3 * v + a]).abs());
            assert!((s.v[3 * v + a] - vel[a]).abs() < 1e-6, "velocity of {id}: {} vs {}", s.v[3 * v + a], vel[a]);
        }
    }
    println!("1000 steps: largest displacement {moved:.3e}, largest native - LAMMPS position difference {worst:.3e}");
    assert!(moved > 1e-3, "the sheet moved: {moved}");
    assert!(worst < 1e-8, "positions differ by {worst:e}");
}

/// `export-lammps --protocol force-steps` run through `lmp` and brought back
/// by `import-lammps` gives the tip z of dcone's own equilibria at the same forces.
#[test]
fn the_exported_force_steps_reproduce_the_quasi_static_curve() {
    require_lmp();
    let dir = tmp("fsteps");
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, format!("{}\n[md]\ntemperature = 1e-4\n[minimize]\nftol = 1e-7\n[run]\nstart = 50.0\nstep = 50.0\nmax_force = 200.0\n", small_text().replace("noise = 0.01", "noise = 0.0"))).unwrap();
    let exe = env!("CARGO_BIN_EXE_dcone");
    let out = Command::new(exe).args(["export-lammps", scene_path.to_str().unwrap(), "--out", dir.join("lmp").to_str().unwrap(), "--protocol", "force-steps", "--relax-steps", "200"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    run_lmp(&dir.join("lmp"), "in.force_steps").unwrap();
    let out = Command::new(exe).args(["import-lammps", dir.join("lmp/log.lammps").to_str().unwrap(), "--out", dir.join("imported").to_str().unwrap()]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let rows = dcone::continuation::curve::read_csv(&dir.join("imported/curve.csv")).unwrap();
    assert_eq!(rows.len(), 4);
    for r in &rows {
        let out = Command::new(exe).args(["minimize", scene_path.to_str().unwrap(), "--force", &r.force.to_string(), "--json", "--no-stability"]).output().unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        // the tip starts at initial.z0 = 2^(1/6) (no noise on it)
        let z = dcone::scene::TWO_SIXTH - v["tip_z"].as_f64().expect("tip_z in the report");
        println!("F {}: LAMMPS z {:.9} dcone z {:.9}", r.force, r.z, z);
        assert!((r.z - z).abs() < 1e-4, "F {}: LAMMPS z {} dcone z {}", r.force, r.z, z);
    }
}

/// A run stopped at step 2000 and resumed to 4000 writes the curve and
/// trajectory of the uninterrupted run, byte for byte.
#[test]
fn a_stopped_md_run_resumes_to_the_identical_curve() {
    let dir = tmp("resume");
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("scene.toml");
    std::fs::write(&scene_path, format!("{}\n[md]\nevery = 500\ndump_every = 1000\n", small_text())).unwrap();
    let exe = env!("CARGO_BIN_EXE_dcone");
    let run = |out: &str, steps: &str, resume: bool| {
        let mut c = Command::new(exe);
        c.args(["md", scene_path.to_str().unwrap(), "--out", dir.join(out).to_str().unwrap(), "--steps", steps, "--quiet"]);
        if resume {
            c.arg("--resume");
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run("whole", "4000", false);
    run("split", "2000", false);
    run("split", "4000", true);
    for f in ["curve.csv", "traj.dump"] {
        let a = std::fs::read(dir.join("whole").join(f)).unwrap();
        let b = std::fs::read(dir.join("split").join(f)).unwrap();
        assert!(a == b, "{f} differs after the resume");
    }
    let o = Command::new(exe).args(["md", scene_path.to_str().unwrap(), "--out", dir.join("whole").to_str().unwrap(), "--steps", "4000"]).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("--resume"), "an existing run is not overwritten");
}

/// `dcone compare` on curves with a known answer: a quasi-static F = 1e4 z^3
/// up to its d-cone at z = 2, MD curves at V = 0.01 and 0.005 lying
/// 50 + 2e4 V above it and dropping to 30 % past z = 2.1: the excess of each
/// run, its force drop and the extrapolation to V -> 0 (50) come back.
#[test]
fn compare_recovers_a_known_excess_and_its_zero_velocity_limit() {
    use dcone::commands::compare::{compare, read_curve};
    use dcone::continuation::curve::{to_csv, Row};
    use dcone::dynamics::pull::{md_csv, MdRow};
    let dir = tmp("compare");
    let qs = |z: f64| 1e4 * z * z * z;
    let qdir = dir.join("qs");
    std::fs::create_dir_all(&qdir).unwrap();
    let rows: Vec<Row> = (1..=40)
        .map(|k| {
            let z = 0.05 * k as f64;
            Row { force: qs(z), z, z_over_d: z, stretch: 0.0, bend: 0.0, self_avoid: 0.0, hole: 0.0, total: 0.0, max_force: 0.0, iterations: 1, lambda_min: 1.0, status: "minimum".into(), lambda_rotation: f64::NAN, asymmetry: 0.0, wavenumber: 0, branch: "symmetric".into(), step: k }
        })
        .collect();
    std::fs::write(qdir.join("curve.csv"), to_csv(&rows)).unwrap();
    std::fs::write(qdir.join("events.json"), r#"[{"kind":"dcone","force":80000.0,"z":2.0,"step":40}]"#).unwrap();
    let mut dirs = vec![qdir];
    for v in [0.01, 0.005] {
        let d = dir.join(format!("md{v}"));
        std::fs::create_dir_all(&d).unwrap();
        let rows: Vec<MdRow> = (0..=300)
            .map(|k| {
                let z = 0.01 * k as f64;
                let f = if z <= 2.1 { qs(z) + 50.0 + 2e4 * v } else { 0.3 * qs(2.1) };
                MdRow { step: k, time: 0.0, z, z_over_d: z, force: f, force_avg: f, hole_force_z: f, hole_force_avg: f, temperature: 0.0, stretch: 0.0, bend: 0.0, self_avoid: 0.0, hole: 0.0, kinetic: 0.0 }
            })
            .collect();
        std::fs::write(d.join("curve.csv"), md_csv(&rows)).unwrap();
        std::fs::write(d.join("md.json"), format!("{{\"velocity\": {v}}}")).unwrap();
        dirs.push(d);
    }
    let curves: Vec<_> = dirs.iter().map(|d| read_curve(d).unwrap()).collect();
    let c = compare(&curves, 0.8).unwrap();
    assert_eq!(c.reference_dcone_z, Some(2.0));
    for (m, v) in c.md.iter().zip([0.01, 0.005]) {
        println!("V {}: excess {} (expected {}), drop at z {:?}", m.velocity, m.excess_force, 50.0 + 2e4 * v, m.dcone_z);
        // PCHIP of the coarse cubic: within 0.5 of the offset
        assert!((m.excess_force - (50.0 + 2e4 * v)).abs() < 0.5, "excess {}", m.excess_force);
        assert!((m.dcone_z.unwrap() - 2.1).abs() < 1e-9);
    }
    let a0 = c.excess_at_zero_velocity.unwrap();
    assert!((a0 - 50.0).abs() < 1.0, "extrapolated excess {a0}");
    assert!((c.excess_slope.unwrap() - 2e4).abs() < 200.0);
}
