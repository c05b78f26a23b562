//! The continuation (`dcone run`) against things it must reproduce: the
//! analytic limit point of a shallow two-bar truss built from the spring
//! term, the agreement of force, displacement and arclength control on a
//! stable branch, and the symmetry breaking of the six-fold-symmetric sheet
//! against plain force stepping from a perturbed start.
use dcone::continuation::solve::{solve, Settings, Target};
use dcone::continuation::RunState;
use dcone::energy::load::Load;
use dcone::energy::stretch::Stretch;
use dcone::mesh::{Mesh, Topology};
use dcone::minimize::{minimize, Method, Params, Problem, TipMode};
use dcone::scene::{build_model, Scene};
use dcone::Model;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-cont-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Von Mises truss: supports at (+-a, 0, 0), apex (the tip) at (0, 0, h).
const A: f64 = 1.0;
const H: f64 = 0.3;
const K: f64 = 100.0;

fn truss() -> Model {
    let positions = vec![0.0, 0.0, H, A, 0.0, 0.0, -A, 0.0, 0.0];
    let bonds = vec![[0, 1], [0, 2]];
    let l0 = A.hypot(H);
    let topology = Topology { n_vertices: 3, triangles: Vec::new(), bonds: bonds.clone(), hinges: Vec::new() };
    let mesh = Mesh { positions, topology, rest_lengths: vec![l0; 2], tip: 0, ids: vec![1, 2, 3] };
    Model { mesh, terms: vec![Box::new(Stretch::new(3, &bonds, &[l0, l0], K))], load: Load { force: 0.0, tip: 0 }, ring: Vec::new(), held: vec![3, 4, 5, 6, 7, 8], hole_reach: 0.0 }
}

/// The load that holds the apex at height w: F = 2 k w (L0 / L - 1).
fn truss_force(w: f64) -> f64 {
    let (l0, l) = (A.hypot(H), A.hypot(w));
    2.0 * K * w * (l0 / l - 1.0)
}

/// The limit point: L^3 = L0 a^2.
fn truss_limit() -> (f64, f64) {
    let l = (A.hypot(H) * A * A).cbrt();
    let w = (l * l - A * A).sqrt();
    (w, truss_force(w))
}

fn truss_run(run: &str, name: &str) -> RunState {
    let scene = Scene::from_toml(&format!("[sheet]\nradius = 2.0\nspacing = 1.0\n[run]\n{run}\n")).unwrap();
    dcone::continuation::run(scene, truss(), &tmp(name), None, false, false).unwrap()
}

#[test]
fn truss_snaps_through_at_its_analytic_limit_load_under_force_control() {
    let (w_c, f_c) = truss_limit();
    let s = truss_run("control = \"force\"\nstart = 0.1\nstep = 0.1\nmax_force = 1.5\nmax_dz = 0.05", "truss-force");
    assert!(!s.failed, "{:?}", s.finished);
    let snaps: Vec<_> = s.events.iter().filter(|e| e.kind == "snap_through").collect();
    assert_eq!(snaps.len(), 1, "{:?}", s.events);
    let e = snaps[0];
    let before = e.details["force_before"].as_f64().unwrap();
    assert!(before < f_c && f_c <= e.force, "bracket {before} .. {} must hold F_max = {f_c}", e.force);
    assert!((e.force - f_c).abs() < 1e-3 * f_c, "snap at {} vs F_max {f_c}", e.force);
    assert!((e.z - (H - w_c)).abs() < 0.02, "snap from z = {} vs the limit point's {}", e.z, H - w_c);
    // every accepted row is an equilibrium of the analytic truss, and the
    // lowest eigenvalue goes to zero at the fold: k_t = dF/dw
    for r in &s.rows {
        let w = H - r.z;
        assert!((truss_force(w) - r.force).abs() < 1e-6 * r.force.abs().max(1.0), "F({w}) = {} vs {}", truss_force(w), r.force);
        assert!(r.lambda_min > 0.0, "{r:?}");
    }
    let last_on_branch = s.rows.iter().filter(|r| r.z < H).map(|r| r.lambda_min).fold(f64::INFINITY, f64::min);
    assert!(last_on_branch < 0.05 * K, "lambda_min near the fold {last_on_branch}");
    // located and classified: a fold, its critical mode along the tangent
    let lp: Vec<_> = s.events.iter().filter(|e| e.kind == "limit_point").collect();
    assert_eq!(lp.len(), 1, "{:?}", s.events);
    assert_eq!(lp[0].details["mechanism"], "fold");
    assert!(lp[0].details["overlap"].as_f64().unwrap() > 0.9, "{:?}", lp[0].details);
    assert!((lp[0].force - f_c).abs() < 1e-3 * f_c, "{} vs {f_c}", lp[0].force);
}

