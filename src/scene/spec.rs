//! The serde structure of a scene file. Units: lengths in sigma, energies
//! in epsilon, forces in epsilon/sigma (Lennard-Jones units; README.md, The model).
use serde::{Deserialize, Serialize};

/// `2^(1/6)`: the lattice spacing and WCA cutoff in units of sigma.
pub const TWO_SIXTH: f64 = 1.122_462_048_309_373;

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    pub sheet: SheetSpec,
    #[serde(default)]
    pub initial: InitialSpec,
    /// `1/2 k (r - r0)^2` per bond; absent = off.
    pub stretch: Option<StretchSpec>,
    /// `J (1 + cos phi)` per hinge; absent = off.
    pub bend: Option<BendSpec>,
    /// WCA between non-bonded sheet vertices; absent = off.
    pub self_avoid: Option<SelfAvoidSpec>,
    /// The hole's ring; absent = off.
    pub hole: Option<HoleSpec>,
    #[serde(default)]
    pub load: LoadSpec,
    #[serde(default)]
    pub minimize: MinimizeSpec,
    /// The continuation schedule of `dcone run`.
    #[serde(default)]
    pub run: RunSpec,
    /// Displacement-controlled molecular dynamics (`dcone md`).
    #[serde(default)]
    pub md: MdSpec,
}

/// `dcone md` (`[md]`): the paper's pulling protocol. The tip moves along
/// -z at constant speed (x and y held, as LAMMPS' `fix move`), the ring is
/// fixed, every other vertex follows Langevin dynamics (BAOAB, unit masses,
/// k_B = 1). Lennard-Jones units: time in tau.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct MdSpec {
    /// Time step (tau).
    pub dt: f64,
    /// Thermostat temperature (epsilon / k_B); 0 with `gamma = 0` is plain
    /// velocity Verlet (NVE for the mobile vertices).
    pub temperature: f64,
    /// Friction (1/tau); LAMMPS' `fix langevin ... damp` is 1/gamma.
    pub gamma: f64,
    /// Tip speed V along -z (sigma/tau); the paper uses 0.002, 0.005 and 0.01.
    pub velocity: f64,
    /// Seed of the thermostat's noise.
    pub seed: u64,
    /// Steps to run (the command line's --steps overrides it); without it the
    /// run stops when the tip has moved `max_z`.
    pub steps: Option<usize>,
    /// Stop when the tip displacement reaches this (sigma).
    pub max_z: Option<f64>,
    /// A row of curve.csv every this many steps (its force_avg averages them).
    pub every: usize,
    /// A frame of traj.dump every this many steps (0 = none).
    pub dump_every: usize,
    /// Seconds between checkpoints.
    pub checkpoint_seconds: f64,
}

impl Default for MdSpec {
    fn default() -> Self {
        MdSpec {
            dt: 5e-4,
            temperature: 1e-4,
            gamma: 0.1,
            velocity: 0.01,
            seed: 1,
            steps: None,
            max_z: None,
            every: 1000,
            dump_every: 20_000,
            checkpoint_seconds: 60.0,
        }
    }
}

/// What the continuation prescribes at each step.
#[derive(Copy, Clone, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Control {
    /// The tip force F is prescribed; z is measured (the paper's Fig. 6, black).
    #[default]
    Force,
    /// The tip's z is prescribed; the reaction force is measured.
    Displacement,
    /// Pseudo-arclength in (z, F): the step is a distance along the curve.
    Arclength,
}

/// How a step's start is predicted from the current equilibrium.
#[derive(Copy, Clone, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Predictor {
    /// Along the branch's tangent (first order).
    #[default]
    Tangent,
    /// Once the d-cone is located: the parabola through the previous
    /// equilibrium of the branch with the current tangent (second order;
    /// the tangent where there is no previous equilibrium or where the
    /// parabola's curvature term would exceed its linear one).
    Parabola,
}

