//! Surface particles and their outward normals (seed 000: empty angular sectors, volume-averaged
//! relative positions) from the unbroken bonds: the flags from the bonds' reference vectors,
//! the normals from the current positions.
//!
//! Sectors. The directions of a particle's horizon are binned:
//! - 2-D (xy plane): [`SECTORS_2D`] = 8 sectors of 45° by azimuth, the seed's; the particle is
//!   on the surface when any sector is empty. The seed asks for 2 consecutive empty sectors (a
//!   90° wedge), which misses rim particles of a staircase lattice circle (see
//!   [`empty_run_2d`] and the disc test); one 45° sector is still always filled in a full
//!   δ = 3 dx square-lattice horizon.
//! - 3-D: [`BANDS_3D`] = 4 bands of equal width in cos θ (so of equal solid angle) times
//!   [`SECTORS_3D`] = 8 azimuth sectors of 45°: 32 bins of 4π/32 sr each (as much solid angle as
//!   a cone of half-angle ≈ 20°). The particle is on the surface when any bin is empty. The bin
//!   edges lie on lattice directions, so every bin of a full δ = 3 dx horizon of a cubic lattice
//!   holds a neighbour (an interior particle is never flagged), while a particle of a flat face
//!   has a whole band or sector empty.
//!
//! Flags from the reference vectors. With the bin edges on lattice directions, a bond along
//! an edge falls on either side of it by rounding alone, and the current bond vector of a
//! deformed body crosses it under any displacement, however small: on a flat bed deformed by
//! 1e-3 Δs the second layer's family then leaves a bin empty (its only bond in the bin lies on
//! the edge) and the layer is flagged too. Binning the reference vectors ξ makes the flag a
//! property of which bonds are intact, as the seed's rule means it: a particle is on the
//! surface when its broken or missing bonds leave a bin of directions empty, whatever the
//! deformation.
//!
//! Normal: n_i ∝ −Σ_j V_j β_ij (x_j − x_i) over unbroken bonds, normalised; the family's centre
//! of volume lies inside the body, so the normal points out. [`detect`] then averages it over
//! the surface particles of the family, which removes the lattice staircase's scatter.

use std::f64::consts::PI;

use rayon::prelude::*;

use super::bed::Bed;
use super::body::Body;
use crate::geom::vec3::{norm, sub};

/// A particle set with families of bonds that may break: what surface detection reads.
pub trait Horizon: Sync {
    fn count(&self) -> usize;
    fn volume(&self, i: usize) -> f64;
    /// Calls `f(j, x_j − x_i, V_j β)` for every unbroken bond of particle i, in family order.
    fn for_each_intact(&self, i: usize, f: impl FnMut(usize, [f64; 3], f64));
    /// Calls `f(j, V_j β)` for every unbroken bond of particle i, in family order: the
    /// neighbours and weights without the bond vectors.
    fn for_each_intact_neighbour(&self, i: usize, mut f: impl FnMut(usize, f64)) {
        self.for_each_intact(i, |j, _, w| f(j, w));
    }
    /// Calls `f(ξ)`, the reference bond vector, for every unbroken bond of particle i.
    fn for_each_intact_reference(&self, i: usize, f: impl FnMut([f64; 3]));
    /// Bit b set: bin b of particle i's horizon holds an unbroken bond's reference vector (8
    /// bins in 2-D, 32 in 3-D, numbered band·8 + sector; see [`bin`]).
    fn filled_bins(&self, i: usize, dim: Dim) -> u64 {
        let mut filled = 0u64;
        self.for_each_intact_reference(i, |d| filled |= 1 << bin(d, dim));
        filled
    }
}

impl Horizon for Body {
    fn count(&self) -> usize {
        self.len()
    }

    fn volume(&self, i: usize) -> f64 {
        self.volume[i]
    }

