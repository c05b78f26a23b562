//! The table: each number the paper reports, dcone's value, its
//! uncertainty, the scene and its size, and where they differ the reason
//! found, each backed by runs that change only that.
use super::collapse::{num, Collapse};
use super::energies::Crossing;
use super::jobs::{MdRun, QsRun};
use super::models::Models;
use super::packing::{PackingFit, PAPER_ALPHA, PAPER_B};
use crate::analysis::fit::PowerLaw;
use crate::analysis::packing::Packing;
use crate::scene::spec::TWO_SIXTH;
use serde::Serialize;

#[derive(Serialize)]
pub struct Row {
    pub quantity: String,
    pub paper: String,
    pub dcone: String,
    pub uncertainty: String,
    pub scene: String,
    pub explanation: String,
}

fn row(q: &str, paper: &str, dcone: String, unc: String, scene: String, why: String) -> Row {
    Row { quantity: q.into(), paper: paper.into(), dcone, uncertainty: unc, scene, explanation: why }
}

/// The sheet of a run, for the scene column.
fn sheet(run: &QsRun) -> String {
    let s = &run.state.scene;
    format!("`{}`: R = {}, R_h = {}, {} vertices", run.name, s.sheet.radius, s.hole.as_ref().map_or(0.0, |h| h.radius), run.state.x.len() / 3)
}

pub struct Inputs<'a> {
    pub force: &'a QsRun,
    pub disp: &'a QsRun,
    pub md: &'a [MdRun],
    pub collapse: &'a Collapse,
    pub crossing: &'a Crossing,
    pub packing: &'a PackingFit,
    pub cone: &'a QsRun,
    pub cone_fit: Option<PowerLaw>,
    pub models: &'a Models,
}

