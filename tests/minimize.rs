//! Minimizers: convergence, agreement between methods and with LAMMPS, honest
//! terminations where methods fail, and the second-order check.
mod common;
use common::*;
use dcone::minimize::{minimize, Method, Params, Problem, Report, Termination, TipMode};
use dcone::stability::analyze;
use dcone::Model;

fn run(model: &Model, method: Method, tip: TipMode, x0: Vec<f64>, params: &Params) -> (Vec<f64>, Report) {
    let p = Problem::new(model, tip);
    let mut m = method.build();
    minimize(&p, m.as_mut(), x0, params, &mut |_| {})
}

/// The force recomputed independently of the minimizer's own bookkeeping.
fn true_max_force(model: &Model, tip: TipMode, x: &[f64]) -> f64 {
    let p = Problem::new(model, tip);
    let mut g = vec![0.0; x.len()];
    p.energy_gradient(x, &mut g);
    dcone::minimize::problem::max_force(&g)
}

fn assert_honest(label: &str, model: &Model, tip: TipMode, x: &[f64], r: &Report, ftol: f64) {
    let f = true_max_force(model, tip, x);
    if r.status == Termination::Converged {
        assert!(f <= ftol * (1.0 + 1e-9), "{label}: says converged with max force {f:e} > {ftol:e}");
    }
    assert!((f - r.max_force).abs() <= 1e-9 * f.max(1e-300) || !f.is_finite(), "{label}: reported max force {} vs {f}", r.max_force);
}

fn small(force: f64) -> Model {
    let sc = scene_with_hole("radius = 6.0", "[initial]\nnoise = 0.01\n", 3.0);
    let (mut m, _) = generated(&sc);
    m.set_force(force);
    m
}

#[test]
fn every_method_converges_on_a_small_sheet_to_the_same_minimum() {
    let model = small(100.0);
    let x0 = model.mesh.positions.clone();
    let params = Params { ftol: 1e-6, max_iterations: 200_000, time_limit: Some(std::time::Duration::from_secs(20)), ..Default::default() };
    let (xn, rn) = run(&model, Method::Newton, TipMode::Axis, x0.clone(), &params);
    assert_eq!(rn.status, Termination::Converged, "{rn:?}");
    for method in Method::ALL {
        let (x, r) = run(&model, method, TipMode::Axis, x0.clone(), &params);
        println!("{}: {:?} in {} iterations, {} evaluations, {:.3} s, E = {:.15e}: {}", r.method, r.status, r.iterations, r.evaluations, r.seconds, r.energy, r.message);
        assert_honest(method.key(), &model, TipMode::Axis, &x, &r, params.ftol);
        if method == Method::LbfgsArgmin && r.status != Termination::Converged {
            // argmin's line search works on energies alone and stalls in their
            // round-off near the minimum: shown failing, with its reason
            assert!(!r.message.is_empty());
            continue;
        }
        assert_eq!(r.status, Termination::Converged, "{}: {}", r.method, r.message);
        assert!((r.energy - rn.energy).abs() < 1e-10 * rn.energy.abs(), "{}: E {} vs newton {}", r.method, r.energy, rn.energy);
        let tip = 3 * model.tip() + 2;
        assert!((x[tip] - xn[tip]).abs() < 1e-6, "{}: tip z {} vs {}", r.method, x[tip], xn[tip]);
    }
}

