//! A peridynamic bed on the grid fluid, both advanced in the same RK3 sub-stages (Dalla Barba
//! & Picano 2020). Sub-stage s:
//!
//! 1. the fluid's predicted velocity u*;
//! 2. the immersed-boundary forcing with the bed's free surface particles as markers, at
//!    their current positions and with their own velocities ([`BedCoupling::force_stage`]);
//! 3. the fluid's projection;
//! 4. normal probes from the same particles give the fluid's tractions (the wall-stress
//!    statistics), applied to them as body force densities τ/Δs (a surface particle carries
//!    the traction of its Δs² face) when the bed is loaded by the probes ([`BedLoad`]); with
//!    the load by the forcing only the statistics read them, and they are probed in the last
//!    sub-stage of a step whose tractions are read ([`BedCoupling::tractions_read`]);
//! 5. the bed's sub-stage, then, when the bed is loaded by the forcing, each particle's
//!    velocity takes the momentum the forcing of the sub-stage took from it with the
//!    internal-fluid correction ([`BedLoad::Forcing`]); if bonds broke, particles left
//!    without a bond are eroded
//!    ([`Bed::detach_loose`]) and the surface is detected again near the particles that lost
//!    bonds ([`surface::redetect_smoothed`]), so that particles a crack exposes become
//!    markers and eroded ones stop being markers (4 and 5: [`BedCoupling::solid_stage`]).
//!
//! The cells of the particles below the markers (interior and fixed particles, not eroded) are
//! held at the particles' velocity in every pass of the forcing ([`super::bed_interior`]), so
//! no flow passes through the bed. Fixed particles are the rigid wall, not markers. A
//! marker's volume is its face Δs² times the grid spacing (Breugem's ΔV = A Δx; (ΔxΔyΔz)^⅓
//! for unequal sides), Δs³ at Δs = Δx.
//!
//! **The bed's load.** The probed tractions, applied explicitly, make an added-mass-type
//! partitioned scheme that amplifies the motion of a light, soft bed a little in every step
//! (docs/ibm.md, "Coupling stability"). The default load is instead the forcing's own
//! reaction, as for resolved rigid particles (Uhlmann 2005; Breugem 2012, eq. 15): in
//! sub-stage s, a free particle p of mass m_p = ρ_s Δs³ gains
//!
//!   m_p Δv_p = −ρ_f [Σ_l∈p F_l ΔV_l c_sΔt (1 − h_l) + Σ_n∈p (v_p − u*_n) ΔV]
//!              + ρ_f [(Σ_n∈p u_n ΔV)^s − (Σ_n∈p u_n ΔV)^(s−1)],
//!
//! the first bracket the momentum its markers' passes and its held points gave the fluid:
//! h_l is the share of marker l's spreading that lands on held points (its stencil's weights
//! summed over them), which the next pass sets back, so its particle keeps only the rest,
//! and u*_n a held point's velocity before the first pass (the later sets take back only that
//! spill, booked on the markers' particles instead of the held ones'; the total is the same);
//! the second the change of the momentum of the fluid inside it (its held points, or the
//! points of a marker's cell behind its surface), after the projections of this sub-stage
//! and of the previous one, so that the bed pays only for the fluid outside. Over the bed
//! this is the momentum that crossed its surface; the pressure of this sub-stage's
//! projection enters through the second bracket, the viscous stress through the first.

use std::time::{Duration, Instant};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::bed_interior::{self, Interior};
use super::fluid::{Fluid, RK3};
use super::ibm::{Ibm, Markers};
use super::mesh::Mesh;
use super::normal_probe::{PROBE_CELLS, traction_with_length};
use crate::peri::bed::Bed;
use crate::peri::surface::{self, Dim, Surface};

/// What loads the bed (the `ibm` key `bed_load`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BedLoad {
    /// The reaction of the immersed boundary's forcing with the internal-fluid correction.
    #[default]
    Forcing,
    /// The normal probes' tractions, explicit.
    Probe,
}

