//! The 135-degree cone (the paper's Figs. 2 and 4) pulled by its apex: F
//! against z with the exponent of F ~ z^b fitted before its first drop
//! (the paper: 1.50 +- 0.02 before its satellite d-cone).
use super::collapse::before_dcone;
use super::jobs::QsRun;
use super::{write_csv, Figure};
use crate::analysis::fit::{local_exponents, power_law, thinned, PowerLaw};
use crate::plot::{panels, Chart, Series};
use crate::scene::spec::TWO_SIXTH;
use std::path::Path;

/// The cone's apex height at which it rests on the ring: the ring's circle
/// (radius `rh`, plane z = 0) at distance `reach` from the cone's surface.
/// The cone opens upwards with half-angle cosine `c = 1 - deficit / 360`
/// (a vertex at sector radius r sits at axis distance c r, height s r).
pub fn resting_apex(rh: f64, deficit_deg: f64, reach: f64) -> f64 {
    let c = 1.0 - deficit_deg / 360.0;
    let s = (1.0 - c * c).sqrt();
    (reach - rh * s) / c
}

pub fn make(out: &Path, run: &QsRun) -> anyhow::Result<(Figure, Option<PowerLaw>)> {
    let d = TWO_SIXTH;
    let p = before_dcone(run);
    let (z, f): (Vec<f64>, Vec<f64>) = p.iter().copied().unzip();
    let lo = 0.2;
    let hi = z.last().copied().unwrap_or(0.0);
    let fit = power_law(&z, &f, lo, hi);
    let all: Vec<(f64, f64)> = run.state.rows.iter().filter(|r| r.z > 0.0 && r.force > 0.0).map(|r| (r.z, r.force)).collect();
    let mut top = vec![Series::line("dcone, displacement control", all.clone())];
    if let Some(ft) = &fit {
        let mid = (lo * hi).sqrt();
        let at = |z: f64, b: f64| ft.prefactor * mid.powf(ft.exponent) * (z / mid).powf(b);
        top.push(Series { baseline: true, ..Series::line(&format!("fit b = {:.3} +- {:.3} on {lo} .. {hi:.2} sigma", ft.exponent, ft.exponent_err), vec![(lo, at(lo, ft.exponent)), (hi, at(hi, ft.exponent))]) });
        top.push(Series { baseline: true, ..Series::line("the paper's b = 1.50", vec![(lo, at(lo, 1.5)), (hi, at(hi, 1.5))]) });
    }
    for e in &run.state.events {
        if e.z > 0.0 && e.force > 0.0 {
            top.push(Series::markers(&e.kind, vec![(e.z, e.force)]));
        }
    }
    let (zt, ft): (Vec<f64>, Vec<f64>) = thinned(&p, 0.02).into_iter().unzip();
    let bottom = vec![Series::line("d ln F / d ln z before the first drop (rows 2 % apart)", local_exponents(&zt, &ft)), Series { baseline: true, ..Series::line("1.50 (paper)", vec![(z.first().copied().unwrap_or(lo), 1.5), (hi.max(lo), 1.5)]) }];
    let s = &run.state.scene;
    let title = format!("the {}-degree cone: R = {}, R_h = {}", s.sheet.deficit_deg.unwrap_or(0.0), s.sheet.radius, s.hole.as_ref().map_or(0.0, |h| h.radius));
    let c1 = Chart { title: &title, x_label: "apex displacement z (sigma)", y_label: "F (epsilon/sigma)", log_x: true, log_y: true, legend_upper: true, x_twin: None };
    let c2 = Chart { title: "local exponent", x_label: "apex displacement z (sigma)", y_label: "d ln F / d ln z", log_x: true, log_y: false, legend_upper: true, x_twin: None };
    panels(&out.join("cone_force_z"), &[(&c1, &top), (&c2, &bottom)])?;
    let mut csv = vec![["z", "z_over_d", "force", "stretch", "bend", "branch"].map(String::from).to_vec()];
    for r in &run.state.rows {
        csv.push(vec![format!("{:.9e}", r.z), format!("{:.9e}", r.z / d), format!("{:.9e}", r.force), format!("{:.9e}", r.stretch), format!("{:.9e}", r.bend), r.branch.clone()]);
    }
    write_csv(&out.join("cone_force_z.csv"), &csv)?;
    let caption = format!(
        "`{}`: a disk with a {}-degree sector removed and its edges joined, R = {}, resting on a ring of R_h = {} with its apex below the ring's plane (z = 0 is the resting state), pulled by the apex under displacement control ({:.0} s). {}. The first drop (the run's `dcone` event, where the stretched branch ends){}.",
        run.name,
        s.sheet.deficit_deg.unwrap_or(0.0),
        s.sheet.radius,
        s.hole.as_ref().map_or(0.0, |h| h.radius),
        run.seconds(),
        fit.as_ref().map_or("Too few rows to fit".into(), |f| format!("Fit of F = a z^b over z = {lo} .. {hi:.2} sigma ({} rows): b = {:.3} +- {:.3}", f.n, f.exponent, f.exponent_err)),
        run.state.dcone.as_ref().map_or(" was not reached".into(), |c| format!(" is at z = {:.3} sigma ({:.2} d), F = {:.1}", c.z, c.z / d, c.force))
    );
    Ok((Figure { name: "cone_force_z".into(), title: "The 135-degree cone".into(), caption, files: vec!["cone_force_z.png".into(), "cone_force_z.svg".into(), "cone_force_z.csv".into()] }, fit))
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_resting_cone_touches_the_ring() {
        // the ring's circle lies at distance `reach` from the cone's generator
        let (rh, deficit, reach) = (5.0, 135.0, 1.122462048309373);
        let z0 = super::resting_apex(rh, deficit, reach);
        let c = 1.0 - deficit / 360.0;
        let s = (1.0f64 - c * c).sqrt();
        // distance from (rh, 0) to the line through (0, z0) along (c, s)
        let dist = (rh * s - (0.0 - z0) * c).abs();
        assert!((dist - reach).abs() < 1e-12, "{dist}");
        assert!(z0 < 0.0);
    }
}
