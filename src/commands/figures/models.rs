//! The speed-accuracy chart of model choices: for the d-cone's F_c and the
//! symmetry breaking's F of one scene, each reduced model's error against
//! the most complete model set against its wall time. The most complete
//! model: R = 6 R_h, the discrete ring at the paper's spacing 0.05 d,
//! ftol = 1e-6, the quickstart's force steps; each choice changes one thing.
use super::jobs::{Jobs, QsRun};
use super::scenes::{resize, ring_count};
use super::{write_csv, Figure};
use crate::plot::{panels, Chart, Series};
use crate::scene::spec::TWO_SIXTH;
use crate::scene::{HoleModel, Scene};
use std::path::Path;

/// One model choice and what it gave.
pub struct Choice {
    pub name: String,
    pub what: String,
    pub seconds: f64,
    pub vertices: usize,
    pub dcone: Option<f64>,
    /// z of the d-cone (sigma).
    pub dcone_z: Option<f64>,
    pub symmetry_breaking: Option<f64>,
    /// The sheet radius over the hole radius.
    pub ratio: f64,
    /// Why the run ended.
    pub finished: String,
}

impl Choice {
    fn of(run: &QsRun, what: &str) -> Choice {
        Choice {
            name: run.name.clone(),
            what: what.into(),
            seconds: run.seconds(),
            vertices: run.state.x.len() / 3,
            dcone: run.state.dcone.as_ref().map(|c| c.force),
            dcone_z: run.state.dcone.as_ref().map(|c| c.z),
            ratio: run.state.scene.sheet.radius / run.state.scene.hole.as_ref().map_or(f64::NAN, |h| h.radius),
            symmetry_breaking: run.state.symmetry_breaking.as_ref().map(|c| c.force),
            finished: run.state.finished.clone().unwrap_or_default(),
        }
    }
}

pub struct Models {
    pub rh: f64,
    pub choices: Vec<Choice>,
    /// The cheapest choice with both errors at most 1e-3 (None: none).
    pub recommended: Option<usize>,
}

fn rel(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some((a? - b?).abs() / b?.abs())
}

/// The reference scene: the quickstart's physics at hole radius `rh`, R = 6 R_h,
/// its force steps scaled by (5 / R_h)^2, F_c located to 1e-5.
fn reference(base: &Scene, rh: f64) -> Scene {
    let d = TWO_SIXTH;
    let mut s = resize(base.clone(), 6.0 * rh, rh, 0.05 * d);
    let k = (5.0 / rh).powi(2);
    s.run.start *= k;
    s.run.step *= k;
    s.run.max_step = s.run.max_step.map(|v| v * k);
    // every choice stops right after its d-cone; the bound only ends a run without one
    s.run.max_force = Some(3.0 * 112_000.0 * k.max(1.0));
    s.run.stop_after_dcone = true;
    s.run.fc_tolerance = 1e-5;
    s
}

