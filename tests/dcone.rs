//! The paper's d-cone on the quickstart sheet (R = 20, R_h = 5): the
//! symmetry breaking and the d-cone located by force, displacement and
//! arclength control at one F_c, the snap into the bending-dominated fold,
//! the hysteresis (the fold branch traced back to its end, the Maxwell
//! point), and the classification of losses of stability (a branch point on
//! the six-fold-symmetric sheet, a sign change of lambda_min on the paper's
//! 1120-vertex ring; the fold is the truss's, in tests/continuation.rs).
use dcone::continuation::{Critical, RunState};
use dcone::scene::{build_model, Scene};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("dcone-dc-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn problem_text(name: &str) -> String {
    std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("problems").join(name)).unwrap()
}

/// A scene of `problems/` with its [run] replaced by `run`.
fn with_run(name: &str, run: &str) -> Scene {
    let text = problem_text(name);
    let head = &text[..text.find("[run]").unwrap()];
    Scene::from_toml(&format!("{head}[run]\n{run}\n")).unwrap()
}

fn run(scene: &Scene, name: &str) -> RunState {
    let s = dcone::continuation::run(scene.clone(), build_model(scene), &tmp(name), None, false, false).unwrap();
    assert!(!s.failed, "{name}: {:?}", s.finished);
    s
}

fn events<'a>(s: &'a RunState, kind: &str) -> Vec<&'a dcone::continuation::events::Event> {
    s.events.iter().filter(|e| e.kind == kind).collect()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn detail(e: &dcone::continuation::events::Event, key: &str) -> f64 {
    e.details[key].as_f64().unwrap_or_else(|| panic!("{} lacks {key}: {:?}", e.kind, e.details))
}

#[test]
fn force_displacement_and_arclength_control_find_one_dcone() {
    let force = run(&with_run("quickstart.toml", "control = \"force\"\nstart = 100.0\nstep = 500.0\nmax_step = 4000.0\nmax_force = 110000.0\ntrace_back = false"), "force");
    let disp = run(&with_run("quickstart.toml", "control = \"displacement\"\nstart = 0.2\nstep = 0.1\nmax_step = 0.4\nmax_z = 2.0\ntrace_back = false"), "displacement");
    let arc = run(&with_run("quickstart.toml", "control = \"arclength\"\nstart = 100.0\nstep = 0.1\nmax_step = 0.4\nmax_z = 2.0\ntrace_back = false"), "arclength");
    let sb = |s: &RunState| s.symmetry_breaking.clone().expect("a symmetry breaking");
    let dc = |s: &RunState| -> Critical { s.dcone.clone().expect("a d-cone") };
    let (sf, sd, sa) = (sb(&force), sb(&disp), sb(&arc));
    let (df, dd, da) = (dc(&force), dc(&disp), dc(&arc));
    eprintln!("symmetry breaking F: {} {} {}; d-cone F_c: {} {} {} (z_c {} {} {})", sf.force, sd.force, sa.force, df.force, dd.force, da.force, df.z, dd.z, da.z);
    // the symmetry breaking: a sign change of lambda_min, wavenumber 2, F ~ 2848
    for s in [&sf, &sd, &sa] {
        assert!(s.lambda_lo > 0.0 && s.lambda_hi < 0.0, "{s:?}");
        assert_eq!(s.wavenumber, 2, "{s:?}");
        assert!(rel(s.force, sf.force) < 1e-3, "symmetry breaking at {} vs {} (force control)", s.force, sf.force);
    }
    assert!(rel(sf.force, 2847.6) < 1e-3, "{}", sf.force);
    assert!((sf.force_hi - sf.force_lo) <= 1e-3 * sf.force);
    // the d-cone: one F_c for the three controls, located to 1e-3
    assert!((df.force_hi - df.force_lo) <= 1e-3 * df.force, "{df:?}");
    assert!(dd.z_hi - dd.z_lo <= 1e-3 * dd.z, "{dd:?}");
    for d in [&dd, &da] {
        assert!(rel(d.force, df.force) < 1e-3, "F_c {} vs {} (force control)", d.force, df.force);
        assert!((d.z - df.z).abs() < 1e-2, "z_c {} vs {}", d.z, df.z);
    }
    assert!(df.force > 5.0 * sf.force, "the d-cone comes long after the symmetry breaking");
    // it is the snap from a stretching- into a bending-dominated state
    for s in [&force, &disp, &arc] {
        let e = events(s, "dcone");
        assert_eq!(e.len(), 1, "{:?}", s.events);
        let e = e[0];
        assert!(detail(e, "stretch_before") > detail(e, "bend_before"), "{:?}", e.details);
        assert!(detail(e, "bend_after") > detail(e, "stretch_after"), "{:?}", e.details);
        assert!(["fold", "subcritical_bifurcation", "discontinuous"].contains(&e.details["mechanism"].as_str().unwrap()));
        // the last state before it is stretched, the one after folded
        let k = e.step;
        assert!(s.rows[k - 1].stretch > s.rows[k - 1].bend, "{:?}", s.rows[k - 1]);
        assert!(s.rows[k].bend > s.rows[k].stretch && s.rows[k].branch == "dcone");
    }
    // force control: the tip jumps to the far equilibrium at F_c (the plateau) and goes on from it
    let e = events(&force, "dcone")[0];
    assert!(detail(e, "z_after") > df.z + 2.0, "{:?}", e.details);
    assert!(force.rows.last().unwrap().force >= 110000.0 - 1e-6);
    // displacement control: the force drops at z_c
    let e = events(&disp, "dcone")[0];
    assert!(detail(e, "force_after") < 0.8 * dd.force, "{:?}", e.details);
}

