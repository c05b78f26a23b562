//! Agreement with LAMMPS on the reference configurations in data/lammps-cases
//! (copied from the project's shared LAMMPS runs, `run 0`, 29 Sep 2021 build):
//! per-term energies within 1e-9 relative, forces within 1e-8 of the largest.
mod common;
use common::*;
use dcone::energy::TermKind;
use dcone::io::lammps_run::read_force_dump;
use std::collections::HashMap;

fn reference_energies(case: &str) -> HashMap<String, f64> {
    let text = std::fs::read_to_string(data_dir().join("lammps-cases").join(format!("{case}.energy"))).unwrap();
    // lines of `key value` pairs ("etotal 1.2", "natoms 2279 nsheet 1159 ...")
    let mut out = HashMap::new();
    for l in text.lines() {
        let t: Vec<&str> = l.split_whitespace().collect();
        if t.len() % 2 == 0 {
            for kv in t.chunks_exact(2) {
                if let Ok(v) = kv[1].parse::<f64>() {
                    out.insert(kv[0].to_string(), v);
                }
            }
        }
    }
    out
}

fn rel(a: f64, b: f64) -> f64 {
    if a == b {
        0.0
    } else {
        (a - b).abs() / a.abs().max(b.abs())
    }
}

/// Forces of the given terms against a LAMMPS dump of the same terms.
fn compare_forces(case: &str, suffix: &str, kinds: &[TermKind]) -> f64 {
    let sc = scene("radius = 20.0", "");
    let (model, x) = case_model(case, &sc);
    let mut g = vec![0.0; x.len()];
    for t in model.terms.iter().filter(|t| kinds.contains(&t.kind())) {
        t.energy_gradient(&x, &mut g);
    }
    let dump = read_force_dump(&data_dir().join("lammps-cases").join(format!("{case}.{suffix}"))).unwrap();
    let fmax = (0..model.n_vertices())
        .map(|v| {
            let f = dump[&model.mesh.ids[v]].1;
            (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt()
        })
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for v in 0..model.n_vertices() {
        let (pos, f) = dump[&model.mesh.ids[v]];
        for a in 0..3 {
            assert_eq!(pos[a], x[3 * v + a], "{case}: positions must be read exactly");
            worst = worst.max((f[a] + g[3 * v + a]).abs());
        }
    }
    let r = worst / fmax.max(1e-300);
    println!("{case}.{suffix}: largest force {fmax:.6e}, worst component error {worst:.3e} ({r:.2e} of the largest)");
    assert!(r < 1e-8, "{case}.{suffix}: force error {r:e} of the largest force");
    r
}

#[test]
fn energies_match_lammps() {
    let sc = scene("radius = 20.0", "");
    for case in CASES {
        let (model, x) = case_model(case, &sc);
        let e = model.energies(&x, None);
        let r = reference_energies(case);
        assert_eq!(model.n_vertices() as f64, r["nsheet"]);
        assert_eq!(model.ring.len() as f64, r["nring"]);
        for (ours, key) in [(e.stretch, "ebond"), (e.bend, "edihed"), (e.self_avoid, "e_sheet_sheet"), (e.hole, "e_sheet_ring"), (e.total, "etotal")] {
            let err = rel(ours, r[key]);
            println!("{case} {key}: dcone {ours:.17e} LAMMPS {:.17e} rel {err:.1e}", r[key]);
            assert!(err < 1e-9, "{case} {key}: dcone {ours} vs LAMMPS {} (rel {err:e})", r[key]);
        }
    }
}

#[test]
fn forces_match_lammps_per_term_and_total() {
    for case in CASES {
        compare_forces(case, "forces_bond", &[TermKind::Stretch]);
        compare_forces(case, "forces_dihedral", &[TermKind::Bend]);
        compare_forces(case, "forces_pair", &[TermKind::SelfAvoid, TermKind::Hole]);
        compare_forces(case, "forces", &[TermKind::Stretch, TermKind::Bend, TermKind::SelfAvoid, TermKind::Hole]);
    }
}
