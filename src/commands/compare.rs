//! `dcone compare DIR...`: quasi-static and MD curves in one F(z) chart, the
//! quasi-static curve as the reference, and per MD run its velocity, its
//! mean excess force over the quasi-static curve before the d-cone, and
//! where its force drops (its d-cone) against the quasi-static `dcone`
//! event; the excess extrapolated to V -> 0 by a least-squares line.
use super::cli::CompareArgs;
use crate::io::write_atomic;
use crate::plot::{line_chart, Chart, Series};
use anyhow::{bail, Context};
use serde::Serialize;
use std::path::Path;

/// A curve read by column name: any dcone curve.csv (run, md, imported).
pub struct Curve {
    pub name: String,
    pub md: bool,
    pub velocity: f64,
    /// (z, F): F is force_avg for MD, force otherwise.
    pub points: Vec<(f64, f64)>,
    /// The quasi-static d-cone (z, F) from events.json.
    pub dcone: Option<(f64, f64)>,
}

pub fn read_curve(dir: &Path) -> anyhow::Result<Curve> {
    let path = dir.join("curve.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| crate::Error::io(&path, e))?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |k: &str| header.iter().position(|h| *h == k);
    let md = col("force_avg").is_some();
    let (Some(iz), Some(iforce)) = (col("z"), col(if md { "force_avg" } else { "force" })) else {
        bail!("{}: the header {:?} has no z and force columns (a curve.csv of dcone run, md or import-lammps)", path.display(), header.join(","));
    };
    let mut points = Vec::new();
    for l in lines {
        let c: Vec<&str> = l.split(',').collect();
        if let (Some(z), Some(f)) = (c.get(iz).and_then(|v| v.parse::<f64>().ok()), c.get(iforce).and_then(|v| v.parse::<f64>().ok())) {
            if z.is_finite() && f.is_finite() {
                points.push((z, f));
            }
        }
    }
    let json = |name: &str| std::fs::read_to_string(dir.join(name)).ok().and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok());
    let velocity = json("md.json").and_then(|v| v["velocity"].as_f64()).unwrap_or(f64::NAN);
    let dcone = json("events.json").and_then(|v| {
        v.as_array()?.iter().find(|e| e["kind"] == "dcone").map(|e| (e["z"].as_f64().unwrap_or(f64::NAN), e["force"].as_f64().unwrap_or(f64::NAN)))
    });
    Ok(Curve { name: dir.display().to_string(), md, velocity, points, dcone })
}

/// The quasi-static branch before the d-cone: the rows in order up to the
/// first beyond `z_c` (the snap), sorted by z.
pub fn reference_branch(qs: &Curve) -> Vec<(f64, f64)> {
    let zc = qs.dcone.map_or(f64::INFINITY, |d| d.0);
    let mut b: Vec<(f64, f64)> = qs.points.iter().copied().take_while(|p| p.0 <= zc).collect();
    b.sort_by(|a, c| a.0.total_cmp(&c.0));
    b
}

/// Monotone cubic (Fritsch-Carlson PCHIP) interpolation in a z-sorted
/// branch (None outside it): F(z) is convex up to the d-cone, and a chord
/// between the reference's coarse rows would lie above it by up to 1 %.
pub fn interpolate(branch: &[(f64, f64)], z: f64) -> Option<f64> {
    let n = branch.len();
    if n == 0 || z < branch[0].0 || z > branch[n - 1].0 {
        return None;
    }
    if n == 1 {
        return Some(branch[0].1);
    }
    let k = branch.partition_point(|p| p.0 <= z).clamp(1, n - 1);
    let h = |i: usize| branch[i + 1].0 - branch[i].0;
    let secant = |i: usize| (branch[i + 1].1 - branch[i].1) / h(i).max(f64::MIN_POSITIVE);
    let slope = |i: usize| -> f64 {
        // the ends: the shape-preserving three-point formula (Moler, pchipend)
        let end = |h0: f64, h1: f64, d0: f64, d1: f64| {
            let d = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
            if d * d0 <= 0.0 {
                0.0
            } else if d0 * d1 < 0.0 && d.abs() > 3.0 * d0.abs() {
                3.0 * d0
            } else {
                d
            }
        };
        if n == 2 {
            return secant(0);
        }
        if i == 0 {
            return end(h(0), h(1), secant(0), secant(1));
        }
        if i == n - 1 {
            return end(h(n - 2), h(n - 3), secant(n - 2), secant(n - 3));
        }
        let (d0, d1) = (secant(i - 1), secant(i));
        if d0 * d1 <= 0.0 {
            return 0.0;
        }
        let (w1, w2) = (2.0 * h(i) + h(i - 1), h(i) + 2.0 * h(i - 1));
        (w1 + w2) / (w1 / d0 + w2 / d1)
    };
    let (a, b) = (branch[k - 1], branch[k]);
    let hk = (b.0 - a.0).max(f64::MIN_POSITIVE);
    let t = (z - a.0) / hk;
    let (h00, h10, h01, h11) = (2.0 * t * t * t - 3.0 * t * t + 1.0, t * t * t - 2.0 * t * t + t, -2.0 * t * t * t + 3.0 * t * t, t * t * t - t * t);
    Some(h00 * a.1 + h10 * hk * slope(k - 1) + h01 * b.1 + h11 * hk * slope(k))
}

