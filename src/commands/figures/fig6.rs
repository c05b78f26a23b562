//! The paper's Fig. 6: F against z under force control (the stepwise
//! curve, its jumps drawn as such), under displacement control (both
//! branches of the d-cone), and the MD pulls, every event marked.
use super::jobs::{MdRun, QsRun};
use super::{write_csv, Figure};
use crate::continuation::plots::{branches, jumps};
use crate::plot::{line_chart, Chart, Series};
use crate::scene::spec::TWO_SIXTH;
use std::path::Path;

pub fn make(out: &Path, force: &QsRun, disp: &QsRun, md: &[MdRun]) -> anyhow::Result<Figure> {
    let d = TWO_SIXTH;
    let mut series = Vec::new();
    let mut csv = vec![["curve", "branch", "z_over_d", "z", "force"].map(String::from).to_vec()];
    for (label, run) in [("force control", force), ("displacement control", disp)] {
        let (rows, events) = (&run.state.rows, &run.state.events);
        for (name, pts) in branches(rows, events, |r| r.force) {
            series.push(Series::line(&format!("{label}: {name}"), pts.iter().map(|&(z, f)| (z / d, f)).collect()));
        }
        let j = jumps(rows, events, |r| r.force);
        if !j.is_empty() {
            series.push(Series::jumps(&format!("{label}: jumps"), j.into_iter().map(|p| p.map(|(z, f)| (z / d, f))).collect()));
        }
        for r in rows {
            csv.push(vec![run.name.clone(), r.branch.clone(), format!("{:.9e}", r.z / d), format!("{:.9e}", r.z), format!("{:.9e}", r.force)]);
        }
    }
    for m in md {
        series.push(Series::line(&format!("MD, V = {} sigma/tau", m.velocity), m.curve.points.iter().map(|&(z, f)| (z / d, f)).collect()));
        for &(z, f) in &m.curve.points {
            csv.push(vec![m.name.clone(), "md".into(), format!("{:.9e}", z / d), format!("{z:.9e}"), format!("{f:.9e}")]);
        }
    }
    // every event, named by run and kind
    let mut events = vec![["run", "kind", "step", "z_over_d", "z", "force"].map(String::from).to_vec()];
    for (label, run) in [("force control", force), ("displacement control", disp)] {
        // events at one point (the d-cone, its snap and plateau) share one label
        let mut pts: Vec<((f64, f64), String)> = Vec::new();
        for e in &run.state.events {
            let p = (e.z / d, e.force);
            match pts.iter_mut().find(|(q, _)| (q.0 - p.0).abs() < 1e-6 * (1.0 + p.0.abs()) && (q.1 - p.1).abs() < 1e-6 * (1.0 + p.1.abs())) {
                Some((_, l)) if !l.split(", ").any(|k| k == e.kind) => *l = format!("{l}, {}", e.kind),
                Some(_) => {}
                None => pts.push((p, e.kind.clone())),
            }
        }
        series.push(Series::named_markers(&format!("{label}: events"), pts));
        for e in &run.state.events {
            events.push(vec![run.name.clone(), e.kind.clone(), e.step.to_string(), format!("{:.9e}", e.z / d), format!("{:.9e}", e.z), format!("{:.9e}", e.force)]);
        }
    }
    let s = &force.state.scene;
    let title = format!("F(z): R = {}, R_h = {}", s.sheet.radius, s.hole.as_ref().map_or(0.0, |h| h.radius));
    let chart = Chart {
        title: &title,
        x_label: "tip displacement z / d (in brackets: z in sigma)",
        y_label: "tip force F (epsilon/sigma)",
        log_x: false,
        log_y: false,
        legend_upper: true,
        x_twin: Some(d),
    };
    line_chart(&out.join("fig6_force_z"), &chart, &series)?;
    write_csv(&out.join("fig6_force_z.csv"), &csv)?;
    write_csv(&out.join("fig6_events.csv"), &events)?;
    let md_text = if md.is_empty() {
        "no MD pull".to_string()
    } else {
        md.iter().map(|m| format!("MD at V = {} sigma/tau ({:.0} s)", m.velocity, m.seconds)).collect::<Vec<_>>().join(", ")
    };
    let event_list = |run: &QsRun| {
        let mut v: Vec<String> = run.state.events.iter().map(|e| format!("{} at z = {:.3} sigma ({:.3} d), F = {:.1}", e.kind, e.z, e.z / d, e.force)).collect();
        v.dedup();
        v.join("; ")
    };
    Ok(Figure {
        name: "fig6_force_z".into(),
        title: "Fig. 6: force against tip displacement".into(),
        caption: format!(
            "Scene R = {}, R_h = {} ({} vertices, the ring at 0.05 d). Force control (`{}`, {:.0} s): steps in F{}. Displacement control (`{}`, {:.0} s): steps in z{}. {md_text}. Events, force control: {}. Displacement control: {}.",
            s.sheet.radius,
            s.hole.as_ref().map_or(0.0, |h| h.radius),
            force.state.x.len() / 3,
            force.name,
            force.seconds(),
            if force.state.dcone.is_some() { ", the d-cone's jump dashed" } else { " (no d-cone reached)" },
            disp.name,
            disp.seconds(),
            if disp.state.events.iter().any(|e| e.kind == "dcone_end") { ", the d-cone's branch traced back to where it ends (dcone_end)" } else { "" },
            event_list(force),
            event_list(disp)
        ),
        files: vec!["fig6_force_z.png".into(), "fig6_force_z.svg".into(), "fig6_force_z.csv".into(), "fig6_events.csv".into()],
    })
}