#[test]
fn slide_tolerance_coarsens_only_the_brackets_past_the_dcone() {
    let base = "control = \"displacement\"\nstart = 0.2\nstep = 0.1\nmax_step = 0.4\nmax_z = 2.4\ntrace_back = false";
    let fine = run(&with_run("quickstart.toml", base), "slide_fine");
    let tol = 0.02;
    let coarse = run(&with_run("quickstart.toml", &format!("{base}\nslide_tolerance = {tol}")), "slide_coarse");
    // everything up to and including the d-cone is the same run
    let (a, b) = (fine.dcone.clone().expect("a d-cone"), coarse.dcone.clone().expect("a d-cone"));
    assert_eq!((a.force, a.z), (b.force, b.z));
    assert_eq!(fine.symmetry_breaking.as_ref().map(|c| c.force), coarse.symmetry_breaking.as_ref().map(|c| c.force));
    // the jump past it (z = 2.278): found by both, the coarse bracket within
    // its own tolerance of the fine one, in fewer trials
    let jump = |s: &RunState| events(s, "jump").into_iter().find(|e| e.force > 5e4 && e.z > 2.0).cloned().unwrap_or_else(|| panic!("no jump past the d-cone: {:?}", s.events));
    let (jf, jc) = (jump(&fine), jump(&coarse));
    eprintln!("jump at z = {} ({} trials) and {} ({} trials)", jf.z, detail(&jf, "bisections"), jc.z, detail(&jc, "bisections"));
    let width = |e: &dcone::continuation::events::Event| detail(e, "z_hi") - detail(e, "z_lo");
    assert!(width(&jf) <= 0.25 * 1e-3 * jf.z * (1.0 + 1e-9), "{:?}", jf.details);
    assert!(width(&jc) <= 0.25 * tol * jc.z * (1.0 + 1e-9), "{:?}", jc.details);
    assert!(width(&jc) > width(&jf), "the coarse bracket is the wider");
    assert!(rel(jc.z, jf.z) <= tol, "{} vs {}", jc.z, jf.z);
    assert!(detail(&jc, "bisections") < detail(&jf, "bisections"));
}

