//! Particle–facet contact: particles are slaves, triangle facets of a surface are masters.
//!
//! Gap g = (x_p − x_c)·n − (r_p + t/2), with x_c = Σ N_a x_a the closest point of the facet,
//! N_a its barycentric weights and n the facet normal turned towards the particle (both faces
//! are contact surfaces). Two enforcements (docs/contact.md):
//! - [`lagrange`]: exact non-penetration by impulses on the velocities after the unconstrained
//!   update: the normal relative velocity w = (v_p − Σ N_a v_a)·n of every active contact is
//!   raised to −max(g, 0)/Δt, so the gap cannot become negative at the next drift. The impulse
//!   P n on the particle is balanced by −P N_a n on the facet nodes (Σ N_a = 1): momentum is
//!   conserved to round-off. Contacts sharing nodes are resolved by projected Gauss–Seidel.
//! - Facet nodes carry one inverse mass per global translation ([`Nodes`]): 0 where the
//!   translation is fixed, so a node held in one direction (a symmetry plane) still moves,
//!   and takes load, in the others. The facet's side of the effective mass along n is then
//!   Σ N_a² n·(M_a⁻¹ n), and its impulse moves only the free components.
//! - [`penalty`]: a force k⟨−g⟩₊ n with k = s m*/Δt², m* the effective mass of the contact, so
//!   the contact never limits the step (s ≈ 0.1).

pub mod coupling;
pub mod facet_grid;
pub mod mirror;

use crate::geom::vec3::{cross, dot, sub};
pub use facet_grid::{BoxIndex, FacetIndex};
use facet_grid::{FacetBoxes, box_distance2, facet_boxes, grown_boxes};

/// A read/write view of a point set: positions, velocities, inverse masses (0 = fixed).
pub struct Points<'a> {
    pub x: &'a [[f64; 3]],
    pub v: &'a mut [[f64; 3]],
    pub inv_mass: &'a [f64],
}

/// A read/write view of the facet nodes: positions, velocities and one inverse mass per
/// global translation (0 where that translation is fixed).
pub struct Nodes<'a> {
    pub x: &'a [[f64; 3]],
    pub v: &'a mut [[f64; 3]],
    pub inv_mass: &'a [[f64; 3]],
}

/// n·(M⁻¹ n) for a diagonal inverse mass M⁻¹ = diag(`inv`).
fn inv_along(inv: &[f64; 3], n: &[f64; 3]) -> f64 {
    n[0] * n[0] * inv[0] + n[1] * n[1] * inv[1] + n[2] * n[2] * inv[2]
}

/// Triangle facets on the nodes of a [`Points`] set. Inactive facets (eroded elements,
/// broken regions) are not contact surfaces.
pub struct Facets<'a> {
    pub tris: &'a [[u32; 3]],
    pub active: &'a [bool],
    /// Half the thickness of the surface (t/2), added to the particle radius.
    pub half_thickness: f64,
}

/// A particle touches a surface when its gap is at most this fraction of its radius: the
/// contact holds it there (`hold`), and the liquid wets the surface for the mirror.
pub const TOUCHING: f64 = 0.1;

/// An active particle–facet pair found by [`detect`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    pub particle: u32,
    pub facet: u32,
    /// Barycentric weights of the closest point.
    pub weights: [f64; 3],
    /// Unit normal from the facet towards the particle.
    pub normal: [f64; 3],
    pub gap: f64,
}

