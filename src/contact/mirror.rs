//! The part of a liquid particle's kernel support that a contact surface cuts off, stood in
//! for by the surface as a mirror image of the liquid would be.
//!
//! A shell has no wall particles, and pairs across a membrane are screened, so a particle
//! within a kernel radius R of the surface misses the neighbours beyond it. For a uniform
//! pressure the truncated pressure sum then pushes the particle into the surface, spread over
//! the whole boundary layer while contact holds the first layer only, and the truncated
//! continuity sum misses half of the compression of liquid that approaches the surface: liquid
//! held by contact alone loses density, and pressure, whenever it moves against the surface.
//!
//! Mirror images of the liquid beyond a locally flat surface (pressure p_i, normal velocity
//! reflected about the surface's) give the missing terms in closed form,
//!
//!   a_i += −(2 p_i/ρ_i) F(y_i) n,    Dρ_i/Dt += 2 ρ_i F(y_i) (v_i − v_s)·n,
//!
//! (for a particle at the cavitation floor no less than the floor's density, [`volume_density`]),
//! with n the unit normal from the particle towards the surface, y_i the distance to the
//! contact plane (the face, or the mid-surface), v_s the surface's velocity at the foot and
//! F(y) the kernel's normal gradient summed over the mirror's particle layers ([`PlaneKernel`];
//! 2π ∫_y^R W(r) r dr in the continuum limit). Over the boundary layer (∫_0^R F dy = 1/2 in
//! that limit) the force per area is p and the rate of volume change per area (v − v_s)·n:
//! the surface carries the liquid's pressure and the liquid's volume follows its motion. The reaction m_i (2p_i/ρ_i) F n goes to the facet's
//! nodes by their weights, so momentum is exact, and the work of the force is the liquid's
//! stored energy change (to the step's second order, which [`compress`] pays). The images
//! stand in for liquid beyond a surface the liquid wets, so a particle is mirrored as far as
//! the liquid near it touches the surface ([`wetted`]).

use rayon::prelude::*;

use super::facet_grid::{BoxIndex, FacetIndex, Planes, grown_boxes};
use super::{Facets, TOUCHING, closest_point_weights};
use crate::geom::vec3::{cross, dot, sub};

/// F(y), the normal kernel gradient summed over the particle layers beyond a plane at
/// distance y, tabulated on [0, R].
#[derive(Debug, Clone)]
pub struct PlaneKernel {
    pub radius: f64,
    samples: Vec<f64>,
}

impl PlaneKernel {
    const INTERVALS: usize = 256;

    /// Tabulates F(y) = Σ_l Δx 2π z_l W(z_l), z_l = y + (l + ½) Δx < R, for a radial kernel
    /// `w` of support `radius` and particles of `spacing` Δx: over a plane at normal distance
    /// z the kernel's gradient integrates to 2π z W(z) along the normal, and the liquid beyond
    /// the surface would lie in layers Δx apart (its first half a spacing off the contact
    /// plane, as the liquid's own first layer). This is the truncated lattice sum for a
    /// particle in layers parallel to the surface, laterally averaged; its limit Δx → 0 is
    /// 2π ∫_y^R W r dr, whose integral over y is 1/2.
    pub fn new(w: impl Fn(f64) -> f64, radius: f64, spacing: f64) -> Self {
        let n = Self::INTERVALS;
        let samples = (0..=n)
            .map(|k| {
                let y = k as f64 * radius / n as f64;
                (0..)
                    .map(|l| y + (l as f64 + 0.5) * spacing)
                    .take_while(|&z| z < radius)
                    .map(|z| spacing * 2.0 * std::f64::consts::PI * z * w(z))
                    .sum()
            })
            .collect();
        PlaneKernel { radius, samples }
    }

    /// F(y), linear between samples; F(0) for y < 0 (a particle on or past the plane), 0 at
    /// and beyond R.
    pub fn at(&self, y: f64) -> f64 {
        let s = y.max(0.0) / self.radius * Self::INTERVALS as f64;
        if s >= Self::INTERVALS as f64 {
            return 0.0;
        }
        let k = s as usize;
        let f = s - k as f64;
        self.samples[k] * (1.0 - f) + self.samples[k + 1] * f
    }
}