/// How the bed is advanced (the `ibm` key `bed_integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BedIntegrator {
    /// The fluid's RK3: a force pass in each sub-stage (the study's scheme).
    #[default]
    Rk3,
    /// Velocity Verlet over a cycle of [`BedCoupling::interval`] fluid steps: one force pass
    /// per cycle, the fluid's load kicking the bed and the bed drifting in each sub-stage (see
    /// [`BedCoupling::solid_stage`]).
    Verlet,
}

/// Where the Verlet bed stands in its cycle of k fluid steps (the `ibm` key `bed_interval`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct VerletCycle {
    /// Fluid steps done in the current cycle (0: the next step opens one).
    pub steps: usize,
    /// Their time, Σ Δt [s].
    pub elapsed: f64,
    /// K̂ = kΔt₀, the cycle's length the opening kick ½K̂ a_n assumed [s].
    pub planned: f64,
}

pub struct BedCoupling {
    pub ibm: Ibm,
    pub load: BedLoad,
    pub integrator: BedIntegrator,
    /// k: the Verlet bed's force pass comes once per k fluid steps (1 with RK3).
    pub interval: usize,
    /// The Verlet bed's place in its cycle of `interval` steps.
    pub cycle: VerletCycle,
    /// The bed's accelerations are those of its current state (the Verlet bed's opening kick
    /// needs them; false until the first force pass).
    pub primed: bool,
    pub surface: Surface,
    /// Free surface particles that are not eroded: markers and probe roots.
    pub markers: Vec<usize>,
    /// ρ_f [kg/m³]: the fluid's pressure and viscosity are per unit density.
    pub fluid_density: f64,
    /// Normal-probe length l_p [m] (default 2Δx).
    pub probe_length: f64,
    /// Markers sit this far inside the bed, along −n̂, from the surface particles [m]
    /// (default 0): a direct-forcing wall lies about a third of a cell outside its markers,
    /// so a retraction of that size puts the effective wall at the particles, where the
    /// probes start (Breugem 2012's retraction, r_d = 0.3Δx).
    pub retraction: f64,
    /// Traction on each marker [Pa]: with the load by the probes of the last sub-stage; with
    /// the load by the forcing of the last sub-stage of the last step whose tractions were
    /// read, and empty after a step that was not.
    pub traction: Vec<[f64; 3]>,
    /// Whether the current step's tractions are read (frames, probes, the wall-stress and the
    /// channel's statistics). With the load by the forcing nothing else needs them, so they
    /// are probed in the last sub-stage of such a step only. Back to true after every step:
    /// the driver clears it before a step whose tractions it will not read.
    pub tractions_read: bool,
    /// Bonds broken so far (counted from both ends).
    pub broken: usize,
    /// ΔV of a marker [m³].
    pub marker_volume: f64,
    /// Hold the bed's interior at its velocity (default true; false leaves the fluid under
    /// the markers free, as a surface-only immersed boundary).
    pub hold_interior: bool,
    /// The held grid points, rebuilt with the markers.
    pub interior: Interior,
    /// Per component and particle: the momentum over density the forcing of the current
    /// sub-stage gave the fluid [m⁴/s] (the load by the forcing).
    gain: [Vec<f64>; 3],
    /// Per particle: Σ u_n ΔV over the fluid inside it after the last projection [m⁴/s]
    /// (None until measured on the current interior; zero for the fixed particles, whose
    /// load no one reads).
    pub inside: Option<Vec<[f64; 3]>>,
    /// The markers of the current sub-stage (positions and velocities at its start).
    stage_markers: Markers,
    /// The fluid's mesh and y periodicity, for rebuilding the held points.
    mesh: Mesh,
    y_periodic: bool,
    /// Wall time of the coupling's phases since the last reset (`rupture bench --grid-bed`).
    pub times: CouplingTimes,
}

