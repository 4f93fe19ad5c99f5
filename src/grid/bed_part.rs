//! The peridynamic bed as a part of the driver (`[[part]] kind = "bed"`): advanced in the RK3
//! sub-stages of the grid fluid it is coupled to by an `ibm` interaction
//! ([`super::bed_ibm::BedIbm`]), with the erosion accounting, probes, frames and checkpoints.
//!
//! Erosion: a free particle that has lost every bond is eroded ([`Bed::detach_loose`]): it
//! leaves the bed's volume and the marker set and is frozen where it came loose (kept in the
//! frames with `eroded = 1`). The bed's volume is V(t) = (free particles not eroded) Δs³, the
//! eroded fraction E(t) = (V(0) − V(t))/V(0) and the erosion rate e(t) its gain over a window
//! (Dalla Barba & Picano write e = d/dt[(V(t) − V(0))/V(0)] and E = ∫e dt with V the eroded
//! volume; with V the bed's volume both change sign, and the columns give the positive
//! figures).

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::bed_coupling::{BedCoupling, BedIntegrator, VerletCycle};
use super::fluid::Fluid;
use super::wall_stress::{WallStress, shear_strength};
use crate::output::vtk::{Field, FieldData, PointCloud, write_polydata};
use crate::peri::Pmb;
use crate::peri::bed::{Bed, BedState};
use crate::peri::surface::Surface;
use crate::scene::Scene;
use crate::scene::schema::{BedPart as Spec, Material, Part as ScenePart, Probe};
use crate::sim::part::{Description, Failure, FailureKind, Globals, Part, Timers};

/// Bond-updates per second of the bed's force pass for the cost estimate of `rupture check`
/// (`rupture bench --peri`, 2 threads on the project's 2-core machine: 2.7e8).
pub const BED_RATE: f64 = 2.7e8;

/// Step safety factor on the bed's RK3 or Verlet bound (the fluid's Courant number plays
/// this role); with a Verlet cycle of k steps, on the cycle's length kΔt.
pub const SAFETY: f64 = 0.9;

pub struct BedPart {
    name: String,
    pub bed: Bed,
    /// Set by the `ibm` interaction when the scene is built.
    pub coupling: Option<BedCoupling>,
    /// (time, eroded count) at the end of every step that eroded particles, from (0, 0).
    history: Vec<(f64, u32)>,
    /// Free particles at the start: V(0) = free Δs³.
    free: usize,
    breakable: bool,
    /// The wall shear that breaks a bond at s₀ in simple shear, τ_c = 2 G s₀ [Pa]
    /// (infinite for bonds that never break).
    pub strength: f64,
    /// The scene's output interval: the wall-stress files are numbered by t over it.
    output_interval: f64,
}

#[derive(Serialize, Deserialize)]
struct State {
    bed: BedState,
    history: Vec<(f64, u32)>,
    surface: Option<Surface>,
    /// The fluid's momentum inside the particles after the last projection (the load by
    /// the forcing's internal-fluid correction starts from it).
    inside: Option<Vec<[f64; 3]>>,
    /// The Verlet bed's cycle and whether its saved accelerations are those of its last force
    /// pass (false from an RK3 bed: a Verlet restart of it evaluates the forces first).
    cycle: VerletCycle,
    primed: bool,
}

/// One part per `[[part]] kind = "bed"` of a validated scene.
pub fn build(scene: &Scene) -> Vec<Box<dyn Part>> {
    scene
        .parts
        .iter()
        .filter_map(|p| match p {
            ScenePart::Bed(s) => BedPart::new(scene, s).map(|b| Box::new(b) as Box<dyn Part>),
            _ => None,
        })
        .collect()
}

impl BedPart {
    /// None where the scene was not validated (a material missing).
    pub fn new(scene: &Scene, s: &Spec) -> Option<Self> {
        let Some(Material::Peri(m)) = scene.material(&s.material) else {
            return None;
        };
        let horizon = s.horizon * s.spacing;
        let g0 = m.fracture_energy.unwrap_or(1.0);
        let mut pmb = Pmb::solid_3d_from_youngs(m.young, g0, horizon, m.density);
        if m.fracture_energy.is_none() {
            pmb = pmb.unbreakable();
        }
        let bed = Bed::new(crate::scene::bed_validate::spec(s, pmb)).ok()?;
        let free = bed.len() - bed.fixed();
        let strength = shear_strength(pmb.c, horizon, pmb.s0);
        Some(BedPart {
            name: s.name.clone(),
            bed,
            coupling: None,
            history: vec![(0.0, 0)],
            free,
            breakable: m.fracture_energy.is_some(),
            strength,
            output_interval: scene.run.output_interval,
        })
    }

