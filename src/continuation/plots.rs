//! The pictures of a run: F against z with the events marked, and the
//! energies against z (PNG and SVG), from `curve.csv` and `events.json`.
use super::curve::Row;
use super::events::Event;
use crate::error::Result;
use crate::plot::{line_chart, Chart, Series};
use std::path::Path;

/// The rows as lines: before the d-cone, past it, and its branch traced
/// back, each broken (NaN) where the branch label changes (a jump).
pub(crate) fn branches(rows: &[Row], events: &[Event], value: impl Fn(&Row) -> f64) -> Vec<(&'static str, Vec<(f64, f64)>)> {
    let dcone_row = events.iter().find(|e| e.kind == "dcone").map_or(usize::MAX, |e| e.step);
    let group = |k: usize, r: &Row| if r.branch.starts_with("dcone_back") { 2 } else if k >= dcone_row { 1 } else { 0 };
    let names = ["before the d-cone", "past the d-cone", "d-cone branch traced back"];
    let mut out: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 3];
    let mut last: [Option<&str>; 3] = [None; 3];
    for (k, r) in rows.iter().enumerate() {
        let g = group(k, r);
        if last[g].is_some_and(|lb| lb != r.branch.as_str()) {
            out[g].push((f64::NAN, f64::NAN));
        }
        // the branch traced back starts at the d-cone's snapped state
        if g == 2 && r.branch == "dcone_back" && last[2].is_none() && k > 0 {
            out[2].push((rows[k - 1].z, value(&rows[k - 1])));
        }
        out[g].push((r.z, value(r)));
        last[g] = Some(r.branch.as_str());
    }
    names.into_iter().zip(out).filter(|(_, p)| p.iter().any(|q| q.0.is_finite())).collect()
}

/// The jumps from the end of a branch to the state it snapped to.
pub(crate) fn jumps(rows: &[Row], events: &[Event], value: impl Fn(&Row) -> f64) -> Vec<[(f64, f64); 2]> {
    const SNAPS: [&str; 5] = ["symmetry_breaking", "dcone", "limit_point", "bifurcation", "jump"];
    events
        .iter()
        .filter(|e| SNAPS.contains(&e.kind.as_str()) && e.step >= 1 && e.step < rows.len())
        .map(|e| [(rows[e.step - 1].z, value(&rows[e.step - 1])), (rows[e.step].z, value(&rows[e.step]))])
        .collect()
}

pub fn write(dir: &Path, rows: &[Row], events: &[Event], title: &str) -> Result<()> {
    let mut series: Vec<Series> = branches(rows, events, |r| r.force).into_iter().map(|(name, p)| Series::line(name, p)).collect();
    let j = jumps(rows, events, |r| r.force);
    if !j.is_empty() {
        series.push(Series::jumps("jumps (snaps)", j));
    }
    // the events seen in the rows first, the located ones on top (the d-cone last)
    const LOCATED: [&str; 9] = ["branch_found", "jump", "bifurcation", "limit_point", "dcone_maxwell", "dcone_end", "symmetry_breaking", "dcone", ""];
    let mut kinds: Vec<&str> = events.iter().map(|e| e.kind.as_str()).collect();
    kinds.sort_by_key(|k| (LOCATED.iter().position(|l| l == k).map_or(0, |p| p + 1), *k));
    kinds.dedup();
    for k in kinds {
        let pts = events.iter().filter(|e| e.kind == k).map(|e| (e.z, e.force)).collect();
        series.push(Series::markers(k, pts));
    }
    let d = crate::scene::spec::TWO_SIXTH;
    let x_label = format!("tip displacement z (sigma; d = {d:.4} sigma)");
    let chart = Chart { title, x_label: &x_label, y_label: "tip force F (epsilon/sigma)", log_x: false, log_y: false, legend_upper: true, x_twin: None };
    line_chart(&dir.join("force_z"), &chart, &series)?;
    let e = |name: &str, f: fn(&Row) -> f64| Series::line(name, rows.iter().map(|r| (r.z, f(r))).collect());
    let series = [
        e("stretch", |r| r.stretch),
        e("bend", |r| r.bend),
        e("self_avoid", |r| r.self_avoid),
        e("hole", |r| r.hole),
        e("total", |r| r.total),
    ];
    let chart = Chart { title, x_label: "tip displacement z (sigma)", y_label: "energy (epsilon)", log_x: false, log_y: false, legend_upper: true, x_twin: None };
    line_chart(&dir.join("energies_z"), &chart, &series)
}