#[test]
fn bifurcation_tolerance_coarsens_the_brackets_between_the_symmetry_breaking_and_the_dcone() {
    let force = "control = \"force\"\nstart = 100.0\nstep = 500.0\nmax_step = 4000.0\nmax_force = 110000.0\ntrace_back = false";
    let disp = "control = \"displacement\"\nstart = 0.2\nstep = 0.1\nmax_step = 0.4\nmax_z = 2.0\ntrace_back = false";
    // 0.2: wide enough that, before the bracket kept fc_tolerance until
    // lambda_min was seen to fall to zero, force control read the
    // bifurcation as a `jump` (F = 12,338, 3 trials), and displacement
    // control brackets its d-cone coarsely and closes it again
    let tol = 0.2;
    let coarse = |base: &str| format!("{base}\nbifurcation_tolerance = {tol}");
    let fine = run(&with_run("quickstart.toml", force), "bif_fine");
    let runs = [("force", run(&with_run("quickstart.toml", &coarse(force)), "bif_coarse")), ("displacement", run(&with_run("quickstart.toml", &coarse(disp)), "bif_coarse_disp"))];
    let width = |e: &dcone::continuation::events::Event, lo: &str, hi: &str| detail(e, hi) - detail(e, lo);
    let fine_bif = events(&fine, "bifurcation")[0].clone();
    let fine_dc = events(&fine, "dcone")[0].clone();
    for (control, s) in &runs {
        // the symmetry breaking keeps fc_tolerance
        let (a, b) = (fine.symmetry_breaking.as_ref().unwrap(), s.symmetry_breaking.as_ref().expect("a symmetry breaking"));
        assert!(rel(b.force, a.force) < 1e-3 && b.force_hi - b.force_lo <= 0.25e-3 * b.force * (1.0 + 1e-9), "{control}: {b:?}");
        // the wrinkled branch's bifurcation (wavenumber 3, F = 12,474) is
        // bracketed to the coarse tolerance, and found within it
        let bif = events(s, "bifurcation");
        assert_eq!(bif.len(), 1, "{control}: {:?}", s.events);
        assert!(events(s, "jump").is_empty(), "{control}: {:?}", s.events);
        let bif = bif[0];
        let (w, scale, fw) = match *control {
            "force" => (width(bif, "force_lo", "force_hi"), bif.force, width(&fine_bif, "force_lo", "force_hi")),
            _ => (width(bif, "z_lo", "z_hi"), bif.z, 0.0),
        };
        eprintln!("{control}: bifurcation at F = {} ({} trials, width {w:e}), fine F = {} ({} trials); d-cone F_c = {} ({} trials) against {}", bif.force, detail(bif, "bisections"), fine_bif.force, detail(&fine_bif, "bisections"), s.dcone.as_ref().unwrap().force, detail(events(s, "dcone")[0], "bisections"), fine_dc.force);
        assert_eq!(detail(bif, "bracket_tolerance"), tol);
        assert!(w <= 0.25 * tol * scale * (1.0 + 1e-9) && w > fw, "{control}: {:?}", bif.details);
        assert!(rel(bif.force, fine_bif.force) < tol, "{control}: {} vs {}", bif.force, fine_bif.force);
        // the d-cone's bracket is closed again to fc_tolerance: F_c as the fine run's
        let dc = s.dcone.as_ref().expect("a d-cone");
        let ev = events(s, "dcone")[0];
        assert_eq!(detail(ev, "bracket_tolerance"), 1e-3);
        match *control {
            "force" => assert!(dc.force_hi - dc.force_lo <= 0.25e-3 * dc.force * (1.0 + 1e-9), "{dc:?}"),
            _ => assert!(dc.z_hi - dc.z_lo <= 0.25e-3 * dc.z * (1.0 + 1e-9), "{dc:?}"),
        }
        assert!(rel(dc.force, fine_dc.force) < 1e-3, "{control}: F_c {} vs {}", dc.force, fine_dc.force);
        assert!(detail(ev, "bend_after") > detail(ev, "stretch_after"));
        if *control == "displacement" {
            assert_eq!(detail(ev, "reclosed_from"), tol, "{:?}", ev.details);
        }
        // its last stretched state is a row, and the snapped state the next
        let k = ev.step;
        assert!(s.rows[k - 1].stretch > s.rows[k - 1].bend && s.rows[k].branch == "dcone", "{:?}", &s.rows[k - 1..=k]);
    }
}

