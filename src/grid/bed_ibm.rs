//! `[[interaction]] kind = "ibm"`: a bed part in a grid fluid. In every RK3 sub-stage the
//! driver predicts the fluid, calls [`BedIbm::stage`] (the forcing on u*), projects the fluid,
//! then calls [`BedIbm::after_stage`] (the probed tractions, the bed's sub-stage and its
//! load); see
//! [`super::bed_coupling`].

use super::bed_coupling::BedCoupling;
use super::bed_part::BedPart;
use super::part::{GridPart, LowerWall};
use crate::peri::bed::Bed;
use crate::sim::part::{Interaction, Part};

pub struct BedIbm {
    name: String,
    fluid: usize,
    bed: usize,
}

/// The fluid and the bed, mutably (their indices differ).
fn pair(parts: &mut [Box<dyn Part>], f: usize, b: usize) -> Option<(&mut GridPart, &mut BedPart)> {
    let (fluid, bed) = if f < b {
        let (lo, hi) = parts.split_at_mut(b);
        (&mut lo[f], &mut hi[0])
    } else {
        let (lo, hi) = parts.split_at_mut(f);
        (&mut hi[0], &mut lo[b])
    };
    Some((
        fluid.as_any_mut()?.downcast_mut::<GridPart>()?,
        bed.as_any_mut()?.downcast_mut::<BedPart>()?,
    ))
}

/// The bed as the fluid's lower wall for its channel probe.
fn set_lower_wall(f: &mut GridPart, bed: &Bed, c: &BedCoupling) {
    let (height, shear) = c.lower_wall(bed);
    f.lower_wall = Some(LowerWall { height, shear });
}

impl BedIbm {
    /// Builds the coupling into the bed part; None if the parts are not a grid fluid and a
    /// bed (validation reports that) or the fluid's mesh refuses a delta.
    pub fn new(
        parts: &mut [Box<dyn Part>],
        fluid: usize,
        bed: usize,
        spec: &crate::scene::schema::IbmSpec,
    ) -> Option<Self> {
        if fluid == bed {
            return None;
        }
        let (f, b) = pair(parts, fluid, bed)?;
        let mut c = BedCoupling::new(&f.fluid, &b.bed, spec.iterations, spec.fluid_density).ok()?;
        c.probe_length = spec.probe_length * f.fluid.mesh.dx;
        c.retraction = spec.retraction * f.fluid.mesh.dx;
        b.bed.damping = spec.bed_damping;
        c.integrator = spec.bed_integrator;
        c.interval = spec.bed_interval;
        if !spec.hold_interior || spec.bed_load != c.load {
            c.hold_interior = spec.hold_interior;
            c.load = spec.bed_load;
            c.set_interior(&b.bed);
            c.measure_inside(&f.fluid, &b.bed);
        }
        set_lower_wall(f, &b.bed, &c);
        b.coupling = Some(c);
        Some(BedIbm {
            name: format!("ibm {}–{}", spec.between[0], spec.between[1]),
            fluid,
            bed,
        })
    }
}

impl Interaction for BedIbm {
    fn name(&self) -> &str {
        &self.name
    }

    fn apply(&mut self, _parts: &mut [Box<dyn Part>], _dt: f64) {}

    fn stage(&mut self, parts: &mut [Box<dyn Part>], s: usize, dt: f64) {
        if let Some((f, b)) = pair(parts, self.fluid, self.bed)
            && let Some(c) = &mut b.coupling
        {
            c.force_stage(&mut f.fluid, &mut b.bed, s, dt);
        }
    }

    fn after_stage(&mut self, parts: &mut [Box<dyn Part>], s: usize, dt: f64) {
        if let Some((f, b)) = pair(parts, self.fluid, self.bed) {
            // The statistics of the fluid's next step read this step's lower wall.
            if s == 2
                && f.may_sample_next()
                && let Some(c) = &mut b.coupling
            {
                c.tractions_read = true;
            }
            b.solid_stage(&f.fluid, s, dt);
            if s == 2
                && let Some(c) = &b.coupling
            {
                set_lower_wall(f, &b.bed, c);
            }
        }
    }

    fn before_failure(&mut self, parts: &mut [Box<dyn Part>]) {
        if let Some((f, b)) = pair(parts, self.fluid, self.bed)
            && let Some(c) = &mut b.coupling
        {
            c.probe_if_unread(&f.fluid, &b.bed);
        }
    }
}
