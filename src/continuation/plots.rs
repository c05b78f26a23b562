//! The pictures of a run: F against z with the events marked, and the
//! energies against z (PNG and SVG), from `curve.csv` and `events.json`.
use super::curve::Row;
use super::events::Event;
use crate::error::Result;
use crate::plot::{line_chart, Chart, Series};
use std::path::Path;

pub fn write(dir: &Path, rows: &[Row], events: &[Event], title: &str) -> Result<()> {
    let curve: Vec<(f64, f64)> = rows.iter().map(|r| (r.z, r.force)).collect();
    let mut series = vec![Series::line("F(z)", curve)];
    let mut kinds: Vec<&str> = events.iter().map(|e| e.kind.as_str()).collect();
    kinds.dedup();
    kinds.sort_unstable();
    kinds.dedup();
    for k in kinds {
        let pts = events.iter().filter(|e| e.kind == k).map(|e| (e.z, e.force)).collect();
        series.push(Series::markers(k, pts));
    }
    let chart = Chart { title, x_label: "tip displacement z (sigma)", y_label: "tip force F (epsilon/sigma)", log_x: false, log_y: false, legend_upper: true };
    line_chart(&dir.join("force_z"), &chart, &series)?;
    let e = |name: &str, f: fn(&Row) -> f64| Series::line(name, rows.iter().map(|r| (r.z, f(r))).collect());
    let series = [
        e("stretch", |r| r.stretch),
        e("bend", |r| r.bend),
        e("self_avoid", |r| r.self_avoid),
        e("hole", |r| r.hole),
        e("total", |r| r.total),
    ];
    let chart = Chart { title, x_label: "tip displacement z (sigma)", y_label: "energy (epsilon)", log_x: false, log_y: false, legend_upper: true };
    line_chart(&dir.join("energies_z"), &chart, &series)
}
