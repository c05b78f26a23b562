//! `dcone plot DIR`: the pictures of a run from its curve.csv and events.json.
use super::cli::PlotArgs;
use crate::continuation::curve::read_csv;
use crate::continuation::events::Event;
use crate::continuation::plots;
use anyhow::Context;

pub fn run(a: PlotArgs) -> anyhow::Result<()> {
    let rows = read_csv(&a.dir.join("curve.csv"))?;
    let ev_path = a.dir.join("events.json");
    let events: Vec<Event> = match std::fs::read_to_string(&ev_path) {
        Ok(t) => serde_json::from_str(&t).with_context(|| format!("reading {}", ev_path.display()))?,
        Err(_) => Vec::new(),
    };
    plots::write(&a.dir, &rows, &events, &a.dir.display().to_string())?;
    println!("{0}/force_z.png {0}/force_z.svg {0}/energies_z.png {0}/energies_z.svg", a.dir.display());
    Ok(())
}