    /// Eroded particles so far.
    pub fn eroded(&self) -> usize {
        self.history.last().map_or(0, |h| h.1 as usize)
    }

    fn volume_of(&self, particles: usize) -> f64 {
        particles as f64 * self.bed.spec.spacing.powi(3)
    }

    /// E at time t: the eroded count of the last step that ended at or before t.
    fn eroded_fraction_at(&self, t: f64) -> f64 {
        let k = self.history.partition_point(|h| h.0 <= t);
        let n = if k == 0 { 0 } else { self.history[k - 1].1 };
        n as f64 / self.free.max(1) as f64
    }

    /// e(t) over the window [max(0, t − w), t].
    pub fn erosion_rate(&self, w: f64) -> f64 {
        let t = self.bed.time;
        let from = (t - w).max(0.0);
        if t <= from {
            return 0.0;
        }
        let e_from = if from > 0.0 {
            self.eroded_fraction_at(from)
        } else {
            0.0
        };
        (self.eroded_fraction_at(t) - e_from) / (t - from)
    }

    /// Moves the coupling's phase times into the driver's timers.
    fn drain_times(&mut self, timers: &mut Timers) {
        if let Some(c) = &mut self.coupling {
            let t = std::mem::take(&mut c.times);
            timers.ibm_forcing += t.forcing;
            timers.normal_probes += t.probes;
            timers.bed += t.solid;
            timers.bed_surface += t.surface;
        }
    }

    /// The ibm interaction's half of sub-stage s after the fluid's projection: tractions, the
    /// bed's sub-stage, erosion; at the last sub-stage the erosion history.
    pub fn solid_stage(&mut self, fluid: &Fluid, s: usize, dt: f64) {
        if let Some(c) = &mut self.coupling {
            c.solid_stage(fluid, &mut self.bed, s, dt);
        }
        if s == 2 {
            let n = self.bed.detached_count() as u32;
            if n != self.eroded() as u32 {
                self.history.push((self.bed.time, n));
            }
        }
    }

    fn write_particles(&self, path: &Path) -> std::io::Result<()> {
        let b = &self.bed;
        let x: Vec<[f64; 3]> = (0..b.len()).map(|i| b.position(i)).collect();
        let damage = b.damage();
        let eroded: Vec<i32> = b.detached.iter().map(|&d| i32::from(d)).collect();
        let mut marker = vec![0i32; b.len()];
        let mut traction = vec![[0.0; 3]; b.len()];
        if let Some(c) = &self.coupling {
            for (k, &i) in c.markers.iter().enumerate() {
                marker[i] = 1;
                if let Some(t) = c.traction.get(k) {
                    traction[i] = *t;
                }
            }
        }
        write_polydata(
            path,
            &PointCloud {
                points: &x,
                fields: vec![
                    Field::Vector {
                        name: "displacement",
                        data: &b.u,
                    },
                    Field::Vector {
                        name: "velocity",
                        data: &b.v,
                    },
                    Field::Scalar {
                        name: "damage",
                        data: FieldData::F64(&damage),
                    },
                    Field::Scalar {
                        name: "eroded",
                        data: FieldData::I32(&eroded),
                    },
                    Field::Scalar {
                        name: "marker",
                        data: FieldData::I32(&marker),
                    },
                    Field::Vector {
                        name: "traction",
                        data: &traction,
                    },
                ],
            },
        )
    }

    /// Statistics of the tractions of the last sub-stage on the markers (None before the
    /// first probe).
    pub fn wall_stress(&self) -> Option<WallStress> {
        let c = self.coupling.as_ref()?;
        WallStress::of(&c.traction, self.strength)
    }
}

impl Part for BedPart {
    fn name(&self) -> &str {
        &self.name
    }