#[test]
fn newton_pcg_on_a_single_precision_factor_reaches_newtons_minimum() {
    // large enough for a supernodal factor, which newton-pcg keeps in single precision
    let sc = scene_with_hole("radius = 20.0", "[initial]\nnoise = 0.01\n", 5.0);
    let (mut model, _) = generated(&sc);
    model.set_force(2000.0);
    let x0 = model.mesh.positions.clone();
    let params = Params { ftol: 1e-6, max_iterations: 500, ..Default::default() };
    let (xn, rn) = run(&model, Method::Newton, TipMode::Axis, x0.clone(), &params);
    assert_eq!(rn.status, Termination::Converged, "{rn:?}");
    let p = Problem::new(&model, TipMode::Axis);
    let mut m = Method::NewtonPcg.build();
    let (x, r) = minimize(&p, m.as_mut(), x0, &params, &mut |_| {});
    assert!(m.take_factor().expect("newton-pcg's factor").is_single(), "the preconditioner was not single precision");
    println!("newton {} it, newton-pcg {} it, E {:.15e} / {:.15e}", rn.iterations, r.iterations, rn.energy, r.energy);
    assert_eq!(r.status, Termination::Converged, "{r:?}");
    assert_honest("newton-pcg", &model, TipMode::Axis, &x, &r, params.ftol);
    assert!((r.energy - rn.energy).abs() < 1e-10 * rn.energy.abs(), "E {} vs newton {}", r.energy, rn.energy);
    let tip = 3 * model.tip() + 2;
    assert!((x[tip] - xn[tip]).abs() < 1e-6, "tip z {} vs {}", x[tip], xn[tip]);
    let stability = analyze(&p, &x).expect("the check");
    assert!(stability.lambda_min > 0.0, "a minimum: {stability:?}");
}