pub fn make(out: &Path, jobs: &Jobs, base: &Scene, rh: f64) -> anyhow::Result<(Figure, Models)> {
    let d = TWO_SIXTH;
    let refs = reference(base, rh);
    let first = jobs.quasi("models_reference", &refs)?;
    let mut list: Vec<(String, String, Scene)> = Vec::new();
    let variant = |f: &dyn Fn(&mut Scene)| {
        let mut s = refs.clone();
        f(&mut s);
        s
    };
    for ratio in [4.0, 3.0, 2.0] {
        list.push((format!("models_r{ratio}"), format!("R = {ratio} R_h"), variant(&|s| s.sheet.radius = ratio * rh)));
    }
    for (name, what, spacing) in [("models_ring_0.1d", "ring spacing 0.1 d", 0.1 * d), ("models_ring_0.2d", "ring spacing 0.2 d", 0.2 * d)] {
        list.push((name.into(), format!("{what} ({} vertices)", ring_count(rh, spacing)), variant(&|s| s.hole.as_mut().unwrap().count = Some(ring_count(rh, spacing)))));
    }
    list.push(("models_smooth".into(), "smooth ring (the same line density)".into(), variant(&|s| s.hole.as_mut().unwrap().model = HoleModel::Smooth)));
    list.push(("models_ftol_1e-3".into(), "ftol = 1e-3 (reference 1e-6)".into(), variant(&|s| s.minimize.ftol = 1e-3)));
    list.push(("models_steps_x4".into(), "force steps x 4".into(), variant(&|s| {
        s.run.step *= 4.0;
        s.run.max_step = s.run.max_step.map(|v| v * 4.0);
    })));
    list.push(("models_fc_1e-3".into(), "F_c bracket 1e-3 (reference 1e-5)".into(), variant(&|s| s.run.fc_tolerance = 1e-3)));
    let mut choices = vec![Choice::of(&first, "reference: R = 6 R_h, discrete ring at 0.05 d, ftol 1e-6, quickstart steps, F_c to 1e-5")];
    for (name, what, scene) in &list {
        let run = jobs.quasi(name, scene)?;
        choices.push(Choice::of(&run, what));
    }
    let (fc_ref, sb_ref) = (choices[0].dcone, choices[0].symmetry_breaking);
    let mut csv = vec![["name", "choice", "vertices", "seconds", "dcone_force", "dcone_error", "symmetry_breaking_force", "symmetry_breaking_error", "finished"].map(String::from).to_vec()];
    for c in &choices {
        let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.6e}"));
        csv.push(vec![c.name.clone(), c.what.clone(), c.vertices.to_string(), format!("{:.3}", c.seconds), f(c.dcone), f(rel(c.dcone, fc_ref)), f(c.symmetry_breaking), f(rel(c.symmetry_breaking, sb_ref)), c.finished.replace(',', ";")]);
    }
    write_csv(&out.join("models.csv"), &csv)?;
    // one series per choice (markers), errors floored at 1e-9 to show on a log axis
    let chart_of = |value: fn(&Choice) -> Option<f64>, reference: Option<f64>| -> Vec<Series> {
        let mut s: Vec<Series> = choices[1..]
            .iter()
            .filter_map(|c| rel(value(c), reference).map(|e| Series::markers(&format!("{} ({:.1} s)", c.what, c.seconds), vec![(c.seconds, e.max(1e-9))])))
            .collect();
        let (t0, t1) = choices.iter().map(|c| c.seconds).fold((f64::INFINITY, 0.0f64), |a, t| (a.0.min(t), a.1.max(t)));
        s.push(Series { baseline: true, ..Series::line(&format!("1e-3; the reference took {:.1} s", choices[0].seconds), vec![(t0, 1e-3), (t1, 1e-3)]) });
        s
    };
    let top = chart_of(|c| c.dcone, fc_ref);
    let bottom = chart_of(|c| c.symmetry_breaking, sb_ref);
    let c1 = Chart { title: "d-cone F_c: relative error against the reference model", x_label: "wall time (s, one core)", y_label: "|F_c - F_c,ref| / F_c,ref", log_x: true, log_y: true, legend_upper: false, x_twin: None };
    let c2 = Chart { title: "symmetry breaking F: relative error against the reference model", x_label: "wall time (s, one core)", y_label: "|F - F_ref| / F_ref", log_x: true, log_y: true, legend_upper: false, x_twin: None };
    panels(&out.join("models"), &[(&c1, &top), (&c2, &bottom)])?;
    // the cheapest choice that keeps both within 1e-3
    let ok = |c: &Choice| rel(c.dcone, fc_ref).is_some_and(|e| e <= 1e-3) && rel(c.symmetry_breaking, sb_ref).is_some_and(|e| e <= 1e-3);
    let recommended = (1..choices.len()).filter(|&i| ok(&choices[i]) && choices[i].seconds < choices[0].seconds).min_by(|&a, &b| choices[a].seconds.total_cmp(&choices[b].seconds));
    let lines: Vec<String> = choices
        .iter()
        .map(|c| {
            let e = |v: Option<f64>| v.map_or("none".to_string(), |x| format!("{x:.2e}"));
            format!("{}: {:.1} s, F_c {} (error {}), symmetry breaking {} (error {})", c.what, c.seconds, c.dcone.map_or("not found".into(), |v| format!("{v:.1}")), e(rel(c.dcone, fc_ref)), c.symmetry_breaking.map_or("not found".into(), |v| format!("{v:.2}")), e(rel(c.symmetry_breaking, sb_ref)))
        })
        .collect();
    let caption = format!(
        "Force control, the quickstart's physics at R_h = {rh}; each point one model choice against the reference (R = {}, {} vertices, ring of {} at 0.05 d). {}. Within 1e-3 on both and cheapest: {}.",
        6.0 * rh,
        choices[0].vertices,
        ring_count(rh, 0.05 * d),
        lines.join("; "),
        recommended.map_or("none of the reduced models".to_string(), |i| format!("{} ({:.1} s against {:.1} s)", choices[i].what, choices[i].seconds, choices[0].seconds))
    );
    Ok((
        Figure { name: "models".into(), title: "Speed against accuracy of the model choices".into(), caption, files: vec!["models.png".into(), "models.svg".into(), "models.csv".into()] },
        Models { rh, choices, recommended },
    ))
}
