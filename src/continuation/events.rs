//! Events of a continuation (`events.json`) seen in the accepted rows:
//! `first_contact`, `snap_through` (z jumps at nearly constant F),
//! `force_drop` (the reaction falls at nearly constant z: a snap seen under
//! z control), `plateau`, `satellite_dcone`. Found by small pure detectors,
//! so that each can be tested on a synthetic curve. The located events
//! (`symmetry_breaking`, `dcone`, `limit_point`, `bifurcation`,
//! `branch_found`, `dcone_end`, `dcone_maxwell`) come from
//! [`super::instability`].
use super::curve::Row;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Event {
    /// `first_contact`, `dcone`, `snap_through`, `plateau`, `satellite_dcone`.
    pub kind: String,
    /// The load of the event (for `dcone`, F_c).
    pub force: f64,
    /// Tip displacement (sigma).
    pub z: f64,
    /// The accepted step (row of curve.csv, from 0) at which it was seen.
    pub step: usize,
    /// Event-specific numbers (bracket, wavenumber, end of a plateau, ...).
    #[serde(default, skip_serializing_if = "serde_json::Map::is_empty")]
    pub details: serde_json::Map<String, serde_json::Value>,
}

impl Event {
    pub fn new(kind: &str, force: f64, z: f64, step: usize) -> Self {
        Event { kind: kind.into(), force, z, step, details: Default::default() }
    }
    pub fn with(mut self, key: &str, v: impl Into<serde_json::Value>) -> Self {
        self.details.insert(key.into(), v.into());
        self
    }
}

/// Thresholds of the detectors (from the scene's `[run]`).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct Thresholds {
    /// A step whose z changes by more than this at nearly constant F is a snap-through.
    pub snap_dz: f64,
    pub plateau_slope: f64,
    pub plateau_min_dz: f64,
    pub satellite_drop: f64,
    /// Displacement or arclength control: a step whose reaction falls by more than this fraction is a `force_drop`.
    pub drop_fraction: f64,
    /// Force control cannot see force drops (no satellite d-cone) and every
    /// big z jump is a snap; displacement control cannot snap in z.
    pub force_controlled: bool,
    pub displacement_controlled: bool,
}

impl Thresholds {
    /// From the scene's `[run]` and the lattice spacing `d`.
    pub fn from_spec(spec: &crate::scene::RunSpec, d: f64) -> Self {
        use crate::scene::Control;
        Thresholds {
            snap_dz: spec.max_dz(d),
            plateau_slope: spec.plateau_slope,
            plateau_min_dz: spec.plateau_min_dz,
            satellite_drop: spec.satellite_drop,
            drop_fraction: 0.2,
            force_controlled: spec.control == Control::Force,
            displacement_controlled: spec.control == Control::Displacement,
        }
    }
}

/// What the detectors remember between rows (checkpointed).
#[derive(Clone, Debug, Default, Serialize, Deserialize, PartialEq)]
pub struct Detector {
    contact_seen: bool,
    /// first row of the current plateau candidate
    plateau_start: Option<usize>,
    /// largest force since the d-cone or the last satellite: (row, force)
    peak: Option<(usize, f64)>,
    /// set by the runner once the first d-cone is found
    pub dcone_seen: bool,
}

impl Detector {
    /// Events completed by the newest row `rows.last()`, which continues
    /// from row `prev` (the row before it, except after a branch traced
    /// back); `last` = the run ends here.
    pub fn observe(&mut self, rows: &[Row], prev: Option<usize>, th: &Thresholds, last: bool) -> Vec<Event> {
        let mut out = Vec::new();
        let k = rows.len() - 1;
        let r = &rows[k];
        if !self.contact_seen && r.self_avoid > 0.0 {
            self.contact_seen = true;
            out.push(Event::new("first_contact", r.force, r.z, k).with("self_avoid", r.self_avoid));
        }
        if let Some(j) = prev {
            let p = &rows[j];
            let (dz, df) = (r.z - p.z, r.force - p.force);
            if !th.displacement_controlled && dz.abs() > th.snap_dz && df.abs() <= 0.05 * r.force.abs().max(p.force.abs()) {
                out.push(Event::new("snap_through", r.force, p.z, k).with("z_after", r.z).with("force_before", p.force));
            }
            // under z control a snap shows as a drop of the reaction at nearly constant z
            if !th.force_controlled && p.force > 0.0 && df < -th.drop_fraction * p.force {
                out.push(Event::new("force_drop", p.force, p.z, k).with("force_after", r.force).with("z_after", r.z).with("drop", p.force / r.force.max(1e-300)));
            }
            // plateau: slope dF/dz below a fraction of the secant F/z
            let flat = dz > 0.0 && r.z > 0.0 && (df / dz).abs() < th.plateau_slope * (r.force / r.z).abs();
            match (self.plateau_start, flat) {
                (None, true) => self.plateau_start = Some(j),
                (Some(s), false) => {
                    out.extend(plateau(rows, s, j, th));
                    self.plateau_start = None;
                }
                _ => {}
            }
        }
        if last {
            if let Some(s) = self.plateau_start.take() {
                out.extend(plateau(rows, s, k, th));
            }
        }
        if self.dcone_seen && !th.force_controlled {
            match self.peak {
                Some((pk, pf)) if pf > 0.0 && r.force < pf / th.satellite_drop => {
                    out.push(
                        Event::new("satellite_dcone", pf, rows[pk].z, k)
                            .with("peak_step", pk)
                            .with("force_after", r.force)
                            .with("z_after", r.z)
                            .with("drop", pf / r.force.max(1e-300)),
                    );
                    // a new peak starts at the next positive force
                    self.peak = None;
                }
                Some((_, pf)) if r.force <= pf => {}
                _ if r.force > 0.0 => self.peak = Some((k, r.force)),
                _ => {}
            }
        }
        out
    }
}