/// Wall time of the coupling's phases, summed over sub-stages.
#[derive(Debug, Clone, Copy, Default)]
pub struct CouplingTimes {
    /// The forcing passes, the held interior's included.
    pub forcing: Duration,
    /// The normal probes' tractions.
    pub probes: Duration,
    /// The bed's sub-stages (its force pass).
    pub solid: Duration,
    /// Erosion, surface detection and the held interior's rebuild after bonds broke.
    pub surface: Duration,
    /// Within the forcing: the markers' positions and the load's per-particle sums, outside
    /// [`Ibm::force_holding`] (whose parts are [`Ibm::times`]).
    pub markers: Duration,
    /// Within the bed's sub-stages: the load by the forcing, the fluid's momentum inside the
    /// bed and the kick ([`BedLoad::Forcing`]), with the Verlet bed's drift that follows it.
    pub kick: Duration,
    /// Within the bed's sub-stages: the bond-force passes ([`Bed::compute_forces`]).
    pub bonds: Duration,
    /// The bond-force passes counted in `bonds`.
    pub passes: usize,
}

/// Particles per parallel job of the passes over the bed.
const PARTICLES_PER_JOB: usize = 4096;

/// The fluid's velocity components and its cell volume ΔV (what the momentum inside the bed
/// sums).
fn fields_and_cell(fluid: &Fluid) -> ([&[f64]; 3], f64) {
    let m = &fluid.mesh;
    (
        [&fluid.u[..], &fluid.v[..], &fluid.w[..]],
        m.dx * m.dy * m.dzf[1],
    )
}

/// The grid spacing a marker's face is thickened by: Δx on cubic cells, else (ΔxΔyΔz)^⅓.
fn grid_spacing(fluid: &Fluid) -> f64 {
    let m = &fluid.mesh;
    let (dx, dy, dz) = (m.dx, m.dy, m.dzf[1]);
    if dx == dy && dy == dz {
        dx
    } else {
        (dx * dy * dz).cbrt()
    }
}

impl BedCoupling {
    pub fn new(
        fluid: &Fluid,
        bed: &Bed,
        iterations: usize,
        fluid_density: f64,
    ) -> Result<Self, String> {
        let ibm = Ibm::new(&fluid.mesh, iterations)?;
        let mut c = BedCoupling {
            ibm,
            surface: Surface::default(),
            markers: Vec::new(),
            fluid_density,
            probe_length: PROBE_CELLS * fluid.mesh.dx,
            retraction: 0.0,
            traction: Vec::new(),
            tractions_read: true,
            broken: 0,
            marker_volume: bed.spec.spacing.powi(2) * grid_spacing(fluid),
            hold_interior: true,
            interior: Interior::default(),
            load: BedLoad::default(),
            integrator: BedIntegrator::default(),
            interval: 1,
            cycle: VerletCycle::default(),
            primed: false,
            gain: Default::default(),
            inside: None,
            stage_markers: Markers::default(),
            mesh: fluid.mesh.clone(),
            y_periodic: bed_interior::y_periodic(fluid),
            times: CouplingTimes::default(),
        };
        c.refresh(bed);
        c.measure_inside(fluid, bed);
        Ok(c)
    }

    /// The fluid's momentum inside each particle, the start of the internal-fluid
    /// correction's difference (the load by the forcing only).
    pub fn measure_inside(&mut self, fluid: &Fluid, bed: &Bed) {
        self.inside = (self.load == BedLoad::Forcing).then(|| {
            let (fields, cell) = fields_and_cell(fluid);
            let fixed = bed.fixed();
            let mut inside = vec![[0.0; 3]; bed.len()];
            inside[fixed..]
                .par_chunks_mut(PARTICLES_PER_JOB)
                .enumerate()
                .for_each(|(b, chunk)| {
                    let from = fixed + b * PARTICLES_PER_JOB;
                    for (q, m) in chunk.iter_mut().enumerate() {
                        *m = self.interior.momentum_of(fields, cell, from + q);
                    }
                });
            inside
        });
    }

    /// Surface detection over the whole bed and the marker list from the current bonds.
    pub fn refresh(&mut self, bed: &Bed) {
        bed.take_cracked();
        self.surface = surface::detect_smoothed(bed, Dim::Three);
        self.set_markers(bed);
    }

