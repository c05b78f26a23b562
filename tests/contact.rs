//! The sheet never passes through itself or the ring: a step that would
//! tunnel is cut by the conservative-advancement bound (for every
//! minimizer's trial points), and a state in which triangles intersect is
//! found, exactly, and named.
mod common;
use common::*;
use dcone::minimize::{minimize, Method, Params, Problem, TipMode};

/// A sheet folded over itself (no hole): the half x > 0 lies 2 r above the half x < 0.
fn folded(r: f64) -> (dcone::Model, Vec<f64>) {
    let sc = dcone::Scene::from_toml(&format!("[sheet]\nradius = 8.0\n[initial]\nshape = \"fold\"\nfold_radius = {r}\n{PAPER_PHYSICS}")).unwrap();
    generated(&sc)
}

/// Moves the far part of the upper layer (x < -2, away from the bend) down by `dz`.
fn push_down(model: &dcone::Model, x: &[f64], dz: f64) -> Vec<f64> {
    let z0 = model.mesh.positions.chunks_exact(3).map(|c| c[2]).fold(f64::INFINITY, f64::min);
    let mut d = vec![0.0; x.len()];
    for (i, c) in x.chunks_exact(3).enumerate() {
        if c[2] > z0 + 0.6 && c[0] < -2.0 {
            d[3 * i + 2] = -dz;
        }
    }
    d
}

#[test]
fn a_step_through_the_other_layer_is_cut_to_half_the_gap() {
    let (model, x) = folded(0.6);
    assert!(model.check_intersections(&x, "the fold").is_ok());
    // the upper layer 1.2 sigma above the lower one, pushed 4 sigma down: through it
    let d = push_down(&model, &x, 4.0);
    let through: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + b).collect();
    let err = model.check_intersections(&through, "pushed through").unwrap_err().to_string();
    assert!(err.contains("passes through itself") && err.contains("vertex ids"), "{err}");
    let s = model.advance(&x, &d);
    // the layers are about 1.2 apart: about a seventh of the 4 sigma step is safe
    assert!(s > 0.1 && s * 4.0 <= 0.6 * 1.3, "safe fraction {s}");
    let cut: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + s * b).collect();
    // brute force: no non-bonded pair came closer than half its distance
    let n = x.len() / 3;
    let bonded: std::collections::HashSet<(usize, usize)> = model.mesh.topology.bonds.iter().flat_map(|b| [(b[0], b[1]), (b[1], b[0])]).collect();
    let dist = |y: &[f64], i: usize, j: usize| ((0..3).map(|k| (y[3 * i + k] - y[3 * j + k]).powi(2)).sum::<f64>()).sqrt();
    let worst = (0..n)
        .flat_map(|i| (i + 1..n).map(move |j| (i, j)))
        .filter(|p| !bonded.contains(p))
        .map(|(i, j)| dist(&cut, i, j) / dist(&x, i, j))
        .fold(f64::INFINITY, f64::min);
    assert!(worst >= 0.5 - 1e-12, "a pair closed to {worst} of its distance");
    assert!(model.check_intersections(&cut, "the cut step").is_ok());
    // the ring: a sheet pushed down through the ring is caught too
    let (m2, x2) = generated(&scene_with_hole("radius = 8.0", "", 3.0));
    let mut tilted = x2.clone();
    for c in tilted.chunks_exact_mut(3) {
        c[2] = 0.5 * c[0];
    }
    let err = m2.check_intersections(&tilted, "tilted through the ring").unwrap_err().to_string();
    assert!(err.contains("the ring"), "{err}");
}

#[test]
fn no_minimizer_tunnels_when_a_huge_force_pulls_the_sheet_against_the_ring() {
    // a flat sheet of radius 8 over a ring of radius 3, its tip pulled with
    // F = 3e5 (the scale of the d-cone's load at R = 20): every iterate of
    // every method keeps the sheet out of the ring's wire and out of itself
    let (mut model, x) = generated(&scene_with_hole("radius = 8.0", "", 3.0));
    model.set_force(3.0e5);
    let params = Params { ftol: 1e-6, max_iterations: 60, time_limit: Some(std::time::Duration::from_secs(5)), ..Default::default() };
    for method in [Method::Newton, Method::NewtonCg, Method::Lbfgs, Method::Cg, Method::Fire, Method::LbfgsArgmin] {
        let p = Problem::new(&model, TipMode::Axis);
        let mut bad: Option<String> = None;
        let mut m = method.build();
        let (xf, r) = minimize(&p, m.as_mut(), x.clone(), &params, &mut |pr| {
            if bad.is_none() {
                if let Err(e) = model.check_intersections(pr.x, &format!("iteration {}", pr.iteration)) {
                    bad = Some(e.to_string());
                }
            }
        });
        let tip_z = xf[3 * model.tip() + 2];
        println!("{}: {} after {} iterations, tip z {tip_z:.3} ({})", method.key(), r.status.key(), r.iterations, r.message);
        assert!(bad.is_none(), "{}: {}", method.key(), bad.unwrap());
        assert!(model.check_intersections(&xf, "the end").is_ok(), "{}", method.key());
    }
}
