//! What the driver asks of a part, phase by phase.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::scene::schema::Probe;

/// Why a run cannot go on, with the particles (or elements) at fault.
#[derive(Debug, Clone)]
pub struct Failure {
    pub kind: FailureKind,
    pub message: String,
    /// Indices (in the part's current order) of the offending items.
    pub items: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailureKind {
    NotFinite,
    LeftDomain,
    StepCollapse,
    Unphysical,
}

/// Sums over a part at one instant, reduced in fixed chunks so they do not depend on the
/// thread count.
#[derive(Debug, Clone, Copy)]
pub struct Globals {
    pub kinetic: f64,
    pub potential: f64,
    pub mass: f64,
    pub max_pressure: f64,
    pub max_speed: f64,
}

impl Globals {
    /// Neutral element of [`Globals::combine`].
    pub const EMPTY: Globals = Globals {
        kinetic: 0.0,
        potential: 0.0,
        mass: 0.0,
        max_pressure: f64::NEG_INFINITY,
        max_speed: 0.0,
    };

    pub fn combine(self, o: Globals) -> Globals {
        Globals {
            kinetic: self.kinetic + o.kinetic,
            potential: self.potential + o.potential,
            mass: self.mass + o.mass,
            max_pressure: self.max_pressure.max(o.max_pressure),
            max_speed: self.max_speed.max(o.max_speed),
        }
    }
}

/// What has left the run through outflow faces since its start (the `outflow_*` columns of
/// `globals.csv`); momentum has three components, z is 0 in 2-D.
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outflow {
    pub count: u64,
    pub mass: f64,
    pub momentum: [f64; 3],
    /// Kinetic and stored energy (as `globals.csv` counts them) carried out.
    pub energy: f64,
}

/// Wall time spent per phase of the step.
#[derive(Debug, Clone, Default)]
pub struct Timers {
    pub neighbours: Duration,
    pub walls: Duration,
    pub forces: Duration,
    pub update: Duration,
    /// Pressure Poisson solves of a grid fluid.
    pub poisson: Duration,
    pub probes: Duration,
    pub output: Duration,
    pub checkpoint: Duration,
    /// An immersed boundary's forcing passes (a bed's held interior included).
    pub ibm_forcing: Duration,
    /// The normal probes on an immersed bed.
    pub normal_probes: Duration,
    /// An immersed bed's sub-stages (its bond pass).
    pub bed: Duration,
    /// Its erosion and surface re-detection after broken bonds.
    pub bed_surface: Duration,
}

impl Timers {
    /// Adds the time since `start` to one phase and returns now, to chain phases.
    pub fn lap(slot: &mut Duration, start: Instant) -> Instant {
        let now = Instant::now();
        *slot += now - start;
        now
    }

