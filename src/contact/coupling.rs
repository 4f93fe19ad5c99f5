//! Contact as a driver interaction: liquid particles of one part against the facets of
//! another, by Lagrange-multiplier impulses between the first half kick and the drift.

use super::{Facets, Points, detect, lagrange};
use crate::sim::part::{Interaction, Part};

pub struct LagrangeContact {
    pub name: String,
    /// Index of the part with the contact points (slaves).
    pub points: usize,
    /// Index of the part with the contact surface (master).
    pub surface: usize,
    pub iterations: usize,
    inv_mass: Vec<f64>,
    /// Active contacts of the last step.
    pub active: usize,
}

impl LagrangeContact {
    pub fn new(name: String, points: usize, surface: usize, iterations: usize) -> Self {
        LagrangeContact {
            name,
            points,
            surface,
            iterations,
            inv_mass: Vec::new(),
            active: 0,
        }
    }
}

/// Two distinct elements of a slice, mutably.
fn pair<T>(v: &mut [T], a: usize, b: usize) -> (&mut T, &mut T) {
    assert_ne!(a, b, "contact between a part and itself");
    if a < b {
        let (lo, hi) = v.split_at_mut(b);
        (&mut lo[a], &mut hi[0])
    } else {
        let (lo, hi) = v.split_at_mut(a);
        (&mut hi[0], &mut lo[b])
    }
}

fn max_speed(v: &[[f64; 3]]) -> f64 {
    v.iter()
        .map(|v| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt())
        .fold(0.0, f64::max)
}

impl Interaction for LagrangeContact {
    fn name(&self) -> &str {
        &self.name
    }

    fn apply(&mut self, parts: &mut [Box<dyn Part>], dt: f64) {
        let (pp, sp) = pair(parts, self.points, self.surface);
        let (Some(pts), Some(surf)) = (pp.contact_points(), sp.contact_surface()) else {
            return;
        };
        self.inv_mass.clear();
        self.inv_mass.extend(pts.mass.iter().map(|m| 1.0 / m));
        // Search as far as a pair can close during the drift (twice, for margin).
        let reach = 2.0 * dt * (max_speed(pts.v) + max_speed(surf.v));
        let facets = Facets {
            tris: surf.tris,
            active: surf.active,
            half_thickness: surf.half_thickness,
        };
        let contacts = detect(pts.x, pts.radius, surf.x, &facets, reach);
        self.active = contacts.len();
        let mut slaves = Points {
            x: pts.x,
            v: pts.v,
            inv_mass: &self.inv_mass,
        };
        let mut masters = Points {
            x: surf.x,
            v: surf.v,
            inv_mass: surf.inv_mass,
        };
        lagrange(
            &contacts,
            &mut slaves,
            &mut masters,
            &facets,
            dt,
            self.iterations,
        );
    }
}
