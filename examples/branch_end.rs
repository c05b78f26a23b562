//! Walks a displacement-controlled branch from a run's checkpoint in small
//! steps of the tip's z and prints, per step, what decides where a branch
//! ends: Newton's iterations and travel, lambda_min, and the contacts (sheet
//! vertices inside the ring's WCA range and inside another vertex's), with
//! the vertices that entered or left them since the step before
//! (a tool for reading a branch end the run calls `discontinuous`):
//! `cargo run --release --example branch_end -- DIR Z_TO DZ [Z_FINE DZ_FINE]`.
use dcone::continuation::output::read_checkpoint;
use dcone::continuation::solve::{problem, Settings, Target};
use dcone::energy::TermKind;
use std::collections::BTreeSet;

fn contacts(model: &dcone::Model, x: &[f64], kind: TermKind) -> (BTreeSet<usize>, f64) {
    let ve = model.vertex_energies(x);
    let v = ve.iter().find(|(k, _)| *k == kind).map(|(_, v)| v.clone()).unwrap_or_default();
    let set: BTreeSet<usize> = v.iter().enumerate().filter(|(_, e)| **e > 0.0).map(|(i, _)| i).collect();
    let weakest = v.iter().copied().filter(|e| *e > 0.0).fold(f64::INFINITY, f64::min);
    (set, weakest)
}

/// Sheet-ring pairs inside the WCA cutoff `rc`, and how many lie within `band` of it.
fn ring_pairs(x: &[f64], ring: &[[f64; 3]], rc: f64, band: f64) -> (usize, usize) {
    let (mut inside, mut edge) = (0, 0);
    for p in x.chunks_exact(3) {
        let rho = p[0].hypot(p[1]);
        if p[2].abs() > rc || (rho - ring_radius(ring)).abs() > rc {
            continue;
        }
        for q in ring {
            let r = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
            if r < rc {
                inside += 1;
                if r > rc - band {
                    edge += 1;
                }
            }
        }
    }
    (inside, edge)
}

fn ring_radius(ring: &[[f64; 3]]) -> f64 {
    ring[0][0].hypot(ring[0][1])
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    anyhow::ensure!(args.len() == 3 || args.len() == 5, "usage: branch_end DIR Z_TO DZ [Z_FINE DZ_FINE]");
    let state = read_checkpoint(&std::path::Path::new(&args[0]).join("checkpoint.json"))?;
    let num = |i: usize| args[i].parse::<f64>().expect("a number");
    let (z_to, dz) = (num(1), num(2));
    let (z_fine, dz_fine) = if args.len() == 5 { (num(3), num(4)) } else { (f64::INFINITY, dz) };
    let scene = state.scene.clone();
    let mut model = dcone::scene::build::build_model(&scene);
    let mut settings = Settings::from_scene(&scene, &model);
    settings.method = dcone::minimize::Method::Newton;
    let mut x = state.x.clone();
    let mut z = state.here.z;
    let (mut ring, _) = contacts(&model, &x, TermKind::Hole);
    let (mut own, _) = contacts(&model, &x, TermKind::SelfAvoid);
    println!("start z = {z:.6} F = {:.6}: {} ring contacts, {} self contacts", state.here.force, ring.len(), own.len());
    while z < z_to - 1e-12 {
        let step = if z >= z_fine - 1e-12 { dz_fine } else { dz };
        z = (z + step).min(z_to);
        // the last step: every Newton iterate's ring pairs and definiteness
        let last = z >= z_to - 1e-12;
        let ring_pts = scene.hole.as_ref().map(|h| dcone::mesh::ring::ring_positions(h.radius, h.ring_count(scene.sheet.spacing))).unwrap_or_default();
        let rc = 2f64.powf(1.0 / 6.0) * scene.hole.as_ref().map_or(1.0, |h| h.sigma);
        let mut iterates: Vec<Vec<f64>> = Vec::new();
        let s = dcone::continuation::solve::solve_observed(&mut model, &settings, &x, Target::Displacement(z), &mut |pr| {
            if last && pr.iteration < 8 {
                iterates.push(pr.x.to_vec());
            }
        });
        if last && !ring_pts.is_empty() {
            let p = problem(&model, &settings, &Target::Displacement(z));
            let (n0, _) = ring_pairs(&x, &ring_pts, rc, 1e-3);
            println!("the last equilibrium: {n0} ring pairs inside the cutoff {rc:.6}");
            for (k, xi) in iterates.iter().enumerate() {
                let (n, e) = ring_pairs(xi, &ring_pts, rc, 1e-3);
                let d = dcone::minimize::problem::max_step(&xi.iter().zip(&x).map(|(a, b)| a - b).collect::<Vec<f64>>());
                let lam = dcone::stability::analyze(&p, xi).map(|st| st.lambda_min).unwrap_or(f64::NAN);
                println!("  iterate {k}: {d:.3e} from it, {n} ring pairs ({e} within 1e-3 of the cutoff), lambda_min {lam:.4e}");
            }
        }
        let moved = dcone::minimize::problem::max_step(&s.x.iter().zip(&x).map(|(a, b)| a - b).collect::<Vec<f64>>());
        let p = problem(&model, &settings, &Target::Displacement(z));
        let lambda = dcone::stability::analyze(&p, &s.x).map(|st| st.lambda_min).unwrap_or(f64::NAN);
        let (r2, r_weak) = contacts(&model, &s.x, TermKind::Hole);
        let (o2, o_weak) = contacts(&model, &s.x, TermKind::SelfAvoid);
        let diff = |a: &BTreeSet<usize>, b: &BTreeSet<usize>| (b.difference(a).count(), a.difference(b).count());
        let (ri, rl) = diff(&ring, &r2);
        let (oi, ol) = diff(&own, &o2);
        println!(
            "z = {z:.6} F = {:.6} {} ({} it, moved {moved:.4}) lambda_min {lambda:.4e}; ring {} (+{ri} -{rl}, weakest {r_weak:.2e}), self {} (+{oi} -{ol}, weakest {o_weak:.2e})",
            s.force,
            s.report.status.key(),
            s.report.iterations,
            r2.len(),
            o2.len()
        );
        (ring, own, x) = (r2, o2, s.x);
    }
    Ok(())
}