/// The schedule of `dcone run` (`[run]`). Forces in epsilon/sigma, lengths in sigma.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RunSpec {
    /// `force`, `displacement` or `arclength`.
    pub control: Control,
    /// Value of the control at the first point: the force (force and
    /// arclength control) or the tip displacement z (displacement control).
    pub start: f64,
    /// First step: in F (force control), in z (displacement), or in arclength
    /// (z and F / force_scale, both in sigma).
    pub step: f64,
    /// Smallest step before a failure stops the run (default step / 1024).
    pub min_step: Option<f64>,
    /// Largest step (default 8 step).
    pub max_step: Option<f64>,
    /// Stop once F exceeds this (force and arclength control).
    pub max_force: Option<f64>,
    /// Stop once z exceeds this (sigma).
    pub max_z: Option<f64>,
    /// Stop after this many accepted steps.
    pub max_steps: usize,
    /// Largest change of z in one accepted step before it is retried smaller
    /// (sigma; default d / 4); a larger jump at the smallest step is a snap-through.
    pub max_dz: Option<f64>,
    /// Snapshots every this many accepted steps (0 = at events only).
    pub snapshot_every: usize,
    /// Lowest Hessian eigenvalue at every accepted step (needed for `dcone` events).
    pub stability: bool,
    /// Relative tolerance of the critical load F_c (the bracket's width is a quarter of it).
    pub fc_tolerance: f64,
    /// Relative tolerance of the points located after the d-cone and its
    /// trace-back (the ends of its branches: slides, folds, bifurcations;
    /// the limit points of F(z)); default fc_tolerance. A coarser one brackets each of the many
    /// slides past the d-cone in fewer trials.
    pub slide_tolerance: Option<f64>,
    /// Relative tolerance of the ends of branches between the symmetry
    /// breaking and the d-cone where lambda_min crosses zero on the branch
    /// (the bracket's far end a saddle of it: the wrinkled branch's
    /// bifurcations), once the bracket's trials have seen lambda_min fall
    /// to zero (where it jumps below zero, the end keeps fc_tolerance, so
    /// that the bracket's width does not read a crossing as a jump);
    /// default fc_tolerance. Ends with no state of the
    /// branch beyond (a snap, as the d-cone's most often is) and the limit
    /// points of F(z) located on the branch keep fc_tolerance; a d-cone
    /// that was such a crossing has its bracket closed again to
    /// fc_tolerance from its last state before the snap. Arclength control
    /// keeps fc_tolerance throughout. A coarser one brackets each end of the paper sheet's
    /// cascade of wrinkles in fewer trials.
    pub bifurcation_tolerance: Option<f64>,
    /// Past an instability, the largest per-vertex push (sigma) along the
    /// critical mode (or a seeded random field) that leaves the unstable branch.
    pub perturbation: f64,
    /// Seed of the random fallback perturbation.
    pub seed: u64,
    /// The minimizations keep the sheet's mirror symmetry about the x axis
    /// while the state they start from has it (to 1e-9 sigma): their
    /// gradients, Hessian products, steps and the branch's tangent are
    /// restricted to the symmetric fields, and the branch stays exactly
    /// symmetric until the run leaves a saddle along an antisymmetric mode.
    /// The second-order check still sees every mode. For sheets whose
    /// wrinkled branch has a nearly neutral antisymmetric mode (the paper's
    /// R = 290.7: the wrinkle's orientation against the lattice, curvature
    /// 1e-8), on which Newton's steps fail (README, Where the time goes).
    /// Needs a mirror-symmetric lattice (a row along x through the tip).
    pub keep_mirror: bool,
    /// The predictor of the steps ([`Predictor`]; `tangent` by default).
    /// Before the d-cone the tangent serves everywhere: the parabola carried
    /// trials of the small force-controlled scenes across the symmetry
    /// breaking's pitchfork onto the asymmetric branch (README, Where the
    /// time goes), so `parabola` applies once the d-cone is located, where
    /// the folded sheet's flap moves along a curved path.
    pub predictor: Predictor,
    /// After the d-cone, trace its branch back (decreasing the control) to
    /// where it ends (`dcone_end`) and locate the Maxwell point of the two
    /// branches (`dcone_maxwell`), then go on forward.
    pub trace_back: bool,
    /// End the run at the first accepted step after the d-cone (and its
    /// trace back): the runs that only need F_c (`dcone figures`' models).
    pub stop_after_dcone: bool,
    /// Arclength control: the force unit that makes F comparable to z
    /// (default: the slope dF/dz of the first step, so it starts at 45 degrees).
    pub force_scale: Option<f64>,
    /// A satellite d-cone is a drop of the reaction force by this factor (after the first d-cone).
    pub satellite_drop: f64,
    /// A plateau: consecutive steps whose slope dF/dz is below this fraction
    /// of the secant F/z, over at least `plateau_min_dz` (sigma).
    pub plateau_slope: f64,
    pub plateau_min_dz: f64,
}