    fn for_each_intact(&self, i: usize, mut f: impl FnMut(usize, [f64; 3], f64)) {
        let fam = &self.families;
        let xi = self.x[i];
        for k in fam.range(i) {
            if !fam.is_broken(k) {
                let j = fam.neighbour[k] as usize;
                f(j, sub(self.x[j], xi), fam.weight[k]);
            }
        }
    }

    fn for_each_intact_reference(&self, i: usize, mut f: impl FnMut([f64; 3])) {
        let fam = &self.families;
        let xi = self.x0[i];
        for k in fam.range(i) {
            if !fam.is_broken(k) {
                f(sub(self.x0[fam.neighbour[k] as usize], xi));
            }
        }
    }
}

impl Horizon for Bed {
    fn count(&self) -> usize {
        self.len()
    }

    fn volume(&self, _i: usize) -> f64 {
        self.spec.spacing.powi(3)
    }

    fn for_each_intact(&self, i: usize, mut f: impl FnMut(usize, [f64; 3], f64)) {
        for k in self.range(i) {
            if !self.is_broken(k) {
                let w = self.stencil[self.entry[k] as usize].weight;
                f(self.neighbour[k] as usize, self.bond_vector(i, k), w);
            }
        }
    }

    fn for_each_intact_neighbour(&self, i: usize, mut f: impl FnMut(usize, f64)) {
        for k in self.range(i) {
            if !self.is_broken(k) {
                f(
                    self.neighbour[k] as usize,
                    self.stencil[self.entry[k] as usize].weight,
                );
            }
        }
    }

    fn for_each_intact_reference(&self, i: usize, mut f: impl FnMut([f64; 3])) {
        for k in self.range(i) {
            if !self.is_broken(k) {
                f(self.stencil[self.entry[k] as usize].xi);
            }
        }
    }

    /// A bond's bin is its stencil entry's: looked up, not recomputed (an arctangent each).
    fn filled_bins(&self, i: usize, dim: Dim) -> u64 {
        let bins = &self.stencil_bins[usize::from(dim == Dim::Three)];
        self.range(i)
            .filter(|&k| !self.is_broken(k))
            .fold(0, |f, k| f | 1 << bins[self.entry[k] as usize])
    }
}

pub const SECTORS_2D: usize = 8;
pub const BANDS_3D: usize = 4;
pub const SECTORS_3D: usize = 8;

/// Which sector test to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dim {
    /// A plate in the xy plane: azimuth sectors only.
    Two,
    Three,
}

/// Surface flags and unit outward normals (zero where the particle has no unbroken bond).
#[derive(Debug, Clone, Default, serde::Serialize, serde::Deserialize)]
pub struct Surface {
    pub on_surface: Vec<bool>,
    /// Averaged over the surface neighbours (see [`detect`]).
    pub normal: Vec<[f64; 3]>,
    /// The seed's formula alone, [`normal`].
    pub raw_normal: Vec<[f64; 3]>,
}

impl Surface {
    /// Indices of the surface particles.
    pub fn ids(&self) -> Vec<usize> {
        (0..self.on_surface.len())
            .filter(|&i| self.on_surface[i])
            .collect()
    }
}

/// Azimuth sector in [0, n) of direction d (xy components); the sector edges start at +x.
fn azimuth_sector(d: [f64; 3], n: usize) -> usize {
    let mut phi = d[1].atan2(d[0]);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    ((phi / (2.0 * PI) * n as f64) as usize).min(n - 1)
}

/// Bin of direction d in the 3-D scheme: band (by cos θ) × azimuth sector, band·8 + sector.
pub fn bin_3d(d: [f64; 3]) -> usize {
    let cz = d[2] / norm(d);
    let band = (((cz + 1.0) * 0.5 * BANDS_3D as f64) as usize).min(BANDS_3D - 1);
    band * SECTORS_3D + azimuth_sector(d, SECTORS_3D)
}

/// The bin of direction d: its azimuth sector in 2-D, [`bin_3d`] in 3-D.
pub fn bin(d: [f64; 3], dim: Dim) -> usize {
    match dim {
        Dim::Two => azimuth_sector(d, SECTORS_2D),
        Dim::Three => bin_3d(d),
    }
}

