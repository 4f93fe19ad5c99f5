//! `rupture bench --grid-bed`: the coupled RK3 step of the erosion channel (fluid, immersed
//! boundary with the held interior, normal probes, the PD bed) per phase, next to the
//! fluid-only step on the same grid, interleaved cycle by cycle so that both see the same load.
//!
//! The case is `inputs/channel_erosion.toml` at any size: cubic cells of Δ = H/(n_z − n_b)
//! (H = 2 m the channel above a bed of n_b layers of Δs = Δ, 3 fixed), box n_x Δ × n_y Δ ×
//! n_z Δ, Re_b = 4500 on H, the bed's E/(ρ_f U_b²) = 0.2, ρ_s/ρ_f = 5, G₀/(E H) = 2.6e-5,
//! markers retracted 0.3Δ, 3 forcing passes, a tripped parabola above the bed. The seed's
//! size is 288 × 144 × 108 cells over a 288 × 144 × 14 bed. The bed's bonds do not break
//! (the spin-up's bed: the brittle one breaks its top layer in the impulsive first step,
//! doubling the markers), so every timed step costs the same. The surface detection that runs
//! in each sub-stage that breaks bonds is timed on its own after the rounds: over the whole
//! bed, then near one eroded top particle (what the coupling runs), and the markers' and held
//! interior's rebuild that follows either. With `--bed-verlet --bed-interval k` the timed
//! steps are whole cycles of the multi-rate Verlet bed (one force pass per k steps).
//!
//! Each round times the coupled step twice: reading the tractions every step (the phases
//! are those steps'), and as the case runs it, where the probes run only in the steps whose
//! tractions a probe row or a frame reads, one in [`CASE_PROBE_INTERVAL`]/Δt: those steps
//! are timed unread and the probes of a read step added over that many steps.

use std::fmt;
use std::time::{Duration, Instant};

use super::bed_coupling::{BedCoupling, BedIntegrator};
use super::fluid::{Config, Fluid, Forcing};
use super::part::hash_noise;
use super::{Boundaries, Wall, YBoundary};
use crate::peri::bed::{Bed, BedSpec};
use crate::peri::surface::{self, Dim};
use crate::peri::{Pmb, Quadrature};

/// The erosion case's `probe_interval` (`inputs/channel_erosion.toml`) [s]: the case reads
/// the bed's tractions in one step per this interval.
pub const CASE_PROBE_INTERVAL: f64 = 0.5;

/// The erosion channel's fluid on `cells` over `layers` bed layers, from the tripped
/// parabola above the bed (at rest inside it).
pub fn fluid(cells: [usize; 3], layers: usize) -> Fluid {
    let (h, dx) = height_and_spacing(cells, layers);
    let zb = layers as f64 * dx;
    let lz = cells[2] as f64 * dx;
    let mut f = Fluid::new(Config {
        cells,
        length: [cells[0] as f64 * dx, cells[1] as f64 * dx, lz],
        stretching: 0.0,
        nu: h / 4500.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [Wall::NoSlip([0.0, 0.0]); 2],
        },
        forcing: Forcing::FlowRate(h / lz),
        cfl: 0.95,
    });
    let [nx, ny, _] = cells;
    f.set_velocity(|[x, y, z]| {
        let e = ((z - zb) * (lz - z)).max(0.0) / (h * h);
        let cell = ((z / dx) as u64 * ny as u64 + (y / dx) as u64) * nx as u64 + (x / dx) as u64;
        let n = |c: u64| 0.4 * hash_noise(3 * cell + c);
        [6.0 * e + e * n(0), e * n(1), e * n(2)]
    });
    f
}

/// H = 2 m above the bed and Δ = H/(n_z − n_b).
fn height_and_spacing(cells: [usize; 3], layers: usize) -> (f64, f64) {
    let h = 2.0;
    (h, h / (cells[2] - layers) as f64)
}

