//! Contact as a driver interaction: liquid particles of one part against the facets of
//! another, as velocity impulses between the first half kick and the drift, and the screening
//! of SPH pair forces across the surface before every force evaluation.

use super::{BoxIndex, FacetIndex, Facets, Nodes, Points, detect_in, lagrange, penalty, sides_in};
use crate::scene::schema::ContactMethod;
use crate::sim::part::{ContactSurface, Interaction, Part};

pub struct SurfaceContact {
    pub name: String,
    /// Index of the part with the contact points (slaves).
    pub points: usize,
    /// Index of the part with the contact surface (master).
    pub surface: usize,
    pub method: ContactMethod,
    /// Gauss–Seidel sweeps (lagrange).
    pub iterations: usize,
    /// s in k = s m*/Δt² (penalty).
    pub stiffness: f64,
    inv_mass: Vec<f64>,
    force_p: Vec<[f64; 3]>,
    force_n: Vec<[f64; 3]>,
    /// Active contacts of the last step.
    pub active: usize,
    /// Hold the liquid at the shell's mid-surface (particle radius off it) instead of its
    /// faces.
    pub mid_surface: bool,
    /// Whether this surface's side labels replace those another surface gave. False for a
    /// surface round the liquid (channel walls): next to the junction the membrane's labels
    /// must win, whatever the order of the contacts, or a pair across the membrane could take
    /// the walls' common inner side.
    pub screen_overrides: bool,
    /// Remove a touching particle's acceleration into the surface from the drift's predicted
    /// velocity ([`hold_predicted`]).
    pub hold: bool,
    /// The surface stands in for the liquid's kernel support it cuts off ([`super::mirror`]).
    pub mirror: bool,
    plane_kernel: Option<super::mirror::PlaneKernel>,
    /// The surface's facet grid, shared by the screening and kept across steps; the mirror
    /// and the detection keep their own, fitted to their reach.
    pub index: FacetIndex,
    pub mirror_index: BoxIndex,
    pub detect_index: FacetIndex,
    scratch_liquid: Vec<i8>,
    scratch_wall: Vec<i8>,
}

