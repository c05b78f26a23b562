//! From a scene (and optionally a LAMMPS data file) to a [`Model`].
use super::spec::*;
use crate::energy::bend::Bend;
use crate::energy::hole::HoleRing;
use crate::energy::hole_smooth::HoleSmooth;
use crate::energy::load::Load;
use crate::energy::self_avoid::SelfAvoid;
use crate::energy::stretch::Stretch;
use crate::energy::Term;
use crate::error::Result;
use crate::io::lammps_data::LammpsData;
use crate::mesh::{cone, disk, placement, ring, Mesh};
use crate::model::Model;

/// The sheet of the scene at its initial placement.
pub fn build_mesh(scene: &Scene) -> Mesh {
    let s = &scene.sheet;
    let init = &scene.initial;
    let (sites, topology, rest_lengths, cone_x) = match s.shape {
        Shape::Disk => {
            let d = disk::lattice_disk(s.radius, s.spacing);
            let t = d.topology();
            let rest = vec![s.spacing; t.bonds.len()];
            (d.sites, t, rest, None)
        }
        Shape::Cone => {
            let c = cone::lattice_cone(s.radius, s.spacing, s.deficit_deg.unwrap_or(0.0));
            let x = c.embedded(init.z0);
            let sites = c.polar.iter().map(|&[r, th]| [r * th.cos(), r * th.sin()]).collect();
            (sites, c.topology, c.rest_lengths, Some(x))
        }
    };
    let mut x = match (init.shape, cone_x) {
        (InitialShape::Flat, Some(cx)) => cx,
        (InitialShape::Flat, None) => placement::flat(&sites, init.z0),
        (InitialShape::Fold, _) => placement::folded(&sites, init.z0, init.fold_radius),
    };
    placement::perturb(&mut x, init.noise, init.seed, &[0]);
    let n = sites.len();
    Mesh { positions: x, topology, rest_lengths, tip: 0, ids: (1..=n).collect() }
}

/// The ring of the scene's hole: `round(2 pi R_h / s)` vertices.
pub fn build_ring(scene: &Scene) -> Vec<[f64; 3]> {
    match &scene.hole {
        Some(h) => ring::ring_positions(h.radius, h.ring_count(scene.sheet.spacing)),
        None => Vec::new(),
    }
}

/// The scene's model on its own generated mesh.
pub fn build_model(scene: &Scene) -> Model {
    let mesh = build_mesh(scene);
    let ring = build_ring(scene);
    assemble(scene, mesh, ring)
}

/// The scene's physics on the topology and positions of a LAMMPS data file
/// (type 1 = sheet, type 2 = ring, atom id 1 = tip), used exactly as given.
pub fn build_model_from_lammps(scene: &Scene, data: &LammpsData) -> Result<Model> {
    let (mesh, file_ring) = data.to_mesh(scene.sheet.spacing)?;
    let ring = if file_ring.is_empty() { build_ring(scene) } else { file_ring };
    Ok(assemble(scene, mesh, ring))
}

/// The vertex nearest to (tip + d, tip y): its y pins the rotation about z.
pub fn rotation_pin(x: &[f64], tip: usize, d: f64) -> usize {
    let (tx, ty) = (x[3 * tip], x[3 * tip + 1]);
    let dist = |i: usize| (x[3 * i] - tx - d).hypot(x[3 * i + 1] - ty);
    (0..x.len() / 3).filter(|&i| i != tip).min_by(|&a, &b| dist(a).total_cmp(&dist(b))).unwrap_or(tip)
}

fn assemble(scene: &Scene, mesh: Mesh, ring: Vec<[f64; 3]>) -> Model {
    let n = mesh.n_vertices();
    let t = &mesh.topology;
    let mut terms: Vec<Box<dyn Term>> = Vec::new();
    if let Some(s) = &scene.stretch {
        terms.push(Box::new(Stretch::new(n, &t.bonds, &mesh.rest_lengths, s.k)));
    }
    if let Some(b) = &scene.bend {
        terms.push(Box::new(Bend::new(n, t.hinges.clone(), b.j)));
    }
    if let Some(a) = &scene.self_avoid {
        terms.push(Box::new(SelfAvoid::new(n, &t.bonds, a.epsilon, a.sigma, a.skin)));
    }
    if let Some(h) = &scene.hole {
        match h.model {
            HoleModel::Discrete => terms.push(Box::new(HoleRing::new(ring.clone(), h.epsilon, h.sigma))),
            HoleModel::Smooth => {
                let nr = h.ring_count(scene.sheet.spacing);
                let density = nr as f64 / (2.0 * std::f64::consts::PI * h.radius);
                terms.push(Box::new(HoleSmooth::new(h.radius, density, h.epsilon, h.sigma, h.quadrature)));
            }
        }
    }
    let load = Load { force: scene.load.force, tip: mesh.tip };
    let ring = if scene.hole.is_some() { ring } else { Vec::new() };
    let mut held = Vec::new();
    if scene.load.pin_rotation {
        held.push(3 * rotation_pin(&mesh.positions, mesh.tip, scene.sheet.spacing) + 1);
    }
    let hole_reach = scene.hole.as_ref().map_or(0.0, |h| crate::geometry::radial::Wca::new(h.epsilon, h.sigma).rc);
    Model { mesh, terms, load, ring, held, hole_reach }
}