/// The erosion case's bed, unbreakable: `cells[0] × cells[1] × layers` particles of the
/// grid spacing, 3 fixed.
pub fn bed(cells: [usize; 3], layers: usize) -> Result<Bed, String> {
    let (h, dx) = height_and_spacing(cells, layers);
    let young = 0.2;
    Bed::new(BedSpec {
        cells: [cells[0], cells[1], layers],
        spacing: dx,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: 3,
        material: Pmb::solid_3d_from_youngs(young, 2.6e-5 * young * h, 3.0 * dx, 5.0).unbreakable(),
        periodic: [true; 2],
        quadrature: Quadrature::Full,
    })
}

/// What `rupture bench --grid-bed` measures: the least time per step over the rounds.
pub struct BedBenchReport {
    pub cells: [usize; 3],
    pub layers: usize,
    pub particles: usize,
    pub bonds: usize,
    pub markers: usize,
    pub held: usize,
    pub rounds: usize,
    pub steps: usize,
    pub threads: usize,
    pub build: Duration,
    /// Seconds per step of the fluid alone, of the coupled step reading the tractions every
    /// step and of the coupled step reading none, per round.
    pub fluid: Vec<f64>,
    pub coupled: Vec<f64>,
    pub unread: Vec<f64>,
    /// Per coupled step over all rounds: tendency, Poisson, correction, forcing, probes,
    /// bed, surface [s].
    pub phases: [f64; 7],
    /// The forcing's parts per coupled step: stencils, interpolation, spreading, held
    /// interior, ghosts, markers and the load's sums; and the load's kick within the bed
    /// phase [s].
    pub forcing_parts: [f64; 7],
    /// Within the bed phase per coupled step: the bond-force passes [s], and the passes per
    /// step.
    pub bond_pass: f64,
    pub passes: f64,
    /// One surface detection over the whole bed [s].
    pub detect_global: f64,
    /// The detection near one eroded top particle [s] and the particles it re-detected.
    pub detect_local: f64,
    pub redetected: usize,
    /// The markers' and the held interior's rebuild [s].
    pub rebuild: f64,
    pub broken: usize,
    pub load: Option<String>,
    /// The bed advanced by velocity Verlet with a force pass per this many steps (else by
    /// the fluid's RK3).
    pub verlet: Option<usize>,
    /// The step [s] and whether the bed's bound set it (else the fluid's).
    pub dt: f64,
    pub bed_limited: bool,
}

fn min(v: &[f64]) -> f64 {
    v.iter().copied().fold(f64::INFINITY, f64::min)
}

/// The middle value (the mean of the two middle ones for an even count; 0 for none).
fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => 0.0,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

