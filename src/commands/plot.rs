//! `dcone plot DIR`: the pictures of a run from its curve.csv and events.json.
use super::cli::PlotArgs;
use crate::continuation::curve::read_csv;
use crate::continuation::events::Event;
use crate::continuation::plots;
use anyhow::Context;

pub fn run(a: PlotArgs) -> anyhow::Result<()> {
    if let Some(rows) = crate::dynamics::pull::read_md_csv(&a.dir.join("curve.csv"))? {
        let title = std::fs::read_to_string(a.dir.join("md.json"))
            .ok()
            .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
            .and_then(|v| v["title"].as_str().map(str::to_string))
            .unwrap_or_else(|| a.dir.display().to_string());
        super::md::plot(&a.dir, &rows, &title)?;
        println!("{0}/force_z.png {0}/force_z.svg", a.dir.display());
        return Ok(());
    }
    let rows = read_csv(&a.dir.join("curve.csv"))?;
    let ev_path = a.dir.join("events.json");
    let events: Vec<Event> = match std::fs::read_to_string(&ev_path) {
        Ok(t) => serde_json::from_str(&t).with_context(|| format!("reading {}", ev_path.display()))?,
        Err(_) => Vec::new(),
    };
    // the run's own title (run.json), else one from its checkpoint's scene
    let title = std::fs::read_to_string(a.dir.join("run.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .and_then(|v| v["title"].as_str().map(str::to_string))
        .or_else(|| {
            crate::continuation::output::read_checkpoint(&a.dir.join("checkpoint.json"))
                .ok()
                .map(|s| format!("{}: R = {}, R_h = {}", a.dir.display(), s.scene.sheet.radius, s.scene.hole.as_ref().map_or(0.0, |h| h.radius)))
        })
        .unwrap_or_else(|| a.dir.display().to_string());
    plots::write(&a.dir, &rows, &events, &title)?;
    println!("{0}/force_z.png {0}/force_z.svg {0}/energies_z.png {0}/energies_z.svg", a.dir.display());
    Ok(())
}
