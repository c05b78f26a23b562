//! The paper's pulling protocol (its Fig. 6): the tip moves along -z at
//! constant speed with x and y held (LAMMPS' `fix move linear`), the ring is
//! fixed (it is not a degree of freedom: the hole term holds it), every
//! other sheet vertex follows [`super::langevin`]. No tip load is applied:
//! the pulling force is measured, as the z force that the rest of the sheet
//! exerts on the prescribed tip.
//!
//! Sign conventions are those of `dcone run`: `z` is the tip's displacement
//! from its start, positive downward; `force` is F of the pull `(0, 0, -F)`
//! that would hold the tip where it is, i.e. `-dE/dz_tip` of the elastic and
//! contact terms (positive while the sheet resists); `hole_force_z` is the
//! ring's z force on the sheet, `-sum_i dE_hole/dz_i` (positive when it holds
//! the sheet up). In a quasi-static pull the two balance.
use super::langevin::{first_half, second_half, Thermostat};
use crate::energy::TermKind;
use crate::model::{Energies, Model};
use crate::rng::SplitMix64;
use crate::scene::MdSpec;
use serde::{Deserialize, Serialize};

/// What changes from step to step; with the model and the spec it is the
/// whole simulation (a checkpoint holds it).
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct PullState {
    pub step: u64,
    pub x: Vec<f64>,
    pub v: Vec<f64>,
    /// The thermostat's generator.
    pub rng: u64,
    /// The tip's start.
    pub tip0: [f64; 3],
    /// Sums since the last row (force, hole force, steps).
    pub window: [f64; 3],
}

/// The measurements at one configuration.
#[derive(Clone, Debug, Default)]
pub struct Measure {
    pub force: f64,
    pub hole_force_z: f64,
    pub energies: Energies,
}

/// One row of an MD `curve.csv`.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct MdRow {
    pub step: u64,
    /// tau
    pub time: f64,
    /// Tip displacement from the start (sigma), positive downward.
    pub z: f64,
    pub z_over_d: f64,
    /// The pulling force at this step (epsilon/sigma).
    pub force: f64,
    /// `force` averaged over the steps since the previous row.
    pub force_avg: f64,
    pub hole_force_z: f64,
    /// `hole_force_z` averaged over the same steps.
    pub hole_force_avg: f64,
    /// Kinetic temperature of the mobile vertices, `2 K / (3 N)`.
    pub temperature: f64,
    pub stretch: f64,
    pub bend: f64,
    pub self_avoid: f64,
    pub hole: f64,
    /// Kinetic energy of the mobile vertices.
    pub kinetic: f64,
}

pub const MD_COLUMNS: [&str; 14] = [
    "step", "time", "z", "z_over_d", "force", "force_avg", "hole_force_z", "hole_force_avg", "temperature", "stretch", "bend", "self_avoid",
    "hole", "kinetic",
];

impl MdRow {
    pub fn values(&self) -> [f64; 14] {
        [
            self.step as f64,
            self.time,
            self.z,
            self.z_over_d,
            self.force,
            self.force_avg,
            self.hole_force_z,
            self.hole_force_avg,
            self.temperature,
            self.stretch,
            self.bend,
            self.self_avoid,
            self.hole,
            self.kinetic,
        ]
    }
}

/// `curve.csv` of an MD run.
pub fn md_csv(rows: &[MdRow]) -> String {
    let mut s = MD_COLUMNS.join(",");
    s.push('\n');
    for r in rows {
        let v = r.values();
        let cells: Vec<String> = v.iter().enumerate().map(|(k, x)| if k == 0 { format!("{}", r.step) } else { format!("{:.17e}", x + 0.0) }).collect();
        s.push_str(&cells.join(","));
        s.push('\n');
    }
    s
}

/// An MD `curve.csv` read back; `None` when the file is another kind of curve.
pub fn read_md_csv(path: &std::path::Path) -> crate::Result<Option<Vec<MdRow>>> {
    let text = std::fs::read_to_string(path).map_err(|e| crate::Error::io(path, e))?;
    let mut lines = text.lines();
    if lines.next() != Some(MD_COLUMNS.join(",").as_str()) {
        return Ok(None);
    }
    let mut rows = Vec::new();
    for (k, l) in lines.enumerate() {
        let v: Vec<f64> = l.split(',').map(|c| c.parse::<f64>()).collect::<std::result::Result<_, _>>().map_err(|_| crate::Error::invalid(&format!("{} line {}", path.display(), k + 2), l, "a row written by dcone md"))?;
        if v.len() != MD_COLUMNS.len() {
            return Err(crate::Error::invalid(&format!("{} line {}", path.display(), k + 2), l, format!("{} columns", MD_COLUMNS.len())));
        }
        rows.push(MdRow {
            step: v[0] as u64,
            time: v[1],
            z: v[2],
            z_over_d: v[3],
            force: v[4],
            force_avg: v[5],
            hole_force_z: v[6],
            hole_force_avg: v[7],
            temperature: v[8],
            stretch: v[9],
            bend: v[10],
            self_avoid: v[11],
            hole: v[12],
            kinetic: v[13],
        });
    }
    Ok(Some(rows))
}