impl fmt::Display for BedBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [nx, ny, nz] = self.cells;
        writeln!(
            f,
            "grid fluid {nx}×{ny}×{nz} over a PD bed {nx}×{ny}×{} ({} particles, {} bonds, \
             {} markers, {} held points), {} rounds of {} RK3 steps on {} threads, the bed by {}",
            self.layers,
            self.particles,
            self.bonds,
            self.markers,
            self.held,
            self.rounds,
            self.steps,
            self.threads,
            match self.verlet {
                Some(1) => "velocity Verlet (one force pass per step)".to_string(),
                Some(k) => format!("velocity Verlet (one force pass per {k} steps)"),
                None => "the fluid's RK3".to_string(),
            }
        )?;
        writeln!(
            f,
            "  step:                  {:.4e} s (set by the {})",
            self.dt,
            if self.bed_limited { "bed" } else { "fluid" }
        )?;
        writeln!(
            f,
            "  bed build:             {:.2} s",
            self.build.as_secs_f64()
        )?;
        let (fl, co) = (min(&self.fluid), min(&self.coupled));
        let list = |v: &[f64]| {
            v.iter()
                .map(|x| format!("{x:.3}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        writeln!(
            f,
            "  fluid-only step:       {fl:.4} s (rounds: {})",
            list(&self.fluid)
        )?;
        writeln!(
            f,
            "  coupled step, tractions read every step: {co:.4} s (rounds: {})",
            list(&self.coupled)
        )?;
        let read: Vec<f64> = self
            .coupled
            .iter()
            .zip(&self.fluid)
            .map(|(c, f)| c / f)
            .collect();
        writeln!(
            f,
            "  coupled / fluid:       {:.3} (least of each; per round: {}, median {:.3})",
            co / fl,
            list(&read),
            median(&read)
        )?;
        let every = CASE_PROBE_INTERVAL / self.dt;
        let un = min(&self.unread);
        let case = un + self.phases[4] / every;
        let as_case: Vec<f64> = self
            .unread
            .iter()
            .zip(&self.fluid)
            .map(|(c, f)| (c + self.phases[4] / every) / f)
            .collect();
        writeln!(
            f,
            "  coupled step as the case runs it (tractions read one step in {every:.1}, \
             probe_interval {CASE_PROBE_INTERVAL} s): unread step {un:.4} s (rounds: {}) + \
             probes {:.4} s / {every:.1} = {case:.4} s; / fluid {:.3} (per round: {}, median \
             {:.3})",
            list(&self.unread),
            self.phases[4],
            case / fl,
            list(&as_case),
            median(&as_case)
        )?;
        let p = self.phases;
        let sum: f64 = p.iter().sum();
        writeln!(
            f,
            "  coupled step by phase: advection + diffusion {:.4} s, Poisson {:.4} s, \
             correction {:.4} s, forcing {:.4} s, probes {:.4} s, bed {:.4} s, \
             surface {:.4} s (sum {sum:.4} s; mean over all rounds)",
            p[0], p[1], p[2], p[3], p[4], p[5], p[6]
        )?;
        let q = self.forcing_parts;
        writeln!(
            f,
            "  forcing by part:       stencils with the first interpolation {:.4} s, the later \
             interpolations {:.4} s, spreading {:.4} s, \
             held interior {:.4} s, ghosts {:.4} s, markers and the load's sums {:.4} s; the \
             load's kick (in the bed phase) {:.4} s",
            q[0], q[1], q[2], q[3], q[4], q[5], q[6]
        )?;
        let rate = self.bonds as f64 * self.passes / self.bond_pass.max(f64::MIN_POSITIVE);
        writeln!(
            f,
            "  bed by part:           bond-force passes {:.4} s ({:.3} per step, {rate:.3e} \
             bond-updates/s counting both ends of the {} bonds, each evaluated once), the \
             load's kick and drift {:.4} s, the rest (the Verlet kicks, drifts) {:.4} s",
            self.bond_pass,
            self.passes,
            self.bonds,
            q[6],
            p[5] - self.bond_pass - q[6]
        )?;
        writeln!(
            f,
            "  surface detection, whole bed: {:.4} s; near one eroded particle: {:.2e} s ({} \
             particles re-detected); markers + held interior: {:.4} s ({} bonds broke in the \
             timed steps)",
            self.detect_global, self.detect_local, self.redetected, self.rebuild, self.broken
        )?;
        if let Some(l) = &self.load {
            writeln!(f, "  load average           {l}")?;
        }
        Ok(())
    }
}