/// A particle within the kernel radius of a facet it lies over.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MirrorPair {
    pub particle: u32,
    pub facet: u32,
    /// Barycentric weights of the foot.
    pub weights: [f64; 3],
    /// Unit normal from the particle towards the surface.
    pub normal: [f64; 3],
    /// The particle's distance y from the contact plane [m].
    pub y: f64,
    /// F(y) [1/m].
    pub f: f64,
}

/// A pair's image fades out over this much of the difference of facet distances behind a
/// nearer facet of its surface, in units of `tol` (the particle radius): an eighth of a
/// spacing, so a particle is mirrored by the one or few facets nearest its foot.
const BLEND: f64 = 0.25;

/// How far two facet directions are one surface, from their normals' cosine: 1 within 30°
/// (a smoothly curved surface: the facets a particle lies over on the bulged membrane spread
/// by 14–20°), 0 beyond 60° (a corner of walls, the other side of a folded sheet), smooth
/// between.
fn same_surface(cos: f64) -> f64 {
    let (lo, hi) = (0.5, 0.75_f64.sqrt());
    smooth_step((cos - lo) / (hi - lo))
}

/// A facet a particle lies over: its facet distance e, λ, the kept a, and the pair.
type Near = (f64, f64, f64, MirrorPair);

/// For every particle, its mirror images: the facets it lies over (foot within `tol` of the
/// projection on the facet's plane) within the kernel radius of the contact plane, each
/// with its share of one image per surface (`f` = share × F(y)).
///
/// The facets a particle lies over on one surface are the same wall seen at several points:
/// a flat wall's triangles, or the nearby facets of a curved one, whose normals the particle
/// sees some 20° apart. One image stands for all of them. Pair k, at distance y_k from the
/// facet's plane with its foot ℓ_k off the projection on that plane (0 over the facet), at
/// facet distance e_k = y_k + ℓ_k, keeps
///
///   a_k = λ_k Π_{j: e_j < e_k} (1 − σ_jk λ_j ψ(e_k − e_j)),   share_k = a_k / max(1, Σ_j σ_jk a_j),
///
/// σ_jk = [`same_surface`] of the normals' cosine, ψ(Δ) = smoothstep(Δ/b), b = [`BLEND`] `tol`,
/// and λ = 1 − smoothstep((ℓ − tol/2)/(tol/2)), 1 over the facet and 0 at `tol` off it. A
/// pair is put out by every nearer facet of its surface: on a flat wall the facet the
/// particle lies over puts out those whose foot is more than b off, and along a curved one
/// only the nearest facets (within b of each other) remain. They share one image: the shares
/// of a surface sum to 1 (at a common edge of two facets, equally far from both, half each),
/// and fade to 0 only beyond the surface's edge or a hole's. A facet at an angle to every
/// nearer one (a corner's other wall) keeps an image of its own. Every factor is a
/// continuous function of the positions and is 0 where a pair enters or leaves the set (at
/// `tol`, at the kernel radius, where F = 0), so a particle passes from facet to facet
/// without its image jumping. (The rule this replaces, one image per direction with facets
/// within 8° one direction, split a curved membrane into two or three images of the same
/// wall.)
///
/// A facet whose plane puts the point's projection farther than `tol` from its box (by more
/// than round-off) is not one the point lies over, so the facet grid is `index`'s (kept across
/// calls) over the boxes of the points over each facet ([`Planes::over_boxes`]): a particle
/// by an axis-aligned wall meets a few facets, where the facets' boxes grown by the kernel
/// radius gave it some fifty (at the elastic-walls channel's 1.25 mm particles and 1.67 mm
/// elements). Every test of the pair is as before, so the pairs are those of any grid.
pub fn pairs(
    index: &mut BoxIndex,
    points: &[[f64; 3]],
    nodes: &[[f64; 3]],
    facets: &Facets,
    kernel: &PlaneKernel,
    tol: f64,
) -> Vec<MirrorPair> {
    let reach = kernel.radius + facets.half_thickness;
    let boxes = grown_boxes(nodes, facets, reach);
    let planes = Planes::new(nodes, facets);
    let lateral_max = tol * tol + 1e-6 * reach * reach;
    let over = planes.over_boxes(lateral_max.sqrt(), reach);
    let grid = index.grid(&over, facets.active, FacetIndex::SKIN * reach);
    let blend = BLEND * tol;
    let chunks: Vec<Vec<MirrorPair>> = (0..points.len())
        .into_par_iter()
        .fold_chunks(
            1024,
            || (Vec::new(), Vec::new()),
            |(mut out, mut near): (Vec<MirrorPair>, Vec<Near>), p| {
                let xp = &points[p];
                near.clear();
                for &f in grid.candidates(xp) {
                    let (lo, hi) = boxes[f as usize];
                    if (0..3).any(|k| xp[k] < lo[k] || xp[k] > hi[k])
                        || planes.bounds(xp, f as usize).1 > lateral_max
                    {
                        continue;
                    }
                    let [a, b, c] = facets.tris[f as usize].map(|n| nodes[n as usize]);
                    let n = cross(sub(b, a), sub(c, a));
                    let len = dot(n, n).sqrt();
                    if len == 0.0 {
                        continue;
                    }
                    let n = n.map(|x| x / len);
                    let w = closest_point_weights(*xp, a, b, c);
                    let xc: [f64; 3] =
                        std::array::from_fn(|k| w[0] * a[k] + w[1] * b[k] + w[2] * c[k]);
                    let rel = sub(*xp, xc);
                    let d = dot(rel, n);
                    let y = d.abs() - facets.half_thickness;
                    let r2 = dot(rel, rel);
                    let lateral2 = (r2 - d * d).max(0.0);
                    if y >= kernel.radius || lateral2 > tol * tol {
                        continue;
                    }
                    let towards = if d >= 0.0 { n.map(|x| -x) } else { n };
                    let pair = MirrorPair {
                        particle: p as u32,
                        facet: f,
                        weights: w,
                        normal: towards,
                        y,
                        f: kernel.at(y),
                    };
                    let over = 1.0 - smooth_step(2.0 * lateral2.sqrt() / tol - 1.0);
                    near.push((y + lateral2.sqrt(), over, 0.0, pair));
                }
                // Nearest first, of equals the lower facet: the shares do not depend on the
                // order in which the grid lists the candidates.
                near.sort_by(|u, v| u.0.total_cmp(&v.0).then(u.3.facet.cmp(&v.3.facet)));
                let sigma = |near: &[Near], j: usize, k: usize| {
                    same_surface(dot(near[j].3.normal, near[k].3.normal))
                };
                for k in 0..near.len() {
                    let (ek, mut a) = (near[k].0, near[k].1);
                    for j in 0..k {
                        if a == 0.0 {
                            break;
                        }
                        let (ej, over) = (near[j].0, near[j].1);
                        let psi = smooth_step((ek - ej) / blend);
                        if psi > 0.0 && over > 0.0 {
                            a *= 1.0 - sigma(&near, j, k) * over * psi;
                        }
                    }
                    near[k].2 = a;
                }
                for k in 0..near.len() {
                    let a = near[k].2;
                    if a == 0.0 {
                        continue;
                    }
                    let others: f64 = (0..near.len())
                        .filter(|&j| j != k && near[j].2 > 0.0)
                        .map(|j| sigma(&near, j, k) * near[j].2)
                        .sum();
                    let mut q = near[k].3;
                    q.f *= a / (a + others).max(1.0);
                    if q.f > 0.0 {
                        out.push(q);
                    }
                }
                (out, near)
            },
        )
        .map(|(out, _)| out)
        .collect();
    chunks.concat()
}