/// [`Horizon::filled_bins`] of particle i.
pub fn filled_bins(body: &impl Horizon, i: usize, dim: Dim) -> u64 {
    body.filled_bins(i, dim)
}

/// Whether particle i has an empty sector (see the module docs).
pub fn has_empty_sector(body: &impl Horizon, i: usize, dim: Dim) -> bool {
    let filled = filled_bins(body, i, dim);
    match dim {
        Dim::Two => empty_run_2d(filled) >= 1,
        Dim::Three => filled != (1u64 << (BANDS_3D * SECTORS_3D)) - 1,
    }
}

/// Longest cyclic run of empty 2-D sectors in a [`filled_bins`] mask (the seed flags ≥ 2).
pub fn empty_run_2d(filled: u64) -> usize {
    let empty = |s: usize| filled & (1 << (s % SECTORS_2D)) == 0;
    (0..SECTORS_2D)
        .map(|s| (0..SECTORS_2D).take_while(|&k| empty(s + k)).count())
        .max()
        .unwrap_or(0)
}

/// The seed's vector m_i = −Σ_j V_j β (x_j − x_i) over unbroken bonds, not normalised: zero
/// for a point-symmetric (interior) family, growing towards the surface.
pub fn deficit(body: &impl Horizon, i: usize) -> [f64; 3] {
    let mut n = [0.0; 3];
    body.for_each_intact(i, |_, d, w| {
        for q in 0..3 {
            n[q] -= w * d[q];
        }
    });
    n
}

/// Unit normal −Σ_j V_j β (x_j − x_i)/|…| over unbroken bonds (zero if the sum vanishes).
pub fn normal(body: &impl Horizon, i: usize) -> [f64; 3] {
    let n = deficit(body, i);
    let l = norm(n);
    if l > 0.0 { n.map(|c| c / l) } else { [0.0; 3] }
}

/// Surface flags and normals of every particle. The normal of a surface particle is its raw
/// normal averaged with those of the surface particles in its family (weights V_j β, unbroken
/// bonds), then normalised: on a lattice sphere (R = 20–30 dx, δ = 3 dx) the raw normals of the
/// staircase surface are up to 8° off radial, the averaged ones within 4.2°. Interior particles
/// keep their raw normal (meaningless there: a full family is point-symmetric).
pub fn detect(body: &impl Horizon, dim: Dim) -> Surface {
    let (on_surface, raw): (Vec<bool>, Vec<[f64; 3]>) = (0..body.count())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| (has_empty_sector(body, i, dim), normal(body, i)))
        .unzip();
    let normal = (0..body.count())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| {
            if !on_surface[i] {
                return raw[i];
            }
            let mut n = raw[i].map(|c| c * body.volume(i));
            body.for_each_intact_neighbour(i, |j, w| {
                if on_surface[j] {
                    for q in 0..3 {
                        n[q] += w * raw[j][q];
                    }
                }
            });
            let l = norm(n);
            if l > 0.0 { n.map(|c| c / l) } else { raw[i] }
        })
        .collect();
    Surface {
        on_surface,
        normal,
        raw_normal: raw,
    }
}

/// Surface flags as [`detect`], with normals from the family average of the unnormalised
/// seed vectors, n_i ∝ V_i m_i + Σ_j V_j β m_j over unbroken bonds ([`deficit`]). Interior
/// particles have m = 0, so no surface flag enters the average: the normal inherits the
/// lattice's symmetries exactly (the bisector of an edge, the diagonal of a corner), which
/// the flag-weighted average of [`detect`] does not (its 3-D bins treat z apart from x and
/// y, so the flags around an x edge are not symmetric about the bisector: 5.5° off there);
/// on a lattice sphere of R = 20Δs it is radial within the figure of the bed tests.
pub fn detect_smoothed(body: &impl Horizon, dim: Dim) -> Surface {
    let (on_surface, m): (Vec<bool>, Vec<[f64; 3]>) = (0..body.count())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| (has_empty_sector(body, i, dim), deficit(body, i)))
        .unzip();
    let normal = (0..body.count())
        .into_par_iter()
        .with_min_len(256)
        .map(|i| smoothed_normal(body, i, |j| m[j]))
        .collect();
    Surface {
        on_surface,
        normal,
        raw_normal: m.into_iter().map(unit).collect(),
    }
}