/// Times `rounds` × `steps` fluid-only steps and as many coupled steps, read and unread,
/// interleaved cycle by cycle (k steps, 1 with the RK3 bed), after a warm-up
/// of one step of the fluid and one Verlet cycle (k steps) or one step of the coupled
/// case, at one step size: the smallest of the fluid's, 0.9 × the bed's RK3 bound and, for a
/// Verlet bed of k steps a force pass, 0.9 × its bound 2/ω_max over k, at the start.
/// `verlet`: Some(k) for the Verlet bed; the timed steps are whole cycles.
pub fn run(
    cells: [usize; 3],
    layers: usize,
    steps: usize,
    rounds: usize,
    verlet: Option<usize>,
) -> Result<BedBenchReport, String> {
    if layers <= 3 || layers + 8 > cells[2] {
        return Err(format!(
            "--bed-layers {layers}: give 4 to {} layers (3 fixed, at least 8 cells above)",
            cells[2].saturating_sub(8)
        ));
    }
    let k = verlet.unwrap_or(1);
    if k == 0 || !steps.is_multiple_of(k) {
        return Err(format!(
            "--steps {steps} with --bed-interval {k}: give a multiple of the interval (whole \
             cycles of the bed)"
        ));
    }
    let t0 = Instant::now();
    let mut bed = bed(cells, layers)?;
    let build = t0.elapsed();
    let mut coupled = fluid(cells, layers);
    let mut alone = fluid(cells, layers);
    let mut c = BedCoupling::new(&coupled, &bed, 3, 1.0)?;
    c.retraction = 0.3 * coupled.mesh.dx;
    if verlet.is_some() {
        c.integrator = BedIntegrator::Verlet;
        c.interval = k;
    }
    let fluid_dt = coupled.stable_dt();
    let mut dt = fluid_dt.min(0.9 * bed.stable_dt());
    if verlet.is_some() {
        dt = dt.min(0.9 * bed.verlet_stable_dt() / k as f64);
    }
    alone.step(dt);
    for _ in 0..k {
        c.step(&mut coupled, &mut bed, dt);
    }
    coupled.times = Default::default();
    c.times = Default::default();
    c.ibm.times = Default::default();
    let broken0 = c.broken;
    let (mut fl, mut co, mut un) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rounds {
        // Cycle by cycle (k steps), the three kinds in turn, so that the machine's speed,
        // which drifts within seconds, weighs on each alike.
        let mut times = [Duration::ZERO; 3];
        for _ in 0..steps / k {
            let t = Instant::now();
            for _ in 0..k {
                alone.step(dt);
            }
            times[0] += t.elapsed();
            let t = Instant::now();
            for _ in 0..k {
                c.step(&mut coupled, &mut bed, dt);
            }
            times[1] += t.elapsed();
            // The same steps unread, left out of the phases (those of the steps read).
            let kept = (coupled.times, c.times, c.ibm.times);
            let t = Instant::now();
            for _ in 0..k {
                c.tractions_read = false;
                c.step(&mut coupled, &mut bed, dt);
            }
            times[2] += t.elapsed();
            (coupled.times, c.times, c.ibm.times) = kept;
        }
        let [a, b, u] = times.map(|t| t.as_secs_f64() / steps as f64);
        fl.push(a);
        co.push(b);
        un.push(u);
    }
    let (markers, held) = (c.markers.len(), c.interior.len());
    // After the timed steps, on the deformed bed: a global detection, then one top particle
    // (mid-bed) eroded and the local detection the coupling runs after it.
    let t = Instant::now();
    c.surface = surface::detect_smoothed(&bed, Dim::Three);
    let detect_global = t.elapsed().as_secs_f64();
    let t = Instant::now();
    c.set_markers(&bed);
    let rebuild = t.elapsed().as_secs_f64();
    let [bx, by, _] = bed.spec.cells;
    let p = bed.len() - bx * by + bx * (by / 2) + bx / 2;
    for k in bed.range(p) {
        bed.break_bond(p, k);
    }
    bed.detach_loose();
    let t = Instant::now();
    let cracked = bed.take_cracked();
    let redetected = surface::redetect_smoothed(&bed, Dim::Three, &mut c.surface, &cracked);
    let detect_local = t.elapsed().as_secs_f64();
    let n = (rounds * steps) as f64;
    let ft = coupled.times;
    let ct = c.times;
    let phases = [
        ft.tendency,
        ft.poisson,
        ft.correction,
        ct.forcing,
        ct.probes,
        ct.solid,
        ct.surface,
    ]
    .map(|d| d.as_secs_f64() / n);
    let it = c.ibm.times;
    let forcing_parts = [
        it.stencils,
        it.interpolation,
        it.spreading,
        it.holding,
        it.ghosts,
        ct.markers,
        ct.kick,
    ]
    .map(|d| d.as_secs_f64() / n);
    Ok(BedBenchReport {
        cells,
        layers,
        particles: bed.len(),
        bonds: bed.bond_count(),
        markers,
        held,
        rounds,
        steps,
        threads: rayon::current_num_threads(),
        build,
        fluid: fl,
        coupled: co,
        unread: un,
        bond_pass: ct.bonds.as_secs_f64() / n,
        passes: ct.passes as f64 / n,
        phases,
        forcing_parts,
        detect_global,
        detect_local,
        redetected,
        rebuild,
        broken: c.broken - broken0,
        load: crate::bench::load_average(),
        verlet,
        dt,
        bed_limited: dt < fluid_dt,
    })
}
