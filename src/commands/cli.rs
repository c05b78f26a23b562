//! clap definitions: one variant per subcommand. Numeric options are parsed
//! by validators that name the option, the value and the allowed range
//! (negative numbers reach them too), the same ranges as the scene's fields.
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// A finite number > 0.
pub fn positive(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("allowed: a finite number > 0".into()),
    }
}

/// A finite number >= 0.
pub fn non_negative(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= 0.0 => Ok(v),
        _ => Err("allowed: a finite number >= 0".into()),
    }
}

/// A finite number.
pub fn finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err("allowed: a finite number".into()),
    }
}

/// An integer >= 1.
pub fn at_least_one(s: &str) -> Result<usize, String> {
    match s.trim().parse::<i128>() {
        Ok(v) if v >= 1 && v <= usize::MAX as i128 => Ok(v as usize),
        _ => Err("allowed: an integer >= 1".into()),
    }
}

/// An integer >= 1 (threads: omit the option for all cores).
pub fn threads(s: &str) -> Result<usize, String> {
    at_least_one(s).map_err(|_| "allowed: an integer >= 1 (omit --threads to use all cores)".into())
}

const EXIT_CODES: &str = "Exit status: 0 done; 2 an error (bad input, a file that cannot be read or written), naming the field, the value and the allowed range; 3 not converged (minimize), a run that failed, or a non-finite state (eval).

Scene files: TOML, one section per energy term (a section left out is a term switched off) plus [initial], [load], [minimize] and [run]; see README.md (Scene files) and problems/paper.toml, where every field is written out with its unit.";

#[derive(Parser, Debug)]
#[command(name = "dcone", version, about = "Quasi-static solver for a self-avoiding elastic sheet pulled through a hole", after_help = EXIT_CODES)]
pub struct Cli {
    /// Worker threads (default: all cores; results are identical for any count).
    #[arg(long, global = true, value_parser = threads)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Energies per term, total, largest force and counts at one configuration.
    #[command(after_help = "Example: dcone eval problems/quickstart.toml --force 1000 --json")]
    Eval(EvalArgs),
    /// Write a LAMMPS data file and input scripts that define the same model.
    #[command(after_help = "Example: dcone export-lammps problems/quickstart.toml --force 1000 --out out/lammps && cd out/lammps && lmp -in in.minimize")]
    ExportLammps(ExportArgs),
    /// Minimize the energy at a tip force; report the equilibrium and its stability.
    #[command(after_help = "Example: dcone minimize problems/quickstart.toml --force 5000 --out out/min --json\nExit status 3 when it did not converge (the report says why).")]
    Minimize(MinimizeArgs),
    /// Trace the force-displacement curve (the scene's [run]): the symmetry breaking, the d-cone's F_c, events, snapshots, checkpoints.
    #[command(after_help = "Example: dcone --threads 1 run problems/quickstart.toml --out out/quickstart (then --resume to continue it)\nExit status 3 when the run failed.")]
    Run(RunArgs),
    /// The paper's pull as molecular dynamics: the tip at constant speed along -z, Langevin thermostat (the scene's [md]).
    #[command(after_help = "Example: dcone md problems/md_small.toml --velocity 0.01 --out out/md (then --resume to continue it; --engine lammps runs the same protocol on lmp)")]
    Md(MdArgs),
    /// Convert LAMMPS logs (of in.md or in.force_steps) and dumps into a dcone curve.csv and traj.dump.
    #[command(after_help = "Example: dcone import-lammps out/lammps/log.lammps out/lammps/traj.dump --out out/imported")]
    ImportLammps(ImportArgs),
    /// Overlay quasi-static and MD curves in one F(z) chart; a table of each MD run's excess force and d-cone.
    #[command(after_help = "Example: dcone compare out/quickstart out/md_v0.01 out/md_v0.005 --out out/compare")]
    Compare(CompareArgs),
    /// The paper's figures (Fig. 6, 7a, 7b, energies and their maps, the cone), the speed-accuracy chart of model choices, and the table paper against dcone.
    #[command(after_help = "Example: dcone --threads 1 figures --quick --out out/figures_quick (a few minutes; without --quick the larger scenes take hours)\nReuse runs: --from out/figures (or any directory holding run directories of the same scenes).")]
    Figures(FiguresArgs),
    /// Draw force_z and energies_z (PNG, SVG) from a run directory's curve.csv and events.json.
    #[command(after_help = "Example: dcone plot out/quickstart")]
    Plot(PlotArgs),
    /// Benchmarks.
    Bench {
        #[command(subcommand)]
        what: BenchCommand,
    },
}

