//! `dcone figures`: the paper's results from one command. It runs (or
//! reuses) every run a figure needs, then writes each figure as PNG and SVG
//! with its data as CSV, the table paper-against-dcone (`table.md`,
//! `table.csv`) and `figures.md` (every figure with a caption stating the
//! scene, the control and the time it took).
//!
//! One module per figure; [`jobs`] runs the children, [`scenes`] builds
//! their scenes, [`table`] collects the numbers.
mod collapse;
mod cone;
mod energies;
mod fig6;
pub mod jobs;
mod models;
mod packing;
pub mod scenes;
mod table;

use super::cli::FiguresArgs;
use anyhow::Context;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A written figure and its caption.
pub struct Figure {
    pub name: String,
    pub title: String,
    pub caption: String,
    /// Files in the output directory (the PNG first).
    pub files: Vec<String>,
}

/// Writes rows as CSV (fields with a comma or a quote are quoted).
pub fn write_csv(path: &Path, rows: &[Vec<String>]) -> anyhow::Result<()> {
    let mut s = String::new();
    for r in rows {
        let f: Vec<String> = r.iter().map(|v| if v.contains(',') || v.contains('"') || v.contains('\n') { format!("\"{}\"", v.replace('"', "\"\"")) } else { v.clone() }).collect();
        s.push_str(&f.join(","));
        s.push('\n');
    }
    crate::io::write_atomic(path, &s)?;
    Ok(())
}

/// `dcone bench models`: the model-choice runs and their chart only.
pub fn run_models(a: FiguresArgs) -> anyhow::Result<()> {
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(if a.quick { "out/models_quick" } else { "out/models" }));
    std::fs::create_dir_all(&out).with_context(|| format!("creating --out {}", out.display()))?;
    let set = scenes::Set::new(a.quick);
    let jobs = jobs::Jobs::new(&out, &a.from, Some(rayon::current_num_threads()), a.quiet)?;
    let (fig, models) = models::make(&out, &jobs, &scenes::quickstart(), set.models_rh)?;
    println!("dcone bench models: {} ({}): {}", out.join("models.png").display(), fig.files.join(", "), fig.caption);
    if let Some(k) = models.recommended {
        println!("  within 1e-3 and cheapest: {}", models.choices[k].what);
    }
    Ok(())
}

pub fn run(a: FiguresArgs) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let out = a.out.clone().unwrap_or_else(|| PathBuf::from(if a.quick { "out/figures_quick" } else { "out/figures" }));
    std::fs::create_dir_all(&out).with_context(|| format!("creating --out {}", out.display()))?;
    let set = scenes::Set::new(a.quick);
    let jobs = jobs::Jobs::new(&out, &a.from, Some(rayon::current_num_threads()), a.quiet)?;
    // the runs first (each with its own log and checkpoints), then the figures
    let force = jobs.quasi("force", &set.force)?;
    let disp = jobs.quasi("displacement", &set.displacement)?;
    let md = set.md.iter().map(|s| jobs.md(&format!("md_v{}", s.md.velocity), s)).collect::<anyhow::Result<Vec<_>>>()?;
    let holes = set.holes.iter().map(|(rh, s)| Ok((*rh, jobs.quasi(&format!("hole_{rh}"), s)?))).collect::<anyhow::Result<Vec<_>>>()?;
    let cone = jobs.quasi("cone", &set.cone)?;
    let (models_fig, models) = models::make(&out, &jobs, &scenes::quickstart(), set.models_rh)?;
    let mut figures = vec![fig6::make(&out, &force, &disp, &md)?];
    let (f7b, collapse) = collapse::make(&out, &holes)?;
    figures.push(f7b);
    let (efigs, crossing) = energies::make(&out, &disp)?;
    figures.extend(efigs);
    let (f7a, packing) = packing::make(&out, &disp)?;
    figures.push(f7a);
    let (fcone, cone_fit) = cone::make(&out, &cone)?;
    figures.push(fcone);
    figures.push(models_fig);
    let rows = table::rows(&table::Inputs { force: &force, disp: &disp, md: &md, collapse: &collapse, crossing: &crossing, packing: &packing, cone: &cone, cone_fit, models: &models });
    let table_md = table::markdown(&rows);
    crate::io::write_atomic(&out.join("table.md"), &table_md)?;
    let mut csv = vec![["quantity", "paper", "dcone", "uncertainty", "scene", "explanation"].map(String::from).to_vec()];
    csv.extend(rows.iter().map(|r| vec![r.quantity.clone(), r.paper.clone(), r.dcone.clone(), r.uncertainty.clone(), r.scene.clone(), r.explanation.clone()]));
    write_csv(&out.join("table.csv"), &csv)?;
    let mut md_text = String::new();
    let seconds = t0.elapsed().as_secs_f64();
    let _ = writeln!(
        md_text,
        "# dcone figures\n\nWritten by `dcone figures{}` in {seconds:.0} s (this invocation; each caption gives its runs' own time, on one core unless `--threads` said otherwise). Scenes: `scenes/`, runs: `runs/` (each with its curve.csv, events.json, run.log).\n",
        if a.quick { " --quick" } else { "" }
    );
    for f in &figures {
        let _ = writeln!(md_text, "## {}\n\n![{}]({})\n\n{}\n\nFiles: {}\n", f.title, f.name, f.files[0], f.caption, f.files.iter().map(|x| format!("`{x}`")).collect::<Vec<_>>().join(", "));
    }
    let _ = writeln!(md_text, "## The paper against dcone\n\n{table_md}");
    crate::io::write_atomic(&out.join("figures.md"), &md_text)?;
    println!("dcone figures: {} figures and the table ({} rows) in {} ({seconds:.0} s)", figures.len(), rows.len(), out.display());
    for f in &figures {
        println!("  {}: {}", f.name, f.files.join(", "));
    }
    println!("  table: {}/table.md, {}/table.csv; captions: {}/figures.md", out.display(), out.display(), out.display());
    Ok(())
}