    pub fn rows(&self) -> [(&'static str, Duration); 12] {
        [
            ("neighbour search", self.neighbours),
            ("wall extrapolation", self.walls),
            ("forces", self.forces),
            ("time update", self.update),
            ("pressure Poisson", self.poisson),
            ("probes", self.probes),
            ("output", self.output),
            ("checkpoint", self.checkpoint),
            ("IBM forcing", self.ibm_forcing),
            ("normal probes", self.normal_probes),
            ("bed sub-stages", self.bed),
            ("bed surface", self.bed_surface),
        ]
    }
}

/// One line of the summary printed before a run (and by `rupture check`).
#[derive(Debug, Clone)]
pub struct Description {
    pub name: String,
    pub kind: String,
    pub count: usize,
    pub detail: String,
}

/// Point set another part can push on (contact slaves): SPH particles in 3-D.
pub struct ContactPoints<'a> {
    pub x: &'a [[f64; 3]],
    pub v: &'a mut [[f64; 3]],
    /// Accelerations of the last force evaluation: the drift predicts the end-of-step
    /// velocity from them.
    pub a: &'a mut [[f64; 3]],
    pub mass: &'a [f64],
    /// Pressure of the last force evaluation.
    pub p: &'a [f64],
    /// Sound speed at that density (a mirror's second-order compression energy).
    pub c: &'a [f64],
    /// Density, which a mirror's rate advances.
    pub rho: &'a mut [f64],
    /// Per point, its liquid's index in `rho_floor`.
    pub fluid: &'a [u16],
    /// The cavitation floor's pressure (−∞ without a floor): a point at it has cavitated.
    pub p_floor: f64,
    /// Per liquid, the floor's density (0 without a floor): a cavitated point's p/ρ is taken
    /// at no less than that density, as the SPH momentum equation takes its p/ρ².
    pub rho_floor: Vec<f64>,
    /// The points' smoothing kernel W(r) and its support radius (a mirroring surface
    /// integrates it over planes once).
    pub kernel: Box<dyn Fn(f64) -> f64 + 'a>,
    pub kernel_radius: f64,
    /// Contact radius of a point (half the particle spacing).
    pub radius: f64,
    /// Fixed tanks around the points: they bound the surface's nodes too.
    pub bounds: Vec<crate::sph::system::Tank<3>>,
}

/// Triangle surface other parts are pushed by (contact masters): shell or membrane facets.
pub struct ContactSurface<'a> {
    pub x: &'a [[f64; 3]],
    pub v: &'a mut [[f64; 3]],
    /// 1/m per node and global translation; 0 where that translation is fixed or prescribed.
    pub inv_mass: &'a [[f64; 3]],
    pub tris: &'a [[u32; 3]],
    /// False for facets of eroded elements.
    pub active: &'a [bool],
    pub half_thickness: f64,
}

/// Liquid and wall particles whose pair forces a surface may screen (SPH in 3-D): their
/// positions and side labels (0: no side; pairs of opposite sides do not interact).
pub struct Screening<'a> {
    pub liquid_x: &'a [[f64; 3]],
    pub liquid_side: &'a mut Vec<i8>,
    pub wall_x: &'a [[f64; 3]],
    pub wall_side: &'a mut Vec<i8>,
    /// Reach of a pair force (the kernel radius).
    pub band: f64,
    /// How far beside a facet a liquid particle still counts as over it.
    pub over_tolerance: f64,
}