    /// Surface detection near the particles that lost bonds since the last detection, and
    /// the marker list; returns the particles whose normal was recomputed.
    pub fn redetect(&mut self, bed: &Bed) -> usize {
        let cracked = bed.take_cracked();
        let near = surface::redetect_smoothed(bed, Dim::Three, &mut self.surface, &cracked);
        self.set_markers(bed);
        near
    }

    /// The marker list from the surface flags (free, on the surface, not eroded) and the
    /// held interior below them.
    pub fn set_markers(&mut self, bed: &Bed) {
        let fixed = bed.fixed();
        self.markers = (fixed..bed.len())
            .filter(|&i| self.surface.on_surface[i] && !bed.detached[i])
            .collect();
        self.set_interior(bed);
    }

    /// Rebuilds the held points (none unless `hold_interior`) and, for the load by the
    /// forcing, the measured ones; the fluid inside is to be measured again.
    pub fn set_interior(&mut self, bed: &Bed) {
        let forcing = self.load == BedLoad::Forcing;
        self.interior = if self.hold_interior || forcing {
            let normals = forcing.then_some(&self.surface.normal[..]);
            let (m, yp) = (&self.mesh, self.y_periodic);
            Interior::build_with(m, yp, bed, &self.markers, normals, self.hold_interior)
        } else {
            Interior::default()
        };
        // With the load by the forcing and the interior held, the forcing sums the markers'
        // stencils over the held points: the share of their spreading those take back.
        if forcing && self.hold_interior {
            let flags = &mut self.ibm.held_flags;
            self.interior.held_flags(self.mesh.len(), flags);
        } else {
            self.ibm.held_flags = Default::default();
        }
        self.inside = None;
    }

    /// The markers at the bed's current state.
    pub fn marker_set(&self, bed: &Bed) -> Markers {
        let mut m = Markers::default();
        self.marker_set_into(bed, &mut m);
        m
    }

    /// [`BedCoupling::marker_set`] into `out`, its allocations kept.
    fn marker_set_into(&self, bed: &Bed, out: &mut Markers) {
        let r = self.retraction;
        let n = &self.surface.normal;
        let at = |i: usize| {
            let x = bed.position(i);
            if r == 0.0 {
                x
            } else {
                std::array::from_fn(|q| x[q] - r * n[i][q])
            }
        };
        out.x.clear();
        out.x.extend(self.markers.iter().map(|&i| at(i)));
        out.v.clear();
        out.v.extend(self.markers.iter().map(|&i| bed.v[i]));
        out.volume.clear();
        out.volume.resize(self.markers.len(), self.marker_volume);
    }

