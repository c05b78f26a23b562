//! The paper's Fig. 7b: F R_h^2 / (k sigma^3) against z for four hole radii
//! before the d-cone, at a fixed R / R_h = 4, so that the only length ratio
//! that changes is R_h / d (and R_h / t); at a fixed R the overhang R / R_h
//! would change too, and it moves F_c by 25 % between R = 4 and 6 R_h
//! (`models`). The exponent of F ~ z^b is fitted over a stated range, and
//! the local exponent d ln F / d ln z is drawn in a panel of its own.
use super::jobs::QsRun;
use super::{write_csv, Figure};
use crate::analysis::fit::{local_exponents, power_law, thinned, PowerLaw};
use crate::commands::compare::interpolate;
use crate::plot::{panels, Chart, Series};
use crate::scene::spec::TWO_SIXTH;
use std::path::Path;

/// What the table needs from the collapse.
pub struct Collapse {
    /// Fit range (sigma).
    pub lo: f64,
    pub hi: f64,
    /// Per hole radius: R_h, its fit, its d-cone (z_c, F_c) if the run reached it.
    pub fits: Vec<(f64, PowerLaw, Option<(f64, f64)>)>,
    /// All radii's scaled points together.
    pub pooled: PowerLaw,
    /// Largest and mean relative spread (max - min) / mean of the scaled
    /// force across the radii, on 20 points of the fit range.
    pub spread_max: f64,
    pub spread_mean: f64,
    /// The local exponent's range over the fit range (all radii).
    pub local_lo: f64,
    pub local_hi: f64,
    /// Pooled fits over the lower and the upper half (in ln z) of the range.
    pub lower: Option<PowerLaw>,
    pub upper: Option<PowerLaw>,
    /// The pooled fit below the range, z = 0.02 .. lo (None: too few rows).
    pub below: Option<PowerLaw>,
    /// The spread between the two smallest and between the two largest radii.
    pub spread_small: f64,
    pub spread_large: f64,
    /// Per hole radius, the z (sigma) where the local exponent first reaches
    /// the paper's 1.33 from below (None: never, or it starts above).
    pub z_at_paper: Vec<(f64, Option<f64>)>,
}

/// The rows before the d-cone, as (z, F), z ascending: before the `dcone`
/// event, or, in a run without one, before the first row where bending
/// exceeds stretching (a fold). The stretched regime's own changes of
/// wrinkle pattern (bifurcations, jumps between stretched states) stay in.
pub fn before_dcone(run: &QsRun) -> Vec<(f64, f64)> {
    let rows = &run.state.rows;
    let end = match run.state.events.iter().find(|e| e.kind == "dcone") {
        Some(e) => e.step,
        None => rows.iter().position(|r| r.bend > r.stretch).unwrap_or(usize::MAX),
    };
    let mut p: Vec<(f64, f64)> = run.state.rows.iter().filter(|r| r.step < end && r.z > 0.0 && r.force > 0.0).map(|r| (r.z, r.force)).collect();
    p.sort_by(|a, b| a.0.total_cmp(&b.0));
    p.dedup_by(|a, b| a.0 == b.0);
    p
}

/// A number with `digits` decimals, or "-" (none, or not finite).
pub fn num(v: Option<f64>, digits: usize) -> String {
    v.filter(|x| x.is_finite()).map_or("-".into(), |x| format!("{x:.digits$}"))
}