impl SurfaceContact {
    pub fn new(name: String, points: usize, surface: usize, method: ContactMethod) -> Self {
        SurfaceContact {
            name,
            points,
            surface,
            method,
            iterations: 20,
            stiffness: 0.1,
            inv_mass: Vec::new(),
            force_p: Vec::new(),
            force_n: Vec::new(),
            active: 0,
            mid_surface: false,
            screen_overrides: true,
            hold: false,
            mirror: false,
            plane_kernel: None,
            index: FacetIndex::new(FacetIndex::SKIN),
            mirror_index: BoxIndex::new(),
            detect_index: FacetIndex::new(FacetIndex::SKIN),
            scratch_liquid: Vec::new(),
            scratch_wall: Vec::new(),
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

impl Interaction for SurfaceContact {
    fn name(&self) -> &str {
        &self.name
    }

    fn apply(&mut self, parts: &mut [Box<dyn Part>], dt: f64) {
        let (pp, sp) = pair(parts, self.points, self.surface);
        let (Some(pts), Some(mut surf)) = (pp.contact_points(), sp.contact_surface()) else {
            return;
        };
        self.inv_mass.clear();
        self.inv_mass.extend(pts.mass.iter().map(|m| 1.0 / m));
        let facets = Facets {
            tris: surf.tris,
            active: surf.active,
            half_thickness: if self.mid_surface {
                0.0
            } else {
                surf.half_thickness
            },
        };
        // The mirror's pressure acts before the constraint, which then only catches what is
        // left; its compression uses the velocities the drift will use.
        let mirrored = if self.mirror {
            let kernel = self.plane_kernel.get_or_insert_with(|| {
                super::mirror::PlaneKernel::new(&pts.kernel, pts.kernel_radius, 2.0 * pts.radius)
            });
            let pairs = super::mirror::wetted(
                super::mirror::pairs(
                    &mut self.mirror_index,
                    pts.x,
                    surf.x,
                    &facets,
                    kernel,
                    pts.radius,
                ),
                pts.x,
                pts.radius,
                pts.kernel_radius,
            );
            super::mirror::push(
                &pairs,
                pts.p,
                pts.rho,
                pts.fluid,
                pts.p_floor,
                &pts.rho_floor,
                pts.mass,
                pts.v,
                pts.a,
                surf.tris,
                surf.v,
                surf.inv_mass,
                dt,
            );
            pairs
        } else {
            Vec::new()
        };
        match self.method {
            ContactMethod::Lagrange => {
                // Search as far as a pair can close during the drift (twice, for margin).
                let reach = 2.0 * dt * (max_speed(pts.v) + max_speed(surf.v));
                let contacts = detect_in(
                    &mut self.detect_index,
                    pts.x,
                    pts.radius,
                    surf.x,
                    &facets,
                    reach,
                    true,
                );
                self.active = contacts.len();
                let mut slaves = Points {
                    x: pts.x,
                    v: pts.v,
                    inv_mass: &self.inv_mass,
                };
                let mut masters = Nodes {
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
                if self.hold {
                    hold_predicted(&contacts, pts.a, pts.radius);
                }
            }
            ContactMethod::Penalty => {
                // Only penetrating pairs carry force; the impulse dt f closes the fraction s
                // of the penetration per step.
                let contacts = detect_in(
                    &mut self.detect_index,
                    pts.x,
                    pts.radius,
                    surf.x,
                    &facets,
                    0.0,
                    false,
                );
                self.active = contacts.iter().filter(|c| c.gap < 0.0).count();
                self.force_p.clear();
                self.force_p.resize(pts.x.len(), [0.0; 3]);
                self.force_n.clear();
                self.force_n.resize(surf.x.len(), [0.0; 3]);
                penalty(
                    &contacts,
                    &self.inv_mass,
                    surf.inv_mass,
                    &facets,
                    self.stiffness / (dt * dt),
                    &mut self.force_p,
                    &mut self.force_n,
                );
                for c in &contacts {
                    let p = c.particle as usize;
                    for q in 0..3 {
                        pts.v[p][q] += dt * self.force_p[p][q] * self.inv_mass[p];
                    }
                }
                for (a, f) in self.force_n.iter().enumerate() {
                    for q in 0..3 {
                        surf.v[a][q] += dt * f[q] * surf.inv_mass[a][q];
                    }
                }
                if self.hold {
                    hold_predicted(&contacts, pts.a, pts.radius);
                }
            }
        }
        bound_nodes(&pts.bounds, &mut surf, dt);
        super::mirror::compress(
            &mirrored,
            pts.p,
            pts.c,
            pts.fluid,
            pts.p_floor,
            &pts.rho_floor,
            pts.mass,
            pts.v,
            pts.a,
            pts.rho,
            surf.tris,
            surf.v,
            surf.inv_mass,
            dt,
        );
    }

    fn before_forces(&mut self, parts: &mut [Box<dyn Part>]) {
        self.before_forces_impl(parts);
    }
}

/// A particle the surface holds does not accelerate into it: the drift predicts the
/// end-of-step velocity v + dt/2 a that the density rate and the viscosity see, and with the
/// push towards the surface left in, a particle at rest on it would seem to move into it,
/// away from its neighbours, and its density (then the pressure the surface carries) would
/// fall step after step. The component of `a` into the surface is removed for every touching
/// contact (gap at most [`super::TOUCHING`] of the particle radius); the kick after the next force
/// evaluation uses the new accelerations, so the motion itself is the contact's.
fn hold_predicted(contacts: &[super::Contact], a: &mut [[f64; 3]], radius: f64) {
    for c in contacts {
        if c.gap > super::TOUCHING * radius {
            continue;
        }
        let ap = &mut a[c.particle as usize];
        let an: f64 = (0..3).map(|q| ap[q] * c.normal[q]).sum();
        if an < 0.0 {
            for q in 0..3 {
                ap[q] -= an * c.normal[q];
            }
        }
    }
}

/// Keeps the free translations of the surface's nodes inside the tanks that hold the liquid.
fn bound_nodes(bounds: &[crate::sph::system::Tank<3>], surf: &mut ContactSurface, dt: f64) {
    for t in bounds {
        for (a, (x, v)) in surf.x.iter().zip(surf.v.iter_mut()).enumerate() {
            let inv = surf.inv_mass[a];
            if inv.iter().any(|&m| m > 0.0) {
                let held = *v;
                t.limit_velocity(x, v, dt);
                for q in 0..3 {
                    if inv[q] == 0.0 {
                        v[q] = held[q];
                    }
                }
            }
        }
    }
}

impl SurfaceContact {
    fn before_forces_impl(&mut self, parts: &mut [Box<dyn Part>]) {
        let (pp, sp) = pair(parts, self.points, self.surface);
        let (Some(screen), Some(surf)) = (pp.screening(), sp.contact_surface()) else {
            return;
        };
        let facets = Facets {
            tris: surf.tris,
            active: surf.active,
            half_thickness: surf.half_thickness,
        };
        screen.liquid_side.resize(screen.liquid_x.len(), 0);
        screen.wall_side.resize(screen.wall_x.len(), 0);
        let tol = screen.over_tolerance;
        if self.screen_overrides {
            sides_in(
                &mut self.index,
                screen.liquid_x,
                surf.x,
                &facets,
                screen.band,
                Some(tol),
                screen.liquid_side,
            );
            sides_in(
                &mut self.index,
                screen.wall_x,
                surf.x,
                &facets,
                screen.band,
                None,
                screen.wall_side,
            );
            return;
        }
        for (x, out, scratch, over) in [
            (
                screen.liquid_x,
                &mut *screen.liquid_side,
                &mut self.scratch_liquid,
                Some(tol),
            ),
            (
                screen.wall_x,
                &mut *screen.wall_side,
                &mut self.scratch_wall,
                None,
            ),
        ] {
            scratch.clear();
            scratch.resize(x.len(), 0);
            sides_in(
                &mut self.index,
                x,
                surf.x,
                &facets,
                screen.band,
                over,
                scratch,
            );
            for (o, &n) in out.iter_mut().zip(scratch.iter()) {
                if *o == 0 {
                    *o = n;
                }
            }
        }
    }
}
