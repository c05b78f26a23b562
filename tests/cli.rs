//! The command line as a user meets it: `dcone eval` output, `--forces`
//! files, and clear errors for bad input.
mod common;
use common::data_dir;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn dcone(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dcone")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}

fn case(name: &str) -> String {
    data_dir().join("lammps-cases").join(format!("{name}.data")).display().to_string()
}

#[test]
fn eval_json_is_one_object_with_the_documented_keys() {
    let out = dcone(&["eval", "problems/paper.toml", "--lammps-data", &case("c_fold"), "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1);
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    for key in ["stretch", "bend", "self_avoid", "hole", "load", "total", "n_vertices", "max_force"] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["n_vertices"], 1159);
    let ref_total = 1125005.9536829223;
    assert!((v["total"].as_f64().unwrap() - ref_total).abs() < 1e-9 * ref_total);
}

#[test]
fn forces_file_matches_the_lammps_dump() {
    let f = tmp("forces.txt");
    let out = dcone(&["eval", "problems/paper.toml", "--lammps-data", &case("a_flat_noise"), "--force", "500", "--forces", f.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let ours: Vec<Vec<f64>> = std::fs::read_to_string(&f)
        .unwrap()
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect();
    assert_eq!(ours.len(), 1159);
    let dump = dcone::io::lammps_run::read_force_dump(&data_dir().join("lammps-cases/a_flat_noise.forces")).unwrap();
    let fmax = ours.iter().map(|r| (r[1] * r[1] + r[2] * r[2] + r[3] * r[3]).sqrt()).fold(0.0, f64::max);
    for r in &ours {
        let lf = dump[&(r[0] as usize)].1;
        for a in 0..3 {
            // the tip load is excluded, as in LAMMPS' run 0
            assert!((r[1 + a] - lf[a]).abs() < 1e-8 * fmax, "atom {}: {} vs {}", r[0], r[1 + a], lf[a]);
        }
    }
}

fn expect_error(scene_text: &str, needles: &[&str]) {
    let p = tmp(&format!("bad-{:x}.toml", scene_text.len() * 31 + needles[0].len()));
    std::fs::write(&p, scene_text).unwrap();
    let out = dcone(&["eval", p.to_str().unwrap()]);
    assert!(!out.status.success(), "a bad scene must fail: {scene_text}");
    let err = String::from_utf8_lossy(&out.stderr);
    for n in needles {
        assert!(err.contains(n), "error message `{err}` should mention `{n}`");
    }
}

#[test]
fn bad_scenes_are_rejected_with_the_field_value_and_range() {
    let base = "[stretch]\nk = 5.7e5\n";
    expect_error(&format!("[sheet]\nradius = 10.0\n[hole]\nradius = 12.0\n{base}"), &["hole.radius", "12", "< sheet.radius = 10"]);
    expect_error(&format!("[sheet]\nradius = 10.0\nspacing = -1.0\n{base}"), &["sheet.spacing", "-1", "> 0"]);
    expect_error("[sheet]\nradius = 10.0\n[stretch]\nk = 0.0\n", &["stretch.k", "0", "> 0"]);
    expect_error("[sheet]\nradius = 10.0\n[bend]\nJ = -3.0\n", &["bend.J", "-3"]);
    expect_error("[sheet]\nradius = 10.0\n[self_avoid]\nepsilon = -1.0\n", &["self_avoid.epsilon", "-1"]);
    expect_error("[sheet]\nradius = 10.0\n[self_avoid]\nsigma = 0.0\n", &["self_avoid.sigma"]);
    expect_error("[sheet]\nradius = nan\n", &["sheet.radius", "NaN", "finite"]);
    expect_error("[sheet]\nradius = 10.0\n[load]\nforce = inf\n", &["load.force", "inf"]);
    expect_error("[sheet]\nradius = 10.0\nradios = 3.0\n", &["radios", "unknown field"]);
    expect_error("[sheet]\nradius = 10.0\n[stretchh]\nk = 1.0\n", &["stretchh"]);
    expect_error("[sheet]\nshape = \"cone\"\nradius = 10.0\n", &["sheet.deficit_deg", "required"]);
    expect_error("[sheet]\nshape = \"cone\"\nradius = 10.0\ndeficit_deg = 400.0\n", &["sheet.deficit_deg", "400", "360"]);
    expect_error("[sheet]\nradius = 10.0\n[hole]\nradius = 0.5\nmodel = \"smooth\"\n", &["hole.radius", "smooth"]);
}

#[test]
fn missing_files_and_bad_data_are_reported() {
    let out = dcone(&["eval", "problems/does-not-exist.toml"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("does-not-exist.toml") && err.contains("No such file"), "{err}");
    let bad = tmp("bad.data");
    std::fs::write(&bad, "title\n\n2 atoms\n\nAtoms # molecular\n\n1 1 1 0.0 0.0 x\n2 1 1 1.0 0.0 0.0\n").unwrap();
    let out = dcone(&["eval", "problems/sixfold_r20.toml", "--lammps-data", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("line 7") && err.contains("not a number"), "{err}");
    let nan = tmp("nan.data");
    std::fs::write(&nan, "title\n\n2 atoms\n\nAtoms # molecular\n\n1 1 1 0.0 0.0 nan\n2 1 1 1.0 0.0 0.0\n").unwrap();
    let out = dcone(&["eval", "problems/sixfold_r20.toml", "--lammps-data", nan.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("non-finite") && err.contains("id 1"), "{err}");
}

#[test]
fn every_shipped_scene_evaluates() {
    for entry in std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("problems")).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() || p.file_name().unwrap() == "paper.toml" {
            continue; // paper.toml and problems/bench: large sheets, benchmarked, not tested
        }
        let out = dcone(&["eval", p.to_str().unwrap(), "--json"]);
        assert!(out.status.success(), "{}: {}", p.display(), String::from_utf8_lossy(&out.stderr));
    }
}

#[test]
fn minimize_json_keys_outputs_and_restart_from_a_snapshot() {
    let dir = tmp("min-out");
    let out = dcone(&["minimize", "problems/sixfold_r20.toml", "--json", "--out", dir.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let text = String::from_utf8(out.stdout).unwrap();
    assert_eq!(text.trim().lines().count(), 1, "exactly one JSON object");
    let v: serde_json::Value = serde_json::from_str(text.trim()).unwrap();
    for key in ["status", "iterations", "evaluations", "energy", "max_force", "force_norm", "tip_z", "lambda_min", "seconds"] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["status"], "converged");
    assert_eq!(v["stationary_point"], "minimum");
    assert!(v["max_force"].as_f64().unwrap() <= 1e-6);
    for f in ["final.snapshot.json", "final.dump", "report.json", "mode.snapshot.json"] {
        assert!(dir.join(f).exists(), "{f} missing");
    }
    // a restart from the converged snapshot converges at once to the same energy
    let snap = dir.join("final.snapshot.json");
    let out = dcone(&["minimize", "problems/sixfold_r20.toml", "--json", "--from", snap.to_str().unwrap(), "--no-stability"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let w: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert_eq!(w["iterations"], 0);
    assert_eq!(w["energy"], v["energy"]);
    // not converged: exit status 3 and a status that says why
    let out = dcone(&["minimize", "problems/sixfold_r20.toml", "--json", "--method", "fire", "--max-iterations", "5", "--no-stability"]);
    assert_eq!(out.status.code(), Some(3));
    let w: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert_eq!(w["status"], "max_iterations");
    // a snapshot of another sheet is refused with the sizes named
    let bad = tmp("other.snapshot.json");
    std::fs::write(&bad, r#"{"format":"dcone-snapshot-1","n_vertices":2,"force":0.0,"x":[0,0,0,1,0,0]}"#).unwrap();
    let out = dcone(&["minimize", "problems/sixfold_r20.toml", "--from", bad.to_str().unwrap()]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success() && err.contains("--from n_vertices") && err.contains("1159"), "{err}");
}

/// `bench md --run`: a run's wall time against the MD pull over its z at
/// each of the paper's speeds, from the engine's measured time per step.
#[test]
fn bench_md_sets_a_run_against_the_pull_at_the_papers_speeds() {
    let (run, out) = (tmp("md-run"), tmp("md-out"));
    std::fs::create_dir_all(&run).unwrap();
    std::fs::write(run.join("run.json"), r#"{"seconds_total": 10.0, "last_z": 1.5}"#).unwrap();
    let o = dcone(&["--threads", "1", "bench", "md", "problems/md_quickstart.toml", "--steps", "20", "--no-lammps", "--run", run.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let per_step: f64 = std::fs::read_to_string(out.join("md_bench.csv")).unwrap().lines().nth(1).unwrap().split(',').nth(3).unwrap().parse().unwrap();
    let table = std::fs::read_to_string(out.join("md_vs_run.csv")).unwrap();
    let rows: Vec<Vec<String>> = table.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect();
    // the native engine only (no LAMMPS), at V = 0.002, 0.005 and 0.01
    assert_eq!(rows.iter().map(|r| (r[0].as_str(), r[1].as_str())).collect::<Vec<_>>(), [("native", "0.002"), ("native", "0.005"), ("native", "0.01")]);
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-5 * b.abs();
    for r in &rows {
        let f: Vec<f64> = r[1..].iter().map(|c| c.parse().unwrap()).collect();
        let (speed, steps, t, md, run_s, z, cheaper) = (f[0], f[1], f[2], f[3], f[4], f[5], f[6]);
        // the scene's dt = 5e-4: z / (V dt) steps, each at the measured time
        assert!(close(steps, 1.5 / (speed * 5e-4)) && close(t, per_step) && close(md, steps * t), "{r:?}");
        assert!(run_s == 10.0 && z == 1.5 && close(cheaper, md / 10.0), "{r:?}");
    }
    // a run on another sheet than the one the MD was timed on
    std::fs::write(run.join("run.json"), r#"{"seconds_total": 10.0, "last_z": 1.5, "vertices": 5}"#).unwrap();
    let o = dcone(&["--threads", "1", "bench", "md", "problems/md_quickstart.toml", "--steps", "20", "--no-lammps", "--run", run.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("has 5 vertices"), "{}", String::from_utf8_lossy(&o.stderr));
    // a run.json without a z gives an error that names it
    std::fs::write(run.join("run.json"), r#"{"seconds_total": 10.0, "last_z": 0.0}"#).unwrap();
    let o = dcone(&["--threads", "1", "bench", "md", "problems/md_quickstart.toml", "--steps", "20", "--no-lammps", "--run", run.to_str().unwrap(), "--out", out.to_str().unwrap()]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("last_z 0"), "{}", String::from_utf8_lossy(&o.stderr));
}
