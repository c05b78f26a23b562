//! Helpers shared by the integration tests.
#![allow(dead_code)]
use dcone::io::lammps_data::LammpsData;
use dcone::scene::{build_model, build_model_from_lammps, Scene};
use dcone::Model;
use std::path::PathBuf;

/// The paper's physical parameters (README.md, The model) on a small sheet, as TOML.
pub const PAPER_PHYSICS: &str = r#"
[stretch]
k = 5.7e5
[bend]
J = 2850.0
[self_avoid]
epsilon = 100.0
sigma = 1.0
"#;

pub fn data_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data")
}

/// A scene of radius 20 with the paper's physics plus `extra` TOML.
pub fn scene(sheet: &str, extra: &str) -> Scene {
    scene_with_hole(sheet, extra, 10.0)
}

/// As [`scene`] with a hole of radius `rh`.
pub fn scene_with_hole(sheet: &str, extra: &str, rh: f64) -> Scene {
    Scene::from_toml(&format!("[sheet]\n{sheet}\n{extra}\n{PAPER_PHYSICS}\n[hole]\nradius = {rh:?}\n")).expect("test scene")
}

/// The model of a reference case in data/lammps-cases.
pub fn case_model(case: &str, scene: &Scene) -> (Model, Vec<f64>) {
    let path = data_dir().join("lammps-cases").join(format!("{case}.data"));
    let data = LammpsData::read(&path).expect("reference data");
    let model = build_model_from_lammps(scene, &data).expect("model");
    let x = model.mesh.positions.clone();
    (model, x)
}

pub fn generated(scene: &Scene) -> (Model, Vec<f64>) {
    let model = build_model(scene);
    let x = model.mesh.positions.clone();
    (model, x)
}

pub const CASES: [&str; 3] = ["a_flat_noise", "b_cone", "c_fold"];