#[test]
fn newton_minimum_matches_lammps_cg_minimum() {
    use dcone::io::lammps_run::{lmp_available, read_force_dump, run_lmp};
    assert!(lmp_available(), "LAMMPS (`lmp`) is needed: apt-get install -y lammps (.ci/run does)");
    let sc = scene_with_hole("radius = 6.0", "[initial]\nnoise = 0.01\n[load]\nforce = 100.0\n", 3.0);
    let (model, x0) = generated(&sc);
    let dir = std::env::temp_dir().join(format!("dcone-min-lmp-{}", std::process::id()));
    dcone::commands::export::export(&sc, &model, &x0, &dir, "minimize test").unwrap();
    let log = run_lmp(&dir, "in.minimize").unwrap();
    assert!(log.contains("Stopping criterion = force tolerance"), "LAMMPS did not converge:\n{log}");
    let dump = read_force_dump(&dir.join("final.dump")).unwrap();
    let xl: Vec<f64> = (0..model.n_vertices()).flat_map(|v| dump[&model.mesh.ids[v]].0).collect();
    let (xn, rn) = run(&model, Method::Newton, TipMode::Axis, x0, &Params::default());
    assert_eq!(rn.status, Termination::Converged);
    let el = model.energy(&xl);
    println!("dcone newton E = {:.15e}, LAMMPS cg E = {el:.15e}", rn.energy);
    assert!((rn.energy - el).abs() < 1e-9 * el.abs());
    let worst = xn.iter().zip(&xl).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst < 1e-5, "positions differ by up to {worst}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// R = 20, R_h = 10, F = 100: the equilibrium with the tip held on the axis
/// (its scene, model, state and report).
fn axis_equilibrium() -> (dcone::Scene, Model, Vec<f64>, Report) {
    let sc = scene("radius = 20.0", "[load]\nforce = 100.0\n");
    let (model, x0) = generated(&sc);
    let (x, r) = run(&model, Method::Newton, TipMode::Axis, x0, &Params { ftol: 1e-8, ..Default::default() });
    assert_eq!(r.status, Termination::Converged, "{}", r.message);
    (sc, model, x, r)
}

#[test]
fn symmetric_equilibrium_with_a_free_tip_is_a_saddle() {
    // R = 20, R_h = 10, F = 100: measured with an independent Newton solver,
    // lowest eigenvalue about -0.04 with the tip free, positive on the axis.
    // The equilibrium is found with the tip on the axis; by symmetry it is
    // one with the tip free too (a minimization with the tip free reaches
    // the saddle only while round-off keeps the mirror symmetry exact, and
    // a different fill-reducing order of the factor leaves it).
    let (_, model, x, _) = axis_equilibrium();
    let free_force = true_max_force(&model, TipMode::Free, &x);
    assert!(free_force < 1e-7, "the axis equilibrium has a lateral tip force {free_force:e}");
    for (tip, saddle) in [(TipMode::Axis, false), (TipMode::Free, true)] {
        let p = Problem::new(&model, tip);
        let s = analyze(&p, &x).unwrap();
        println!("{tip:?}: lambda_min {:.5} lambda_rotation {:.5} lambda_min_all {:.5}", s.lambda_min, s.lambda_rotation, s.lambda_min_all);
        assert_eq!(s.is_saddle(1e-8), saddle, "{tip:?}: lambda_min = {}", s.lambda_min);
        if saddle {
            assert!((s.lambda_min + 0.04).abs() < 0.02, "free tip at F = 100: lambda_min {} (expected about -0.04)", s.lambda_min);
        }
    }
}

#[test]
fn newton_raphson_returns_to_the_saddle_newton_leaves() {
    // the saddle of the test above (the axis equilibrium with the tip free,
    // lambda_min about -0.04), perturbed by 1e-3 sigma along its unstable
    // mode and by 1e-6 at random (1e-4 at random, bond strains of 1e-4 and
    // forces of 60, is outside Newton-Raphson's basin): Newton's descending
    // steps leave it for a lower minimum; Newton-Raphson's full steps on the
    // L D L^T return to it
    let (sc, model, x, r) = axis_equilibrium();
    let p = Problem::new(&model, TipMode::Free);
    let s = analyze(&p, &x).unwrap();
    assert!(s.is_saddle(1e-8), "lambda_min {}", s.lambda_min);
    let scale = 1e-3 / s.mode.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let start: Vec<f64> = x.iter().zip(&s.mode).enumerate().map(|(i, (a, m))| a + scale * m + 1e-6 * ((i as f64) * 0.77).sin()).collect();
    let distance = |y: &[f64]| y.iter().zip(&x).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
    let params = Params { ftol: 1e-8, ..Default::default() };
    let (xr, rr) = minimize(&p, &mut dcone::minimize::newton_raphson::NewtonRaphson::default(), start.clone(), &params, &mut |_| {});
    assert_eq!(rr.status, Termination::Converged, "{}", rr.message);
    assert!(rr.iterations <= 6, "Newton-Raphson took {} iterations", rr.iterations);
    assert!(distance(&xr) < 1e-6, "Newton-Raphson ended {:.2e} sigma from the saddle", distance(&xr));
    assert!(analyze(&p, &xr).unwrap().is_saddle(1e-8));
    // handed a shifted (positive definite) factor of the saddle's Hessian,
    // as a check beside a crossing leaves one, it takes no chord step on it
    // (whose component along the unstable mode points away from the saddle);
    // handed the saddle's own L D L^T, it does
    for ldlt in [false, true] {
        let mut chol = dcone::sparse_cholesky::Cholesky::default();
        let mut h = p.hessian(&x);
        assert!(if ldlt { chol.factor_ldlt(&mut h, 0.0, &x) } else { chol.factor(&mut h, 0.1, &x) });
        chol.tag = Some(dcone::sparse_cholesky::fingerprint(&x, &p.free));
        let mut nr = dcone::minimize::newton_raphson::NewtonRaphson::default();
        dcone::minimize::Minimizer::warm(&mut nr, chol);
        let (xh, rh) = minimize(&p, &mut nr, start.clone(), &params, &mut |_| {});
        assert_eq!(rh.status, Termination::Converged, "handed {}: {}", if ldlt { "L D L^T" } else { "shifted L L^T" }, rh.message);
        assert!(distance(&xh) < 1e-6 && rh.iterations <= 6, "handed a factor: {} iterations, {:.2e} sigma from the saddle", rh.iterations, distance(&xh));
    }
    let (xn, rn) = run(&model, Method::Newton, TipMode::Free, start, &params);
    assert_eq!(rn.status, Termination::Converged, "{}", rn.message);
    assert!(rn.energy < r.energy - 1e-6 && distance(&xn) > 0.1, "Newton stayed at the saddle: {:.2e} sigma, energy {} vs {}", distance(&xn), rn.energy, r.energy);
    // far from any stationary point it says so instead of wandering
    let flat = generated(&sc).1;
    let (_, rf) = minimize(&p, &mut dcone::minimize::newton_raphson::NewtonRaphson::default(), flat, &params, &mut |_| {});
    assert_eq!(rf.status, Termination::Stalled, "from the flat start: {} {}", rf.status.key(), rf.message);
    assert!(rf.iterations <= 3 && rf.message.starts_with("newton-raphson: "), "{} it: {}", rf.iterations, rf.message);
}

/// The eigenvalue `lambda_min` reports: the lowest of a positive definite
/// Hessian, the negative one nearest zero of an indefinite one.
fn reported(eigenvalues: &[f64]) -> f64 {
    let min = eigenvalues.iter().copied().fold(f64::INFINITY, f64::min);
    if min > 0.0 {
        min
    } else {
        eigenvalues.iter().copied().filter(|&v| v < 0.0).fold(f64::NEG_INFINITY, f64::max)
    }
}

#[test]
fn lanczos_agrees_with_a_dense_eigensolver() {
    // a noisy start (indefinite), its minimum on the axis (definite), and a
    // free tip under load (a saddle)
    let sc = scene_with_hole("radius = 4.0", "[initial]\nnoise = 0.05\nz0 = 0.9\n", 2.0);
    let (model, x) = generated(&sc);
    dense_check(&model, TipMode::Axis, &x);
    let (xm, r) = run(&model, Method::Newton, TipMode::Axis, x.clone(), &Params { ftol: 1e-8, ..Default::default() });
    assert_eq!(r.status, Termination::Converged);
    dense_check(&model, TipMode::Axis, &xm);
    let sc = scene_with_hole("radius = 4.0", "[load]\nforce = 40.0\n", 2.0);
    let (model, x0) = generated(&sc);
    let (xf, r) = run(&model, Method::Newton, TipMode::Free, x0, &Params { ftol: 1e-8, ..Default::default() });
    assert_eq!(r.status, Termination::Converged);
    dense_check(&model, TipMode::Free, &xf);
}

fn dense_check(model: &Model, tip: TipMode, x: &[f64]) {
    let x = x.to_vec();
    let p = Problem::new(model, tip);
    let s = analyze(&p, &x).unwrap();
    let h = dcone::model::symmetric_dense(&p.hessian(&x));
    let n = x.len();
    let r = dcone::stability::rotation_mode(&p, &x);
    // project held coordinates (identity rows) and the rotation out
    let mut basis: Vec<usize> = (0..n).filter(|&i| p.free[i]).collect();
    basis.sort();
    let m = basis.len();
    let hf = nalgebra::DMatrix::from_fn(m, m, |i, j| h[(basis[i], basis[j])]);
    let all = reported(nalgebra::SymmetricEigen::new(hf.clone()).eigenvalues.as_slice());
    let rv = nalgebra::DVector::from_fn(m, |i, _| r[basis[i]]);
    let proj = nalgebra::DMatrix::identity(m, m) - &rv * rv.transpose();
    let hp = &proj * hf * &proj + &rv * rv.transpose() * 1e9;
    let rot = reported(nalgebra::SymmetricEigen::new(hp).eigenvalues.as_slice());
    println!("{tip:?}: lanczos {} / {} (shift {}, residual {:.1e}), dense {rot} / {all}", s.lambda_min, s.lambda_min_all, s.shift, s.residual);
    assert!((s.lambda_min_all - all).abs() < 1e-6 * all.abs().max(1.0), "all: {} vs dense {all}", s.lambda_min_all);
    assert!((s.lambda_min - rot).abs() < 1e-6 * rot.abs().max(1.0), "projected: {} vs dense {rot}", s.lambda_min);
}

#[test]
fn a_nan_start_is_rejected_before_any_work() {
    let model = small(100.0);
    let mut x0 = model.mesh.positions.clone();
    x0[7] = f64::NAN;
    for method in Method::ALL {
        let (_, r) = run(&model, method, TipMode::Axis, x0.clone(), &Params::default());
        assert_eq!(r.status, Termination::NonFinite);
        assert_eq!(r.evaluations, 0, "{}: no evaluation may happen", r.method);
        assert!(r.message.contains("vertex 2"), "{}", r.message);
    }
}

#[test]
fn overlapping_and_contact_rich_starts_end_honestly() {
    // a fold with a layer gap of 0.5 sigma: WCA forces of order 1e7
    let sc = scene_with_hole("radius = 6.0", "[initial]\nshape = \"fold\"\nfold_radius = 0.25\nnoise = 0.02\n", 3.0);
    let (mut model, x0) = generated(&sc);
    model.set_force(100.0);
    let g0 = true_max_force(&model, TipMode::Axis, &x0);
    assert!(g0 > 1e6, "the start must overlap: max force {g0:e}");
    let params = Params { ftol: 1e-6, max_iterations: 3000, time_limit: Some(std::time::Duration::from_secs(20)), ..Default::default() };
    for method in Method::ALL {
        let (x, r) = run(&model, method, TipMode::Axis, x0.clone(), &params);
        println!("{}: {:?} {} ({} it)", r.method, r.status, r.message, r.iterations);
        assert_honest(method.key(), &model, TipMode::Axis, &x, &r, params.ftol);
        if method == Method::Newton {
            assert_eq!(r.status, Termination::Converged, "{}", r.message);
        }
    }
}

#[test]
fn a_load_that_pulls_the_sheet_through_never_converges() {
    // far beyond what a ring of radius 3 can hold for a sheet of radius 6
    let model = small(2e6);
    let params = Params { ftol: 1e-6, max_iterations: 300, ..Default::default() };
    for method in Method::ALL {
        let (x, r) = run(&model, method, TipMode::Axis, model.mesh.positions.clone(), &params);
        println!("{}: {:?} {}; tip z {}", r.method, r.status, r.message, r.tip_z);
        assert_ne!(r.status, Termination::Converged, "{} claims an equilibrium at F = 2e6", r.method);
        assert_honest(method.key(), &model, TipMode::Axis, &x, &r, params.ftol);
        assert!(!r.message.is_empty());
    }
}

#[test]
fn near_zero_soft_modes_end_honestly() {
    // a light load, tip on the axis and free: the symmetric state with a free
    // tip is a saddle with a soft sliding mode, and rotation is nearly free;
    // no method may claim convergence it does not have
    let sc = scene_with_hole("radius = 8.0", "[initial]\nnoise = 0.005\n[load]\nforce = 5.0\n", 4.0);
    let (model, x0) = generated(&sc);
    let params = Params { ftol: 1e-6, max_iterations: 100_000, time_limit: Some(std::time::Duration::from_secs(4)), ..Default::default() };
    for tip in [TipMode::Axis, TipMode::Free] {
        for method in Method::ALL {
            let (x, r) = run(&model, method, tip, x0.clone(), &params);
            println!("{tip:?} {}: {:?} {} ({} it)", r.method, r.status, r.message, r.iterations);
            assert_honest(method.key(), &model, tip, &x, &r, params.ftol);
            if r.status != Termination::Converged {
                assert!(!r.message.is_empty(), "{}: a failure must say why", r.method);
            }
        }
        let (x, r) = run(&model, Method::Newton, tip, x0.clone(), &params);
        if r.status == Termination::Converged {
            let s = analyze(&Problem::new(&model, tip), &x).unwrap();
            println!("{tip:?} newton: lambda_min {:.3e} lambda_rotation {:.3e}", s.lambda_min, s.lambda_rotation);
            // from a perturbed start, Newton's shifted steps leave the saddle:
            // with the tip free the sheet slides off the axis to a true minimum
            let t = 3 * model.tip();
            println!("{tip:?} newton: tip at ({:.4}, {:.4})", x[t], x[t + 1]);
            assert!(s.lambda_min > 0.0, "{tip:?}: Newton stopped on a saddle, lambda_min {}", s.lambda_min);
            if tip == TipMode::Free {
                assert!(x[t].hypot(x[t + 1]) > 1e-3, "the free tip must have left the axis");
            }
        }
    }
}

#[test]
fn just_below_the_dcone_every_method_ends_honestly() {
    // locate the symmetry breaking of the six-fold scene with the continuation, then
    // start every method from its last stable state (lambda_min near zero),
    // perturbed, at that load
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems/sixfold_r20.toml");
    let text = std::fs::read_to_string(&path).unwrap().replace("max_force = 12000.0", "max_force = 3000.0");
    let sc = dcone::scene::Scene::from_toml(&text).unwrap();
    let dir = std::env::temp_dir().join(format!("dcone-below-fc-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let state = dcone::continuation::run(sc.clone(), dcone::scene::build_model(&sc), &dir, None, false, false).unwrap();
    let crit = state.symmetry_breaking.expect("the six-fold scene loses its symmetry below F = 3000");
    let soft = crit.lambda_lo;
    let mut model = dcone::scene::build_model(&sc);
    let x_c = dcone::io::snapshot::Snapshot::read(&dir.join("symmetry_breaking.snapshot.json"), model.n_vertices()).unwrap().x;
    model.set_force(crit.force_lo);
    println!("F_c bracket {} .. {}, lambda_min below {soft:e}", crit.force_lo, crit.force_hi);
    assert!(soft > 0.0 && soft < 0.1, "a soft mode near zero: {soft}");
    let mut x0 = x_c.clone();
    dcone::mesh::placement::perturb(&mut x0, 1e-3, 7, &[model.tip()]);
    let params = Params { ftol: 1e-6, max_iterations: 100_000, time_limit: Some(std::time::Duration::from_secs(2)), ..Default::default() };
    for method in Method::ALL {
        let (x, r) = run(&model, method, TipMode::Axis, x0.clone(), &params);
        println!("{}: {:?} {} ({} it, max force {:.2e})", r.method, r.status, r.message, r.iterations, r.max_force);
        assert_honest(method.key(), &model, TipMode::Axis, &x, &r, params.ftol);
        if r.status != Termination::Converged {
            assert!(!r.message.is_empty(), "{}: a failure must say why", r.method);
        }
    }
    let (x, r) = run(&model, Method::Newton, TipMode::Axis, x0, &params);
    assert_eq!(r.status, Termination::Converged, "{}", r.message);
    let s = analyze(&Problem::new(&model, TipMode::Axis), &x).unwrap();
    assert!(s.lambda_min > 0.0, "Newton just below F_c must end on a minimum: {}", s.lambda_min);
}

/// A force that pulls the whole sheet through the hole has no equilibrium:
/// the minimizer says so (`fell_through`) instead of descending for ever.
#[test]
fn a_sheet_pulled_through_the_hole_is_reported() {
    let sc = scene_with_hole("radius = 4.0", "[initial]\nnoise = 0.0\n[load]\nforce = 2.0e6\n", 3.0);
    let (model, x0) = generated(&sc);
    let t0 = std::time::Instant::now();
    let (x, r) = run(&model, Method::Newton, TipMode::Axis, x0, &Params::default());
    println!("{r:?} in {:.2} s", t0.elapsed().as_secs_f64());
    assert_eq!(r.status, Termination::FellThrough, "{r:?}");
    assert!(r.message.contains("pulled through the hole"), "{}", r.message);
    assert!(model.fell_through(&x));
    // at a force the ring holds, it converges
    let sc = scene_with_hole("radius = 4.0", "[initial]\nnoise = 0.0\n[load]\nforce = 100.0\n", 3.0);
    let (model, x0) = generated(&sc);
    let (x, r) = run(&model, Method::Newton, TipMode::Axis, x0, &Params::default());
    assert_eq!(r.status, Termination::Converged, "{r:?}");
    assert!(!model.fell_through(&x));
}

/// A soft mode handed to Newton (`Minimizer::neutral`) is kept while it is
/// soft and left out of the steps, and one that is not soft is dropped. On a
/// sheet over the smooth ring with the tip on the axis, the rotation about z
/// is an exact symmetry: its eigenvalue is zero to round-off. Fitted to the
/// Hessian's factor it stays active (one inverse iteration keeps it on the
/// rotation); a stiff mode (the uniform lift) is dropped. Newton and
/// newton-pcg handed the rotation converge from a perturbed start to the
/// same energy and the same turn as without it (the symmetry makes the
/// gradient's component along it vanish, so leaving it alone changes
/// nothing here); handed the stiff mode they take exactly their own steps.
/// (The mode that needs it, the paper wrinkle's orientation at 1e-10 with a
/// gradient along it, is measured in `benches/results/scale/`.)
#[test]
fn newton_keeps_a_neutral_mode_and_drops_a_stiff_one() {
    use dcone::minimize::neutral::Neutral;
    use dcone::minimize::problem::dot;
    use dcone::stability::{rotation_mode, SADDLE_TOLERANCE};
    let mut sc = scene_with_hole("radius = 6.0", "[initial]\nnoise = 0.01\n[load]\nforce = 100.0\n", 3.0);
    sc.hole.as_mut().unwrap().model = dcone::scene::HoleModel::Smooth;
    let (model, x0) = generated(&sc);
    let params = Params { ftol: 1e-7, ..Default::default() };
    let (xs, rs) = run(&model, Method::Newton, TipMode::Axis, x0, &params);
    assert_eq!(rs.status, Termination::Converged, "{rs:?}");
    let p = Problem::new(&model, TipMode::Axis);
    let r = rotation_mode(&p, &xs);
    let mut hr = vec![0.0; r.len()];
    p.hvp(&xs, &r, &mut hr);
    let lambda_r = dot(&r, &hr);
    println!("rotation's Rayleigh quotient at the minimum: {lambda_r:e}");
    assert!(lambda_r.abs() < SADDLE_TOLERANCE, "the smooth ring's rotation is not neutral: {lambda_r:e}");
    let mut stiff = vec![0.0; r.len()];
    stiff.iter_mut().skip(2).step_by(3).for_each(|v| *v = 1.0);
    p.project(&mut stiff);
    let n = dot(&stiff, &stiff).sqrt();
    stiff.iter_mut().for_each(|v| *v /= n);
    // fitted to the factor of the Hessian at the minimum
    let mut h = p.hessian(&xs);
    let mut chol = dcone::sparse_cholesky::Cholesky::default();
    assert!(chol.factor(&mut h, 1e-7, &xs));
    // soft up to ftol / 0.25 sigma of travel, as a trial hands it
    let lambda_max = params.ftol / 0.25;
    let mut kept = Neutral::new(r.clone(), params.ftol, lambda_max);
    kept.refresh(&p, &xs, &mut chol);
    let mut dropped = Neutral::new(stiff.clone(), params.ftol, lambda_max);
    dropped.refresh(&p, &xs, &mut chol);
    assert!(kept.active() && !dropped.active(), "rotation kept {}, lift dropped {}", kept.active(), !dropped.active());
    let mut d = r.clone();
    kept.deflate(&mut d);
    assert!(dot(&d, &d).sqrt() < 1e-6, "the deflated rotation keeps {:e}", dot(&d, &d).sqrt());
    // a start off the minimum: a smooth out-of-plane bump
    let start: Vec<f64> = xs.chunks_exact(3).flat_map(|c| [c[0], c[1], c[2] + 0.02 * (0.7 * c[0]).sin() * (0.4 * c[1]).cos()]).collect();
    for method in [Method::Newton, Method::NewtonPcg] {
        let solve = |mode: Option<&Vec<f64>>| {
            let mut m = method.build();
            if let Some(v) = mode {
                m.neutral(Neutral::new(v.clone(), params.ftol, lambda_max));
            }
            minimize(&p, m.as_mut(), start.clone(), &params, &mut |_| {})
        };
        let (xn, rn) = solve(Some(&r));
        let (xf, rf) = solve(None);
        let (xt, rt) = solve(Some(&stiff));
        let turned = |x: &[f64]| dot(&x.iter().zip(&start).map(|(a, b)| a - b).collect::<Vec<f64>>(), &r);
        println!("{}: neutral {} it, turned {:.3e}; none {} it, turned {:.3e}; stiff {} it", method.key(), rn.iterations, turned(&xn), rf.iterations, turned(&xf), rt.iterations);
        assert_eq!(rn.status, Termination::Converged, "{}: {rn:?}", method.key());
        assert_honest(method.key(), &model, TipMode::Axis, &xn, &rn, params.ftol);
        assert!((rn.energy - rs.energy).abs() < 1e-10 * rs.energy.abs(), "{}: E {} vs {}", method.key(), rn.energy, rs.energy);
        assert!((turned(&xn) - turned(&xf)).abs() < 1e-10, "{}: turned by {:e} against {:e}", method.key(), turned(&xn), turned(&xf));
        assert_eq!(xt, xf, "{}: a stiff mode was not dropped", method.key());
        assert_eq!(rt.iterations, rf.iterations);
    }
}

/// `stability::restricted_lowest` (`run.keep_mirror`) against a dense
/// eigensolver on the fields symmetric about the x axis: at a minimum
/// (a factor of the slightly shifted Hessian: the rigid rotation is free)
/// and at the free tip's saddle (an `L D L^T`).
#[test]
fn the_symmetric_fields_lowest_eigenvalue_agrees_with_a_dense_eigensolver() {
    let sc = scene_with_hole("radius = 4.0", "[initial]\nnoise = 0.0\n[load]\nforce = 40.0\n", 2.0);
    let (model, x0) = generated(&sc);
    let mirror = dcone::mesh::mirror::Mirror::of(&model.mesh.positions, sc.sheet.spacing).expect("a mirror-symmetric lattice");
    let (xm, r) = run(&model, Method::Newton, TipMode::Axis, x0, &Params { ftol: 1e-9, ..Default::default() });
    assert_eq!(r.status, Termination::Converged);
    let mut xm = xm;
    mirror.symmetrize(&mut xm);
    for (tip, saddle) in [(TipMode::Axis, false), (TipMode::Free, true)] {
        let full = Problem::new(&model, tip);
        let (s, chol) = dcone::stability::analyze_reusing(&full, &xm, false, Default::default()).unwrap();
        let mut p = Problem::new(&model, tip);
        p.mirror = Some(&mirror);
        let (sym, _) = dcone::stability::restricted_lowest(&p, &xm, chol);
        let sym = sym.expect("converged");
        // the dense Hessian on an orthonormal basis of the symmetric free fields
        let h = dcone::model::symmetric_dense(&full.hessian(&xm));
        let n = xm.len();
        let mut basis: Vec<Vec<f64>> = Vec::new();
        for k in 0..n {
            let mut e = vec![0.0; n];
            e[k] = 1.0;
            p.restrict(&mut e);
            let norm = e.iter().map(|v| v * v).sum::<f64>().sqrt();
            // one basis vector per vertex pair and coordinate: keep it once
            if norm > 0.0 && basis.iter().all(|b| b.iter().zip(&e).map(|(a, c)| a * c).sum::<f64>().abs() < 1e-12) {
                basis.push(e.iter().map(|v| v / norm).collect());
            }
        }
        let m = basis.len();
        let hb: Vec<Vec<f64>> = basis.iter().map(|b| (0..n).map(|i| (0..n).map(|j| h[(i, j)] * b[j]).sum()).collect()).collect();
        let hs = nalgebra::DMatrix::from_fn(m, m, |i, j| basis[i].iter().zip(&hb[j]).map(|(a, c)| a * c).sum::<f64>());
        let dense = nalgebra::SymmetricEigen::new(hs).eigenvalues.iter().cloned().fold(f64::INFINITY, f64::min);
        println!("{tip:?}: full lambda_min {:.6e}, symmetric fields {:.6e} (dense {dense:.6e}), {} basis vectors of {n}", s.lambda_min, sym.lambda_min, m);
        assert_eq!(s.is_saddle(1e-8), saddle);
        assert!((sym.lambda_min - dense).abs() < 1e-6 * dense.abs().max(1.0), "restricted {} against dense {dense}", sym.lambda_min);
        // a minimum's lowest mode is symmetric here; at the saddle the
        // symmetric fields hold a negative eigenvalue too (the tip's tilt
        // along x), which an `L D L^T` reports as the one nearest zero
        assert_eq!(sym.lambda_min < -1e-8, saddle);
        if !saddle {
            assert!((sym.lambda_min - s.lambda_min).abs() < 1e-6 * s.lambda_min.abs(), "{} against {}", sym.lambda_min, s.lambda_min);
        }
    }
}