    fn describe(&self) -> Vec<Description> {
        let b = &self.bed;
        let [nx, ny, nz] = b.spec.cells;
        let bonds = b.bond_count();
        let passes = match &self.coupling {
            Some(c) if c.integrator == BedIntegrator::Verlet => 1.0 / c.interval as f64,
            _ => 3.0,
        };
        let coupling = match &self.coupling {
            Some(c) => format!(
                "{} markers, {} forcing passes, probes {:.2} Δx",
                c.markers.len(),
                c.ibm.iterations,
                c.probe_length / (c.marker_volume / b.spec.spacing.powi(2))
            ),
            None => "no fluid".into(),
        };
        vec![Description {
            name: self.name.clone(),
            kind: "bed".into(),
            count: b.len(),
            detail: format!(
                "PMB bed {nx}×{ny}×{nz} of Δs {:.3e} m, {} particles ({} fixed in {} layers), \
                 {bonds} bonds, δ = {:.2} Δs, {}; {coupling}; step {:.3e} s; per step {passes:.3} \
                 force passes, about {:.3} s at {BED_RATE:.1e} bond-updates/s",
                b.spec.spacing,
                b.len(),
                b.fixed(),
                b.spec.fixed_layers,
                b.spec.horizon_ratio,
                if self.breakable {
                    format!(
                        "critical stretch {:.3e}, shear strength 2Gs0 {:.3e} Pa",
                        b.spec.material.s0, self.strength
                    )
                } else {
                    "unbreakable bonds".into()
                },
                self.stable_dt(),
                passes * bonds as f64 / BED_RATE
            ),
        }]
    }

    fn count(&self) -> usize {
        self.bed.len()
    }

    fn memory_bytes(&self) -> usize {
        let n = self.bed.len() as f64;
        let markers = self.coupling.as_ref().map_or(0, |c| c.markers.len()) as f64;
        (Bed::state_bytes(n, self.bed.bond_count() as f64)
            + n * SURFACE_BYTES
            + markers * MARKER_BYTES) as usize
    }

    fn init(&mut self, _timers: &mut Timers) -> Result<(), Failure> {
        self.check()
    }

    fn stable_dt(&self) -> f64 {
        match &self.coupling {
            // A cycle of k steps of at most this each stays within SAFETY × the bound.
            Some(c) if c.integrator == BedIntegrator::Verlet => {
                SAFETY * self.bed.verlet_stable_dt() / c.interval as f64
            }
            _ => SAFETY * self.bed.stable_dt(),
        }
    }

    fn kick(&mut self, _dt: f64) {}

    /// A step not recorded reads no traction (unless the fluid's statistics read them at the
    /// next step: the `ibm` interaction asks, [`GridPart::may_sample_next`]).
    ///
    /// [`GridPart::may_sample_next`]: super::part::GridPart::may_sample_next
    fn before_step(&mut self, recorded: bool) {
        if let Some(c) = &mut self.coupling {
            c.tractions_read = recorded;
        }
    }

    fn drift(&mut self, _dt: f64) {}

    fn forces(&mut self, _timers: &mut Timers) -> Result<(), Failure> {
        Ok(())
    }

    fn correct(&mut self, _dt: f64) {}

    /// Advanced by its `ibm` interaction inside the fluid's sub-stages.
    fn stages(&self) -> usize {
        3
    }

    /// The coupling's phases of the sub-stages since the last call (the interaction has no
    /// timers of its own).
    fn stage_predict(&mut self, _s: usize, _dt: f64, timers: &mut Timers) -> Result<(), Failure> {
        self.drain_times(timers);
        Ok(())
    }

    fn stage_correct(&mut self, _s: usize, _dt: f64, timers: &mut Timers) -> Result<(), Failure> {
        self.drain_times(timers);
        Ok(())
    }

    fn check(&self) -> Result<(), Failure> {
        let bad: Vec<usize> = (0..self.bed.len())
            .filter(|&i| !(self.bed.u[i].iter().chain(&self.bed.v[i])).all(|c| c.is_finite()))
            .collect();
        if bad.is_empty() {
            return Ok(());
        }
        Err(Failure {
            kind: FailureKind::NotFinite,
            message: format!("{} bed particles have a non-finite state", bad.len()),
            items: bad,
        })
    }

