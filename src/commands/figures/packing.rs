//! The paper's Fig. 7a: the moderate-packing regime past the first d-cone
//! against its analytic model (`analysis::packing`), with the paper's
//! parameters and with B and alpha fitted to this run's bending energy as
//! the paper fitted them, and the d-cone law just after the d-cone,
//! F = z B log(R / r_c) / R_h^2 (valid for z / R_h < 1/4), with B fitted.
use super::jobs::QsRun;
use super::{write_csv, Figure};
use crate::analysis::packing::Packing;
use crate::plot::{line_chart, Chart, Series};
use crate::scene::spec::TWO_SIXTH;
use std::path::Path;

/// The paper's fit (r_c = 7 d).
pub const PAPER_B: f64 = 2.463e3;
pub const PAPER_ALPHA: f64 = 3.26;

pub struct PackingFit {
    pub model: Packing,
    /// B and alpha fitted to the bending energy past the d-cone (None: too few rows).
    pub fitted: Option<(f64, f64)>,
    /// B fitted with the paper's alpha.
    pub fitted_b: Option<f64>,
    /// B of F = z B log(R / r_c) / R_h^2 through the rows with z / R_h < 1/4 past the d-cone.
    pub b_dcone_law: Option<f64>,
    pub z_first: f64,
    pub z_last: f64,
    /// The satellite d-cone (z, F), if the run reached one.
    pub satellite: Option<(f64, f64)>,
    pub rows: usize,
    /// stretch / bend at the first row past the d-cone.
    pub stretch_share: f64,
    /// The cosine between the model's two terms over the rows (1: proportional).
    pub collinearity: f64,
}

