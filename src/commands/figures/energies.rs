//! The energies against z (the paper's Fig. 10a), with the crossing of
//! bending over stretching at the d-cone, and the per-vertex energy
//! densities before and after the d-cone on the undeformed disk (the
//! paper's Fig. 5, rows c and d), as pictures and as VTK point data.
use super::jobs::QsRun;
use super::{write_csv, Figure};
use crate::energy::TermKind;
use crate::io::snapshot::Snapshot;
use crate::io::{vtk, write_atomic};
use crate::plot::{line_chart, maps, Chart, Map, Series};
use crate::scene::build_model;
use crate::scene::spec::TWO_SIXTH;
use std::fmt::Write as _;
use std::path::Path;

/// What the table needs: where bending first exceeds stretching on the
/// forward branch, and the ratio bend / stretch at the run's end.
pub struct Crossing {
    pub z: Option<f64>,
    pub ratio_end: f64,
    pub z_end: f64,
    /// (bend, stretch, self_avoid) at the run's last forward row.
    pub end: [f64; 3],
}

pub fn make(out: &Path, run: &QsRun) -> anyhow::Result<(Vec<Figure>, Crossing)> {
    let d = TWO_SIXTH;
    // the forward rows (not the branch traced back), in order
    let rows: Vec<_> = run.state.rows.iter().filter(|r| !r.branch.starts_with("dcone_back")).collect();
    let e = |name: &str, f: fn(&crate::continuation::curve::Row) -> f64| Series::line(name, rows.iter().map(|r| (r.z, f(r))).filter(|p| p.1 > 0.0).collect());
    let mut series = vec![e("stretch", |r| r.stretch), e("bend", |r| r.bend), e("self_avoid", |r| r.self_avoid), e("hole", |r| r.hole)];
    let crossing = rows.windows(2).find(|w| w[0].bend <= w[0].stretch && w[1].bend > w[1].stretch).map(|w| w[1].z);
    if let Some(z) = crossing {
        let r = rows.iter().find(|r| r.z == z).expect("a row");
        series.push(Series::markers("bending exceeds stretching", vec![(z, r.bend)]));
    }
    // where the stretched branch snaps (the d-cone event's own z is the
    // branch's largest force under displacement control)
    let snap_z = run.state.events.iter().find(|e| e.kind == "dcone").map(|e| e.details.get("snap_z").and_then(|v| v.as_f64()).unwrap_or(e.z));
    if let Some(zs) = snap_z {
        let r = rows.iter().min_by(|a, b| (a.z - zs).abs().total_cmp(&(b.z - zs).abs())).expect("rows");
        series.push(Series::markers("d-cone (the stretched branch snaps)", vec![(zs, r.stretch)]));
    }
    let s = &run.state.scene;
    let title = format!("energies against z: R = {}, R_h = {}", s.sheet.radius, s.hole.as_ref().map_or(0.0, |h| h.radius));
    let chart = Chart { title: &title, x_label: "tip displacement z (sigma)", y_label: "energy (epsilon)", log_x: false, log_y: true, legend_upper: false, x_twin: None };
    line_chart(&out.join("energies_z"), &chart, &series)?;
    let mut csv = vec![["z", "z_over_d", "force", "stretch", "bend", "self_avoid", "hole", "branch"].map(String::from).to_vec()];
    for r in &rows {
        csv.push(vec![format!("{:.9e}", r.z), format!("{:.9e}", r.z / d), format!("{:.9e}", r.force), format!("{:.9e}", r.stretch), format!("{:.9e}", r.bend), format!("{:.9e}", r.self_avoid), format!("{:.9e}", r.hole), r.branch.clone()]);
    }
    write_csv(&out.join("energies_z.csv"), &csv)?;
    let last = rows.last().expect("the run has rows");
    let cross = Crossing { z: crossing, ratio_end: last.bend / last.stretch, z_end: last.z, end: [last.bend, last.stretch, last.self_avoid] };
    let mut figs = vec![Figure {
        name: "energies_z".into(),
        title: "Energies against z (the paper's Fig. 10a)".into(),
        caption: format!(
            "Displacement control (`{}`, {:.0} s), the forward rows. Bending first exceeds stretching at z = {}; the stretched branch snaps into the d-cone at z = {}. At the run's end (z = {:.2} sigma = {:.2} d) bend / stretch = {:.2}, self-avoidance {:.3e} epsilon.",
            run.name,
            run.seconds(),
            crossing.map_or("(never)".into(), |z| format!("{z:.3} sigma ({:.2} d)", z / d)),
            snap_z.map_or("(not reached)".into(), |z| format!("{z:.3} sigma ({:.2} d)", z / d)),
            last.z,
            last.z / d,
            cross.ratio_end,
            last.self_avoid
        ),
        files: vec!["energies_z.png".into(), "energies_z.svg".into(), "energies_z.csv".into()],
    }];
    figs.push(density_maps(out, run)?);
    Ok((figs, cross))
}