/// The smooth step 3x² − 2x³ of x clamped to [0, 1]: 0 at and below 0, 1 at and above 1,
/// continuous with its slope.
fn smooth_step(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// A pair wets the surface fully up to this gap, in particle radii: where the contact counts
/// the particle as touching it (`hold`).
pub const WET: f64 = TOUCHING;
/// A pair does not wet the surface from this gap on, in particle radii. Twice [`WET`]: the
/// fixed liquid boxes of the membrane channel (1 mm under the membrane, 0.4 r at 5 mm
/// particles, 0.2 r at 10 mm) are dry until the water has crossed their gap.
pub const DRY: f64 = 2.0 * TOUCHING;
/// Beyond this fraction of the kernel radius a wet pair's reach tapers to nothing.
const TAPER: f64 = 0.75;

/// The pairs weighted by how far the liquid wets the surface there. A pair's wetness is
/// s(g) = 1 − smoothstep((g − g_wet)/(g_dry − g_wet)) of its gap g = y − r (r = `radius`,
/// g_wet = [`WET`] r, g_dry = [`DRY`] r): 1 where the liquid touches, 0 a fifth of a radius
/// off. A particle is mirrored with the weight w_i = max_j s(g_j) t(|x_i − x_j|) c(n_i·n_j)
/// over the pairs j within the kernel radius `reach` (itself included): t = 1 − smoothstep
/// over the outer quarter of the reach, c = smoothstep of the normals' cosine from 0.5 to 0.7
/// (a corner's other wall does not count). Its force and its density rate both carry w_i
/// (F(y) becomes w_i F(y)), so the liquid resting on a surface (the first layer touching,
/// the layers above within a kernel radius of it) is mirrored in full.
///
/// The images stand in for liquid beyond a wetted surface. A liquid a gap away has a free
/// surface there, which its own truncated sums model: across the gap it neither loads the
/// surface nor is pushed back (without the weight a liquid 1 mm under a membrane, 5 mm
/// particles, loaded it at once).
///
/// Energy: the force −w (2p/ρ) F n and the density rate 2ρ w F (v − v_s)·n carry the same
/// weight, so at every instant the pair's work on particle and surface,
/// −m w (2p/ρ) F (v − v_s)·n, is minus the rate of the particle's stored energy
/// m (p/ρ²) Dρ/Dt, whatever w is: the weight creates no energy in the equations of motion.
/// In the steps, w is a continuous function of the positions (max, products and compositions
/// of continuous functions; a term enters or leaves the max only where it is 0), so no
/// pair's force jumps from one step to the next; the one-step error that remains, the
/// compression energy of the step's Δρ at the pressure of its start, is paid by [`compress`]
/// (without that, liquid meeting the surface at speed gains energy: a block thrown at 2 m/s
/// on a plate rose by up to 6e-3 of its energy with any weight that waits for contact).
pub fn wetted(
    mut pairs: Vec<MirrorPair>,
    points: &[[f64; 3]],
    radius: f64,
    reach: f64,
) -> Vec<MirrorPair> {
    let (g_wet, g_dry, taper) = (WET * radius, DRY * radius, TAPER * reach);
    let wetness = |q: &MirrorPair| 1.0 - smooth_step((q.y - radius - g_wet) / (g_dry - g_wet));
    let cell = |x: &[f64; 3]| x.map(|c| (c / reach).floor() as i64);
    let wet: Vec<(u32, f64)> = pairs
        .iter()
        .enumerate()
        .map(|(k, q)| (k as u32, wetness(q)))
        .filter(|&(_, s)| s > 0.0)
        .collect();
    if wet.is_empty() {
        return Vec::new();
    }
    let table = WetCells::new(&wet, |k| cell(&points[pairs[k as usize].particle as usize]));
    let weight = |q: &MirrorPair| {
        let xi = points[q.particle as usize];
        let c = cell(&xi);
        let mut w: f64 = 0.0;
        // The own cell first, and no further once w = 1, the most a pair gives (s, t and c
        // are at most 1): the max is that of all 27 cells, bit for bit.
        for k in (0..27_i64).map(|k| (k + 13) % 27) {
            let key = [c[0] + k % 3 - 1, c[1] + (k / 3) % 3 - 1, c[2] + k / 9 - 1];
            for (t, s) in table.cell(key) {
                if s <= w {
                    continue;
                }
                let o = &pairs[t as usize];
                let d = sub(points[o.particle as usize], xi);
                let d = dot(d, d).sqrt();
                let near = 1.0 - smooth_step((d - taper) / (reach - taper));
                let aligned = smooth_step((dot(o.normal, q.normal) - 0.5) / 0.2);
                w = w.max(s * near * aligned);
            }
            if w >= 1.0 {
                break;
            }
        }
        w
    };
    let w: Vec<f64> = pairs.par_iter().with_min_len(1024).map(weight).collect();
    for (q, w) in pairs.iter_mut().zip(&w) {
        q.f *= w;
    }
    pairs.retain(|q| q.f > 0.0);
    pairs
}

/// The wet pairs binned by the cell of side `reach` their particle lies in, in a table of
/// buckets addressed by a hash of the cell (spatial hashing, Teschner et al. 2003), filled
/// by a counting sort: no allocation per cell and no keyed hash per look-up (the map of
/// cells this replaces spent 9 % of the elastic-walls channel's run hashing). A bucket can
/// hold other cells' entries; a look-up skips them, so every cell gives exactly its own
/// pairs. At least as many buckets as pairs keep that rare.
struct WetCells {
    shift: u32,
    start: Vec<u32>,
    items: Vec<([i64; 3], u32, f64)>,
}

impl WetCells {
    fn new(wet: &[(u32, f64)], cell: impl Fn(u32) -> [i64; 3] + Sync) -> Self {
        let bits = wet.len().next_power_of_two().trailing_zeros().max(4);
        let mut table = WetCells {
            shift: 64 - bits,
            start: vec![0; (1 << bits) + 1],
            items: vec![([0; 3], 0, 0.0); wet.len()],
        };
        let cells: Vec<[i64; 3]> = wet.par_iter().map(|&(k, _)| cell(k)).collect();
        let slots: Vec<usize> = cells.iter().map(|&c| table.slot(c)).collect();
        for &b in &slots {
            table.start[b + 1] += 1;
        }
        for b in 0..1 << bits {
            table.start[b + 1] += table.start[b];
        }
        let mut fill = table.start.clone();
        for ((&b, &c), &(k, s)) in slots.iter().zip(&cells).zip(wet) {
            table.items[fill[b] as usize] = (c, k, s);
            fill[b] += 1;
        }
        table
    }

    fn slot(&self, c: [i64; 3]) -> usize {
        let h = (c[0] as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (c[1] as u64).wrapping_mul(0xC2B2_AE3D_27D4_EB4F)
            ^ (c[2] as u64).wrapping_mul(0x1656_67B1_9E37_79F9);
        (h.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> self.shift) as usize
    }

    /// The (pair, wetness) entries of cell `c`, in the pairs' order.
    fn cell(&self, c: [i64; 3]) -> impl Iterator<Item = (u32, f64)> + '_ {
        let b = self.slot(c);
        self.items[self.start[b] as usize..self.start[b + 1] as usize]
            .iter()
            .filter(move |e| e.0 == c)
            .map(|e| (e.1, e.2))
    }
}

/// The reaction of an impulse `impulse` n on a pair's particle: on the facet's free node
/// translations by the foot's weights.
fn react(
    q: &MirrorPair,
    impulse: f64,
    tris: &[[u32; 3]],
    node_v: &mut [[f64; 3]],
    node_inv_mass: &[[f64; 3]],
) {
    for (w, &node) in q.weights.iter().zip(&tris[q.facet as usize]) {
        let (nv, inv) = (&mut node_v[node as usize], node_inv_mass[node as usize]);
        for k in 0..3 {
            nv[k] += impulse * w * inv[k] * q.normal[k];
        }
    }
}

/// The density a particle's p/ρ is taken at in the mirror's terms: its own, or for a
/// particle at the cavitation floor's pressure `p_floor` no less than the floor's density
/// `rho_floor`, as the SPH momentum equation takes its p/ρ² and its neighbours its volume
/// (docs/sph.md, "Cavitated particles' volumes"). The image is the liquid at the particle's
/// pressure, for a cavitated particle the liquid at the floor, and the particle counts with
/// its volume m/ρ_floor: the wall then holds it with at most the liquid's tension at the
/// floor, whatever its continuity density. The pressure decides, not the density: the
/// contact acts after the first half kick has moved ρ on from the density the pressure was
/// taken at, and a particle above the floor keeps its own density, bit for bit.
#[inline]
pub fn volume_density(rho: f64, p: f64, p_floor: f64, rho_floor: f64) -> f64 {
    if p > p_floor { rho } else { rho.max(rho_floor) }
}

/// The mirror's pressure force over a step `dt` as velocity impulses: −dt (2p/ρ_v) F n on the
/// particle (ρ_v = [`volume_density`] with the floor's pressure `p_floor` and its liquid's
/// floor density `rho_floor[fluid]`), its reaction on the facet's free node translations; the force is also
/// added to the particle's acceleration `a`, which the drift's predicted velocity is taken
/// from.
#[allow(clippy::too_many_arguments)]
pub fn push(
    pairs: &[MirrorPair],
    p: &[f64],
    rho: &[f64],
    fluid: &[u16],
    p_floor: f64,
    rho_floor: &[f64],
    mass: &[f64],
    v: &mut [[f64; 3]],
    a: &mut [[f64; 3]],
    tris: &[[u32; 3]],
    node_v: &mut [[f64; 3]],
    node_inv_mass: &[[f64; 3]],
    dt: f64,
) {
    for q in pairs {
        let i = q.particle as usize;
        let rho_v = volume_density(rho[i], p[i], p_floor, rho_floor[fluid[i] as usize]);
        let acc = 2.0 * p[i] / rho_v * q.f;
        for k in 0..3 {
            v[i][k] -= dt * acc * q.normal[k];
            a[i][k] -= acc * q.normal[k];
        }
        react(q, dt * mass[i] * acc, tris, node_v, node_inv_mass);
    }
}

/// The mirror's density rate over a step `dt` with the drift's velocities,
/// ρ += dt 2ρ F (v − v_s)·n, v_s = Σ N_a v_a at the foot, and the pressure's rise over the
/// step paid for.
///
/// [`push`] acts with the pressure p at the step's start, but the compression Δρ that
/// follows stores m (p/ρ² Δρ + ½ e'' Δρ²), e'' = d²e/dρ² = (c² − 2p/ρ)/ρ²: the push did the
/// first term's work, not the second's. Where the liquid meets the surface at speed (a large
/// Δρ per step while p is still small) that term is energy created. The push is therefore
/// completed to the pressure half way through the step's compression, p + ½ ρ² e'' Δρ_i
/// (Δρ_i the particle's compression by all its mirrors): the extra acceleration
/// ρ e'' Δρ_i F_k along each of its pairs k does the work
/// m ρ e'' Δρ_i Σ_k F_k (v − v_s)_k·n_k Δt = ½ m e'' Δρ_i², the missing term. Its reaction
/// goes to the facet's nodes as the push's (momentum exact). It is a fraction of order
/// (c Δt F)² of the velocity, and nothing for a particle the constraint holds at rest. Its
/// 2p/ρ is the push's, at [`volume_density`].
#[allow(clippy::too_many_arguments)]
pub fn compress(
    pairs: &[MirrorPair],
    p: &[f64],
    c: &[f64],
    fluid: &[u16],
    p_floor: f64,
    rho_floor: &[f64],
    mass: &[f64],
    v: &mut [[f64; 3]],
    a: &mut [[f64; 3]],
    rho: &mut [f64],
    tris: &[[u32; 3]],
    node_v: &mut [[f64; 3]],
    node_inv_mass: &[[f64; 3]],
    dt: f64,
) {
    let relative = |q: &MirrorPair, v: &[[f64; 3]], node_v: &[[f64; 3]]| {
        let mut vs = [0.0; 3];
        for (w, &node) in q.weights.iter().zip(&tris[q.facet as usize]) {
            for k in 0..3 {
                vs[k] += w * node_v[node as usize][k];
            }
        }
        dot(sub(v[q.particle as usize], vs), q.normal)
    };
    // Pairs of one particle are consecutive (`pairs` gives them together).
    let mut start = 0;
    while start < pairs.len() {
        let i = pairs[start].particle as usize;
        let end = start
            + pairs[start..]
                .iter()
                .take_while(|q| q.particle as usize == i)
                .count();
        let run = &pairs[start..end];
        let r0 = rho[i];
        let rate: f64 = run.iter().map(|q| q.f * relative(q, v, node_v)).sum();
        let drho = dt * 2.0 * r0 * rate;
        rho[i] += drho;
        let rho_v = volume_density(r0, p[i], p_floor, rho_floor[fluid[i] as usize]);
        let half = (c[i] * c[i] - 2.0 * p[i] / rho_v) * drho / r0;
        for q in run {
            let acc = half * q.f;
            for k in 0..3 {
                v[i][k] -= dt * acc * q.normal[k];
                a[i][k] -= acc * q.normal[k];
            }
            react(q, dt * mass[i] * acc, tris, node_v, node_inv_mass);
        }
        start = end;
    }
}