pub fn make(out: &Path, run: &QsRun) -> anyhow::Result<(Figure, PackingFit)> {
    let d = TWO_SIXTH;
    let s = &run.state.scene;
    let rh = s.hole.as_ref().map_or(f64::NAN, |h| h.radius);
    let (k, j) = (s.stretch.as_ref().map_or(5.7e5, |x| x.k), s.bend.as_ref().map_or(2850.0, |b| b.j));
    let model = Packing { r: s.sheet.radius, r_h: rh, r_c: 7.0 * d, t: (8.0 * j / k).sqrt() };
    let dcone_step = run.state.events.iter().find(|e| e.kind == "dcone").map(|e| e.step);
    let Some(first) = dcone_step else {
        anyhow::bail!("Fig. 7a: `{}` has no d-cone (events.json); the moderate-packing regime starts after it", run.name)
    };
    let past: Vec<_> = run.state.rows.iter().filter(|r| r.step >= first && !r.branch.starts_with("dcone_back")).collect();
    let (z, u): (Vec<f64>, Vec<f64>) = past.iter().map(|r| (r.z, r.bend)).unzip();
    let fitted = model.fit(&z, &u);
    let fitted_b = model.fit_b(&z, &u, PAPER_ALPHA);
    // the d-cone law through the origin: F = c z, B = c R_h^2 / log(R / r_c),
    // over z / R_h < 1/4, or (a small sheet, whose d-cone comes later) over
    // the first 0.25 R_h past the d-cone
    let z0 = z.first().copied().unwrap_or(0.0);
    let z_end = if z0 < 0.25 * rh { 0.25 * rh } else { z0 + 0.25 * rh };
    let early: Vec<_> = past.iter().filter(|r| r.z <= z_end).collect();
    let b_dcone_law = (early.len() >= 2).then(|| {
        let c = early.iter().map(|r| r.force * r.z).sum::<f64>() / early.iter().map(|r| r.z * r.z).sum::<f64>();
        c * rh * rh / (model.r / model.r_c).ln()
    });
    let satellite = run.state.events.iter().find(|e| e.kind == "satellite_dcone").map(|e| (e.z, e.force));
    let (z_first, z_last) = (z.first().copied().unwrap_or(f64::NAN), z.last().copied().unwrap_or(f64::NAN));
    let grid: Vec<f64> = (0..=100).map(|i| z_first + (z_last - z_first) * i as f64 / 100.0).collect();
    let mut series = vec![Series::line("dcone, displacement control, past the d-cone", past.iter().map(|r| (r.z, r.force)).collect())];
    series.push(Series { baseline: true, ..Series::line(&format!("model, the paper's B = {PAPER_B}, alpha = {PAPER_ALPHA}"), grid.iter().map(|&z| (z, model.force(z, PAPER_B, PAPER_ALPHA))).collect()) });
    if let Some(b) = fitted_b {
        series.push(Series::line(&format!("model, B = {b:.4e} fitted with the paper's alpha = {PAPER_ALPHA}"), grid.iter().map(|&z| (z, model.force(z, b, PAPER_ALPHA))).collect()));
    }
    if let Some((b, a)) = fitted {
        series.push(Series::line(&format!("model, B = {b:.4e}, alpha = {a:.3} fitted to this run's bending energy"), grid.iter().map(|&z| (z, model.force(z, b, a))).collect()));
    }
    if let Some(b) = b_dcone_law {
        let top = z_end.min(z_last);
        series.push(Series::line(&format!("F = z B log(R / r_c) / R_h^2, B = {b:.4e} fitted (z < {z_end:.2} sigma)"), vec![(z_first, b * z_first * (model.r / model.r_c).ln() / (rh * rh)), (top, b * top * (model.r / model.r_c).ln() / (rh * rh))]));
    }
    if let Some(p) = satellite {
        series.push(Series::markers("satellite d-cone", vec![p]));
    }
    let title = format!("Fig. 7a: moderate packing, R = {}, R_h = {rh}", s.sheet.radius);
    let chart = Chart { title: &title, x_label: "tip displacement z (sigma)", y_label: "tip force F (epsilon/sigma)", log_x: false, log_y: false, legend_upper: true, x_twin: None };
    line_chart(&out.join("fig7a_packing"), &chart, &series)?;
    let mut csv = vec![["z", "force", "bend", "model_paper", "model_fitted"].map(String::from).to_vec()];
    for r in &past {
        csv.push(vec![
            format!("{:.9e}", r.z),
            format!("{:.9e}", r.force),
            format!("{:.9e}", r.bend),
            format!("{:.9e}", model.force(r.z, PAPER_B, PAPER_ALPHA)),
            fitted.map_or("".into(), |(b, a)| format!("{:.9e}", model.force(r.z, b, a))),
        ]);
    }
    write_csv(&out.join("fig7a_packing.csv"), &csv)?;
    let fit = PackingFit { model, fitted, fitted_b, b_dcone_law, z_first, z_last, satellite, rows: past.len(), stretch_share: past.first().map_or(f64::NAN, |r| r.stretch / r.bend), collinearity: model.collinearity(&z) };
    let caption = format!(
        "`{}` (displacement control, {:.0} s) from the d-cone on (z = {:.2} .. {:.2} sigma = {:.2} .. {:.2} d, {} rows). Model (Eqs. e1-e7): U = B [alpha U_core + U_spiral], r_c = 7 d, t = sqrt(8 J / k) = {:.3} sigma, R = {}, R_h = {rh}; it diverges at z_c = R_h sqrt(r_c / t - 1) = {:.1} sigma = {:.1} d. {} {} {}",
        run.name,
        run.seconds(),
        z_first,
        z_last,
        z_first / d,
        z_last / d,
        past.len(),
        model.t,
        model.r,
        model.z_c(),
        model.z_c() / d,
        fitted.map_or("Too few rows to fit B and alpha.".into(), |(b, a)| format!(
            "Fitted to this run's bending energy: B = {b:.4e}, alpha = {a:.3} (both free), B = {} with the paper's alpha (the sheet's B = (sqrt 3 / 2) J = {:.4e}).",
            fitted_b.map_or("-".into(), |b| format!("{b:.4e}")),
            3f64.sqrt() / 2.0 * j
        )),
        b_dcone_law.map_or(String::new(), |b| format!(
            "The d-cone law through the rows with z <= {z_end:.2} sigma{} gives B = {b:.4e}.",
            if z_end > 0.25 * rh { " (this sheet's d-cone comes past z / R_h = 1/4, so the first 0.25 R_h past it)" } else { " (z / R_h < 1/4)" }
        )),
        satellite.map_or(format!("No satellite d-cone up to z = {:.2} d (the paper's is at 175 to 185 d).", z_last / d), |p| format!("Satellite d-cone at z = {:.2} sigma ({:.1} d), F = {:.1}.", p.0, p.0 / d, p.1))
    );
    Ok((
        Figure { name: "fig7a_packing".into(), title: "Fig. 7a: the moderate-packing regime against the paper's model".into(), caption, files: vec!["fig7a_packing.png".into(), "fig7a_packing.svg".into(), "fig7a_packing.csv".into()] },
        fit,
    ))
}