pub fn make(out: &Path, runs: &[(f64, QsRun)]) -> anyhow::Result<(Figure, Collapse)> {
    let d = TWO_SIXTH;
    let k = runs[0].1.state.scene.stretch.as_ref().map_or(5.7e5, |s| s.k);
    let scaled: Vec<(f64, Vec<(f64, f64)>)> = runs.iter().map(|(rh, run)| (*rh, before_dcone(run).into_iter().map(|(z, f)| (z, f * rh * rh / k)).collect())).collect();
    // the fit range: past the ring's seating, below the first d-cone of any radius
    let lo = 0.2;
    let hi = 0.9 * scaled.iter().map(|(_, p)| p.last().map_or(f64::INFINITY, |q| q.0)).fold(f64::INFINITY, f64::min);
    if !(hi > 1.5 * lo) {
        anyhow::bail!("Fig. 7b: the runs end before z = {:.3} sigma (the fit range would be {lo} .. {hi:.3}); give them a larger run.max_z", 1.5 * lo / 0.9);
    }
    let fit = |p: &[(f64, f64)], a: f64, b: f64| {
        let (z, f): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
        power_law(&z, &f, a, b)
    };
    let mut fits = Vec::new();
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    let mut csv = vec![["R_h", "z", "z_over_d", "force", "force_scaled", "local_exponent"].map(String::from).to_vec()];
    let (mut local_lo, mut local_hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut z_at_paper = Vec::new();
    for ((rh, p), (_, run)) in scaled.iter().zip(runs) {
        let f = fit(p, lo, hi).ok_or_else(|| anyhow::anyhow!("Fig. 7b: R_h = {rh} has fewer than 2 rows in {lo} .. {hi:.3} sigma"))?;
        let dc = run.state.dcone.as_ref().map(|c| (c.z, c.force));
        fits.push((*rh, f, dc));
        // the local exponent between rows at least 2 % apart in z
        let (z, y): (Vec<f64>, Vec<f64>) = thinned(p, 0.02).into_iter().unzip();
        let local = local_exponents(&z, &y);
        // where the local exponent crosses 1.33 (interpolated in ln z)
        let cross = local.windows(2).find(|w| w[0].1 < 1.33 && w[1].1 >= 1.33).map(|w| {
            let t = (1.33 - w[0].1) / (w[1].1 - w[0].1);
            (w[0].0.ln() + t * (w[1].0 / w[0].0).ln()).exp()
        });
        z_at_paper.push((*rh, cross));
        for &(_, s) in local.iter().filter(|q| q.0 >= lo && q.0 <= hi) {
            local_lo = local_lo.min(s);
            local_hi = local_hi.max(s);
        }
        for &(zz, yy) in p {
            let le = local.iter().find(|q| q.0 >= zz).map_or(f64::NAN, |q| q.1);
            csv.push(vec![format!("{rh}"), format!("{zz:.9e}"), format!("{:.9e}", zz / d), format!("{:.9e}", yy * k / (rh * rh)), format!("{yy:.9e}"), format!("{le:.6e}")]);
        }
        top.push(Series::line(&format!("R_h = {rh}, R = {}: b = {:.3} +- {:.3}", 4.0 * rh, f.exponent, f.exponent_err), p.clone()));
        bottom.push(Series::line(&format!("R_h = {rh}"), local));
    }
    let all: Vec<(f64, f64)> = scaled.iter().flat_map(|(_, p)| p.iter().copied()).collect();
    let pooled = fit(&all, lo, hi).expect("each radius has points in range");
    let mid = (lo * hi).sqrt();
    let lower = fit(&all, lo, mid);
    let upper = fit(&all, mid, hi);
    let below = fit(&all, 0.02, lo).filter(|f| f.n >= 4);
    // the collapse's spread on 20 log-spaced z, over a subset of the radii
    let spreads = |which: &[usize]| -> Vec<f64> {
        (0..20)
            .filter_map(|i| {
                let z = lo * (hi / lo).powf(i as f64 / 19.0);
                let v: Vec<f64> = which.iter().filter_map(|&j| interpolate(&scaled[j].1, z)).collect();
                (v.len() == which.len()).then(|| {
                    let mean = v.iter().sum::<f64>() / v.len() as f64;
                    (v.iter().copied().fold(f64::NEG_INFINITY, f64::max) - v.iter().copied().fold(f64::INFINITY, f64::min)) / mean
                })
            })
            .collect()
    };
    let every: Vec<usize> = (0..scaled.len()).collect();
    let s_all = spreads(&every);
    let spread_max = s_all.iter().copied().fold(0.0, f64::max);
    let spread_mean = s_all.iter().sum::<f64>() / s_all.len().max(1) as f64;
    let mean_of = |v: Vec<f64>| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let nr = scaled.len();
    let (spread_small, spread_large) = if nr >= 4 { (mean_of(spreads(&[0, 1])), mean_of(spreads(&[nr - 2, nr - 1]))) } else { (f64::NAN, f64::NAN) };
    // the fitted line and the paper's 1.33, through the pooled fit's middle
    let line = |b: f64, name: &str| Series { baseline: true, ..Series::line(name, [lo, hi].iter().map(|&z| (z, pooled.prefactor * mid.powf(pooled.exponent) * (z / mid).powf(b))).collect()) };
    top.push(line(pooled.exponent, &format!("fit, all radii: b = {:.3} +- {:.3} on {lo} .. {hi:.2} sigma", pooled.exponent, pooled.exponent_err)));
    top.push(line(1.33, "the paper's b = 1.33"));
    let zmax = all.iter().map(|p| p.0).fold(0.0, f64::max);
    bottom.push(Series { baseline: true, ..Series::line("1.33 (paper)", vec![(lo.min(0.05), 1.33), (zmax, 1.33)]) });
    bottom.push(Series { baseline: true, ..Series::line("fit range", vec![(lo, local_lo), (lo, local_hi), (f64::NAN, f64::NAN), (hi, local_lo), (hi, local_hi)]) });
    let c1 = Chart { title: "Fig. 7b: F R_h^2 / (k sigma^3) against z, R = 4 R_h", x_label: "tip displacement z (sigma)", y_label: "F R_h^2 / (k sigma^3)", log_x: true, log_y: true, legend_upper: true, x_twin: None };
    let c2 = Chart { title: "local exponent d ln F / d ln z", x_label: "tip displacement z (sigma)", y_label: "d ln F / d ln z", log_x: true, log_y: false, legend_upper: true, x_twin: None };
    panels(&out.join("fig7b_collapse"), &[(&c1, &top), (&c2, &bottom)])?;
    write_csv(&out.join("fig7b_collapse.csv"), &csv)?;
    let mut fcsv = vec![["R_h", "R", "exponent", "exponent_err", "prefactor", "z_lo", "z_hi", "points", "dcone_z", "dcone_force"].map(String::from).to_vec()];
    for (rh, f, dc) in &fits {
        fcsv.push(vec![
            format!("{rh}"),
            format!("{}", 4.0 * rh),
            format!("{:.6}", f.exponent),
            format!("{:.6}", f.exponent_err),
            format!("{:.6e}", f.prefactor),
            format!("{lo}"),
            format!("{hi:.6}"),
            f.n.to_string(),
            dc.map_or("".into(), |c| format!("{:.6}", c.0)),
            dc.map_or("".into(), |c| format!("{:.3}", c.1)),
        ]);
    }
    let mut pooled_fits = vec![("all", pooled)];
    for (name, f) in [("all_lower_half", lower), ("all_upper_half", upper), ("all_below_range", below)] {
        if let Some(f) = f {
            pooled_fits.push((name, f));
        }
    }
    for (name, f) in &pooled_fits {
        fcsv.push(vec![name.to_string(), "".into(), format!("{:.6}", f.exponent), format!("{:.6}", f.exponent_err), format!("{:.6e}", f.prefactor), format!("{:.6}", f.lo), format!("{:.6}", f.hi), f.n.to_string(), "".into(), "".into()]);
    }
    write_csv(&out.join("fig7b_fits.csv"), &fcsv)?;
    let seconds: f64 = runs.iter().map(|(_, r)| r.seconds()).sum();
    let per = fits.iter().map(|(rh, f, dc)| {
        format!("R_h = {rh}: b = {:.3} +- {:.3}{}", f.exponent, f.exponent_err, dc.map_or(", no d-cone before the run's end".into(), |c| format!(", d-cone at z_c = {:.3} sigma = {:.2} d", c.0, c.0 / d)))
    });
    let caption = format!(
        "Displacement control, R = 4 R_h, R_h = {} (the ring at 0.05 d, {:.0} s in all). A fixed R / R_h keeps the overhang's share of the stiffness the same, so the collapse tests the scaling in R_h alone. Fit of F = a z^b over z = {lo} .. {hi:.2} sigma (from past the ring's seating to 0.9 of the shortest run before its d-cone): all radii b = {:.3} +- {:.3}; lower half {}, upper half {}; {}. The local exponent (between rows 2 % apart in z) runs from {} to {} over the range{}. Spread of the collapse (max - min) / mean: {:.1} % at most, {:.1} % on average; {} % between the two smallest radii, {} % between the two largest.",
        runs.iter().map(|(rh, _)| format!("{rh}")).collect::<Vec<_>>().join(", "),
        seconds,
        pooled.exponent,
        pooled.exponent_err,
        num(lower.map(|f| f.exponent), 3),
        num(upper.map(|f| f.exponent), 3),
        per.collect::<Vec<_>>().join("; "),
        num(Some(local_lo), 2),
        num(Some(local_hi), 2),
        below.map_or(String::new(), |b| format!("; below it, over z = 0.02 .. {lo} sigma, b = {:.3} +- {:.3}", b.exponent, b.exponent_err)),
        100.0 * spread_max,
        100.0 * spread_mean,
        num(Some(100.0 * spread_small), 1),
        num(Some(100.0 * spread_large), 1)
    );
    let fig = Figure {
        name: "fig7b_collapse".into(),
        title: "Fig. 7b: the collapse of four hole radii, and the local exponent".into(),
        caption,
        files: vec!["fig7b_collapse.png".into(), "fig7b_collapse.svg".into(), "fig7b_collapse.csv".into(), "fig7b_fits.csv".into()],
    };
    Ok((fig, Collapse { lo, hi, fits, pooled, spread_max, spread_mean, local_lo, local_hi, lower, upper, below, spread_small, spread_large, z_at_paper }))
}