    /// The forcing of sub-stage s on the fluid's predicted velocity (between
    /// [`Fluid::predict_stage`] and [`Fluid::project_stage`]).
    pub fn force_stage(&mut self, fluid: &mut Fluid, bed: &mut Bed, s: usize, dt: f64) {
        if self.integrator == BedIntegrator::Verlet && s == 0 && self.cycle.steps == 0 {
            let t = Instant::now();
            if !self.primed {
                let broke = bed.compute_forces();
                self.primed = true;
                self.times.bonds += t.elapsed();
                self.times.passes += 1;
                self.times.solid += t.elapsed();
                if broke > 0 {
                    self.after_breaks(fluid, bed, broke);
                }
            }
            let t = Instant::now();
            // The cycle's length as if its k steps were all this one's (k = 1: exactly Δt).
            self.cycle.planned = self.interval as f64 * dt;
            bed.kick(0.5 * self.cycle.planned);
            self.times.solid += t.elapsed();
        }
        let bed = &*bed;
        let t0 = Instant::now();
        let mut mk = std::mem::take(&mut self.stage_markers);
        self.marker_set_into(bed, &mut mk);
        self.stage_markers = mk;
        let forcing = self.load == BedLoad::Forcing;
        for g in &mut self.gain {
            if forcing && g.len() == bed.len() {
                g.par_chunks_mut(PARTICLES_PER_JOB)
                    .for_each(|c| c.fill(0.0));
            } else {
                g.clear();
                if forcing {
                    g.resize(bed.len(), 0.0);
                }
            }
        }
        self.times.markers += t0.elapsed();
        self.ibm.measure_slip = s == RK3.len() - 1 && self.tractions_read;
        if self.interior.is_empty() {
            self.ibm.force(fluid, &self.stage_markers, s, dt);
        } else {
            let interior = &self.interior;
            let mut gain = forcing.then_some(&mut self.gain);
            let planes = interior.planes(&fluid.mesh);
            // Only the first set books its change on the held points' particles: the later
            // ones take back what the markers spread there, which their particles keep.
            let mut hold = |f: &mut Fluid, within: Option<&[std::ops::Range<usize>; 3]>| {
                let first = within.is_none();
                let per_particle = gain.as_deref_mut().filter(|_| first);
                interior.hold(f, bed, per_particle, within)
            };
            self.ibm
                .force_holding(fluid, &self.stage_markers, Some((&mut hold, planes)), s, dt);
        }
        if forcing {
            let t = Instant::now();
            let cdt = (RK3[s].0 + RK3[s].1) * dt;
            let mk = &self.stage_markers;
            // h: the share of each marker's spreading that landed on held points, where the
            // next pass's hold took it back (Σ of its stencil's weights over them; none
            // without a held interior): its particle gave the fluid outside only the rest.
            let spill = self.ibm.held_share();
            let it = self.markers.iter().zip(&self.ibm.force).zip(&mk.volume);
            for (((&i, f), vol), h) in it.zip(spill) {
                for q in 0..3 {
                    self.gain[q][i] += f[q] * cdt * vol * (1.0 - h[q]);
                }
            }
            self.times.markers += t.elapsed();
        }
        self.times.forcing += t0.elapsed();
    }

    /// After the projection of sub-stage s: the probed tractions on the markers (with the load
    /// by the forcing in the last sub-stage of a step whose tractions are read only), the
    /// bed's sub-stage, erosion and a new surface if bonds broke. Returns the bonds broken.
    ///
    /// With [`BedIntegrator::Verlet`] the bed's sub-stage is the fluid's load (the kick of the
    /// load by the forcing, or the probed tractions averaged over the cycle with the
    /// sub-stages' weights c_sΔt/K̂) and a drift u += c_s Δt v; the bond forces are evaluated
    /// once per cycle of k = [`BedCoupling::interval`] steps, at the end of its k-th step,
    /// and kick the velocity by ½K a there and at the next cycle's start (K = Σ Δt over the
    /// cycle; see [`BedCoupling::close_cycle`]). The markers of a sub-stage sit where the bed
    /// has drifted to by the sub-stage's start and move with its velocity then, so the
    /// forcing and the bed's motion agree; the fluid's momentum goes to the bed as in the RK3
    /// scheme, in full.
    pub fn solid_stage(&mut self, fluid: &Fluid, bed: &mut Bed, s: usize, dt: f64) -> usize {
        let t0 = Instant::now();
        let inv = 1.0 / bed.spec.spacing;
        let forcing = self.load == BedLoad::Forcing;
        let last = s == RK3.len() - 1;
        if !forcing || (last && self.tractions_read) {
            self.traction = self.probe(fluid, bed, &self.stage_markers.v);
        } else {
            self.traction.clear();
        }
        if last {
            self.tractions_read = true;
        }
        let verlet = self.integrator == BedIntegrator::Verlet;
        let cs = RK3[s].0 + RK3[s].1;
        if !forcing {
            // The sub-stage's weight in the cycle's mean (c_s when k = 1: Δt/K̂ is then 1).
            let w = cs * (dt / self.cycle.planned);
            let opens = s == 0 && self.cycle.steps == 0;
            for (&i, t) in self.markers.iter().zip(&self.traction) {
                let b = &mut bed.body_force[i];
                if !verlet {
                    *b = t.map(|c| c * inv);
                } else {
                    if opens {
                        *b = [0.0; 3];
                    }
                    for q in 0..3 {
                        b[q] += w * t[q] * inv;
                    }
                }
            }
        }
        let t1 = Instant::now();
        self.times.probes += t1 - t0;
        let broke = if verlet {
            if forcing {
                self.kick(fluid, bed, Some(cs * dt));
            } else {
                bed.drift(cs * dt);
            }
            if s == RK3.len() - 1 {
                bed.time += dt;
                self.cycle.steps += 1;
                self.cycle.elapsed += dt;
                if self.cycle.steps >= self.interval {
                    self.close_cycle(bed)
                } else {
                    0
                }
            } else {
                0
            }
        } else {
            let t = Instant::now();
            let broke = bed.stage(s, dt);
            self.times.bonds += t.elapsed();
            self.times.passes += 1;
            if forcing {
                self.kick(fluid, bed, None);
            }
            broke
        };
        self.primed = true;
        self.times.solid += t1.elapsed();
        if broke > 0 {
            self.after_breaks(fluid, bed, broke);
        }
        broke
    }