/// Barycentric weights of the point of triangle (a, b, c) closest to p (Ericson, Real-Time
/// Collision Detection, §5.1.5).
pub fn closest_point_weights(p: [f64; 3], a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> [f64; 3] {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let (d1, d2) = (dot(ab, ap), dot(ac, ap));
    if d1 <= 0.0 && d2 <= 0.0 {
        return [1.0, 0.0, 0.0];
    }
    let bp = sub(p, b);
    let (d3, d4) = (dot(ab, bp), dot(ac, bp));
    if d3 >= 0.0 && d4 <= d3 {
        return [0.0, 1.0, 0.0];
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return [1.0 - v, v, 0.0];
    }
    let cp = sub(p, c);
    let (d5, d6) = (dot(ab, cp), dot(ac, cp));
    if d6 >= 0.0 && d5 <= d6 {
        return [0.0, 0.0, 1.0];
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return [1.0 - w, 0.0, w];
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return [0.0, 1.0 - w, w];
    }
    let denom = 1.0 / (va + vb + vc);
    let (v, w) = (vb * denom, vc * denom);
    [1.0 - v - w, v, w]
}

/// The nearest active facet to `xp` among `candidates` within `band`: (facet, distance²,
/// signed distance along the facet normal, squared offset of the closest point from the
/// projection on its plane); of equally near facets the first. A candidate counts when its
/// box grown by `band` holds the point; the candidate nearest to the point by its own box
/// goes first, and a facet whose box is farther than the nearest so far (by more than
/// round-off) cannot be nearer and is skipped, as is one whose box is farther than the band.
/// `near` is scratch space.
///
/// The box's distance is the lower bound because it is cheap (no plane, no square root; the
/// plane's bound it replaces made the scan of a cell's candidates a fifth of the elastic-walls
/// channel's step): the answer is the least (distance², facet) over the facets within the band
/// either way, so the pairs found are the same bit for bit; only the number of exact distances
/// taken changes (the same by axis-aligned walls, where box and plane bounds agree).
fn nearest_facet(
    xp: &[f64; 3],
    nodes: &[[f64; 3]],
    facets: &Facets,
    candidates: &[u32],
    boxes: &[FacetBoxes],
    band: f64,
    near: &mut Vec<(u32, f64)>,
) -> Option<(u32, f64, f64, f64)> {
    let exact = |f: u32| -> Option<(u32, f64, f64, f64)> {
        let [a, b, c] = facets.tris[f as usize].map(|n| nodes[n as usize]);
        let n = cross(sub(b, a), sub(c, a));
        let len = dot(n, n).sqrt();
        if len == 0.0 {
            return None;
        }
        let w = closest_point_weights(*xp, a, b, c);
        let xc: [f64; 3] = std::array::from_fn(|k| w[0] * a[k] + w[1] * b[k] + w[2] * c[k]);
        let rel = sub(*xp, xc);
        let r2 = dot(rel, rel);
        let d = dot(rel, n) / len;
        (r2 <= band * band).then_some((f, r2, d, (r2 - d * d).max(0.0)))
    };
    let slack = 1e-6 * band * band;
    let keep = band * band + slack;
    // The candidates within the band of their own boxes and whose grown boxes hold the
    // point, with their lower bounds, and the one of least bound.
    near.clear();
    let mut seed = (u32::MAX, f64::INFINITY);
    for &f in candidates {
        let b = &boxes[f as usize];
        let lower = box_distance2(xp, &b.tight.0, &b.tight.1);
        if lower > keep {
            continue;
        }
        let (lo, hi) = &b.grown;
        let inside = (xp[0] >= lo[0])
            & (xp[0] <= hi[0])
            & (xp[1] >= lo[1])
            & (xp[1] <= hi[1])
            & (xp[2] >= lo[2])
            & (xp[2] <= hi[2]);
        if !inside {
            continue;
        }
        if lower < seed.1 {
            seed = (f, lower);
        }
        near.push((f, lower));
    }
    if seed.0 == u32::MAX {
        return None;
    }
    let seed = seed.0;
    let mut best = exact(seed);
    for &(f, lower) in near.iter() {
        if f == seed || lower > best.map_or(band * band, |b| b.1) + slack {
            continue;
        }
        if let Some(c) = exact(f)
            && best.is_none_or(|b| c.1 < b.1 || (c.1 == b.1 && c.0 < b.0))
        {
            best = Some(c);
        }
    }
    best
}

/// The side of the surface of every point within `band` of an active facet: +1 on the side
/// of the facet normal (a × b ordering of its nodes), −1 on the other; points farther away
/// keep the value they had. With `over = Some(tol)` a point only gets a side when it lies
/// over the surface, its foot on the nearest facet within `tol` of its projection on the
/// facet's plane: a point beside a hole in the surface, or beyond its edge, keeps its value.
/// SPH pairs of points with opposite sides are screened (the surface separates them).
pub fn sides(
    points: &[[f64; 3]],
    nodes: &[[f64; 3]],
    facets: &Facets,
    band: f64,
    over: Option<f64>,
    out: &mut [i8],
) {
    sides_in(
        &mut FacetIndex::new(0.0),
        points,
        nodes,
        facets,
        band,
        over,
        out,
    );
}

/// As [`sides`], with the facet grid of `index` (kept across calls).
pub fn sides_in(
    index: &mut FacetIndex,
    points: &[[f64; 3]],
    nodes: &[[f64; 3]],
    facets: &Facets,
    band: f64,
    over: Option<f64>,
    out: &mut [i8],
) {
    use rayon::prelude::*;
    let boxes = facet_boxes(nodes, facets, band);
    let grid = index.grid(nodes, facets, band);
    out.par_iter_mut()
        .zip(points.par_iter())
        .with_min_len(1024)
        .for_each_init(Vec::new, |buf, (side, xp)| {
            let near = nearest_facet(xp, nodes, facets, grid.candidates(xp), &boxes, band, buf);
            if let Some((_, _, d, lateral2)) = near
                && over.is_none_or(|tol| lateral2 <= tol * tol)
            {
                *side = if d >= 0.0 { 1 } else { -1 };
            }
        });
}

/// For every point within `band` of the surface and over it (foot within `tol` of the
/// projection), the nearest facet and the side of it the point is on (±1), else None. A point
/// that has passed through a facet is on the other side of the same facet a step later.
pub fn facet_sides(
    points: &[[f64; 3]],
    nodes: &[[f64; 3]],
    facets: &Facets,
    band: f64,
    tol: f64,
) -> Vec<Option<(u32, i8)>> {
    let boxes = facet_boxes(nodes, facets, band);
    let mut index = FacetIndex::new(0.0);
    let grid = index.grid(nodes, facets, band);
    let mut buf = Vec::new();
    points
        .iter()
        .map(|xp| {
            nearest_facet(
                xp,
                nodes,
                facets,
                grid.candidates(xp),
                &boxes,
                band,
                &mut buf,
            )
            .filter(|b| b.3 <= tol * tol)
            .map(|(f, _, d, _)| (f, if d >= 0.0 { 1 } else { -1 }))
        })
        .collect()
}

/// For each particle, the nearest active facet with a gap below `reach` (a search margin,
/// e.g. the distance a pair can close in one step).
pub fn detect(
    particles: &[[f64; 3]],
    radius: f64,
    nodes: &[[f64; 3]],
    facets: &Facets,
    reach: f64,
) -> Vec<Contact> {
    let mut index = FacetIndex::new(0.0);
    detect_in(&mut index, particles, radius, nodes, facets, reach, false)
}

/// As [`detect`], and besides the nearest facet every other one the particle lies over (its
/// foot inside the facet): in a fold or a crease of a strongly deformed surface a particle
/// touches several facets, and holding it off the nearest alone lets it through another.
pub fn detect_all(
    particles: &[[f64; 3]],
    radius: f64,
    nodes: &[[f64; 3]],
    facets: &Facets,
    reach: f64,
) -> Vec<Contact> {
    let mut index = FacetIndex::new(0.0);
    detect_in(&mut index, particles, radius, nodes, facets, reach, true)
}

/// [`detect`] (`all_over` false) or [`detect_all`] (true) with the facet grid of `index`.
pub fn detect_in(
    index: &mut FacetIndex,
    particles: &[[f64; 3]],
    radius: f64,
    nodes: &[[f64; 3]],
    facets: &Facets,
    reach: f64,
    all_over: bool,
) -> Vec<Contact> {
    use rayon::prelude::*;
    let limit = radius + facets.half_thickness + reach;
    let boxes = grown_boxes(nodes, facets, limit);
    let grid = index.grid(nodes, facets, limit);
    // A foot this close to the projection on the facet's plane counts as inside the facet.
    let over2 = (1e-3 * radius).powi(2);
    let chunks: Vec<Vec<Contact>> = (0..particles.len())
        .into_par_iter()
        .fold_chunks(
            1024,
            || (Vec::new(), Vec::new()),
            |(mut out, mut over), p| {
                let xp = &particles[p];
                let mut best: Option<Contact> = None;
                over.clear();
                for &f in grid.candidates(xp) {
                    let f = f as usize;
                    let (lo, hi) = boxes[f];
                    if (0..3).any(|k| xp[k] < lo[k] || xp[k] > hi[k]) {
                        continue;
                    }
                    let [a, b, c] = facets.tris[f].map(|n| nodes[n as usize]);
                    let mut n = cross(sub(b, a), sub(c, a));
                    let len = dot(n, n).sqrt();
                    if len == 0.0 {
                        continue; // a degenerate facet has no normal
                    }
                    n = n.map(|x| x / len);
                    let w = closest_point_weights(*xp, a, b, c);
                    let xc: [f64; 3] =
                        std::array::from_fn(|k| w[0] * a[k] + w[1] * b[k] + w[2] * c[k]);
                    let rel = sub(*xp, xc);
                    let d = dot(rel, n);
                    if d < 0.0 {
                        n = n.map(|x| -x);
                    }
                    let gap = d.abs() - (radius + facets.half_thickness);
                    let r2 = dot(rel, rel);
                    if r2.sqrt() > limit || gap > reach {
                        continue;
                    }
                    let contact = Contact {
                        particle: p as u32,
                        facet: f as u32,
                        weights: w,
                        normal: n,
                        gap,
                    };
                    if all_over && r2 - d * d <= over2 {
                        over.push(contact);
                    }
                    if best.is_none_or(|b| gap < b.gap) {
                        best = Some(contact);
                    }
                }
                if let Some(b) = best {
                    out.push(b);
                    out.extend(over.iter().filter(|c| c.facet != b.facet));
                }
                (out, over)
            },
        )
        .map(|(out, _)| out)
        .collect();
    chunks.concat()
}

/// Lagrange-multiplier contact: velocity impulses so that no active gap closes below zero
/// at the next drift of length `dt`. Returns the largest remaining violation of the velocity
/// condition after `iterations` Gauss–Seidel sweeps (0 when every contact is satisfied).
pub fn lagrange(
    contacts: &[Contact],
    particles: &mut Points,
    nodes: &mut Nodes,
    facets: &Facets,
    dt: f64,
    iterations: usize,
) -> f64 {
    let mut residual = 0.0;
    for _ in 0..iterations {
        residual = 0.0;
        for c in contacts {
            let p = c.particle as usize;
            let tri = facets.tris[c.facet as usize];
            let mut w = dot(particles.v[p], c.normal);
            let mut denom = particles.inv_mass[p];
            for (k, &a) in tri.iter().enumerate() {
                w -= c.weights[k] * dot(nodes.v[a as usize], c.normal);
                denom +=
                    c.weights[k] * c.weights[k] * inv_along(&nodes.inv_mass[a as usize], &c.normal);
            }
            let target = -c.gap.max(0.0) / dt;
            let violation = target - w;
            if violation <= 0.0 || denom == 0.0 {
                continue;
            }
            residual = f64::max(residual, violation);
            let impulse = violation / denom;
            for q in 0..3 {
                particles.v[p][q] += impulse * particles.inv_mass[p] * c.normal[q];
            }
            for (k, &a) in tri.iter().enumerate() {
                let (s, inv) = (impulse * c.weights[k], nodes.inv_mass[a as usize]);
                for q in 0..3 {
                    nodes.v[a as usize][q] -= s * inv[q] * c.normal[q];
                }
            }
        }
        if residual == 0.0 {
            break;
        }
    }
    residual
}

/// Penalty contact forces, added to `particle_force` and `node_force`: f = k⟨−g⟩₊ n on the
/// particle, −N_a f on the facet nodes, k = `stiffness` · m* with
/// m* = 1/(1/m_p + Σ N_a² n·(M_a⁻¹ n)) and `stiffness` = s/Δt² (s ≈ 0.1 keeps the contact
/// from limiting the step). A fixed component's share of −N_a f is the support's reaction.
pub fn penalty(
    contacts: &[Contact],
    particle_inv_mass: &[f64],
    node_inv_mass: &[[f64; 3]],
    facets: &Facets,
    stiffness: f64,
    particle_force: &mut [[f64; 3]],
    node_force: &mut [[f64; 3]],
) {
    for c in contacts {
        if c.gap >= 0.0 {
            continue;
        }
        let p = c.particle as usize;
        let tri = facets.tris[c.facet as usize];
        let mut inv = particle_inv_mass[p];
        for (k, &a) in tri.iter().enumerate() {
            inv += c.weights[k] * c.weights[k] * inv_along(&node_inv_mass[a as usize], &c.normal);
        }
        if inv == 0.0 {
            continue;
        }
        let f = stiffness / inv * (-c.gap);
        for q in 0..3 {
            particle_force[p][q] += f * c.normal[q];
        }
        for (k, &a) in tri.iter().enumerate() {
            for q in 0..3 {
                node_force[a as usize][q] -= f * c.weights[k] * c.normal[q];
            }
        }
    }
}
