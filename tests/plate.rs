//! The low-load response against the linear plate: a point load at the
//! centre of a plate resting on a ring of radius R_h with a free overhang
//! out to R (`dcone::analysis::plate`, derived there):
//! `z / F = R_h^2 / (8 pi B) [1 + (1 - nu) / (2 (1 + nu)) (R_h / R)^2]`,
//! B = (sqrt 3 / 2) J, nu = 1/3, between the clamped and the simply
//! supported plate. Deflections here are ~1e-3 sigma, far below the sheet's
//! effective thickness sqrt(12 B / Y) ~ 0.2 sigma, so the membrane's
//! stretching is negligible (its share ~ (z / t)^2 ~ 1e-5).
//!
//! The ring is a soft WCA contact: the sheet sinks into it by a little.
//! The tip's deflection relative to the sheet at the ring is the plate's;
//! the sinking is reported apart.
mod common;
use common::*;
use dcone::analysis::plate::{clamped_compliance, ring_compliance, simply_supported_compliance};
use dcone::minimize::{minimize, Method, Params, Problem, Termination, TipMode};

/// (tip deflection / F, tip deflection relative to the ring / F, sinking at the ring / F).
fn compliance(rh: f64, force: f64) -> (f64, f64, f64) {
    let count = 6 * ((2.0 * std::f64::consts::PI * rh / (0.05 * 1.122462048309373)) / 6.0).round() as usize;
    let sc = scene_with_hole(&format!("radius = {:?}", 4.0 * rh), &format!("[initial]\nnoise = 0.0\n[load]\nforce = {force:?}\n"), rh);
    let mut sc = sc;
    sc.hole.as_mut().unwrap().count = Some(count);
    let (model, x0) = generated(&sc);
    let p = Problem::new(&model, TipMode::Axis);
    let mut m = Method::Newton.build();
    let params = Params { ftol: 1e-7, ..Default::default() };
    let (x, r) = minimize(&p, m.as_mut(), x0.clone(), &params, &mut |_| {});
    assert_eq!(r.status, Termination::Converged, "{r:?}");
    let tip = model.tip();
    let z_tip = x0[3 * tip + 2] - x[3 * tip + 2];
    // the sheet's sinking at the ring: the mean downward displacement of the
    // vertices within half a spacing of r = R_h
    let d = 1.122462048309373;
    let (mut s, mut n) = (0.0, 0);
    for v in 0..model.n_vertices() {
        let r0 = x0[3 * v].hypot(x0[3 * v + 1]);
        if (r0 - rh).abs() < 0.5 * d {
            s += x0[3 * v + 2] - x[3 * v + 2];
            n += 1;
        }
    }
    let sink = s / n as f64;
    (z_tip / force, (z_tip - sink) / force, sink / force)
}

/// The incremental compliance `dz / dF` at F = 5 (z ~ 3e-3 to 1e-2 sigma):
/// the first contacts with the ring seat the sheet nonlinearly (at F = 5
/// the sheet has sunk ~1e-3 sigma into the WCA ring, 44 % of the tip's
/// deflection at R_h = 4; at F = 2 to 4 the total z / F changes by 30 %),
/// so the plate is compared with the increment, where the seated contact
/// adds only ~1e-5 / F. Measured: the sheet is 19 % more compliant than the
/// plate at R_h = 4 and 10 % at R_h = 8, an O(d / R_h) correction that halves
/// when R_h doubles (as if the support sat 0.37 sigma outside R_h).
#[test]
fn low_load_compliance_is_the_plate_on_a_ring() {
    let (j, nu) = (2850.0, 1.0 / 3.0);
    let b = 3f64.sqrt() / 2.0 * j;
    let (f, df) = (5.0, 0.1);
    let mut errors = Vec::new();
    for rh in [4.0, 8.0] {
        let plate = ring_compliance(rh, 4.0 * rh, b, nu);
        let (cl, ss) = (clamped_compliance(rh, b), simply_supported_compliance(rh, b, nu));
        let (t1, r1, s1) = compliance(rh, f);
        let (t2, r2, s2) = compliance(rh, f + df);
        let inc = |a: f64, b: f64| ((f + df) * b - f * a) / df;
        let (tip, relative, sink) = (inc(t1, t2), inc(r1, r2), inc(s1, s2));
        let err = relative / plate - 1.0;
        println!(
            "R_h = {rh}, R = {}: dz/dF tip {tip:.5e}, tip - ring {relative:.5e}, plate {plate:.5e} (clamped {cl:.5e}, simply supported {ss:.5e}): error {err:+.3e} (support as if at R_h + {:.3} sigma); the ring's seated contact adds {sink:.3e}; at F = {f}: z = {:.3e}, sunk into the ring {:.3e} ({:.0} % of z)",
            4.0 * rh,
            rh * ((relative / plate).sqrt() - 1.0),
            t1 * f,
            s1 * f,
            100.0 * s1 / t1
        );
        assert!(relative > cl && relative < ss, "outside the clamped / simply supported bounds");
        assert!(sink.abs() < 0.05 * relative, "the seated contact should add little: {sink:e}");
        errors.push(err);
    }
    assert!(errors.iter().all(|e| *e > 0.0), "errors {errors:?}");
    assert!(errors[0] < 0.25 && errors[1] < 0.125, "errors {errors:?}");
    // O(d / R_h): doubling R_h halves the error
    let ratio = errors[1] / errors[0];
    assert!(ratio > 0.35 && ratio < 0.65, "error ratio {ratio} for R_h 4 -> 8: {errors:?}");
}
