//! A peridynamic bed on the grid fluid, both advanced in the same RK3 sub-stages (Dalla Barba
//! & Picano 2020). Sub-stage s:
//!
//! 1. the fluid's predicted velocity u*;
//! 2. the immersed-boundary forcing with the bed's free surface particles as markers, at
//!    their current positions and with their own velocities;
//! 3. the fluid's projection;
//! 4. normal probes from the same particles give the fluid's tractions, applied to them as
//!    body force densities τ/Δs (a surface particle carries the traction of its Δs² face);
//! 5. the bed's sub-stage; if bonds broke, the surface is detected again, so that particles a
//!    crack exposes become markers.
//!
//! Fixed particles are the rigid wall, not markers. A marker's volume is Δs³ (its face Δs²
//! times the grid spacing at Δs = Δx, Breugem's ΔV = A Δx).

use super::fluid::{Fluid, RK3};
use super::ibm::{Ibm, Markers};
use super::normal_probe::traction;
use crate::peri::bed::Bed;
use crate::peri::surface::{self, Dim, Surface};

pub struct BedCoupling {
    pub ibm: Ibm,
    pub surface: Surface,
    /// Free surface particles: markers and probe roots.
    pub markers: Vec<usize>,
    /// ρ_f [kg/m³]: the fluid's pressure and viscosity are per unit density.
    pub fluid_density: f64,
    /// Traction on each marker of the last sub-stage [Pa].
    pub traction: Vec<[f64; 3]>,
    /// Bonds broken so far (counted from both ends).
    pub broken: usize,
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
            traction: Vec::new(),
            broken: 0,
        };
        c.refresh(bed);
        Ok(c)
    }

    /// Surface detection and the marker list from the current bonds.
    pub fn refresh(&mut self, bed: &Bed) {
        self.surface = surface::detect_smoothed(bed, Dim::Three);
        let fixed = bed.fixed();
        self.markers = (fixed..bed.len())
            .filter(|&i| self.surface.on_surface[i])
            .collect();
    }

    /// The markers at the bed's current state.
    pub fn marker_set(&self, bed: &Bed) -> Markers {
        let vol = bed.spec.spacing.powi(3);
        Markers {
            x: self.markers.iter().map(|&i| bed.position(i)).collect(),
            v: self.markers.iter().map(|&i| bed.v[i]).collect(),
            volume: vec![vol; self.markers.len()],
        }
    }

    /// One coupled RK3 step of size dt; returns the bonds broken in it.
    pub fn step(&mut self, fluid: &mut Fluid, bed: &mut Bed, dt: f64) -> usize {
        let mut broke = 0;
        for s in 0..RK3.len() {
            fluid.predict_stage(s, dt);
            let mk = self.marker_set(bed);
            self.ibm.force(fluid, &mk, s, dt);
            fluid.project_stage(s, dt);
            let rho = self.fluid_density;
            let inv = 1.0 / bed.spec.spacing;
            self.traction = self
                .markers
                .iter()
                .zip(&mk.x)
                .zip(&mk.v)
                .map(|((&i, x), v)| {
                    traction(fluid, *x, self.surface.normal[i], *v).map(|t| rho * t)
                })
                .collect();
            for (&i, t) in self.markers.iter().zip(&self.traction) {
                bed.body_force[i] = t.map(|c| c * inv);
            }
            let b = bed.stage(s, dt);
            if b > 0 {
                for &i in &self.markers {
                    bed.body_force[i] = [0.0; 3];
                }
                self.refresh(bed);
                broke += b;
            }
        }
        self.broken += broke;
        broke
    }

    /// −ρ_f Σ_l F̄_l ΔV_l: the force the fluid exerts on the bed through the forcing, averaged
    /// over the sub-stages of the last step ([`Ibm::step_force`]) [N].
    pub fn ibm_force_on_bed(&self, bed: &Bed) -> [f64; 3] {
        let vol = bed.spec.spacing.powi(3);
        let mut f = [0.0; 3];
        for g in &self.ibm.step_force {
            for q in 0..3 {
                f[q] -= self.fluid_density * g[q] * vol;
            }
        }
        f
    }
}