#[test]
fn the_dcone_branch_is_traced_back_to_its_end_and_its_maxwell_point() {
    let text = problem_text("hysteresis.toml").replace("max_z = 2.6", "max_z = 2.0");
    let scene = Scene::from_toml(&text).unwrap();
    let s = run(&scene, "hysteresis");
    let dc = s.dcone.clone().expect("a d-cone");
    let end = events(&s, "dcone_end");
    let maxwell = events(&s, "dcone_maxwell");
    assert_eq!((end.len(), maxwell.len()), (1, 1), "{:?}", s.events);
    let (end, maxwell) = (end[0], maxwell[0]);
    eprintln!("d-cone z_c {} F_c {}; end z {} F {}; Maxwell z {} F {}", dc.z, dc.force, end.z, end.force, maxwell.z, maxwell.force);
    // the window of coexistence: the fold branch ends below z_c, the Maxwell point lies inside
    assert!(end.z < dc.z - 0.1, "the fold branch must reach back below z_c");
    assert!(end.z < maxwell.z && maxwell.z < dc.z, "Maxwell point {} outside ({}, {})", maxwell.z, end.z, dc.z);
    // the traced-back rows: decreasing z, stable, bending-dominated but near
    // the branch's end (where bending and stretching become comparable)
    let back: Vec<_> = s.rows.iter().filter(|r| r.branch.starts_with("dcone_back")).collect();
    assert!(back.len() >= 3, "{} rows traced back", back.len());
    assert!(back.windows(2).all(|w| w[1].z < w[0].z || w[1].branch != w[0].branch));
    assert!(back.iter().all(|r| r.status == "minimum" && r.bend > 0.8 * r.stretch), "{back:?}");
    assert!(back[..back.len() / 2].iter().all(|r| r.bend > r.stretch));
    // the run went on forward from the fold to max_z
    let last = s.rows.last().unwrap();
    assert!(last.z >= 2.0 - 1e-9 && last.bend > last.stretch, "{last:?}");
    // at the reported Maxwell point the energies of the two branches, read
    // from the rows, are equal: the energy of each from its rows below and
    // above, interpolated by the cubic that has their energies and, as dE/dz
    // = F, their forces (exact to fourth order, the interpolant
    // `hysteresis::maxwell` crosses; from the nearest row and the work of a
    // force linear between the rows instead, the stretched branch's rows
    // 0.34 sigma apart put its energy 0.5 % high, against a tolerance of
    // 0.5 %, and the check passed or failed with the rows the folded branch
    // happened to have)
    let e_at = |branch: &dyn Fn(&str) -> bool, z: f64| {
        let pts: Vec<_> = s.rows.iter().filter(|r| branch(&r.branch)).map(|r| (r.z, r.total, r.force)).collect();
        let (z0, e0, f0) = *pts.iter().filter(|p| p.0 <= z).max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let (z1, e1, f1) = *pts.iter().filter(|p| p.0 >= z).min_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
        let h = (z1 - z0).max(1e-300);
        let t = (z - z0) / h;
        let (t2, t3) = (t * t, t * t * t);
        (2.0 * t3 - 3.0 * t2 + 1.0) * e0 + (t3 - 2.0 * t2 + t) * h * f0 + (3.0 * t2 - 2.0 * t3) * e1 + (t3 - t2) * h * f1
    };
    let stretched = e_at(&|b: &str| b != "dcone" && !b.starts_with("dcone_back"), maxwell.z);
    let folded = e_at(&|b: &str| b.starts_with("dcone_back"), maxwell.z);
    eprintln!("energies at the Maxwell point: {stretched} vs {folded}");
    assert!(rel(stretched, folded) < 1e-6, "energies at the Maxwell point: {stretched} vs {folded}");
}