#[cfg(test)]
mod tests {
    /// PCHIP of a convex cubic sampled coarsely: within 1e-3 of its range,
    /// where a chord is off by 9e-3 of it.
    #[test]
    fn monotone_cubic_follows_a_convex_curve() {
        let f = |z: f64| z * z * z + z;
        let branch: Vec<(f64, f64)> = (0..=8).map(|k| (0.25 * k as f64, f(0.25 * k as f64))).collect();
        let scale = f(2.0);
        let (mut worst, mut worst_chord) = (0.0f64, 0.0f64);
        for j in 1..80 {
            let z = 0.025 * j as f64;
            let v = super::interpolate(&branch, z).unwrap();
            worst = worst.max((v - f(z)).abs() / scale);
            let k = ((z / 0.25) as usize).min(7);
            let (a, b) = (branch[k], branch[k + 1]);
            let chord = a.1 + (b.1 - a.1) * (z - a.0) / (b.0 - a.0);
            worst_chord = worst_chord.max((chord - f(z)).abs() / scale);
        }
        assert!(worst < 1e-3, "PCHIP error {worst:e} of the range");
        assert!(worst_chord > 5e-3, "the chord's error {worst_chord:e}");
        assert_eq!(super::interpolate(&branch, 2.5), None);
    }
}

/// The MD d-cone: the peak of force_avg before it first falls below `drop`
/// times its running maximum, counting only peaks above half the run's
/// largest force (the start's thermal noise is no d-cone); None without
/// such a drop.
pub fn force_drop(points: &[(f64, f64)], drop: f64) -> Option<(f64, f64)> {
    let top = points.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let mut peak = (f64::NAN, f64::NEG_INFINITY);
    for &p in points {
        if p.1 > peak.1 {
            peak = p;
        } else if peak.1 >= 0.5 * top && peak.1 > 0.0 && p.1 < drop * peak.1 {
            return Some(peak);
        }
    }
    None
}

#[derive(Serialize)]
pub struct MdComparison {
    pub dir: String,
    pub velocity: f64,
    /// Mean of force_avg - F_qs(z) over the z both cover before the d-cone.
    pub excess_force: f64,
    /// The same, relative to the mean quasi-static force there.
    pub excess_relative: f64,
    pub rows_compared: usize,
    /// Where the MD force peaks before its drop (null: no drop).
    pub dcone_z: Option<f64>,
    pub dcone_force: Option<f64>,
}

#[derive(Serialize)]
pub struct Comparison {
    pub reference: String,
    pub reference_dcone_z: Option<f64>,
    pub reference_dcone_force: Option<f64>,
    pub md: Vec<MdComparison>,
    /// Excess force extrapolated to V -> 0 (null: fewer than two velocities).
    pub excess_at_zero_velocity: Option<f64>,
    /// d(excess)/dV of the same fit.
    pub excess_slope: Option<f64>,
}

pub fn compare(curves: &[Curve], drop: f64) -> anyhow::Result<Comparison> {
    let Some(qs) = curves.iter().find(|c| !c.md) else { bail!("no quasi-static run among the directories (a `dcone run` or an imported force-step log)") };
    let branch = reference_branch(qs);
    let mut md = Vec::new();
    for c in curves.iter().filter(|c| c.md) {
        let peak = force_drop(&c.points, drop);
        let z_end = peak.map_or(f64::INFINITY, |p| p.0).min(qs.dcone.map_or(f64::INFINITY, |d| d.0));
        let pairs: Vec<(f64, f64)> = c.points.iter().filter(|p| p.0 > 0.0 && p.0 <= z_end).filter_map(|p| interpolate(&branch, p.0).map(|q| (p.1, q))).collect();
        let n = pairs.len().max(1) as f64;
        let excess = pairs.iter().map(|(f, q)| f - q).sum::<f64>() / n;
        let mean_q = pairs.iter().map(|(_, q)| q).sum::<f64>() / n;
        md.push(MdComparison {
            dir: c.name.clone(),
            velocity: c.velocity,
            excess_force: if pairs.is_empty() { f64::NAN } else { excess },
            excess_relative: if pairs.is_empty() { f64::NAN } else { excess / mean_q },
            rows_compared: pairs.len(),
            dcone_z: peak.map(|p| p.0),
            dcone_force: peak.map(|p| p.1),
        });
    }
    // least squares excess = a + b V over the runs with a velocity
    let fit: Vec<(f64, f64)> = md.iter().filter(|m| m.velocity.is_finite() && m.excess_force.is_finite()).map(|m| (m.velocity, m.excess_force)).collect();
    let mut distinct: Vec<f64> = fit.iter().map(|p| p.0).collect();
    distinct.sort_by(f64::total_cmp);
    distinct.dedup();
    let (v, e): (Vec<f64>, Vec<f64>) = fit.iter().copied().unzip();
    let line = if distinct.len() >= 2 { crate::analysis::fit::line(&v, &e) } else { None };
    let (a, b) = (line.map(|l| l.intercept), line.map(|l| l.slope));
    Ok(Comparison {
        reference: qs.name.clone(),
        reference_dcone_z: qs.dcone.map(|d| d.0),
        reference_dcone_force: qs.dcone.map(|d| d.1),
        md,
        excess_at_zero_velocity: a,
        excess_slope: b,
    })
}

