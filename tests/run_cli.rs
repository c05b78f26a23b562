//! `dcone run` as a user meets it: outputs, a kill -9 and --resume that
//! reproduces the uninterrupted curve exactly, refusals that lose nothing,
//! and `dcone plot`.
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn dcone(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dcone")).args(args).current_dir(env!("CARGO_MANIFEST_DIR")).output().unwrap()
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-run-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    let p = d.join(name);
    let _ = std::fs::remove_dir_all(&p);
    p
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// `dcone run scene --out dir` with the environment variable `var` set
/// (one that stops the run as a kill would).
fn stopped(scene: &str, dir: &Path, var: &str, value: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_dcone"))
        .args(["run", scene, "--out", dir.to_str().unwrap(), "--quiet"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env(var, value)
        .stdout(Stdio::null())
        .output()
        .unwrap()
}

fn rows(dir: &Path) -> usize {
    std::fs::read_to_string(dir.join("curve.csv")).map(|t| t.lines().count().saturating_sub(1)).unwrap_or(0)
}

#[test]
fn a_killed_run_resumes_to_the_identical_curve() {
    // the six-fold-symmetric sheet past its symmetry breaking (a located event, a branch switch)
    let scene_path = tmp("sixfold.toml");
    std::fs::write(&scene_path, read(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/sixfold_r20.toml")).replace("max_force = 12000.0", "max_force = 5000.0")).unwrap();
    let scene = scene_path.to_str().unwrap();
    killed_and_resumed(scene, "full", "part", 4, "symmetry_breaking");
}

#[test]
fn a_run_killed_while_tracing_the_dcone_branch_back_resumes_to_the_identical_curve() {
    let scene_path = tmp("hysteresis.toml");
    std::fs::write(&scene_path, read(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/hysteresis.toml")).replace("max_z = 2.6", "max_z = 2.0")).unwrap();
    let scene = scene_path.to_str().unwrap();
    let full = killed_and_resumed(scene, "full-h", "part-h", 0, "dcone");
    assert!(read(&full.join("curve.csv")).contains("dcone_back"));
}

/// Runs `scene` whole, then again killed (SIGKILL) once it has `kill_at`
/// rows (0: once it traces a branch back), resumes it, and compares.
fn killed_and_resumed(scene: &str, full_name: &str, part_name: &str, kill_at: usize, event: &str) -> PathBuf {
    let full = tmp(full_name);
    let out = dcone(&["run", scene, "--out", full.to_str().unwrap(), "--quiet", "--json"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_str(String::from_utf8(out.stdout).unwrap().trim()).unwrap();
    assert_eq!(v["status"], "finished");
    let n_full = rows(&full);
    assert!(n_full >= 10);
    let header = read(&full.join("curve.csv")).lines().next().unwrap().to_string();
    for col in ["force", "z", "z_over_d", "stretch", "bend", "self_avoid", "hole", "total", "max_force", "iterations", "lambda_min", "status"] {
        assert!(header.split(',').any(|c| c == col), "curve.csv lacks {col}: {header}");
    }
    let events: serde_json::Value = serde_json::from_str(&read(&full.join("events.json"))).unwrap();
    let dc = events.as_array().unwrap().iter().find(|e| e["kind"] == event).unwrap_or_else(|| panic!("a {event} event"));
    for key in ["kind", "force", "z", "step"] {
        assert!(dc.get(key).is_some(), "event lacks {key}");
    }
    assert_eq!(dc["force"], v[event]["force"]);
    for f in ["force_z.png", "force_z.svg", "energies_z.png", "energies_z.svg", &format!("{event}_mode.snapshot.json"), &format!("{event}_mode.vtk"), "run.json", "snapshots/step_000000.vtk", "snapshots/step_000000.dump"] {
        assert!(full.join(f).exists(), "{f} missing");
    }
    // where the time went: one profile row per curve row, summed in run.json
    let profile = read(&full.join("profile.csv"));
    assert_eq!(profile.lines().count() - 1, n_full, "profile.csv rows");
    let header: Vec<&str> = profile.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|c| *c == name).unwrap_or_else(|| panic!("profile.csv lacks {name}"));
    let sum = |name: &str| -> f64 { profile.lines().skip(1).map(|l| l.split(',').nth(col(name)).unwrap().parse::<f64>().unwrap()).sum() };
    let total = &v["profile"];
    let (seconds, numeric) = (total["seconds"].as_f64().unwrap(), total["numeric"]["calls"].as_f64().unwrap());
    assert!((sum("seconds") - seconds).abs() <= 1e-3 * seconds + 1e-5 && (sum("numeric_calls") - numeric).abs() < 0.5, "run.json's profile is not the sum of profile.csv");
    let kernels: f64 = ["assembly", "symbolic", "numeric", "solve", "hvp", "evaluate"].iter().map(|k| total[k]["seconds"].as_f64().unwrap()).sum();
    assert!(numeric >= n_full as f64 && kernels <= seconds * (1.0 + 1e-9) && kernels > 0.5 * seconds, "kernels {kernels} s of {seconds} s, {numeric} factorizations");
    assert!(total["iterations"].as_f64().unwrap() >= 1.0 && total["peak_rss"].as_f64().unwrap() > 1e6);

    // the same run, killed (SIGKILL) mid-way, then resumed
    let part = tmp(part_name);
    let mut child = Command::new(env!("CARGO_BIN_EXE_dcone"))
        .args(["run", scene, "--out", part.to_str().unwrap(), "--quiet"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t0 = std::time::Instant::now();
    let ready = |p: &Path| if kill_at > 0 { rows(p) >= kill_at } else { std::fs::read_to_string(p.join("curve.csv")).is_ok_and(|t| t.contains("dcone_back")) };
    while !ready(&part) && t0.elapsed().as_secs() < 300 {
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let n_killed = rows(&part);
    assert!(n_killed >= kill_at.max(1) && n_killed < n_full, "killed after {n_killed} of {n_full} rows");
    // without --resume the directory is not overwritten
    let out = dcone(&["run", scene, "--out", part.to_str().unwrap(), "--quiet"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(rows(&part), n_killed);
    let out = dcone(&["run", scene, "--out", part.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(read(&part.join("curve.csv")), read(&full.join("curve.csv")), "resumed curve differs");
    assert_eq!(read(&part.join("events.json")), read(&full.join("events.json")));

    // `dcone plot` redraws from the files
    std::fs::remove_file(part.join("force_z.png")).unwrap();
    let out = dcone(&["plot", part.to_str().unwrap()]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(part.join("force_z.png").exists());
    full
}

#[test]
fn resume_refuses_a_changed_scene_and_bad_run_fields_are_named() {
    let dir = tmp("changed");
    let scene = tmp("scene.toml");
    let text = read(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/sixfold_r20.toml")).replace("max_force = 12000.0", "max_force = 600.0");
    std::fs::write(&scene, &text).unwrap();
    let out = dcone(&["run", scene.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    std::fs::write(&scene, text.replace("step = 250.0", "step = 200.0")).unwrap();
    let out = dcone(&["run", scene.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--resume"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("changed"), "{}", String::from_utf8_lossy(&out.stderr));
    // the tolerance of the brackets still to come may change; the run,
    // finished at its max_force, stays finished: no row is added
    let curve = read(&dir.join("curve.csv"));
    std::fs::write(&scene, text.replace("max_force = 600.0", "bifurcation_tolerance = 0.01\nmax_force = 600.0")).unwrap();
    let out = dcone(&["run", scene.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(read(&dir.join("curve.csv")), curve, "a finished run resumed with a new tolerance gained rows");
    // so may the predictor of the steps still to come
    std::fs::write(&scene, text.replace("max_force = 600.0", "predictor = \"parabola\"\nmax_force = 600.0")).unwrap();
    let out = dcone(&["run", scene.to_str().unwrap(), "--out", dir.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (bad, field) in [("step = 250.0", "step = -1.0"), ("control = \"force\"", "control = \"sideways\""), ("max_force = 600.0", "fc_tolerance = 2.0\nmax_force = 600.0"), ("max_force = 600.0", "slide_tolerance = 0.0\nmax_force = 600.0"), ("max_force = 600.0", "bifurcation_tolerance = 1.5\nmax_force = 600.0"), ("max_force = 600.0", "predictor = \"cubic\"\nmax_force = 600.0")] {
        std::fs::write(&scene, text.replace(bad, field)).unwrap();
        let out = dcone(&["run", scene.to_str().unwrap(), "--out", tmp("bad").to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success());
        let name = field.split(" =").next().unwrap().split('\n').next().unwrap();
        assert!(err.contains(name), "error for {field:?} should name it: {err}");
    }
}

#[test]
fn a_run_stopped_between_a_bracket_and_leaving_its_end_resumes_with_one_trial() {
    // the quickstart sheet under force control: the symmetry breaking is its
    // first located end; DCONE_EXIT_AFTER_BRACKET exits as a kill would, right
    // after the end is checkpointed and before the branch switch
    let scene = "problems/quickstart.toml";
    let full = tmp("pending-full");
    let out = dcone(&["run", scene, "--out", full.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let part = tmp("pending-part");
    let out = stopped(scene, &part, "DCONE_EXIT_AFTER_BRACKET", "1");
    assert_eq!(out.status.code(), Some(75), "{}", String::from_utf8_lossy(&out.stderr));
    let ck: serde_json::Value = serde_json::from_str(&read(&part.join("checkpoint.json"))).unwrap();
    let pending = &ck["pending_end"]["search"];
    assert!(pending["h_hi"].as_f64().unwrap() > 0.0 && pending["trials"].as_u64().unwrap() >= 3, "{pending}");
    assert!(ck["events"].as_array().unwrap().is_empty());
    let out = dcone(&["run", scene, "--out", part.to_str().unwrap(), "--resume", "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // one trial after the resume, then the end is classified
    let log = read(&part.join("run.log"));
    let after = &log[log.find("resumed with a located end pending").expect("the resume from the pending end")..];
    let after = &after[..after.find("ends between").expect("the end classified")];
    assert_eq!(after.matches("trial h =").count(), 1, "{after}");
    let ck: serde_json::Value = serde_json::from_str(&read(&part.join("checkpoint.json"))).unwrap();
    assert!(ck["pending_end"].is_null());
    // the same events, at the same loads; the symmetry breaking's bracket one trial more
    let events = |d: &Path| -> Vec<serde_json::Value> { serde_json::from_str::<serde_json::Value>(&read(&d.join("events.json"))).unwrap().as_array().unwrap().clone() };
    let (a, b) = (events(&full), events(&part));
    let kinds = |e: &[serde_json::Value]| e.iter().map(|e| e["kind"].as_str().unwrap().to_string()).collect::<Vec<_>>();
    assert_eq!(kinds(&a), kinds(&b));
    assert!(kinds(&a).contains(&"dcone".to_string()), "{:?}", kinds(&a));
    for (x, y) in a.iter().zip(&b) {
        let (fx, fy) = (x["force"].as_f64().unwrap(), y["force"].as_f64().unwrap());
        assert!((fx - fy).abs() <= 1e-6 * fx.abs(), "{}: F = {fx} uninterrupted, {fy} resumed", x["kind"]);
    }
    // the symmetry breaking as classified from the bracket's stored trials:
    // every number of its event (where lambda_min is zero, the mode's
    // overlap with the stored tangent, ...) as the uninterrupted run's
    assert_eq!(b[0]["kind"], "symmetry_breaking");
    assert_eq!(b[0]["details"]["bisections"].as_u64().unwrap(), a[0]["details"]["bisections"].as_u64().unwrap() + 1);
    for (k, va) in a[0]["details"].as_object().unwrap() {
        let vb = &b[0]["details"][k];
        match (va.as_f64(), vb.as_f64()) {
            _ if k == "bisections" => {}
            (Some(x), Some(y)) => assert!((x - y).abs() <= 1e-6 * x.abs().max(1.0), "{k}: {x} uninterrupted, {y} resumed"),
            _ => assert_eq!(va, vb, "{k}"),
        }
    }
    assert!((a[0]["z"].as_f64().unwrap() - b[0]["z"].as_f64().unwrap()).abs() <= 1e-9);
}

#[test]
fn a_run_killed_mid_bracket_replays_its_journal_to_the_identical_curve() {
    // the hysteresis scene under displacement control: its brackets hold
    // checks (the check's factor held after them) and departed trials (a
    // minimizer's); DCONE_EXIT_IN_BRACKET exits as a kill would, after so
    // many evaluations inside brackets
    let scene = "problems/hysteresis.toml";
    let full = tmp("journal-full");
    let out = dcone(&["run", scene, "--out", full.to_str().unwrap(), "--quiet"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let mut kinds = String::new();
    for n in [5, 22] {
        let part = tmp(&format!("journal-part-{n}"));
        let out = stopped(scene, &part, "DCONE_EXIT_IN_BRACKET", &n.to_string());
        assert_eq!(out.status.code(), Some(75), "{}", String::from_utf8_lossy(&out.stderr));
        let entries = std::fs::read_dir(part.join("journal")).unwrap().count();
        assert!(entries >= 1, "kill {n}: the journal is empty");
        let out = dcone(&["run", scene, "--out", part.to_str().unwrap(), "--resume", "--quiet"]);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let log = read(&part.join("run.log"));
        assert!(log.contains(&format!("the journal holds {entries} evaluations")), "kill {n}: {log}");
        let replayed: Vec<&str> = log.lines().filter(|l| l.contains("replayed from the journal")).collect();
        assert_eq!(replayed.len(), entries, "kill {n}: every entry replayed");
        kinds += &replayed.join("\n");
        assert_eq!(read(&part.join("curve.csv")), read(&full.join("curve.csv")), "kill {n}: resumed curve differs");
        assert_eq!(read(&part.join("events.json")), read(&full.join("events.json")), "kill {n}");
        assert_eq!(read(&part.join("profile.csv")).lines().count(), read(&full.join("profile.csv")).lines().count());
        assert!(!part.join("journal").read_dir().is_ok_and(|mut d| d.next().is_some()), "kill {n}: the finished run's journal is not empty");
    }
    // both kinds of factor were rebuilt after a replay
    assert!(kinds.contains("the check's factor held") && kinds.contains("a minimizer's factor held"), "{kinds}");
}
