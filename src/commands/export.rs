//! `dcone export-lammps`: the same model as LAMMPS input, and with
//! `--protocol` the paper's two protocols ready for `lmp` or `mpirun`.
use super::cli::{ExportArgs, Protocol};
use super::load_model;
use crate::io::{lammps_data, lammps_md, lammps_script, write_atomic};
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

/// The forces of a force-control schedule: `start`, `start + step`, ... up to `max_force`.
pub fn force_schedule(scene: &Scene) -> anyhow::Result<Vec<f64>> {
    let r = &scene.run;
    let Some(max) = r.max_force else {
        return Err(crate::Error::invalid("run.max_force", "missing", "required by --protocol force-steps (the forces are run.start, run.start + run.step, ... up to it)").into());
    };
    let n = ((max - r.start) / r.step).floor() as usize;
    Ok((0..=n).map(|k| r.start + k as f64 * r.step).filter(|f| *f > 0.0).collect())
}

pub fn run(a: ExportArgs) -> anyhow::Result<()> {
    let (scene, model, x) = load_model(&a.config.scene, a.config.lammps_data.as_deref(), a.config.force)?;
    export(&scene, &model, &x, &a.out, &format!("dcone export of {}", a.config.scene.display()))?;
    let tip_z0 = x[3 * model.tip() + 2];
    let extra = match a.protocol {
        None => String::new(),
        Some(Protocol::Pull) => {
            scene.md.validate()?;
            let steps = scene.md.total_steps()?;
            write_atomic(&a.out.join("in.md"), &lammps_md::md_script(&scene.md, tip_z0, steps))?;
            format!(",in.md}} (the pull: {steps} steps; `dcone import-lammps log.lammps traj.dump --out DIR` brings it back)")
        }
        Some(Protocol::ForceSteps) => {
            let forces = force_schedule(&scene)?;
            let on_axis = scene.load.tip == crate::minimize::TipMode::Axis;
            write_atomic(&a.out.join("in.force_steps"), &lammps_md::force_steps_script(&scene.md, &forces, tip_z0, on_axis, a.relax_steps, scene.minimize.ftol))?;
            format!(",in.force_steps}} ({} forces {} .. {}; `dcone import-lammps log.lammps --out DIR` brings the curve back)", forces.len(), forces.first().unwrap_or(&0.0), forces.last().unwrap_or(&0.0))
        }
    };
    println!(
        "wrote {}/{{model.data,in.model,in.eval,in.minimize{}{}: {} sheet + {} ring atoms; run `cd {} && lmp -in in.eval` (or mpirun -np N lmp -in ...)",
        a.out.display(),
        if extra.is_empty() { "}" } else { "" },
        extra,
        model.n_vertices(),
        model.ring.len(),
        a.out.display()
    );
    Ok(())
}