fn chart(out: &Path, stem: &str, curves: &[Curve], cmp: &Comparison, scale: f64, x_label: &str) -> anyhow::Result<()> {
    let mut series: Vec<Series> = curves
        .iter()
        .map(|c| {
            let name = if c.md { format!("MD V = {} ({})", c.velocity, c.name) } else { format!("quasi-static ({})", c.name) };
            Series::line(&name, c.points.iter().map(|p| (p.0 / scale, p.1)).collect())
        })
        .collect();
    if let (Some(z), Some(f)) = (cmp.reference_dcone_z, cmp.reference_dcone_force) {
        series.push(Series::markers("quasi-static d-cone", vec![(z / scale, f)]));
    }
    let peaks: Vec<(f64, f64)> = cmp.md.iter().filter_map(|m| Some((m.dcone_z? / scale, m.dcone_force?))).collect();
    if !peaks.is_empty() {
        series.push(Series::markers("MD force drop", peaks));
    }
    let ch = Chart { title: "force against tip displacement: quasi-static and MD", x_label, y_label: "F (epsilon/sigma)", log_x: false, log_y: false, legend_upper: true, x_twin: None };
    line_chart(&out.join(stem), &ch, &series)?;
    Ok(())
}

pub fn run(a: CompareArgs) -> anyhow::Result<()> {
    let curves: Vec<Curve> = a.dirs.iter().map(|d| read_curve(d)).collect::<anyhow::Result<_>>()?;
    let cmp = compare(&curves, a.drop)?;
    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    chart(&a.out, "compare_force_z", &curves, &cmp, 1.0, "z (sigma)")?;
    chart(&a.out, "compare_force_z_over_d", &curves, &cmp, a.spacing, "z / d")?;
    let mut csv = String::from("dir,velocity,excess_force,excess_relative,rows_compared,dcone_z,dcone_force,reference_dcone_z,reference_dcone_force\n");
    let opt = |v: Option<f64>| v.map_or("nan".to_string(), |x| format!("{x:.10e}"));
    for m in &cmp.md {
        csv.push_str(&format!(
            "{},{},{:.10e},{:.10e},{},{},{},{},{}\n",
            m.dir, m.velocity, m.excess_force, m.excess_relative, m.rows_compared, opt(m.dcone_z), opt(m.dcone_force), opt(cmp.reference_dcone_z), opt(cmp.reference_dcone_force)
        ));
    }
    write_atomic(&a.out.join("compare.csv"), &csv)?;
    write_atomic(&a.out.join("compare.json"), &serde_json::to_string_pretty(&cmp)?)?;
    println!("reference (quasi-static): {}; d-cone at z = {} F = {}", cmp.reference, opt(cmp.reference_dcone_z), opt(cmp.reference_dcone_force));
    println!("{:<40} {:>10} {:>14} {:>10} {:>12} {:>12}", "MD run", "V", "excess F", "rel.", "dcone z", "dcone F");
    for m in &cmp.md {
        println!("{:<40} {:>10} {:>14.6} {:>10.3e} {:>12} {:>12}", m.dir, m.velocity, m.excess_force, m.excess_relative, opt(m.dcone_z), opt(m.dcone_force));
    }
    match (cmp.excess_at_zero_velocity, cmp.excess_slope) {
        (Some(a0), Some(b)) => println!("excess force extrapolated to V -> 0: {a0:.6} (slope {b:.4} per unit V)"),
        _ => println!("excess force extrapolated to V -> 0: needs MD runs at two or more velocities"),
    }
    println!("wrote {0}/compare_force_z.png (.svg), {0}/compare_force_z_over_d.png, {0}/compare.csv, {0}/compare.json", a.out.display());
    Ok(())
}