fn unit(n: [f64; 3]) -> [f64; 3] {
    let l = norm(n);
    if l > 0.0 { n.map(|c| c / l) } else { [0.0; 3] }
}

/// n_i ∝ V_i m_i + Σ_j V_j β m_j over the unbroken bonds of i, given the deficits m.
fn smoothed_normal(body: &impl Horizon, i: usize, m: impl Fn(usize) -> [f64; 3]) -> [f64; 3] {
    let mut n = m(i).map(|c| c * body.volume(i));
    body.for_each_intact_neighbour(i, |j, w| {
        let mj = m(j);
        for q in 0..3 {
            n[q] += w * mj[q];
        }
    });
    unit(n)
}

/// [`detect_smoothed`] again near the particles in `cracked` only (those that lost bonds since
/// `surface` was detected, each once), in place; returns the particles whose normal was
/// recomputed. A flag depends on the particle's own bonds alone, so only the cracked
/// particles' flags can change; a normal depends on the deficits m of its family, so the
/// normals of the cracked particles and of their bonded neighbours (within δ) change, from the
/// deficits of their own neighbours (within 2δ), all at the current positions. The result
/// equals a global detection there to the bit; elsewhere the normals stay those of the last
/// detection, whose positions they were taken at.
pub fn redetect_smoothed(
    body: &impl Horizon,
    dim: Dim,
    surface: &mut Surface,
    cracked: &[usize],
) -> usize {
    // Bonds are intact from both ends or from neither, so a particle whose family holds a
    // cracked particle is in the cracked particle's family. Marks over all particles keep
    // the rings sorted without a sort (a crack through much of the bed touches most of it).
    let count = body.count();
    let grow = |seed: &[usize]| {
        let mut mark = vec![false; count];
        for &i in seed {
            mark[i] = true;
        }
        if seed.len() * 8 < count {
            for &i in seed {
                body.for_each_intact_neighbour(i, |j, _| mark[j] = true);
            }
            (0..count).filter(|&j| mark[j]).collect::<Vec<usize>>()
        } else {
            // Many seeds: every particle looks for one in its own family, in parallel.
            let mark = &mark;
            (0..count)
                .into_par_iter()
                .with_min_len(1024)
                .filter(|&j| {
                    let mut hit = mark[j];
                    if !hit {
                        body.for_each_intact_neighbour(j, |i, _| hit |= mark[i]);
                    }
                    hit
                })
                .collect::<Vec<usize>>()
        }
    };
    let near = grow(cracked);
    let reach = grow(&near);
    let mut m = vec![[0.0; 3]; count];
    let fresh: Vec<[f64; 3]> = reach
        .par_iter()
        .with_min_len(64)
        .map(|&j| deficit(body, j))
        .collect();
    for (&j, mj) in reach.iter().zip(&fresh) {
        m[j] = *mj;
    }
    let m_of = |j: usize| m[j];
    let flags: Vec<bool> = cracked
        .par_iter()
        .map(|&i| has_empty_sector(body, i, dim))
        .collect();
    let normals: Vec<[f64; 3]> = near
        .par_iter()
        .with_min_len(64)
        .map(|&i| smoothed_normal(body, i, m_of))
        .collect();
    for (&i, f) in cracked.iter().zip(flags) {
        surface.on_surface[i] = f;
    }
    for (&i, n) in near.iter().zip(normals) {
        surface.normal[i] = n;
    }
    for &j in &reach {
        surface.raw_normal[j] = unit(m[j]);
    }
    near.len()
}
