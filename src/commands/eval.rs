//! `dcone eval`: energies, largest force and counts at one configuration.
use super::cli::EvalArgs;
use super::load_model;
use crate::energy::TermKind;
use crate::model::{Energies, Model};
use anyhow::Context;
use serde::Serialize;
use std::fmt::Write as _;

#[derive(Serialize)]
pub struct EvalReport {
    #[serde(flatten)]
    pub energies: Energies,
    pub n_vertices: usize,
    pub n_bonds: usize,
    pub n_hinges: usize,
    pub n_ring: usize,
    /// Sheet-sheet pairs within the WCA cutoff (0 when self-avoidance is off).
    pub n_contacts: usize,
    /// Largest per-vertex force |dE/dx_i| of the total energy (load included).
    pub max_force: f64,
    /// 2-norm of the total force.
    pub force_norm: f64,
    /// Tip force F along -z.
    pub force: f64,
    pub tip_z: f64,
    /// Terms switched on by the scene.
    pub terms: Vec<&'static str>,
}

/// Evaluates everything `dcone eval` reports; `internal` receives the
/// gradient of the elastic and contact terms (load excluded).
pub fn evaluate(model: &Model, x: &[f64], internal: &mut [f64]) -> EvalReport {
    let energies = model.energies(x, Some(internal));
    let mut total = internal.to_vec();
    total[3 * model.tip() + 2] += model.load.force;
    let max_force = crate::minimize::problem::max_force(&total);
    let force_norm = total.iter().map(|g| g * g).sum::<f64>().sqrt();
    let n_contacts = model.term(TermKind::SelfAvoid).and_then(|t| t.pair_stats(x)).map_or(0, |s| s.2);
    EvalReport {
        energies,
        n_vertices: model.n_vertices(),
        n_bonds: model.mesh.topology.bonds.len(),
        n_hinges: model.mesh.topology.hinges.len(),
        n_ring: model.ring.len(),
        n_contacts,
        max_force,
        force_norm,
        force: model.load.force,
        tip_z: x[3 * model.tip() + 2],
        terms: model.terms.iter().map(|t| t.kind().key()).collect(),
    }
}

pub fn run(a: EvalArgs) -> anyhow::Result<()> {
    let (_, model, x) = load_model(&a.config.scene, a.config.lammps_data.as_deref(), a.config.force)?;
    let mut g = vec![0.0; x.len()];
    let r = evaluate(&model, &x, &mut g);
    if let Some(path) = &a.forces {
        let mut s = String::with_capacity(80 * model.n_vertices());
        for v in 0..model.n_vertices() {
            let _ = writeln!(s, "{} {:?} {:?} {:?}", model.mesh.ids[v], -g[3 * v], -g[3 * v + 1], -g[3 * v + 2]);
        }
        crate::io::write_atomic(path, &s).with_context(|| format!("writing --forces {}", path.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        let e = &r.energies;
        println!("terms on: {}", r.terms.join(", "));
        for (k, v) in [("stretch", e.stretch), ("bend", e.bend), ("self_avoid", e.self_avoid), ("hole", e.hole), ("load", e.load)] {
            println!("{k:>12} {v:>24.17e}");
        }
        println!("{:>12} {:>24.17e}", "total", e.total);
        println!("vertices {}  bonds {}  hinges {}  ring {}  sheet contacts {}", r.n_vertices, r.n_bonds, r.n_hinges, r.n_ring, r.n_contacts);
        println!("F = {}  tip z = {}  max force = {:.6e}  force 2-norm = {:.6e}", r.force, r.tip_z, r.max_force, r.force_norm);
    }
    if model.first_non_finite(&x).is_some() || !r.max_force.is_finite() {
        eprintln!("error: non_finite: {} at this configuration", model.describe_non_finite(&x));
        std::process::exit(3);
    }
    Ok(())
}