impl Default for RunSpec {
    fn default() -> Self {
        RunSpec {
            control: Control::Force,
            start: 0.0,
            step: 100.0,
            min_step: None,
            max_step: None,
            max_force: None,
            max_z: None,
            max_steps: 10_000,
            max_dz: None,
            snapshot_every: 10,
            stability: true,
            fc_tolerance: 1e-3,
            slide_tolerance: None,
            bifurcation_tolerance: None,
            perturbation: 1e-2,
            seed: 1,
            keep_mirror: false,
            predictor: Predictor::Tangent,
            trace_back: true,
            stop_after_dcone: false,
            force_scale: None,
            satellite_drop: 3.0,
            plateau_slope: 0.1,
            plateau_min_dz: TWO_SIXTH,
        }
    }
}

impl RunSpec {
    pub fn min_step(&self) -> f64 {
        self.min_step.unwrap_or(self.step / 1024.0)
    }
    pub fn max_step(&self) -> f64 {
        self.max_step.unwrap_or(8.0 * self.step)
    }
    pub fn max_dz(&self, d: f64) -> f64 {
        self.max_dz.unwrap_or(0.25 * d)
    }
}

/// Defaults for `dcone minimize` (the command line overrides them).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MinimizeSpec {
    /// `newton`, `newton-cg`, `lbfgs`, `cg` or `fire`.
    #[serde(default)]
    pub method: crate::minimize::Method,
    /// Converged when the largest per-vertex force is at most this (epsilon/sigma).
    #[serde(default = "default_ftol")]
    pub ftol: f64,
    #[serde(default = "default_max_iterations")]
    pub max_iterations: usize,
    /// Wall-clock limit in seconds; 0 = none.
    #[serde(default)]
    pub time_limit: f64,
}

impl Default for MinimizeSpec {
    fn default() -> Self {
        MinimizeSpec { method: Default::default(), ftol: default_ftol(), max_iterations: default_max_iterations(), time_limit: 0.0 }
    }
}

fn default_ftol() -> f64 {
    1e-6
}
fn default_max_iterations() -> usize {
    100_000
}

#[derive(Copy, Clone, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Shape {
    Disk,
    Cone,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SheetSpec {
    /// `disk` or `cone`.
    #[serde(default = "default_shape")]
    pub shape: Shape,
    /// Sheet radius R (sigma); for a cone, the generator length.
    pub radius: f64,
    /// Lattice spacing d (sigma), the bonds' rest length.
    #[serde(default = "default_spacing")]
    pub spacing: f64,
    /// Cone only: the deficit angle (degrees) of the removed sector.
    pub deficit_deg: Option<f64>,
}

#[derive(Copy, Clone, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum InitialShape {
    /// Flat at height z0 (a cone sheet starts as its embedded cone, apex at z0).
    Flat,
    /// The half x > 0 folded over the half x < 0 (a contact-rich test state).
    Fold,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InitialSpec {
    #[serde(default = "default_initial_shape")]
    pub shape: InitialShape,
    /// Height of the flat sheet (or of the cone's apex) above the ring plane.
    #[serde(default = "default_spacing")]
    pub z0: f64,
    /// Amplitude (sigma) of uniform noise on every coordinate (the tip keeps
    /// x = y = 0); 0 = none.
    #[serde(default)]
    pub noise: f64,
    /// Seed of the noise.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Fold only: radius of the half cylinder joining the layers (gap 2 r).
    #[serde(default = "default_fold_radius")]
    pub fold_radius: f64,
}

