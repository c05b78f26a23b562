//! Export configurations with `dcone export-lammps`'s writer, run them through
//! `lmp` (`run 0`), and compare per-term energies (1e-9 relative) and forces
//! (1e-8 of the largest). Needs the `lmp` binary (Debian package `lammps`,
//! installed by .ci/run); fails with a message saying so when it is missing.
mod common;
use common::*;
use dcone::commands::export::export;
use dcone::energy::TermKind;
use dcone::io::lammps_run::{last_thermo, lmp_available, lmp_binary, read_force_dump, run_lmp};
use dcone::Scene;

fn require_lmp() {
    assert!(
        lmp_available(),
        "LAMMPS binary `{}` not found: these tests compare against LAMMPS. Install it (Debian: apt-get install -y lammps; .ci/run does) or set DCONE_LMP",
        lmp_binary()
    );
}

fn compare(label: &str, scene: &Scene) {
    require_lmp();
    let (mut model, x) = generated(scene);
    model.set_force(0.0);
    let dir = std::env::temp_dir().join(format!("dcone-live-{label}-{}", std::process::id()));
    export(scene, &model, &x, &dir, label).unwrap();
    let log = run_lmp(&dir, "in.eval").unwrap();
    let th = last_thermo(&log);
    let mut g = vec![0.0; x.len()];
    let e = model.energies(&x, Some(&mut g));
    let lmp_hole = th["c_ering"];
    for (name, ours, theirs) in [
        ("stretch", e.stretch, th["E_bond"]),
        ("bend", e.bend, th["E_dihed"]),
        ("hole", e.hole, lmp_hole),
        ("self_avoid", e.self_avoid, th["c_esheet"]),
        ("total", e.total, th["PotEng"]),
    ] {
        let err = if ours == theirs { 0.0 } else { (ours - theirs).abs() / ours.abs().max(theirs.abs()) };
        println!("{label} {name}: dcone {ours:.17e} LAMMPS {theirs:.17e} rel {err:.1e}");
        assert!(err < 1e-9, "{label} {name}: dcone {ours} LAMMPS {theirs} rel {err:e}");
    }
    let dump = read_force_dump(&dir.join("forces.dump")).unwrap();
    let fmax = (0..model.n_vertices()).map(|v| dump[&model.mesh.ids[v]].1.iter().map(|f| f * f).sum::<f64>().sqrt()).fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for v in 0..model.n_vertices() {
        let f = dump[&model.mesh.ids[v]].1;
        for a in 0..3 {
            worst = worst.max((f[a] + g[3 * v + a]).abs());
        }
    }
    println!("{label}: forces worst {worst:.3e} of largest {fmax:.3e}");
    assert!(worst < 1e-8 * fmax, "{label}: force error {worst} vs largest {fmax}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn flat_disk_with_noise_and_ring_contacts() {
    compare("flat", &scene_with_hole("radius = 12.0", "[initial]\nnoise = 0.06\nseed = 5\n", 6.0));
}

#[test]
fn folded_disk_with_many_self_contacts() {
    let sc = scene_with_hole("radius = 10.0", "[initial]\nshape = \"fold\"\nnoise = 0.03\n", 5.0);
    let (model, x) = generated(&sc);
    let e = model.energies(&x, None);
    assert!(e.self_avoid > 1e3 && e.hole > 0.0, "{e:?}");
    compare("fold", &sc);
}

#[test]
fn cone_with_per_bond_rest_lengths() {
    // many bond types in the data file; the cone passes just above the ring
    let sc = scene_with_hole("shape = \"cone\"\nradius = 10.0\ndeficit_deg = 135.0", "[initial]\nnoise = 0.02\nz0 = -3.4\n", 4.0);
    let (model, x) = generated(&sc);
    assert!(model.energies(&x, None).hole > 0.0);
    compare("cone", &sc);
}

#[test]
fn self_avoidance_off_is_off_in_lammps_too() {
    let mut sc = scene_with_hole("radius = 8.0", "[initial]\nshape = \"fold\"\nnoise = 0.03\n", 4.0);
    sc.self_avoid = None;
    let (model, _) = generated(&sc);
    assert!(!model.has(TermKind::SelfAvoid));
    compare("noself", &sc);
}

#[test]
fn bench_eval_alternates_rounds_with_lammps_and_reports_their_medians() {
    require_lmp();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_dcone"))
        .args(["--threads", "1", "bench", "eval", "problems/sixfold_r20.toml", "--lammps", "--rounds", "3", "--repeat", "3", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let r: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let rounds: Vec<[f64; 2]> = serde_json::from_value(r["lammps_rounds"].clone()).unwrap();
    assert_eq!(rounds.len(), 3);
    assert!(rounds.iter().flatten().all(|&t| t > 0.0 && t.is_finite()), "{rounds:?}");
    let median = |mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[1]
    };
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs();
    assert!(close(r["lammps_ms"].as_f64().unwrap(), median(rounds.iter().map(|x| x[1]).collect())));
    assert!(close(r["speedup_vs_lammps"].as_f64().unwrap(), median(rounds.iter().map(|x| x[1] / x[0]).collect())));
    let fastest = |k: usize| rounds.iter().map(|x| x[k]).fold(f64::INFINITY, f64::min);
    assert!(close(r["speedup_fastest"].as_f64().unwrap(), fastest(1) / fastest(0)));
    // each term's product timed alone, for the same terms as their energy+gradient
    let (eg, hvp) = (r["terms_ms"].as_object().unwrap(), r["hvp_terms_ms"].as_object().unwrap());
    assert_eq!(eg.keys().collect::<Vec<_>>(), hvp.keys().collect::<Vec<_>>());
    assert!(hvp.contains_key("bend") && hvp.values().all(|t| t.as_f64().is_some_and(|t| t > 0.0 && t.is_finite())), "{hvp:?}");
}
