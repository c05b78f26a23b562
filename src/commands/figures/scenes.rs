//! The scenes of the figures, derived from the problem files compiled into
//! the binary (so `dcone figures` runs from any directory): the quickstart's
//! sheet and physics, scaled to a hole radius R_h at a ratio R / R_h.
//!
//! `--quick` (minutes on one core): R_h = 5, R = 20 (the quickstart). The
//! default (hours on one core): R_h = 12.5, R = 50. The paper's sheet
//! (R = 290.7, R_h = 25) does not fit in hours on one core (the scale issue);
//! the table says where the size matters.
use crate::scene::spec::TWO_SIXTH;
use crate::scene::{Control, Scene};

const QUICKSTART: &str = include_str!("../../../problems/quickstart.toml");
const HYSTERESIS: &str = include_str!("../../../problems/hysteresis.toml");
const MD: &str = include_str!("../../../problems/md_quickstart.toml");
const CONE: &str = include_str!("../../../problems/cone.toml");

fn parse(text: &str) -> Scene {
    Scene::from_toml(text).unwrap_or_else(|e| panic!("a compiled-in problem file is valid: {e}"))
}

/// The quickstart scene as compiled in (R = 20, R_h = 5, its force schedule).
pub fn quickstart() -> Scene {
    parse(QUICKSTART)
}

/// The ring vertex count at the paper's spacing 0.05 d, rounded to a
/// multiple of 6 (the lattice's six-fold symmetry stays exact).
pub fn ring_count(rh: f64, spacing: f64) -> usize {
    let n = 2.0 * std::f64::consts::PI * rh / spacing;
    (6.0 * (n / 6.0).round()).max(6.0) as usize
}

/// `scene` with sheet radius `r`, hole radius `rh` and the ring at `spacing`
/// (a multiple-of-6 count).
pub fn resize(mut scene: Scene, r: f64, rh: f64, spacing: f64) -> Scene {
    scene.sheet.radius = r;
    let h = scene.hole.as_mut().expect("the figures' scenes have a hole");
    h.radius = rh;
    h.spacing = None;
    h.count = Some(ring_count(rh, spacing));
    scene
}

/// The force-control schedule of the quickstart, scaled by `(5 / R_h)^2`
/// (F = f(z) k sigma^3 / R_h^2), to `max_force` (unscaled units of R_h = 5).
fn scale_force(scene: &mut Scene, rh: f64, max_force: f64) {
    let s = (5.0 / rh).powi(2);
    let r = &mut scene.run;
    r.start *= s;
    r.step *= s;
    r.max_step = r.max_step.map(|v| v * s);
    r.max_force = Some(max_force * s);
}

/// Every scene `dcone figures` runs.
pub struct Set {
    pub quick: bool,
    /// Hole radius and sheet radius of the main scene.
    pub rh: f64,
    pub r: f64,
    /// Force control through the d-cone (Fig. 6's stepwise curve).
    pub force: Scene,
    /// Displacement control through the d-cone, its branch traced back,
    /// then forward into the moderate-packing regime (Fig. 6, 7a, energies).
    pub displacement: Scene,
    /// MD pulls at the velocities given (Fig. 6).
    pub md: Vec<Scene>,
    /// Four hole radii at R = 4 R_h (Fig. 7b).
    pub holes: Vec<(f64, Scene)>,
    /// The 135-degree cone, resting on the ring.
    pub cone: Scene,
    /// The hole radius of the model-choice runs (R = 2 .. 6 R_h).
    pub models_rh: f64,
}

impl Set {
    pub fn new(quick: bool) -> Set {
        let d = TWO_SIXTH;
        let spacing = 0.05 * d;
        let (rh, ratio) = if quick { (5.0, 4.0) } else { (12.5, 4.0) };
        let r = ratio * rh;
        let mut force = resize(parse(QUICKSTART), r, rh, spacing);
        // through the d-cone (F_c ~ 1.08e5 at R_h = 5), to the snapped state
        scale_force(&mut force, rh, 140_000.0);
        force.run.stop_after_dcone = true;
        let mut displacement = resize(parse(HYSTERESIS), r, rh, spacing);
        displacement.run.max_z = Some(if quick { 5.0 } else { 8.0 });
        let velocities: &[f64] = if quick { &[0.05] } else { &[0.01, 0.005] };
        let md = velocities
            .iter()
            .map(|&v| {
                let mut s = resize(parse(MD), r, rh, spacing);
                s.md.velocity = v;
                s.md.max_z = Some(if quick { 2.6 } else { 3.0 });
                s.md.dump_every = 0;
                s
            })
            .collect();
        let radii: &[f64] = if quick { &[3.0, 4.0, 5.0, 6.0] } else { &[10.0, 12.5, 15.0, 20.0] };
        let holes = radii
            .iter()
            .map(|&h| {
                let mut s = resize(parse(HYSTERESIS), 4.0 * h, h, spacing);
                s.run.start = 0.02;
                s.run.step = 0.02;
                s.run.max_step = Some(0.1);
                // past each radius' d-cone (z_c / R_h falls as R_h grows)
                s.run.max_z = Some(if quick { 0.6 * h } else { 0.3 * h + 1.0 });
                s.run.trace_back = false;
                (h, s)
            })
            .collect();
        let mut cone = parse(CONE);
        let (cr, crh) = if quick { (20.0, 5.0) } else { (40.0, 10.0) };
        cone = resize(cone, cr, crh, spacing);
        cone.load.pin_rotation = true;
        let reach = TWO_SIXTH * cone.hole.as_ref().map_or(1.0, |h| h.sigma);
        cone.initial.z0 = super::cone::resting_apex(crh, cone.sheet.deficit_deg.unwrap_or(135.0), reach);
        cone.run.control = Control::Displacement;
        cone.run.start = 0.05;
        cone.run.step = 0.05;
        cone.run.max_step = Some(0.2);
        cone.run.max_z = Some(if quick { 3.0 } else { 6.0 });
        cone.run.trace_back = false;
        Set { quick, rh, r, force, displacement, md, holes, cone, models_rh: if quick { 3.0 } else { 5.0 } }
    }
}