#[derive(Subcommand, Debug)]
pub enum BenchCommand {
    /// Time energy+gradient and one Hessian-vector product.
    #[command(after_help = "Example: dcone --threads 1 bench eval problems/bench/r100_fold.toml --lammps")]
    Eval(BenchEvalArgs),
    /// MD steps per second, native against LAMMPS on the same scenes; the quasi-static run's cost against the MD pull's.
    #[command(after_help = "Example: dcone --threads 1 bench md problems/bench/md_r50.toml --steps 2000")]
    Md(BenchMdArgs),
    /// The speed-accuracy chart of model choices alone (the `models` figure of `dcone figures`).
    #[command(after_help = "Example: dcone --threads 1 bench models --quick --out out/models (about 80 s)")]
    Models(FiguresArgs),
    /// Every minimizer (and LAMMPS cg, fire) from the same start: time to each tolerance, chart.
    #[command(after_help = "Example: dcone --threads 1 bench minimize --time-limit 20")]
    Minimize(BenchMinimizeArgs),
}

#[derive(Args, Debug)]
pub struct BenchMinimizeArgs {
    /// Scenes (default: problems/bench/minimize_{below_fc,large_load,fold}.toml).
    pub scenes: Vec<PathBuf>,
    /// Output directory for minimize_bench.csv and the charts.
    #[arg(long, default_value = "target/bench/minimize")]
    pub out: PathBuf,
    /// Methods (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub methods: Vec<crate::minimize::Method>,
    /// Wall-clock limit per method (seconds).
    #[arg(long, default_value_t = 60.0, allow_hyphen_values = true, value_parser = positive)]
    pub time_limit: f64,
    /// Skip the LAMMPS baselines.
    #[arg(long)]
    pub no_lammps: bool,
}

#[derive(Args, Debug, Clone)]
pub struct ConfigArgs {
    /// Scene file (TOML), e.g. problems/quickstart.toml (format: README.md, Scene files; every field: problems/paper.toml).
    pub scene: PathBuf,
    /// Take topology and positions from this LAMMPS data file instead of the
    /// scene's mesh (physical parameters still come from the scene).
    #[arg(long)]
    pub lammps_data: Option<PathBuf>,
    /// Tip force F along -z (overrides the scene's load.force).
    #[arg(long, allow_hyphen_values = true, value_parser = finite)]
    pub force: Option<f64>,
}

