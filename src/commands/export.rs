//! `dcone export-lammps`: the same model as LAMMPS input.
use super::cli::ExportArgs;
use super::load_model;
use crate::io::{lammps_data, lammps_script, write_atomic};
use crate::scene::Scene;
use anyhow::Context;
use std::path::Path;

/// Writes `model.data`, `in.model`, `in.eval` and `in.minimize` into `dir`.
pub fn export(scene: &Scene, model: &crate::Model, x: &[f64], dir: &Path, title: &str) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let k = scene.stretch.as_ref().map_or(0.0, |s| s.k);
    write_atomic(&dir.join("model.data"), &lammps_data::write_data(&model.mesh, x, &model.ring, k, title))?;
    write_atomic(&dir.join("in.model"), &lammps_script::model_script(scene, "model.data"))?;
    write_atomic(&dir.join("in.eval"), &lammps_script::eval_script())?;
    write_atomic(&dir.join("in.minimize"), &lammps_script::minimize_script(model.load.force, true, 1e-6, "cg"))?;
    Ok(())
}

pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let (scene, model, x) = load_model(&a.config.scene, a.config.lammps_data.as_deref(), a.config.force)?;
    export(&scene, &model, &x, &a.out, &format!("dcone export of {}", a.config.scene.display()))?;
    println!(
        "wrote {}/{{model.data,in.model,in.eval,in.minimize}}: {} sheet + {} ring atoms; run `cd {} && lmp -in in.eval`",
        a.out.display(),
        model.n_vertices(),
        model.ring.len(),
        a.out.display()
    );
    Ok(())
}