    fn probe(&self, probe: &Probe) -> Option<Vec<(String, f64)>> {
        let Probe::Erosion(e) = probe else {
            return None;
        };
        if e.part != self.name {
            return None;
        }
        let eroded = self.eroded();
        let v0 = self.volume_of(self.free);
        let lost = self.volume_of(eroded);
        let w = self.wall_stress();
        let stat = |f: fn(&WallStress) -> f64| w.as_ref().map_or(0.0, f);
        let (markers, slip, force) = match &self.coupling {
            Some(c) => (c.markers.len(), c.ibm.slip_max, c.ibm_force_on_bed()),
            None => (0, 0.0, [0.0; 3]),
        };
        let broken = self.coupling.as_ref().map_or(0, |c| c.broken);
        let cols = [
            ("bed_volume", v0 - lost),
            ("eroded", eroded as f64),
            ("eroded_volume", lost),
            ("eroded_fraction", lost / v0.max(f64::MIN_POSITIVE)),
            ("erosion_rate", self.erosion_rate(e.window)),
            (
                "broken_fraction",
                broken as f64 / self.bed.bond_count().max(1) as f64,
            ),
            ("markers", markers as f64),
            ("shear_mean", stat(|w| w.shear_mean)),
            ("shear_max", stat(|w| w.max_over_mean * w.shear_mean)),
            ("shear_max_over_mean", stat(|w| w.max_over_mean)),
            ("above_strength", stat(|w| w.above)),
            ("strength", self.strength),
            ("normal_mean", stat(|w| w.normal_mean)),
            ("slip_max", slip),
            ("force_x", force[0]),
            ("force_y", force[1]),
            ("force_z", force[2]),
            ("kinetic", self.bed.kinetic_energy()),
        ];
        Some(
            cols.iter()
                .map(|(n, v)| (format!("{}.{n}", e.name), *v))
                .collect(),
        )
    }

    /// Nothing: the grid fluid's sums are per unit density, the bed's energy is in its
    /// erosion probe (`kinetic`).
    fn globals(&self) -> Globals {
        Globals::EMPTY
    }

    fn write_frame(&self, dir: &Path, frame: usize) -> std::io::Result<Vec<String>> {
        let file = format!("{}_{frame:06}.vtp", self.name);
        self.write_particles(&dir.join(&file))?;
        Ok(vec![file])
    }

    /// `NAME_wall_stress_NNNNNN.csv` at every output time (NNNNNN = t over the output
    /// interval, rounded), once the fluid has been probed.
    fn write_results(&self, dir: &Path) -> std::io::Result<()> {
        let Some(w) = self.wall_stress() else {
            return Ok(());
        };
        let k = (self.bed.time / self.output_interval).round() as u64;
        let file = dir.join(format!("{}_wall_stress_{k:06}.csv", self.name));
        crate::output::write_atomic(&file, w.csv().as_bytes())
    }

    fn write_failure(&self, dir: &Path, _failure: &Failure) -> std::io::Result<Vec<String>> {
        let file = format!("failure_{}.vtp", self.name);
        self.write_particles(&dir.join(&file))?;
        Ok(vec![file])
    }

    fn mean_neighbours(&self) -> Option<f64> {
        Some(self.bed.bond_count() as f64 / self.bed.len().max(1) as f64)
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }

    fn save(&self) -> Vec<u8> {
        let s = State {
            bed: self.bed.state(),
            history: self.history.clone(),
            surface: self.coupling.as_ref().map(|c| c.surface.clone()),
            inside: self.coupling.as_ref().and_then(|c| c.inside.clone()),
            cycle: self
                .coupling
                .as_ref()
                .map_or_else(VerletCycle::default, |c| c.cycle),
            primed: self
                .coupling
                .as_ref()
                .is_some_and(|c| c.integrator == BedIntegrator::Verlet && c.primed),
        };
        postcard::to_stdvec(&s).unwrap_or_default()
    }

    fn load(&mut self, bytes: &[u8]) -> Result<(), String> {
        let s: State =
            postcard::from_bytes(bytes).map_err(|e| format!("unreadable bed state: {e}"))?;
        self.bed.set_state(s.bed)?;
        self.history = s.history;
        if let Some(c) = &mut self.coupling {
            // The surface of the last detection (its normals are those of the positions
            // then), not one of the restored positions.
            match s.surface {
                Some(surface) if surface.on_surface.len() == self.bed.len() => {
                    c.surface = surface;
                    c.set_markers(&self.bed);
                }
                _ => c.refresh(&self.bed),
            }
            c.inside = s.inside.filter(|m| m.len() == self.bed.len());
            c.broken = self.bed.broken_count();
            // Mid-cycle, the Verlet bed continues its cycle with the saved accelerations
            // (its opening kick is behind it); at a cycle's end it kicks with them.
            c.cycle = s.cycle;
            c.primed = s.primed;
        }
        Ok(())
    }
}

/// Surface flags and two normals per particle.
pub const SURFACE_BYTES: f64 = 1.0 + 2.0 * 24.0;
/// Per marker: index, position, velocity, volume, traction, forces and the 3 × 27-point
/// stencils of the forcing (indices and weights).
const MARKER_BYTES: f64 = 8.0 + 5.0 * 24.0 + 8.0 + 3.0 * 27.0 * 16.0;