/// The per-vertex energy densities at the state before the d-cone (the
/// run's `dcone.snapshot.json`) and at the run's last state.
fn density_maps(out: &Path, run: &QsRun) -> anyhow::Result<Figure> {
    let d = TWO_SIXTH;
    let model = build_model(&run.state.scene);
    let n = model.n_vertices();
    let before = Snapshot::read(&run.dir.join("dcone.snapshot.json"), n).ok();
    let x0 = &model.mesh.positions;
    let xy: Vec<[f64; 2]> = x0.chunks_exact(3).map(|c| [c[0], c[1]]).collect();
    let tris = &model.mesh.topology.triangles;
    let area = 3f64.sqrt() / 2.0 * run.state.scene.sheet.spacing.powi(2);
    let z_of = |x: &[f64]| x0[3 * model.tip() + 2] - x[3 * model.tip() + 2];
    let mut states: Vec<(String, String, Vec<f64>)> = Vec::new();
    if let Some(b) = &before {
        let z = z_of(&b.x);
        states.push(("before".into(), format!("before the d-cone, z = {z:.3} sigma ({:.2} d)", z / d), b.x.clone()));
    }
    let z = z_of(&run.state.x);
    states.push(("after".into(), format!("after the d-cone, z = {z:.3} sigma ({:.2} d)", z / d), run.state.x.clone()));
    const SHOWN: [TermKind; 3] = [TermKind::Stretch, TermKind::Bend, TermKind::SelfAvoid];
    let densities: Vec<Vec<(TermKind, Vec<f64>)>> =
        states.iter().map(|(_, _, x)| model.vertex_energies(x).into_iter().map(|(k, v)| (k, v.into_iter().map(|e| e / area).collect())).collect()).collect();
    let mut panels = Vec::new();
    let mut files = Vec::new();
    for kind in SHOWN {
        // one colour scale per term, over both states: log10 of the density, 6 decades
        let top = densities.iter().flat_map(|st| st.iter().filter(|(k, _)| *k == kind).flat_map(|(_, v)| v.iter().copied())).fold(0.0f64, f64::max);
        if !(top > 0.0) {
            continue;
        }
        let hi = top.log10();
        let lo = hi - 6.0;
        for (si, (_, label, _)) in states.iter().enumerate() {
            let v = densities[si].iter().find(|(k, _)| *k == kind).map(|(_, v)| v.clone()).unwrap_or_else(|| vec![0.0; n]);
            panels.push((si, Map { title: format!("{}: {label}", kind.key()), xy: &xy, triangles: tris, values: v.iter().map(|e| if *e > 0.0 { e.log10() } else { lo }).collect(), range: (lo, hi), label: format!("log10 {} density (epsilon / sigma^2)", kind.key()) }));
        }
    }
    // rows: the states; columns: the terms
    panels.sort_by_key(|p| p.0);
    let cols = panels.len() / states.len().max(1);
    let panels: Vec<Map> = panels.into_iter().map(|p| p.1).collect();
    let s = &run.state.scene;
    let title = format!("energy densities on the undeformed disk: R = {}, R_h = {}", s.sheet.radius, s.hole.as_ref().map_or(0.0, |h| h.radius));
    maps(&out.join("energy_maps"), &title, cols.max(1), &panels)?;
    files.extend(["energy_maps.png".to_string(), "energy_maps.svg".to_string()]);
    // the deformed sheet with every density as point data, for ParaView
    for ((stem, label, x), dens) in states.iter().zip(&densities) {
        let mut text = vtk::polydata(&format!("{label}: energy densities (epsilon / sigma^2)"), x, x0, tris, None);
        for (k, v) in dens {
            let _ = writeln!(text, "SCALARS {} double 1\nLOOKUP_TABLE default", k.key());
            for e in v {
                let _ = writeln!(text, "{e:.9e}");
            }
        }
        let name = format!("energy_{stem}.vtk");
        write_atomic(&out.join(&name), &text)?;
        files.push(name);
    }
    let mut csv = vec![["state", "vertex", "x0", "y0", "x", "y", "z"].map(String::from).to_vec()];
    csv[0].extend(densities[0].iter().map(|(k, _)| k.key().to_string()));
    for ((stem, _, x), dens) in states.iter().zip(&densities) {
        for v in 0..n {
            let mut row = vec![stem.clone(), v.to_string(), format!("{:.6e}", xy[v][0]), format!("{:.6e}", xy[v][1]), format!("{:.9e}", x[3 * v]), format!("{:.9e}", x[3 * v + 1]), format!("{:.9e}", x[3 * v + 2])];
            row.extend(dens.iter().map(|(_, e)| format!("{:.6e}", e[v])));
            csv.push(row);
        }
    }
    write_csv(&out.join("energy_maps.csv"), &csv)?;
    files.push("energy_maps.csv".into());
    let totals = |si: usize| {
        densities[si].iter().map(|(k, v)| format!("{} {:.4e}", k.key(), v.iter().sum::<f64>() * area)).collect::<Vec<_>>().join(", ")
    };
    Ok(Figure {
        name: "energy_maps".into(),
        title: "Energy densities before and after the d-cone (the paper's Fig. 5, rows c and d)".into(),
        caption: format!(
            "`{}`: each vertex's share of each term's energy (a bond's energy split between its ends, a hinge's between its shared edge's ends, a WCA pair's between its two vertices) per lattice area sqrt(3)/2 d^2, drawn on the undeformed disk, log scale over six decades per term; {}. {}. The VTK files hold the deformed sheet with every term's density as point data (ParaView: colour by stretch, bend, self_avoid, hole).",
            run.name,
            if before.is_none() { "the run wrote no d-cone snapshot: after only" } else { "top row before, bottom row after" },
            states.iter().enumerate().map(|(i, (_, l, _))| format!("energies {l}: {}", totals(i))).collect::<Vec<_>>().join("; ")
        ),
        files,
    })
}
