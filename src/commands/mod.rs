//! The command-line interface: one module per subcommand. `anyhow` only here.
pub mod bench;
pub mod bench_md;
pub mod bench_minimize;
pub mod compare;
pub mod cli;
pub mod eval;
pub mod export;
pub mod figures;
pub mod import_lammps;
pub mod md;
pub mod minimize;
pub mod plot;
pub mod run;

use crate::io::lammps_data::LammpsData;
use crate::model::Model;
use crate::scene::{build_model, build_model_from_lammps, Scene};
use anyhow::Context;
use cli::{BenchCommand, Cli, Command};
use std::path::Path;

pub fn run(cli: Cli) -> anyhow::Result<()> {
    if let Some(n) = cli.threads {
        rayon::ThreadPoolBuilder::new().num_threads(n).build_global().context("setting the thread count")?;
    }
    // the command runs on a worker of the pool: the terms' parallel loops
    // then start there directly, instead of each being handed from the
    // main thread to a sleeping worker and waited for (about 0.1 ms per
    // evaluation on a small sheet, as much as the evaluation itself)
    rayon::scope(|_| dispatch(cli.command))
}

fn dispatch(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Eval(a) => eval::run(a),
        Command::ExportLammps(a) => export::run(a),
        Command::Minimize(a) => minimize::run(a),
        Command::Run(a) => run::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Figures(a) => figures::run(a),
        Command::Md(a) => md::run(a),
        Command::ImportLammps(a) => import_lammps::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Bench { what: BenchCommand::Md(a) } => bench_md::run(a),
        Command::Bench { what: BenchCommand::Eval(a) } => bench::run_eval(a),
        Command::Bench { what: BenchCommand::Minimize(a) } => bench_minimize::run(a),
        Command::Bench { what: BenchCommand::Models(a) } => figures::run_models(a),
    }
}

/// The model of a scene, on its own mesh or on a LAMMPS data file's
/// configuration; returns the scene, the model and the coordinates to evaluate.
pub fn load_model(scene_path: &Path, lammps_data: Option<&Path>, force: Option<f64>) -> anyhow::Result<(Scene, Model, Vec<f64>)> {
    let scene = Scene::from_file(scene_path)?;
    let mut model = match lammps_data {
        Some(p) => build_model_from_lammps(&scene, &LammpsData::read(p)?)?,
        None => build_model(&scene),
    };
    if let Some(f) = force {
        if !f.is_finite() {
            return Err(crate::Error::invalid("--force", f, "a finite number").into());
        }
        model.set_force(f);
    }
    let x = model.mesh.positions.clone();
    model.check_finite(&x)?;
    Ok((scene, model, x))
}