#[test]
fn truss_past_its_limit_point_under_displacement_and_arclength_control() {
    let (_, f_c) = truss_limit();
    for (control, extra) in [("displacement", "start = 0.01\nstep = 0.02\nmax_step = 0.03"), ("arclength", "start = 0.1\nstep = 0.02\nmax_step = 0.05")] {
        let s = truss_run(&format!("control = \"{control}\"\n{extra}\nmax_z = 0.75"), control);
        assert!(!s.failed, "{control}: {:?}", s.finished);
        let fmin = s.rows.iter().map(|r| r.force).fold(f64::INFINITY, f64::min);
        // the whole S-curve: up to the limit load (w > 0), through F < 0, back
        let fmax = s.rows.iter().filter(|r| r.z < H).map(|r| r.force).fold(f64::NEG_INFINITY, f64::max);
        assert!(fmax > 0.97 * f_c && fmax <= f_c * (1.0 + 1e-9), "{control}: max F {fmax} vs {f_c}");
        assert!(fmin < -0.97 * f_c, "{control}: min F {fmin}");
        for r in &s.rows {
            let w = H - r.z;
            assert!((truss_force(w) - r.force).abs() < 1e-6, "{control}: F({w}) = {} vs {}", truss_force(w), r.force);
        }
        assert!(s.rows.last().unwrap().z >= 0.75 - 1e-9);
    }
}

fn sixfold_text() -> String {
    std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/sixfold_r20.toml")).unwrap()
}

/// The six-fold-symmetric scene with its [run] replaced by `run`.
fn sixfold_with(run: &str) -> Scene {
    let text = sixfold_text();
    let head = &text[..text.find("[run]").unwrap()];
    Scene::from_toml(&format!("{head}[run]\n{run}\n")).unwrap()
}

#[test]
fn force_displacement_and_arclength_control_agree_on_the_stable_branch() {
    let force = sixfold_with("control = \"force\"\nstart = 100.0\nstep = 300.0\nmax_force = 2000.0");
    let sf = dcone::continuation::run(force.clone(), build_model(&force), &tmp("qs-force"), None, false, false).unwrap();
    let mut model = build_model(&force);
    let settings = Settings::from_scene(&force, &model);
    for (control, run) in [
        ("displacement", "control = \"displacement\"\nstart = 0.15\nstep = 0.1\nmax_z = 0.65"),
        ("arclength", "control = \"arclength\"\nstart = 100.0\nstep = 0.1\nmax_z = 0.65"),
    ] {
        let scene = sixfold_with(run);
        let s = dcone::continuation::run(scene.clone(), build_model(&scene), &tmp(control), None, false, false).unwrap();
        assert!(!s.failed && s.rows.len() >= 4, "{control}: {:?}", s.finished);
        for r in s.rows.iter().filter(|r| r.force <= 2000.0) {
            assert_eq!(r.status, "minimum");
            // the force-controlled equilibrium at this row's reaction force,
            // reached from the force run's last state (its own path)
            let start = sf.x.clone();
            let eq = solve(&mut model, &settings, &start, Target::Force(r.force));
            assert_eq!(eq.report.status.key(), "converged");
            eprintln!("{control}: F = {} dz = {:e}", r.force, eq.z - r.z);
            assert!((eq.z - r.z).abs() < 1e-7, "{control}: z(F = {}) = {} by force control, {} by {control}", r.force, eq.z, r.z);
        }
    }
}