#[test]
fn on_the_paper_ring_the_symmetry_breaking_is_where_lambda_changes_sign() {
    // 1120 ring vertices keep only a two-fold symmetry: no asymmetry jump may
    // count as an instability; lambda_min crosses zero between F = 2750 and 2950
    let s = run(&with_run("ring1120_r20.toml", "control = \"force\"\nstart = 100.0\nstep = 250.0\nmax_step = 1000.0\nmax_force = 3200.0"), "ring1120");
    let sb = s.symmetry_breaking.clone().expect("a symmetry breaking");
    eprintln!("{sb:?}");
    assert!(sb.lambda_lo > 0.0 && sb.lambda_hi < 0.0, "{sb:?}");
    assert!(sb.force > 2750.0 && sb.force < 2950.0, "{}", sb.force);
    assert!((sb.force_hi - sb.force_lo) <= 1e-3 * sb.force);
    // every row before it was stable
    assert!(s.rows.iter().filter(|r| r.force < sb.force_lo).all(|r| r.lambda_min > 0.0));
}

/// (The fold, a `limit_point` whose mode is the tangent, is the truss's: tests/continuation.rs.)
#[test]
fn the_symmetry_breaking_of_the_six_fold_sheet_is_a_branch_point() {
    // the critical mode (wavenumber 4) is orthogonal to the axisymmetric tangent
    let s = run(&with_run("sixfold_r20.toml", "control = \"force\"\nstart = 100.0\nstep = 250.0\nmax_step = 1000.0\nmax_force = 2600.0"), "sixfold");
    let sb = s.symmetry_breaking.clone().expect("a symmetry breaking");
    assert!(sb.overlap < 0.1, "{sb:?}");
    assert_eq!(sb.mechanism, "supercritical_bifurcation");
    assert!(rel(sb.force, 2434.619) < 1e-3, "{}", sb.force);
}


/// `run.keep_mirror` on the six-fold sheet: at its symmetry breaking
/// (wavenumber 4, a degenerate pair that Lanczos returns as its member
/// antisymmetric about the x axis) the run leaves along the pair's
/// symmetric member, and the wrinkled branch born stays symmetric to the
/// last bit. It is a branch of the full problem: the unrestricted run from
/// the same start slides first onto another orientation of the wrinkle,
/// which ends at a subcritical bifurcation near F = 2454, and from there
/// onto this one; at F = 2500 both runs hold the same state, and the
/// second-order check (every mode) calls it a minimum.
#[test]
fn keeping_the_mirror_follows_a_branch_of_the_full_problem() {
    let scene = |keep: bool| {
        with_run("sixfold_r20.toml", &format!("control = \"force\"\nstart = 2400.0\nstep = 20.0\nmax_step = 20.0\nmax_force = 2500.0\nkeep_mirror = {keep}\n[minimize]\nmethod = \"newton-pcg\""))
    };
    let kept = scene(true);
    let model = build_model(&kept);
    let mirror = dcone::mesh::mirror::Mirror::of(&model.mesh.positions, kept.sheet.spacing).expect("the six-fold lattice is mirror-symmetric");
    let (on, off) = (run(&kept, "mirror-on"), run(&scene(false), "mirror-off"));
    let sb = on.symmetry_breaking.clone().expect("a symmetry breaking");
    assert!(rel(sb.force, 2434.619) < 1e-3 && sb.wavenumber == 4, "{sb:?}");
    let (a, b) = (on.rows.last().unwrap(), off.rows.last().unwrap());
    eprintln!("at F = {}: z {} (kept) {} (free); lambda_min {:e}; asymmetry {:e} {:e}", a.force, a.z, b.z, a.lambda_min, mirror.asymmetry(&on.x), mirror.asymmetry(&off.x));
    assert!(events(&off, "bifurcation").iter().chain(events(&off, "symmetry_breaking").iter()).any(|e| rel(e.force, 2454.3) < 1e-3), "{:?}", off.events);
    assert_eq!(a.force, b.force);
    assert!((a.z - b.z).abs() < 1e-9, "{} {}", a.z, b.z);
    assert!(a.asymmetry > 1e-3 && a.lambda_min > 1e-3, "a stable wrinkled state: {a:?}");
    assert_eq!(mirror.asymmetry(&on.x), 0.0);
    assert!(mirror.asymmetry(&off.x) > 0.0);
}