pub fn rows(i: &Inputs) -> Vec<Row> {
    let d = TWO_SIXTH;
    let c = i.collapse;
    let radii = c.fits.iter().map(|f| format!("{}", f.0)).collect::<Vec<_>>().join(", ");
    let mut out = Vec::new();
    out.push(row(
        "exponent b of F ~ z^b before the d-cone",
        "1.33 +- 0.02",
        format!("{:.3} (all radii, z = {} .. {:.2} sigma)", c.pooled.exponent, c.lo, c.hi),
        format!("+- {:.3} (fit); lower half {}, upper half {}", c.pooled.exponent_err, num(c.lower.map(|f| f.exponent), 3), num(c.upper.map(|f| f.exponent), 3)),
        format!("displacement control, R = 4 R_h, R_h = {radii}"),
        format!(
            "Fit range: {}. The local exponent d ln F / d ln z runs from {} to {} across the range (Fig. 7b, lower panel){}; the same runs fitted over the lower and upper halves of the range give {} and {}{}. The local exponent is 1.33 at z = {} (Fig. 7b, lower panel). The paper does not state its range.",
            // the halves differ by more than three of their combined errors: not one power law
            match (c.lower, c.upper) {
                (Some(l), Some(u)) if (l.exponent - u.exponent).abs() > 3.0 * l.exponent_err.hypot(u.exponent_err) => "no single power law holds (the two halves' exponents differ by more than three errors)",
                (Some(_), Some(_)) => "the two halves of the range agree within three errors",
                _ => "too few rows to compare the halves of the range",
            },
            num(Some(c.local_lo), 2),
            num(Some(c.local_hi), 2),
            if c.local_lo >= 1.0 && c.local_hi <= 3.0 { ", between the plate (F ~ z, checked in tests/plate.rs) and the stretched membrane (F ~ z^3)" } else { "" },
            num(c.lower.map(|f| f.exponent), 3),
            num(c.upper.map(|f| f.exponent), 3),
            c.below.map_or(String::new(), |b| format!(", and below it (z = 0.02 .. {} sigma, where the ring's seating and the plate's linear response mix) {:.3} +- {:.3}", c.lo, b.exponent, b.exponent_err)),
            c.z_at_paper.iter().map(|(rh, z)| format!("{} (R_h = {rh})", z.map_or("-".into(), |z| format!("{z:.3} sigma = {:.3} d", z / d)))).collect::<Vec<_>>().join(", ")
        ),
    ));
    out.push(row(
        "collapse F = f(z) k sigma^3 / R_h^2",
        "the curves of four R_h collapse",
        format!("spread (max - min) / mean {:.1} % at most, {:.1} % on average", 100.0 * c.spread_max, 100.0 * c.spread_mean),
        format!("on 20 points of z = {} .. {:.2} sigma", c.lo, c.hi),
        format!("R = 4 R_h, R_h = {radii}"),
        if c.spread_small.is_finite() && c.spread_large.is_finite() {
            format!(
                "The spread is {:.1} % between the two smallest radii and {:.1} % between the two largest: {}. R_h / d and R_h / t change with R_h while d and t do not scale (tests/plate.rs measures the lattice's correction to the plate as O(d / R_h): 19 % at R_h = 4, 10 % at R_h = 8).",
                100.0 * c.spread_small,
                100.0 * c.spread_large,
                if c.spread_large < c.spread_small { "the collapse improves as the sheet grows, as a lattice correction would" } else { "it does not shrink with the sheet, so it is not only the lattice" }
            )
        } else {
            "Fewer than four radii: no comparison of the small and the large ones.".into()
        },
    ));
    // the d-cone's position
    let zc = |r: &QsRun| r.state.dcone.as_ref().map(|x| x.z);
    let trend = c.fits.iter().map(|(rh, _, dc)| format!("R_h = {rh}: {}", dc.map_or("not reached".into(), |x| format!("{:.2} d", x.0 / d)))).collect::<Vec<_>>().join(", ");
    // the overhang: the model-choice runs that change only R
    let r6 = &i.models.choices[0];
    let overhang = i
        .models
        .choices
        .iter()
        .filter(|m| m.name == r6.name || (m.name.starts_with("models_r") && !m.name.starts_with("models_ring")))
        .map(|m| format!("R = {} R_h: {}", m.ratio, m.dcone_z.map_or("none".into(), |z| format!("{:.2} d", z / d))))
        .collect::<Vec<_>>()
        .join(", ");
    out.push(row(
        "z of the first d-cone",
        "~ 5 d",
        format!("{} (force control), {} (displacement control)", zc(i.force).map_or("not reached".into(), |z| format!("{:.2} d", z / d)), zc(i.disp).map_or("not reached".into(), |z| format!("{:.2} d", z / d))),
        format!("the bracket: {}", i.disp.state.dcone.as_ref().map_or("-".into(), |x| format!("z in {:.4} .. {:.4} sigma", x.z_lo, x.z_hi))),
        sheet(i.disp),
        format!(
            "Sheet size. At R = 4 R_h, z_c is {trend} (Fig. 7b's runs change only R_h); at R_h = {}, {overhang} (the models runs change only R). The paper's sheet (R_h = 25, R / R_h = 11.6) is larger on both counts; dcone's R = 100, R_h = 25 run (README, Where the time goes; measured at commit d028f23) has it at 2.77 d. MD at finite temperature and speed leaves the stretched branch inside the hysteresis window, earlier or later.",
            i.models.rh
        ),
    ));
    // the force's discontinuity at the d-cone
    // the snap: from the last stable state (snap_force; the event's own force
    // is the branch's largest) to the state it lands in
    let drop = i.disp.state.events.iter().find(|e| e.kind == "dcone").and_then(|e| {
        let g = |k: &str| e.details.get(k).and_then(|v| v.as_f64());
        Some((g("snap_force").unwrap_or(e.force), g("force_after")?, g("snap_z").unwrap_or(e.z)))
    });
    out.push(row(
        "force at the d-cone",
        "a small drop / discontinuity",
        drop.map_or("no d-cone".into(), |(b, a, z)| format!("F drops from {b:.1} to {a:.1} ({:.0} %) at z = {:.2} d under displacement control", 100.0 * (1.0 - a / b), z / d)),
        "the bracket of z_c (above)".into(),
        sheet(i.disp),
        "A first-order transition: the stretched branch ends and the sheet snaps onto the coexisting d-cone branch, and the drop is the gap between the two branches where it snaps. The MD row below says where this sheet's MD pull drops. The paper's drop is not explained by a run here.".into(),
    ));
    let b_sheet = 3f64.sqrt() / 2.0 * i.disp.state.scene.bend.as_ref().map_or(2850.0, |b| b.j);
    out.push(row(
        "just after the d-cone: F = z B log(R / r_c) / R_h^2 (z / R_h < 1/4)",
        "fits with B a free parameter, r_c = 5 mm (experiment)",
        i.packing.b_dcone_law.map_or("too few rows".into(), |b| format!("B = {b:.4e} with r_c = 7 d")),
        format!("the sheet's B = (sqrt 3 / 2) J = {b_sheet:.4e}"),
        sheet(i.disp),
        i.packing.b_dcone_law.map_or(String::new(), |b| {
            let r = b / b_sheet;
            let how = if r > 2.0 { "more" } else if r < 0.5 { "less" } else { "about the" };
            format!("The law's B is {r:.3e} times the sheet's: on this sheet the fold branch carries {how} force than the d-cone law gives with the sheet's B (the law has no offset; right after the snap the stretching energy is {:.2} of the bending). Not explained by a run that changes one thing yet.", i.packing.stretch_share)
        }),
    ));
    let [be, st, sa] = i.crossing.end;
    out.push(row(
        "moderate packing: energies",
        "bending exceeds stretching and self-avoidance by an order of magnitude (5 d < z < 175 d)",
        format!(
            "at z = {:.2} d: bend / stretch = {:.2}, bend / self-avoidance = {}; bending first exceeds stretching at {}",
            i.crossing.z_end / d,
            be / st,
            if sa > 0.0 { format!("{:.1e}", be / sa) } else { "(no self-contact)".into() },
            i.crossing.z.map_or("(never)".into(), |z| format!("{:.2} d", z / d))
        ),
        "-".into(),
        sheet(i.disp),
        if be / st >= 10.0 && (sa == 0.0 || be / sa >= 10.0) {
            format!("Agrees at z = {:.1} d.", i.crossing.z_end / d)
        } else {
            format!("Not yet an order of magnitude at z = {:.1} d, the run's end; the paper's window runs to 175 d (a longer run).", i.crossing.z_end / d)
        },
    ));
    let paper_model = Packing { r: 290.7, r_h: 25.0, r_c: 7.0 * d, t: 0.2 };
    out.push(row(
        "analytic model: divergence z_c = R_h sqrt(r_c / t - 1)",
        "~ 165 d (R_h = 25, r_c = 7 d)",
        format!("{:.1} d with the paper's own R_h = 25 sigma, r_c = 7 d, t = 0.2 sigma; {:.1} d for this scene", paper_model.z_c() / d, i.packing.model.z_c() / d),
        "exact (arithmetic)".into(),
        "the formula".into(),
        "The paper's 165 d does not follow from its own formula and parameters with t = sqrt(8 J / k) = 0.2 sigma; it needs t = 0.14 sigma (sqrt(12 B / Y) gives 0.21).".into(),
    ));
    out.push(row(
        "analytic model: B and alpha fitted to the bending energy",
        &format!("B = {PAPER_B:.4e}, alpha = {PAPER_ALPHA}"),
        i.packing.fitted.map_or("too few rows".into(), |(b, a)| format!("B = {b:.4e}, alpha = {a:.3} (both free); B = {} with alpha = {PAPER_ALPHA}", i.packing.fitted_b.map_or("-".into(), |b| format!("{b:.4e}")))),
        format!("{} rows, z = {:.2} .. {:.2} d", i.packing.rows, i.packing.z_first / d, i.packing.z_last / d),
        sheet(i.disp),
        format!(
            "Fit range: dcone's rows cover z = {:.2} .. {:.2} d of the paper's 5 d .. 175 d window. There the model's two terms are {} (the cosine of their angle over the rows is {}), {}; B with alpha fixed is {}.",
            i.packing.z_first / d,
            i.packing.z_last / d,
            if i.packing.collinearity > 0.999 { "nearly proportional" } else { "distinct" },
            num(Some(i.packing.collinearity), 6),
            if i.packing.collinearity > 0.999 { "so a free fit cannot tell B from alpha" } else { "so the free fit determines both" },
            i.packing.fitted_b.map_or("-".into(), |b| format!("{:.2} times the sheet's B", b / b_sheet))
        ),
    ));
    out.push(row(
        "satellite d-cone",
        "at z ~ 175-185 d; F drops by an order of magnitude",
        i.packing.satellite.map_or(format!("not reached (the run ends at {:.1} d)", i.packing.z_last / d), |p| format!("at z = {:.1} d, F = {:.1}", p.0 / d, p.1)),
        "-".into(),
        sheet(i.disp),
        if i.packing.satellite.is_some() { "Reached; compare the z and the drop.".into() } else { "Run length: z = 175 d needs the paper's sheet pulled far into the hole (the scale issue).".into() },
    ));
    out.push(row(
        "cone: exponent of F ~ z^b before its satellite d-cone",
        "1.50 +- 0.02",
        i.cone_fit.map_or("too few rows".into(), |f| format!("{:.3} (z = {} .. {:.2} sigma)", f.exponent, f.lo, f.hi)),
        i.cone_fit.map_or("-".into(), |f| format!("+- {:.3} (fit)", f.exponent_err)),
        sheet(i.cone),
        "Not explained yet. The cone rests on the ring at z = 0 and is pulled by its apex, the fit ends at its first drop (the local exponent is in the figure's lower panel); the paper's cone differs in its size (R = 100 mm, a ring of R_h = 23.5 mm), its start and its friction, none of which a run here has changed alone.".into(),
    ));
    if !i.md.is_empty() {
        let mut curves: Vec<crate::commands::compare::Curve> = vec![crate::commands::compare::read_curve(&i.force.dir).expect("the force run's curve")];
        curves.extend(i.md.iter().map(|m| crate::commands::compare::Curve { name: m.name.clone(), md: true, velocity: m.velocity, points: m.curve.points.clone(), dcone: None }));
        if let Ok(cmp) = crate::commands::compare::compare(&curves, 0.9) {
            let text = cmp.md.iter().map(|m| format!("V = {}: excess force {:+.1} ({:+.1} %), force drop at {}", m.velocity, m.excess_force, 100.0 * m.excess_relative, m.dcone_z.map_or("none".into(), |z| format!("z = {:.2} d", z / d)))).collect::<Vec<_>>().join("; ");
            out.push(row(
                "displacement-controlled MD against the quasi-static curve",
                "MD at V = 0.002 to 0.01 sigma/tau, T = 1e-4 (Fig. 6)",
                text,
                "the thermal noise of force_avg".into(),
                format!("{}; MD on the same sheet", sheet(i.force)),
                format!("The quasi-static d-cone is at z_c = {}; MD's drop comes where the pull leaves the stretched branch, which depends on V and T.", i.force.state.dcone.as_ref().map_or("-".into(), |x| format!("{:.2} d", x.z / d))),
            ));
        }
    }
    let m = i.models;
    out.push(row(
        "the cheapest model within 1e-3 of the most complete one (F_c and the symmetry breaking)",
        "(not in the paper)",
        m.recommended.map_or("none of the reduced models".into(), |k| format!("{} ({:.1} s against {:.1} s)", m.choices[k].what, m.choices[k].seconds, m.choices[0].seconds)),
        "F_c located to 1e-5".into(),
        format!("force control at R_h = {}, reference R = 6 R_h", m.rh),
        {
            let (fc, sb) = (m.choices[0].dcone, m.choices[0].symmetry_breaking);
            let e = |a: Option<f64>, b: Option<f64>| match (a, b) {
                (Some(a), Some(b)) => format!("{:.1e}", (a - b).abs() / b.abs()),
                _ => "none".into(),
            };
            format!(
                "Errors of F_c and of the symmetry breaking against the reference (Fig. `models`): {}.",
                m.choices[1..].iter().map(|c| format!("{}: {} and {}", c.what, e(c.dcone, fc), e(c.symmetry_breaking, sb))).collect::<Vec<_>>().join("; ")
            )
        },
    ));
    out.push(row(
        "first loss of axial symmetry",
        "(not in the paper)",
        i.force.state.symmetry_breaking.as_ref().map_or("none".into(), |x| format!("F = {:.2} at z = {:.3} sigma ({:.2} d), wavenumber {}", x.force, x.z, x.z / d, x.wavenumber)),
        i.force.state.symmetry_breaking.as_ref().map_or("-".into(), |x| format!("F in {:.3} .. {:.3}", x.force_lo, x.force_hi)),
        sheet(i.force),
        "Stretching still dominates; this is not the paper's d-cone (README, The physics).".into(),
    ));
    out
}

pub fn markdown(rows: &[Row]) -> String {
    let esc = |s: &str| s.replace('|', "\\|");
    let mut t = String::from("| quantity | paper | dcone | uncertainty | scene | what explains the difference |\n|---|---|---|---|---|---|\n");
    for r in rows {
        t.push_str(&format!("| {} | {} | {} | {} | {} | {} |\n", esc(&r.quantity), esc(&r.paper), esc(&r.dcone), esc(&r.uncertainty), esc(&r.scene), esc(&r.explanation)));
    }
    t
}