fn plateau(rows: &[Row], s: usize, e: usize, th: &Thresholds) -> Option<Event> {
    let (a, b) = (&rows[s], &rows[e]);
    (b.z - a.z >= th.plateau_min_dz).then(|| {
        Event::new("plateau", 0.5 * (a.force + b.force), a.z, s).with("z_end", b.z).with("force_end", b.force).with("step_end", e)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(force: f64, z: f64, self_avoid: f64) -> Row {
        Row {
            force,
            z,
            z_over_d: z,
            stretch: 0.0,
            bend: 0.0,
            self_avoid,
            hole: 0.0,
            total: 0.0,
            max_force: 0.0,
            iterations: 1,
            lambda_min: 1.0,
            status: "minimum".into(),
            lambda_rotation: 0.0,
            asymmetry: 0.0,
            wavenumber: 1,
            branch: "symmetric".into(),
            step: 0,
        }
    }

    fn run(curve: &[(f64, f64, f64)], th: &Thresholds, dcone_at: usize) -> Vec<Event> {
        let mut d = Detector::default();
        let mut rows = Vec::new();
        let mut ev = Vec::new();
        for (k, &(f, z, sa)) in curve.iter().enumerate() {
            rows.push(row(f, z, sa));
            if k == dcone_at {
                d.dcone_seen = true;
            }
            ev.extend(d.observe(&rows, k.checked_sub(1), th, k + 1 == curve.len()));
        }
        ev
    }

    fn th(force_controlled: bool) -> Thresholds {
        Thresholds { snap_dz: 0.3, plateau_slope: 0.1, plateau_min_dz: 1.0, satellite_drop: 3.0, drop_fraction: 0.2, force_controlled, displacement_controlled: !force_controlled }
    }

    #[test]
    fn contact_snap_and_plateau_on_a_force_controlled_curve() {
        // F = z up to 2, then a jump from z = 2 to 4 at F = 2.01, then F = z / 2
        let c = [(1.0, 1.0, 0.0), (2.0, 2.0, 0.0), (2.01, 4.0, 0.5), (3.0, 6.0, 1.0)];
        let ev = run(&c, &th(true), 99);
        let kinds: Vec<&str> = ev.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds, ["first_contact", "snap_through", "plateau"], "{ev:?}");
        assert_eq!(ev[0].step, 2);
        assert_eq!((ev[1].force, ev[1].z, ev[1].step), (2.01, 2.0, 2));
        assert_eq!(ev[2].z, 2.0);
        assert_eq!(ev[2].details["z_end"], 4.0);
    }

    #[test]
    fn a_tenfold_force_drop_after_the_dcone_is_a_satellite() {
        let c = [(1.0, 1.0, 0.0), (5.0, 2.0, 0.0), (8.0, 3.0, 0.0), (7.0, 3.5, 0.0), (0.8, 3.6, 0.0), (1.5, 4.0, 0.0)];
        let ev = run(&c, &th(false), 1);
        let sat: Vec<&Event> = ev.iter().filter(|e| e.kind == "satellite_dcone").collect();
        assert_eq!(sat.len(), 1, "{ev:?}");
        assert_eq!((sat[0].force, sat[0].z, sat[0].step), (8.0, 3.0, 4));
        let drops: Vec<&Event> = ev.iter().filter(|e| e.kind == "force_drop").collect();
        assert_eq!(drops.len(), 1, "{ev:?}");
        assert_eq!((drops[0].force, drops[0].z, drops[0].step), (7.0, 3.5, 4));
        // no satellite before the d-cone, nor for a drop below the factor
        let ev = run(&c, &th(false), 99);
        assert!(ev.iter().all(|e| e.kind != "satellite_dcone"));
        let negative = [(1.0, 1.0, 0.0), (8.0, 2.0, 0.0), (1.0, 3.0, 0.0), (-2.0, 3.2, 0.0), (-1.5, 3.3, 0.0), (-1.0, 3.4, 0.0), (0.5, 3.5, 0.0)];
        assert_eq!(run(&negative, &th(false), 0).iter().filter(|e| e.kind == "satellite_dcone").count(), 1);
        let mild = [(1.0, 1.0, 0.0), (5.0, 2.0, 0.0), (8.0, 3.0, 0.0), (3.0, 3.5, 0.0)];
        assert!(run(&mild, &th(false), 0).iter().all(|e| e.kind != "satellite_dcone"));
    }

    #[test]
    fn a_smooth_curve_has_no_events() {
        let c: Vec<(f64, f64, f64)> = (1..40).map(|k| (k as f64 * 0.1, (k as f64 * 0.1).powf(0.75), 0.0)).collect();
        assert!(run(&c, &th(true), 99).is_empty());
    }
}