/// The six-fold sheet's wrinkled branch that keeps the mirror (wavenumber
/// 4) ends near F = 6889.5 along the wrinkle's turn against the lattice
/// (the mode antisymmetric about the x axis, nearly all of it the field
/// `Turn::generator` gives). The run first tries the wrinkle's other
/// orientation symmetric about the x axis (turned by 45 degrees): there it
/// is a saddle above the branch's end, so it is not taken and the run
/// leaves the mirror along the mode, to a wrinkle turned off the axis.
#[test]
fn a_kept_branch_that_ends_along_the_wrinkles_turn_tries_the_other_orientation() {
    let scene = with_run("sixfold_r20.toml", "control = \"force\"\nstart = 2400.0\nstep = 50.0\nmax_step = 250.0\nmax_force = 7000.0\nkeep_mirror = true\n[minimize]\nmethod = \"newton-pcg\"");
    let s = run(&scene, "turned");
    // a continuous crossing for the bracket (Candidate::falsi_lambda: the
    // antisymmetric eigenvalue through -ANTISYMMETRIC_NEUTRAL; with the
    // symmetric fields' lambda_min, 1.58 at the bracket's lower end, it was
    // taken for a `jump`)
    let ev = s.events.iter().find(|e| e.details.contains_key("orientation_overlap") && rel(e.force, 6889.5) < 1e-3).unwrap_or_else(|| panic!("{:?}", s.events)).clone();
    assert_eq!(ev.kind, "bifurcation", "{ev:?}");
    assert_eq!(ev.details["continuous"], serde_json::Value::Bool(true));
    eprintln!("{:?}", ev.details);
    assert!(detail(&ev, "orientation_overlap") > 0.9, "{:?}", ev.details);
    assert_eq!(detail(&ev, "turned_wavenumber"), 4.0);
    assert_eq!(ev.details["turned_taken"], serde_json::Value::Bool(false));
    assert!(detail(&ev, "turned_energy_above") > 0.0 && detail(&ev, "turned_lambda_min") < -1e-8, "the other orientation: a saddle above: {:?}", ev.details);
    let mirror = dcone::mesh::mirror::Mirror::of(&build_model(&scene).mesh.positions, scene.sheet.spacing).unwrap();
    assert!(mirror.asymmetry(&s.x) > 1e-2 && s.rows.last().unwrap().lambda_min > 0.0);
}

#[test]
fn keeping_the_mirror_of_a_sheet_without_one_is_refused() {
    let noisy = Scene::from_toml(&problem_text("sixfold_r20.toml").replace("noise = 0.0", "noise = 0.001").replace("max_force = 12000.0", "max_force = 200.0\nkeep_mirror = true")).unwrap();
    let err = dcone::continuation::run(noisy.clone(), build_model(&noisy), &tmp("mirror-none"), None, false, false).unwrap_err().to_string();
    assert!(err.contains("run.keep_mirror") && err.contains("no mirror symmetry"), "{err}");
}