#[test]
fn the_symmetry_breaking_matches_where_perturbed_force_stepping_leaves_the_symmetric_branch() {
    let scene = sixfold_with("control = \"force\"\nstart = 100.0\nstep = 250.0\nmax_step = 1000.0\nmax_force = 3500.0");
    let s = dcone::continuation::run(scene.clone(), build_model(&scene), &tmp("qs-dcone"), None, false, false).unwrap();
    let dc: Vec<_> = s.events.iter().filter(|e| e.kind == "symmetry_breaking").collect();
    assert_eq!(dc.len(), 1, "{:?}", s.events);
    let crit = s.symmetry_breaking.clone().unwrap();
    assert!((crit.force_hi - crit.force_lo) <= 1e-3 * crit.force, "bracket {crit:?}");
    assert!(crit.lambda_lo > 0.0 && crit.lambda_hi < 0.0, "{crit:?}");
    assert_ne!(crit.branch, "none");
    assert_eq!(dc[0].force, crit.force);
    // the branch switch broke the symmetry: past it the asymmetry grows from
    // the lattice's ~1e-4 (continuously: a supercritical bifurcation)
    let before = dc[0].details["asymmetry_before"].as_f64().unwrap();
    let last = s.rows.last().unwrap();
    assert!(last.asymmetry > 1e-2 && last.asymmetry > 30.0 * before && last.branch != "symmetric", "{before} -> {last:?}");
    assert_eq!(crit.mechanism, "supercritical_bifurcation");
    // displacement control finds the same critical point
    let zc = sixfold_with("control = \"displacement\"\nstart = 0.15\nstep = 0.05\nmax_step = 0.2\nmax_z = 0.8");
    let sd = dcone::continuation::run(zc.clone(), build_model(&zc), &tmp("qs-dcone-z"), None, false, false).unwrap();
    let cd = sd.symmetry_breaking.clone().expect("a symmetry breaking under displacement control");
    println!("F_c: force control {} displacement control {} (z_c {} vs {})", crit.force, cd.force, crit.z, cd.z);
    assert!((cd.force - crit.force).abs() < 2e-3 * crit.force, "F_c {} (z control) vs {} (F control)", cd.force, crit.force);
    assert_eq!(cd.wavenumber, crit.wavenumber);
    // plain force stepping (no bisection, no branch switching) from a start
    // perturbed by 1e-3: where does its asymmetry leave the perturbation's size?
    let noisy = Scene::from_toml(&std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/sixfold_r20.toml")).unwrap().replace("noise = 0.0", "noise = 0.001")).unwrap();
    let model = build_model(&noisy);
    let rings = dcone::continuation::azimuthal::Rings::new(&model.mesh.positions, noisy.sheet.spacing);
    let mut model = model;
    let mut x = model.mesh.positions.clone();
    let params = Params::default();
    let mut trace = Vec::new();
    let mut f = 100.0;
    while f <= 3000.0 {
        model.set_force(f);
        let p = Problem::new(&model, TipMode::Axis);
        let mut m = Method::Newton.build();
        let (xn, rep) = minimize(&p, m.as_mut(), x, &params, &mut |_| {});
        assert_eq!(rep.status.key(), "converged", "F = {f}");
        x = xn;
        trace.push((f, rings.spectrum(&x).asymmetry()));
        f += if f < 2000.0 { 300.0 } else { 20.0 };
    }
    let a0 = trace.iter().find(|t| t.0 >= 2000.0).unwrap().1;
    let a1 = trace.last().unwrap().1;
    assert!(a1 > 30.0 * a0, "the asymmetry must grow from the perturbation's size: {a0} -> {a1}");
    let mid = (a0 * a1).sqrt();
    let leave = trace.iter().find(|t| t.0 >= 2000.0 && t.1 > mid).unwrap().0;
    assert!((leave - crit.force).abs() < 0.03 * crit.force, "perturbed stepping leaves at F = {leave}, the symmetry_breaking event says {}", crit.force);
}

#[test]
fn pulling_through_a_small_hole_reports_the_first_contact() {
    // R = 8 through R_h = 2.5 under z control: the sheet folds on itself
    let scene = Scene::from_toml(
        "[sheet]\nradius = 8.0\n[stretch]\nk = 5.7e5\n[bend]\nJ = 2850.0\n[self_avoid]\n[hole]\nradius = 2.5\ncount = 282\n\
         [run]\ncontrol = \"displacement\"\nstart = 0.2\nstep = 0.2\nmax_step = 0.5\nmax_z = 3.0\nstability = false\n",
    )
    .unwrap();
    let dir = tmp("contact");
    let s = dcone::continuation::run(scene.clone(), build_model(&scene), &dir, None, false, false).unwrap();
    assert!(!s.failed, "{:?}", s.finished);
    let first: Vec<_> = s.events.iter().filter(|e| e.kind == "first_contact").collect();
    assert_eq!(first.len(), 1, "{:?}", s.events);
    let k = first[0].step;
    assert!(k > 0 && s.rows[k].self_avoid > 0.0 && s.rows[..k].iter().all(|r| r.self_avoid == 0.0));
    assert_eq!((first[0].force, first[0].z), (s.rows[k].force, s.rows[k].z));
    // unchecked rows say so, and NaN round-trips through the checkpoint
    assert!(s.rows.iter().all(|r| r.status == "converged" && r.lambda_min.is_nan()));
    let back = dcone::continuation::output::read_checkpoint(&dir.join("checkpoint.json")).unwrap();
    assert!(back.rows[0].lambda_min.is_nan());
    assert!(dir.join(format!("snapshots/step_{k:06}.vtk")).exists(), "a snapshot at the event");
}

/// The tangent predictor against central differences of two neighbouring
/// equilibria of the six-fold-symmetric sheet, under force and displacement control.
#[test]
fn branch_tangent_matches_central_differences_of_equilibria() {
    // free rotation (indefinite along it: the CG path) and pinned (direct solve)
    let text = sixfold_text();
    let pinned = text.replace("[load]\n", "[load]\npin_rotation = true\n");
    assert_ne!(pinned, text);
    for (case, t) in [("free rotation", text.as_str()), ("pinned rotation", pinned.as_str())] {
        tangent_against_differences(case, &Scene::from_toml(t).unwrap());
    }
}

fn tangent_against_differences(case: &str, scene: &Scene) {
    use dcone::continuation::solve::{problem, tangent};
    let scene = scene.clone();
    let mut model = build_model(&scene);
    let mut settings = Settings::from_scene(&scene, &model);
    // equilibria well below the differences' size (their error is ftol / lambda_min)
    settings.params.ftol = 1e-8;
    let x0 = model.mesh.positions.clone();
    let base = solve(&mut model, &settings, &x0, Target::Force(1000.0));
    assert_eq!(base.report.status.key(), "converged");
    for (name, at, dh) in [("force", Target::Force(1000.0), 20.0), ("displacement", Target::Displacement(base.z), 2e-3)] {
        let shifted = |h: f64| match at {
            Target::Force(f) => Target::Force(f + h),
            Target::Displacement(z) => Target::Displacement(z + h),
            _ => unreachable!(),
        };
        let eq = solve(&mut model, &settings, &base.x, at);
        let p = problem(&model, &settings, &at);
        let (st, mut chol) = dcone::stability::analyze_factored(&p, &eq.x, false).unwrap();
        eprintln!("{case}, {name}: stability shift {:e}, lambda_min {:e}, lambda_rotation {:e}", st.shift, st.lambda_min, st.lambda_rotation);
        let t = tangent(&p, &mut chol, st.shift, &eq.x, &at, None).expect("a tangent");
        drop(p);
        let plus = solve(&mut model, &settings, &eq.x, shifted(dh));
        let minus = solve(&mut model, &settings, &eq.x, shifted(-dh));
        let fd: Vec<f64> = plus.x.iter().zip(&minus.x).map(|(a, b)| (a - b) / (2.0 * dh)).collect();
        let err = fd.iter().zip(&t).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        let scale = fd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        eprintln!("{case}, {name}: |tangent - central difference| = {err:.3e} of {scale:.3e}");
        assert!(err < 1e-4 * scale, "{case}, {name}: tangent off by {err:e} (scale {scale:e})");
    }
}

/// The benchmark scenes' sheets are mirror-symmetric about the x axis (the
/// symmetry the branch switch keeps at a degenerate symmetry breaking,
/// `mesh::mirror`), and a noisy start is not.
#[test]
fn benchmark_sheets_have_the_mirror_the_branch_switch_keeps() {
    use dcone::mesh::mirror::Mirror;
    for path in ["problems/bench/run_r100.toml", "problems/bench/run_paper.toml", "problems/sixfold_r20.toml"] {
        let scene = dcone::Scene::from_file(std::path::Path::new(path)).expect(path);
        let model = dcone::scene::build::build_model(&scene);
        let m = Mirror::of(&model.mesh.positions, scene.sheet.spacing).unwrap_or_else(|| panic!("{path}: no mirror"));
        assert_eq!(m.asymmetry(&model.mesh.positions), 0.0, "{path}");
        let ring: Vec<f64> = model.ring.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
        let rm = Mirror::of(&ring, scene.sheet.spacing);
        assert!(rm.is_some(), "{path}: the ring is not mirror-symmetric");
    }
}