    /// The end of the Verlet bed's cycle: the force pass at the drifted positions (bonds
    /// break here) and the closing kick ½K a_{n+1}, K the cycle's time. Where the fluid's
    /// step changed within the cycle, K differs from the opening kick's K̂: a_n's kick is
    /// made up to ½K a_n first, and the probed load's mean (weights c_sΔt/K̂) rescaled by
    /// K̂/K, so that each force acts for its share of the cycle. Returns the bonds broken.
    fn close_cycle(&mut self, bed: &mut Bed) -> usize {
        let t = Instant::now();
        let VerletCycle {
            elapsed, planned, ..
        } = std::mem::take(&mut self.cycle);
        if elapsed != planned {
            bed.kick(0.5 * (elapsed - planned));
            if self.load == BedLoad::Probe {
                let r = planned / elapsed;
                for &i in &self.markers {
                    bed.body_force[i] = bed.body_force[i].map(|b| b * r);
                }
            }
        }
        let broke = bed.compute_forces();
        self.times.bonds += t.elapsed();
        self.times.passes += 1;
        bed.kick(0.5 * elapsed);
        broke
    }

    /// Erosion and a new surface near the particles that lost bonds.
    fn after_breaks(&mut self, fluid: &Fluid, bed: &mut Bed, broke: usize) {
        let t = Instant::now();
        for &i in &self.markers {
            bed.body_force[i] = [0.0; 3];
        }
        bed.detach_loose();
        self.redetect(bed);
        self.measure_inside(fluid, bed);
        self.broken += broke;
        self.times.surface += t.elapsed();
    }

    /// The probed tractions on the markers, each probe starting at its particle (not at a
    /// retracted marker: the bed has not moved since the forcing) and moving with the
    /// markers' velocity `v` [Pa].
    fn probe(&self, fluid: &Fluid, bed: &Bed, v: &[[f64; 3]]) -> Vec<[f64; 3]> {
        let (rho, lp) = (self.fluid_density, self.probe_length);
        self.markers
            .par_iter()
            .zip(v)
            .map(|(&i, v)| {
                let x = bed.position(i);
                let n = self.surface.normal[i];
                traction_with_length(fluid, x, n, *v, lp).map(|t| rho * t)
            })
            .collect()
    }

    /// The tractions of a step that did not read them (empty after it), probed at the
    /// current state with the particles' velocities: what a failure frame shows.
    pub fn probe_if_unread(&mut self, fluid: &Fluid, bed: &Bed) {
        if self.traction.is_empty() && !self.markers.is_empty() {
            let v: Vec<[f64; 3]> = self.markers.iter().map(|&i| bed.v[i]).collect();
            self.traction = self.probe(fluid, bed, &v);
        }
    }