impl Default for InitialSpec {
    fn default() -> Self {
        InitialSpec {
            shape: InitialShape::Flat,
            z0: TWO_SIXTH,
            noise: 0.0,
            seed: 1,
            fold_radius: default_fold_radius(),
        }
    }
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct StretchSpec {
    /// Spring constant k (epsilon/sigma^2).
    pub k: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BendSpec {
    /// Hinge stiffness J (epsilon).
    #[serde(rename = "J")]
    pub j: f64,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SelfAvoidSpec {
    /// WCA energy (epsilon).
    #[serde(default = "default_wca_epsilon")]
    pub epsilon: f64,
    /// WCA length (sigma); cutoff 2^(1/6) sigma.
    #[serde(default = "one")]
    pub sigma: f64,
    /// Verlet skin (sigma): the list holds pairs within cutoff + skin and is
    /// rebuilt when a vertex has moved more than skin / 2.
    #[serde(default = "default_skin")]
    pub skin: f64,
}

#[derive(Copy, Clone, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum HoleModel {
    /// Fixed ring vertices at spacing `spacing` (the paper's model).
    Discrete,
    /// The same WCA integrated along the circle with the same line density.
    Smooth,
}

#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct HoleSpec {
    /// Hole radius R_h (sigma).
    pub radius: f64,
    #[serde(default = "default_hole_model")]
    pub model: HoleModel,
    /// Ring vertex spacing (sigma); default 0.05 d.
    pub spacing: Option<f64>,
    /// The number of ring vertices, instead of `spacing`. A multiple of 6
    /// keeps the six-fold symmetry of the lattice disk exact (the paper's
    /// spacing gives 1120 at R_h = 10, which breaks it weakly; 1122 keeps it).
    pub count: Option<usize>,
    /// WCA energy (epsilon).
    #[serde(default = "default_wca_epsilon")]
    pub epsilon: f64,
    /// WCA length (sigma).
    #[serde(default = "one")]
    pub sigma: f64,
    /// Smooth ring only: Gauss-Legendre points on the contact arc.
    #[serde(default = "default_quadrature")]
    pub quadrature: usize,
}

#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LoadSpec {
    /// Tip force F (epsilon/sigma) along -z; energy F z_tip.
    #[serde(default)]
    pub force: f64,
    /// `axis`: the tip's x and y held on the axis (the experiment's wire);
    /// `free`: all three free (LAMMPS `fix addforce`).
    #[serde(default)]
    pub tip: crate::minimize::TipMode,
    /// Hold the tangential (y) coordinate of the tip's neighbour on the +x
    /// axis: fixes the rigid rotation about z, which the discrete ring makes
    /// only nearly a symmetry, so that the Hessian has no (nearly) free
    /// rotation and Newton converges quadratically on soft branches.
    #[serde(default)]
    pub pin_rotation: bool,
}

fn default_shape() -> Shape {
    Shape::Disk
}
fn default_spacing() -> f64 {
    TWO_SIXTH
}
fn default_initial_shape() -> InitialShape {
    InitialShape::Flat
}
fn default_seed() -> u64 {
    1
}
fn default_fold_radius() -> f64 {
    0.475
}
fn default_wca_epsilon() -> f64 {
    100.0
}
fn one() -> f64 {
    1.0
}
fn default_skin() -> f64 {
    0.3
}
fn default_hole_model() -> HoleModel {
    HoleModel::Discrete
}
fn default_quadrature() -> usize {
    24
}

impl MdSpec {
    /// Steps for the tip to move `z` (sigma) at `velocity`.
    pub fn steps_for(&self, z: f64) -> u64 {
        (z / (self.velocity * self.dt)).ceil().max(1.0) as u64
    }
    /// The run's length: `steps`, else the steps to `max_z`.
    pub fn total_steps(&self) -> crate::Result<u64> {
        match (self.steps, self.max_z) {
            (Some(n), _) => Ok(n as u64),
            (None, Some(z)) => Ok(self.steps_for(z)),
            (None, None) => Err(crate::Error::invalid("md.steps", "missing", "md.steps, md.max_z or --steps must end the run")),
        }
    }
}

impl HoleSpec {
    /// Ring spacing: the given one, or 0.05 d.
    pub fn ring_spacing(&self, d: f64) -> f64 {
        self.spacing.unwrap_or(0.05 * d)
    }
    /// Ring vertices: `count`, or `round(2 pi R_h / spacing)`.
    pub fn ring_count(&self, d: f64) -> usize {
        self.count.unwrap_or_else(|| crate::mesh::ring::ring_count(self.radius, self.ring_spacing(d)))
    }
}
