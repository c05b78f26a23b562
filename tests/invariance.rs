//! Symmetries: the sheet's own energy is invariant under rigid motions; the
//! discrete ring's under rotations by 2 pi / n about z; the smooth ring's
//! under any rotation about z.
mod common;
use common::*;
use dcone::energy::TermKind;

fn rotate(x: &[f64], axis: [f64; 3], angle: f64, shift: [f64; 3]) -> Vec<f64> {
    let n = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let [u, v, w] = axis.map(|a| a / n);
    let (c, s) = (angle.cos(), angle.sin());
    let r = [
        [c + u * u * (1.0 - c), u * v * (1.0 - c) - w * s, u * w * (1.0 - c) + v * s],
        [v * u * (1.0 - c) + w * s, c + v * v * (1.0 - c), v * w * (1.0 - c) - u * s],
        [w * u * (1.0 - c) - v * s, w * v * (1.0 - c) + u * s, c + w * w * (1.0 - c)],
    ];
    x.chunks_exact(3)
        .flat_map(|p| [0, 1, 2].map(|a| r[a][0] * p[0] + r[a][1] * p[1] + r[a][2] * p[2] + shift[a]))
        .collect()
}

#[test]
fn sheet_terms_are_invariant_under_rigid_motions() {
    let sc = scene("radius = 20.0", "");
    for case in CASES {
        let (model, x) = case_model(case, &sc);
        let y = rotate(&x, [0.3, -0.5, 0.8], 0.7, [3.1, -2.2, 5.5]);
        for kind in [TermKind::Stretch, TermKind::Bend, TermKind::SelfAvoid] {
            let t = model.term(kind).unwrap();
            let (a, b) = (t.energy(&x), t.energy(&y));
            assert!((a - b).abs() <= 1e-11 * a.abs().max(1.0), "{case} {kind:?}: {a} vs {b}");
        }
    }
}

#[test]
fn ring_symmetries() {
    let mut sc = scene("radius = 20.0", "");
    let (model, x) = case_model("a_flat_noise", &sc);
    let n_ring = model.ring.len() as f64;
    let hole = model.term(TermKind::Hole).unwrap();
    let e0 = hole.energy(&x);
    assert!(e0 > 1.0);
    let y = rotate(&x, [0.0, 0.0, 1.0], 2.0 * std::f64::consts::PI * 7.0 / n_ring, [0.0; 3]);
    let e1 = hole.energy(&y);
    assert!((e0 - e1).abs() < 1e-9 * e0, "discrete ring: {e0} vs {e1} after a rotation by 7 ring spacings");
    sc.hole.as_mut().unwrap().model = dcone::scene::HoleModel::Smooth;
    let (model, x) = case_model("a_flat_noise", &sc);
    let hole = model.term(TermKind::Hole).unwrap();
    let s0 = hole.energy(&x);
    let s1 = hole.energy(&rotate(&x, [0.0, 0.0, 1.0], 0.123, [0.0; 3]));
    assert!((s0 - s1).abs() < 1e-12 * s0, "smooth ring: {s0} vs {s1}");
    // the smooth ring approximates the discrete one it replaces
    println!("discrete ring {e0}, smooth ring {s0}");
    assert!((s0 - e0).abs() < 0.05 * e0);
}
