//! clap definitions: one variant per subcommand.
use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(name = "dcone", version, about = "Quasi-static solver for a self-avoiding elastic sheet pulled through a hole")]
pub struct Cli {
    /// Worker threads (default: all cores; results are identical for any count).
    #[arg(long, global = true)]
    pub threads: Option<usize>,
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Energies per term, total, largest force and counts at one configuration.
    Eval(EvalArgs),
    /// Write a LAMMPS data file and input scripts that define the same model.
    ExportLammps(ExportArgs),
    /// Minimize the energy at a tip force; report the equilibrium and its stability.
    Minimize(MinimizeArgs),
    /// Trace the force-displacement curve (the scene's [run]): F_c, events, snapshots, checkpoints.
    Run(RunArgs),
    /// Draw force_z and energies_z (PNG, SVG) from a run directory's curve.csv and events.json.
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
    Eval(BenchEvalArgs),
    /// Every minimizer (and LAMMPS cg, fire) from the same start: time to each tolerance, chart.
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
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
    /// Skip the LAMMPS baselines.
    #[arg(long)]
    pub no_lammps: bool,
}

#[derive(Args, Debug, Clone)]
pub struct ConfigArgs {
    /// Scene file (TOML), e.g. problems/quickstart.toml.
    pub scene: PathBuf,
    /// Take topology and positions from this LAMMPS data file instead of the
    /// scene's mesh (physical parameters still come from the scene).
    #[arg(long)]
    pub lammps_data: Option<PathBuf>,
    /// Tip force F along -z (overrides the scene's load.force).
    #[arg(long, allow_hyphen_values = true)]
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
}

#[derive(Args, Debug)]
pub struct BenchEvalArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Timed repetitions (after one warm-up).
    #[arg(long, default_value_t = 20)]
    pub repeat: usize,
    /// Print exactly one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also time LAMMPS' force evaluation of the same configuration (`run N`
    /// with no integrator) in the same run.
    #[arg(long)]
    pub lammps: bool,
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
    #[arg(long)]
    pub ftol: Option<f64>,
    /// Iteration limit.
    #[arg(long)]
    pub max_iterations: Option<usize>,
    /// Wall-clock limit (seconds).
    #[arg(long)]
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
    /// Scene file (TOML) with a [run] section, e.g. problems/quickstart.toml.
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
pub struct PlotArgs {
    /// A directory written by `dcone run`.
    pub dir: PathBuf,
}