/// The protocol on one model.
pub struct Pull<'m> {
    pub model: &'m Model,
    pub spec: MdSpec,
    /// The lattice spacing d (sigma), for `z_over_d`.
    pub d: f64,
    thermostat: Option<Thermostat>,
}

impl<'m> Pull<'m> {
    pub fn new(model: &'m Model, spec: &MdSpec, d: f64) -> Self {
        Pull { model, spec: spec.clone(), d, thermostat: Thermostat::new(spec.gamma, spec.temperature, spec.dt) }
    }

    fn tip(&self) -> usize {
        self.model.tip()
    }

    /// At rest at `x`.
    pub fn start(&self, x: &[f64]) -> PullState {
        let t = self.tip();
        PullState {
            step: 0,
            x: x.to_vec(),
            v: vec![0.0; x.len()],
            rng: self.spec.seed,
            tip0: [x[3 * t], x[3 * t + 1], x[3 * t + 2]],
            window: [0.0; 3],
        }
    }

    /// `f = -dE/dx` of the elastic and contact terms (no tip load), and the measurements.
    pub fn forces(&self, x: &[f64], f: &mut [f64]) -> Measure {
        f.iter_mut().for_each(|v| *v = 0.0);
        let mut e = Energies::default();
        let mut hole_gz = 0.0;
        for term in &self.model.terms {
            let before: f64 = if term.kind() == TermKind::Hole { f.iter().skip(2).step_by(3).sum() } else { 0.0 };
            let value = term.energy_gradient(x, f);
            if term.kind() == TermKind::Hole {
                hole_gz = f.iter().skip(2).step_by(3).sum::<f64>() - before;
            }
            *e.slot(term.kind()) += value;
        }
        e.total = e.stretch + e.bend + e.self_avoid + e.hole;
        f.iter_mut().for_each(|v| *v = -*v);
        Measure { force: f[3 * self.tip() + 2], hole_force_z: -hole_gz, energies: e }
    }

    /// The tip's prescribed position and velocity at `step`.
    fn place_tip(&self, s: &mut PullState) {
        let t = self.tip();
        let delta = s.step as f64 * self.spec.dt;
        s.x[3 * t] = s.tip0[0];
        s.x[3 * t + 1] = s.tip0[1];
        s.x[3 * t + 2] = s.tip0[2] - self.spec.velocity * delta;
        s.v[3 * t] = 0.0;
        s.v[3 * t + 1] = 0.0;
        s.v[3 * t + 2] = -self.spec.velocity;
    }

    /// One step; `f` holds the forces at `s.x` before and after.
    pub fn step(&self, s: &mut PullState, f: &mut [f64]) -> Measure {
        let mut rng = SplitMix64::new(s.rng);
        first_half(&mut s.x, &mut s.v, f, self.spec.dt, self.thermostat.as_ref(), &mut rng);
        s.rng = rng.state();
        s.step += 1;
        self.place_tip(s);
        let m = self.forces(&s.x, f);
        second_half(&mut s.v, f, self.spec.dt);
        self.place_tip(s);
        s.window[0] += m.force;
        s.window[1] += m.hole_force_z;
        s.window[2] += 1.0;
        m
    }

    /// Rebuilds the caches that depend on the path (the self-avoidance
    /// neighbour list) and recomputes `f`: what follows depends on the state
    /// alone, so that a resumed run repeats the original bit for bit.
    pub fn refresh(&self, s: &PullState, f: &mut [f64]) -> Measure {
        self.model.refresh(&s.x);
        self.forces(&s.x, f)
    }

    /// Kinetic energy and temperature of the mobile vertices.
    pub fn kinetic(&self, s: &PullState) -> (f64, f64) {
        let t = self.tip();
        let k: f64 = s.v.chunks_exact(3).enumerate().filter(|(i, _)| *i != t).map(|(_, c)| 0.5 * (c[0] * c[0] + c[1] * c[1] + c[2] * c[2])).sum();
        let mobile = (s.v.len() / 3).saturating_sub(1).max(1);
        (k, 2.0 * k / (3.0 * mobile as f64))
    }

    /// The row at the current step; empties the averaging window.
    pub fn row(&self, s: &mut PullState, m: &Measure) -> MdRow {
        let (kinetic, temperature) = self.kinetic(s);
        let n = s.window[2];
        let (fa, ha) = if n > 0.0 { (s.window[0] / n, s.window[1] / n) } else { (m.force, m.hole_force_z) };
        s.window = [0.0; 3];
        let z = self.spec.velocity * s.step as f64 * self.spec.dt;
        let d = self.d;
        let e = &m.energies;
        MdRow {
            step: s.step,
            time: s.step as f64 * self.spec.dt,
            z,
            z_over_d: z / d,
            force: m.force,
            force_avg: fa,
            hole_force_z: m.hole_force_z,
            hole_force_avg: ha,
            temperature,
            stretch: e.stretch,
            bend: e.bend,
            self_avoid: e.self_avoid,
            hole: e.hole,
            kinetic,
        }
    }

    /// Steps needed for the tip to move `z`.
    pub fn steps_for(&self, z: f64) -> u64 {
        self.spec.steps_for(z)
    }
}