#[derive(Args, Debug)]
pub struct EvalArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write `id fx fy fz` per sheet vertex (force of the elastic and contact
    /// terms, tip load excluded) to this file.
    #[arg(long)]
    pub forces: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Output directory (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Also write a protocol: `pull` (in.md, the scene's [md]) or
    /// `force-steps` (in.force_steps: the forces of the scene's [run], each an
    /// MD relaxation then `minimize`).
    #[arg(long, value_enum)]
    pub protocol: Option<Protocol>,
    /// force-steps: MD steps before each minimization (0: none).
    #[arg(long, default_value_t = 1000)]
    pub relax_steps: usize,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Protocol {
    Pull,
    ForceSteps,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Engine {
    /// dcone's own integrator (BAOAB).
    #[default]
    Native,
    /// The same protocol written as LAMMPS input and run by `lmp`.
    Lammps,
}

#[derive(Args, Debug)]
pub struct MdArgs {
    /// Scene file (TOML); its [md] section holds the protocol's defaults.
    pub scene: PathBuf,
    /// Take topology and positions from this LAMMPS data file.
    #[arg(long)]
    pub lammps_data: Option<PathBuf>,
    /// Start from a dcone snapshot (at rest).
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// Tip speed V (sigma/tau), overrides md.velocity.
    #[arg(long, allow_hyphen_values = true, value_parser = non_negative)]
    pub velocity: Option<f64>,
    /// Steps to run, overrides md.steps (and md.max_z).
    #[arg(long, allow_hyphen_values = true, value_parser = at_least_one)]
    pub steps: Option<usize>,
    /// A curve.csv row every this many steps, overrides md.every.
    #[arg(long, allow_hyphen_values = true, value_parser = at_least_one)]
    pub every: Option<usize>,
    /// A traj.dump frame every this many steps (0: none), overrides md.dump_every.
    #[arg(long)]
    pub dump_every: Option<usize>,
    /// Thermostat temperature, overrides md.temperature.
    #[arg(long, allow_hyphen_values = true, value_parser = non_negative)]
    pub temperature: Option<f64>,
    /// Thermostat seed, overrides md.seed.
    #[arg(long)]
    pub seed: Option<u64>,
    /// `native` (default) or `lammps`.
    #[arg(long, value_enum, default_value_t = Engine::Native)]
    pub engine: Engine,
    /// With --engine lammps: run on N MPI ranks (`mpirun -np N lmp`).
    #[arg(long, allow_hyphen_values = true, value_parser = at_least_one)]
    pub mpi: Option<usize>,
    /// Output directory (default: out/<scene name>_md).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the MD run whose checkpoint.json is in the output directory.
    #[arg(long)]
    pub resume: bool,
    /// No progress on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Print exactly one JSON object (md.json) on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ImportArgs {
    /// LAMMPS logs (log.lammps of in.md or in.force_steps) and dumps (`id type x y z ...`).
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// Lattice spacing d (sigma) for z_over_d.
    #[arg(long, default_value_t = crate::scene::TWO_SIXTH, value_parser = positive)]
    pub spacing: f64,
}

#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Run directories: `dcone run` (quasi-static), `dcone md`, `dcone import-lammps`.
    #[arg(required = true)]
    pub dirs: Vec<PathBuf>,
    /// Output directory for compare_force_z.{png,svg}, compare.csv, compare.json.
    #[arg(long, default_value = "out/compare")]
    pub out: PathBuf,
    /// Lattice spacing d (sigma) for the chart in units of d.
    #[arg(long, default_value_t = crate::scene::TWO_SIXTH, value_parser = positive)]
    pub spacing: f64,
    /// An MD d-cone is a drop of force_avg below this fraction of its running maximum.
    #[arg(long, default_value_t = 0.8, value_parser = positive)]
    pub drop: f64,
}

#[derive(Args, Debug)]
pub struct BenchMdArgs {
    /// Scenes (default: problems/bench/md_r50.toml).
    pub scenes: Vec<PathBuf>,
    /// Timed steps per engine.
    #[arg(long, default_value_t = 2000, value_parser = at_least_one)]
    pub steps: usize,
    /// Skip LAMMPS.
    #[arg(long)]
    pub no_lammps: bool,
    /// A `dcone run` directory (displacement control) whose wall time is set
    /// against the MD pull over the same z range, with each engine's
    /// measured time per step (of the last scene), at each of the paper's
    /// speeds V = 0.002, 0.005 and 0.01 (`md_vs_run.csv`).
    #[arg(long)]
    pub run: Option<PathBuf>,
    /// Output directory for md_bench.csv.
    #[arg(long, default_value = "target/bench/md")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct BenchEvalArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Timed repetitions (after one warm-up).
    #[arg(long, default_value_t = 20, allow_hyphen_values = true, value_parser = at_least_one)]
    pub repeat: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also time LAMMPS' force evaluation of the same configuration (`run N`
    /// with no integrator) in the same run.
    #[arg(long)]
    pub lammps: bool,
    /// With `--lammps`: alternate dcone's energy and gradient and LAMMPS'
    /// `run N` this many times, and report the median of the rounds' ratios
    /// (on a shared machine whose speed drifts within seconds, one timing of
    /// each, seconds apart, moved the ratio between 0.8x and 3x).
    #[arg(long, default_value_t = 1, value_parser = at_least_one)]
    pub rounds: usize,
}

#[derive(Args, Debug)]
pub struct MinimizeArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Start from a dcone snapshot (final.snapshot.json of an earlier run).
    #[arg(long)]
    pub from: Option<PathBuf>,
    /// Minimizer (default: the scene's, else newton).
    #[arg(long, value_enum)]
    pub method: Option<crate::minimize::Method>,
    /// Converged when the largest per-vertex force is at most this.
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub ftol: Option<f64>,
    /// Iteration limit.
    #[arg(long, allow_hyphen_values = true, value_parser = at_least_one)]
    pub max_iterations: Option<usize>,
    /// Wall-clock limit (seconds).
    #[arg(long, allow_hyphen_values = true, value_parser = positive)]
    pub time_limit: Option<f64>,
    /// `axis` holds the tip's x and y on the axis; `free` frees them.
    #[arg(long, value_enum)]
    pub tip: Option<crate::minimize::TipMode>,
    /// Write final.snapshot.json, final.dump (LAMMPS), report.json, mode.snapshot.json here.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Skip the second-order check (lowest Hessian eigenvalues).
    #[arg(long)]
    pub no_stability: bool,
}

#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scene file (TOML) with a [run] section, e.g. problems/quickstart.toml (format: README.md, Scene files; every field: problems/paper.toml).
    pub scene: PathBuf,
    /// Output directory (default: out/<scene name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the run whose checkpoint.json is in the output directory.
    #[arg(long)]
    pub resume: bool,
    /// No log lines or progress bar on stderr (run.log still gets them).
    #[arg(long)]
    pub quiet: bool,
    /// Print exactly one JSON object (the run summary) on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct FiguresArgs {
    /// Output directory (default: out/figures, or out/figures_quick with --quick).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Small scenes (R_h = 5, R = 20; hole radii 3 to 6; the model choices at R_h = 3): a few minutes on one core.
    #[arg(long)]
    pub quick: bool,
    /// Directories to take finished runs of the same scenes from (a run directory, or one holding them by name).
    #[arg(long, num_args = 1..)]
    pub from: Vec<PathBuf>,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Args, Debug)]
pub struct PlotArgs {
    /// A directory written by `dcone run`.
    pub dir: PathBuf,
}