    /// The load by the forcing: each free particle's velocity change of the sub-stage, from
    /// the momentum its markers and held points gave the fluid and the change of the fluid's
    /// momentum inside it since the last projection (the module's formula); with `drift`
    /// = Some(h) the Verlet bed's drift u += h v follows in the same pass (as
    /// [`Bed::drift`], on every free particle).
    fn kick(&mut self, fluid: &Fluid, bed: &mut Bed, drift: Option<f64>) {
        let t = Instant::now();
        let n = bed.len();
        let (fields, cell) = fields_and_cell(fluid);
        let scale = self.fluid_density / (bed.spec.material.density * bed.spec.spacing.powi(3));
        let (interior, gain, fixed) = (&self.interior, &self.gain, bed.fixed());
        let measured = self.inside.is_some();
        let inside = self.inside.get_or_insert_with(|| vec![[0.0; 3]; n]);
        let detached = &bed.detached;
        // In chunks of particles with plain loops inside: a per-particle parallel iterator
        // costs as much again here, where each particle sums a few points only.
        let job = PARTICLES_PER_JOB;
        inside[fixed..]
            .par_chunks_mut(job)
            .zip(bed.v[fixed..].par_chunks_mut(job))
            .zip(bed.u[fixed..].par_chunks_mut(job))
            .enumerate()
            .for_each(|(b, ((inside, vs), us))| {
                let from = fixed + b * job;
                let it = inside.iter_mut().zip(vs.iter_mut()).zip(us.iter_mut());
                for (q, ((before, v), u)) in it.enumerate() {
                    let i = from + q;
                    let now = interior.momentum_of(fields, cell, i);
                    if !detached[i] {
                        let change = if measured {
                            std::array::from_fn(|q| now[q] - before[q])
                        } else {
                            [0.0; 3]
                        };
                        for q in 0..3 {
                            v[q] += scale * (change[q] - gain[q][i]);
                        }
                    }
                    *before = now;
                    if let Some(h) = drift {
                        for q in 0..3 {
                            u[q] += h * v[q];
                        }
                    }
                }
            });
        self.times.kick += t.elapsed();
    }

    /// One coupled RK3 step of size dt; returns the bonds broken in it.
    pub fn step(&mut self, fluid: &mut Fluid, bed: &mut Bed, dt: f64) -> usize {
        let mut broke = 0;
        for s in 0..RK3.len() {
            fluid.predict_stage(s, dt);
            self.force_stage(fluid, bed, s, dt);
            fluid.project_stage(s, dt);
            broke += self.solid_stage(fluid, bed, s, dt);
        }
        broke
    }

    /// −ρ_f (Σ_l F̄_l ΔV_l + Σ_n F̄_n ΔV): the force the fluid exerts on the bed through the
    /// forcing of the markers and of the held interior, averaged over the sub-stages of the
    /// last step ([`Ibm::step_force`], [`Ibm::held_step_force`]) [N].
    pub fn ibm_force_on_bed(&self) -> [f64; 3] {
        let held = self.held_force_on_bed();
        let vol = self.marker_volume;
        let mut f = held;
        for g in &self.ibm.step_force {
            for q in 0..3 {
                f[q] -= self.fluid_density * g[q] * vol;
            }
        }
        f
    }

    /// Σ over the bed's particles of the momentum over density the forcing of the last
    /// sub-stage gave the fluid, as the load by the forcing books it [m⁴/s] (zeros with the
    /// load by the probes).
    pub fn stage_gain(&self) -> [f64; 3] {
        self.gain.each_ref().map(|g| g.iter().sum())
    }

    /// The held interior's share of [`BedCoupling::ibm_force_on_bed`] [N].
    pub fn held_force_on_bed(&self) -> [f64; 3] {
        self.ibm.held_step_force.map(|g| -self.fluid_density * g)
    }

    /// The bed as the channel's lower wall: the mean height of the markers' particles (with
    /// retracted markers the effective wall, where the probes start) [m] and the mean
    /// probed x traction over ρ_f [m²/s²] (τ_zx of a flat bed; 0 before the first probe).
    pub fn lower_wall(&self, bed: &Bed) -> (f64, f64) {
        let n = self.markers.len().max(1) as f64;
        let z = self
            .markers
            .iter()
            .map(|&i| bed.position(i)[2])
            .sum::<f64>()
            / n;
        let nt = self.traction.len().max(1) as f64;
        let tau = self.traction.iter().map(|t| t[0]).sum::<f64>() / nt;
        (z, tau / self.fluid_density)
    }
}