/// A body of the scene, advanced by the driver with the global explicit step:
/// `kick(dt)` (first half kick), interactions (velocity impulses), `drift(dt)`, `forces()`,
/// `correct(dt)` (second half kick).
pub trait Part: Send {
    fn name(&self) -> &str;
    /// What the part built, one entry per scene part it holds.
    fn describe(&self) -> Vec<Description>;
    /// Items advanced each step (particles, elements).
    fn count(&self) -> usize;
    fn memory_bytes(&self) -> usize;
    /// Computes the rates of the initial state.
    fn init(&mut self, timers: &mut Timers) -> Result<(), Failure>;
    /// Largest stable step of the current state (safety factor included).
    fn stable_dt(&self) -> f64;
    /// First half kick: v += dt/2 a.
    fn kick(&mut self, dt: f64);
    /// Drift with the (possibly contact-corrected) half-step velocities: x += dt v.
    fn drift(&mut self, dt: f64);
    fn forces(&mut self, timers: &mut Timers) -> Result<(), Failure>;
    fn correct(&mut self, dt: f64);
    /// Non-finite values, items outside the domain, unphysical states.
    fn check(&self) -> Result<(), Failure>;
    /// The columns this part gives for a probe, or None if the probe is not about it.
    fn probe(&self, probe: &Probe) -> Option<Vec<(String, f64)>>;
    fn globals(&self) -> Globals;
    /// The volume Σ m/ρ of each liquid of the part, by liquid part name (the `volume.*`
    /// columns of `globals.csv`); the same names in the same order at every call.
    fn liquid_volumes(&self) -> Vec<(String, f64)> {
        Vec::new()
    }
    /// What left through outflow faces, for a part that has them.
    fn outflow(&self) -> Option<Outflow> {
        None
    }
    /// Writes one frame; returns the file names (relative to `dir`) for the .pvd collection.
    fn write_frame(&self, dir: &Path, frame: usize) -> std::io::Result<Vec<String>>;
    /// Writes the part's own result files (running statistics, their plots) at every output
    /// time, whether or not VTK frames are written.
    fn write_results(&self, _dir: &Path) -> std::io::Result<()> {
        Ok(())
    }
    /// Writes the offending items and the whole state; returns the files written.
    fn write_failure(&self, dir: &Path, failure: &Failure) -> std::io::Result<Vec<String>>;
    /// Mean interaction partners per item, for throughput figures (pair interactions/s).
    fn mean_neighbours(&self) -> Option<f64> {
        None
    }
    /// The part's points as contact slaves, if it has any (3-D only).
    fn contact_points(&mut self) -> Option<ContactPoints<'_>> {
        None
    }
    /// The part's surface as contact master, if it has one.
    /// Pair forces a surface can screen, reset to "no side" at every drift.
    fn screening(&mut self) -> Option<Screening<'_>> {
        None
    }
    fn contact_surface(&mut self) -> Option<ContactSurface<'_>> {
        None
    }
    /// Whether the driver may advance the part with several substeps inside the global step
    /// when its stable step is smaller than the other parts' (see `sim::subcycle`): true for
    /// parts whose only coupling is through the velocity impulses of [`Interaction::apply`].
    fn subcycles(&self) -> bool {
        false
    }
    /// Before each step of [`crate::sim::Simulation::run`]: whether the driver records the
    /// probes or an output (frames, result files) at the step's end. A part may then skip work
    /// whose results only those read; without the call (a caller stepping on its own) it must
    /// assume they are read.
    fn before_step(&mut self, _recorded: bool) {}
    /// Sub-stages of the part's own Runge–Kutta scheme; 0 (the default) for parts advanced
    /// by the kick–drift–kick phases. A scene holding a staged part is advanced stage-wise.
    fn stages(&self) -> usize {
        0
    }
    /// Sub-stage `s` of a step of size `dt`, before the interactions act (a grid fluid's
    /// predicted velocity).
    fn stage_predict(&mut self, _s: usize, _dt: f64, _timers: &mut Timers) -> Result<(), Failure> {
        Ok(())
    }
    /// Sub-stage `s`, after the interactions (a grid fluid's projection).
    fn stage_correct(&mut self, _s: usize, _dt: f64, _timers: &mut Timers) -> Result<(), Failure> {
        Ok(())
    }
    /// For tests and tools that need the concrete part.
    fn as_any(&self) -> &dyn std::any::Any;
    /// The concrete part, mutable, for interactions that drive two parts of known kinds.
    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        None
    }
    fn save(&self) -> Vec<u8>;
    fn load(&mut self, bytes: &[u8]) -> Result<(), String>;
}

/// An effect between parts applied by the driver every step (contact impulses).
pub trait Interaction: Send {
    fn name(&self) -> &str;
    /// Velocity impulses between the first half kick and the drift of every part.
    fn apply(&mut self, parts: &mut [Box<dyn Part>], dt: f64);
    /// Before every force evaluation: after the drift, and once before the first.
    fn before_forces(&mut self, _parts: &mut [Box<dyn Part>]) {}
    /// In every sub-stage of a staged scene, between the parts' predict and correct (an
    /// immersed-boundary forcing before the projection).
    fn stage(&mut self, _parts: &mut [Box<dyn Part>], _s: usize, _dt: f64) {}
    /// In every sub-stage of a staged scene, after the parts' correct (a solid advanced from
    /// the fluid's projected state).
    fn after_stage(&mut self, _parts: &mut [Box<dyn Part>], _s: usize, _dt: f64) {}
    /// Before a failure frame is written: what a frame shows that the interaction computes
    /// only when read (the bed's probed tractions of a step that did not read them).
    fn before_failure(&mut self, _parts: &mut [Box<dyn Part>]) {}
    /// The two parts this interaction joins node to node (a tie): with subcycling they take
    /// the same substeps and the interaction acts again at every substep.
    fn joins(&self) -> Option<[usize; 2]> {
        None
    }
}
