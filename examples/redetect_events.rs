//! Re-derives the row events of a run directory (`first_contact`,
//! `snap_through`, `force_drop`, `plateau`, `satellite_dcone`) from its
//! `curve.csv` with the current detectors, keeping the located ones
//! (`symmetry_breaking`, `dcone`, ...), which need the solver:
//! `cargo run --release --example redetect_events -- SCENE DIR`.
use dcone::continuation::curve::read_csv;
use dcone::continuation::events::{Detector, Event, Thresholds};
use dcone::scene::Scene;
use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    anyhow::ensure!(args.len() == 3, "usage: redetect_events SCENE DIR");
    let scene = Scene::from_file(&PathBuf::from(&args[1]))?;
    let dir = PathBuf::from(&args[2]);
    let rows = read_csv(&dir.join("curve.csv"))?;
    let old: Vec<Event> = serde_json::from_str(&std::fs::read_to_string(dir.join("events.json"))?)?;
    const DETECTED: [&str; 5] = ["first_contact", "snap_through", "force_drop", "plateau", "satellite_dcone"];
    let located: Vec<Event> = old.into_iter().filter(|e| !DETECTED.contains(&e.kind.as_str())).collect();
    let th = Thresholds::from_spec(&scene.run, scene.sheet.spacing);
    let mut d = Detector::default();
    let mut events = Vec::new();
    for k in 0..rows.len() {
        let mut here: Vec<Event> = located.iter().filter(|e| e.step == k).cloned().collect();
        if here.iter().any(|e| e.kind == "dcone") {
            d.dcone_seen = true;
        }
        // a row continues from the one before it (after a traced-back branch the runner knows better)
        here.extend(d.observe(&rows[..=k], k.checked_sub(1), &th, k + 1 == rows.len()));
        events.extend(here);
    }
    std::fs::write(dir.join("events.json"), serde_json::to_string_pretty(&events)?)?;
    for e in &events {
        println!("{:<16} step {:>4} F {:>12.3} z {:>8.4}", e.kind, e.step, e.force, e.z);
    }
    Ok(())
}
