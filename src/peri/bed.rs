//! A 3-D bond-based PD bed: a cubic lattice of nx × ny × nz particles of edge Δs, periodic
//! along x and/or y, its bottom layers fixed to a rigid wall, advanced in the three
//! sub-stages of Wray's low-storage RK3 (the scheme of the grid fluid, so that solid and fluid
//! are integrated together; Dalla Barba & Picano 2020 do the same).
//!
//! Families come from the lattice itself: the family of every particle is the same stencil of
//! integer offsets (a, b, c) with |(a, b, c)|Δs within the horizon (clipped at the bed's top
//! and bottom, wrapped along periodic axes), so no neighbour search is needed and each bond
//! stores only its neighbour and its stencil entry (5 B plus the broken flag).
//!
//! Bonds are written in displacement form, η = ξ + u_j − u_i with ξ the stencil's reference
//! vector: a bond across a periodic boundary needs no image shift, and the bond seen from its
//! other end is the exact negative, so both ends compute the same stretch bit for bit and
//! break together.

use std::sync::atomic::{AtomicU8, Ordering::Relaxed};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::body::Quadrature;
use super::material::Pmb;
use super::surface::{self, Dim};
use crate::geom::vec3::norm;
use crate::grid::fluid::RK3;

/// Smallest rayon chunk (a full family is ~120 bonds at δ = 3Δs).
const MIN_LEN: usize = 64;

/// What a bed is built from.
#[derive(Debug, Clone)]
pub struct BedSpec {
    /// Particles along x, y, z.
    pub cells: [usize; 3],
    /// Particle edge Δs [m].
    pub spacing: f64,
    /// Corner of the bed's lowest particle cell [m].
    pub origin: [f64; 3],
    /// Horizon over spacing δ/Δs.
    pub horizon_ratio: f64,
    /// Bottom layers held at rest (the rigid wall they are attached to).
    pub fixed_layers: usize,
    pub material: Pmb,
    /// Periodic along x, y.
    pub periodic: [bool; 2],
    pub quadrature: Quadrature,
}

/// One entry of the lattice stencil: a neighbour's offset in cells, its reference vector,
/// length and weight V_j β.
#[derive(Debug, Clone, Copy)]
pub struct Offset {
    pub cells: [i32; 3],
    pub xi: [f64; 3],
    pub length: f64,
    pub weight: f64,
}

/// The bed's particles, bonds and RK3 state.
#[derive(Debug)]
pub struct Bed {
    pub spec: BedSpec,
    pub horizon: f64,
    /// Reference positions (cell centres), index ix + nx (iy + ny iz).
    pub x0: Vec<[f64; 3]>,
    /// Displacement and velocity.
    pub u: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// Acceleration of the last force pass.
    pub a: Vec<[f64; 3]>,
    /// External force density [N/m³] (fluid tractions are converted to it).
    pub body_force: Vec<[f64; 3]>,
    /// Mass-proportional damping ζ of the free particles [1/s]: a = (f + b)/ρ − ζ v (see
    /// [`Bed::compute_forces`]); 0 for an undamped bed.
    pub damping: f64,
    pub stencil: Vec<Offset>,
    /// Each stencil entry's bin of the surface test, 2-D and 3-D ([`surface::bin`]).
    pub stencil_bins: [Vec<u8>; 2],
    /// CSR families: bonds of particle i are offsets[i]..offsets[i + 1].
    pub offsets: Vec<usize>,
    pub neighbour: Vec<u32>,
    /// Stencil entry of each bond.
    pub entry: Vec<u8>,
    /// 1 once broken (atomic only so the parallel force pass writes the flags it owns).
    broken: Vec<AtomicU8>,
    /// 1 for a particle that has lost a bond since the last [`Bed::take_cracked`] (atomic so
    /// that the parallel force pass marks the particles it owns): where the surface changes.
    cracked: Vec<AtomicU8>,
    /// Tendencies (u̇ = v, v̇ = a) of the previous sub-stage.
    old_v: Vec<[f64; 3]>,
    old_a: Vec<[f64; 3]>,
    /// Free particles that have lost every bond: eroded, out of the bed (see
    /// [`Bed::detach_loose`]).
    pub detached: Vec<bool>,
    pub time: f64,
    /// The force pass's per-layer buffers (see [`Bed::compute_forces`]), kept between passes.
    scratch: Vec<[f64; 3]>,
}

/// What a checkpoint keeps of a bed: the families and stencil follow from the spec.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BedState {
    pub u: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    pub old_v: Vec<[f64; 3]>,
    pub old_a: Vec<[f64; 3]>,
    /// The last force pass's accelerations and the body force: a Verlet bed kicks with them
    /// at its next cycle's start (and mid-cycle, its probed load is summed into the body
    /// force), so a restart continues without a force pass of its own.
    pub a: Vec<[f64; 3]>,
    pub body_force: Vec<[f64; 3]>,
    pub broken: Vec<u8>,
    pub detached: Vec<bool>,
    pub time: f64,
}

impl Bed {
    /// Builds the lattice and its families; an error names what makes the spec unusable.
    pub fn new(spec: BedSpec) -> Result<Self, String> {
        let [nx, ny, nz] = spec.cells;
        let ds = spec.spacing;
        if nx == 0 || ny == 0 || nz == 0 || ds.is_nan() || ds <= 0.0 {
            return Err("a bed needs at least one particle along each axis and Δs > 0".into());
        }
        if spec.fixed_layers > nz {
            return Err(format!(
                "{} fixed layers exceed the bed's {nz} layers",
                spec.fixed_layers
            ));
        }
        let m = spec.horizon_ratio;
        if m.is_nan() || m < 1.0 {
            return Err(format!("δ/Δs = {m} must be at least 1"));
        }
        let horizon = m * ds;
        let stencil = Self::stencil(&spec);
        let r = stencil.iter().map(|o| o.cells[0]).max().unwrap_or(0);
        for (axis, (&n, &p)) in spec.cells.iter().zip(&spec.periodic).enumerate() {
            if p && (n as i32) < 2 * r + 1 {
                return Err(format!(
                    "a periodic bed needs at least {} particles along axis {axis} for δ/Δs = \
                     {m} (has {n}): a particle would meet two images of one neighbour",
                    2 * r + 1
                ));
            }
        }
        assert!(stencil.len() <= u8::MAX as usize + 1, "stencil too large");
        let count = nx * ny * nz;
        let wrap = |i: i64, n: usize, periodic: bool| -> Option<usize> {
            if periodic {
                Some(i.rem_euclid(n as i64) as usize)
            } else if (0..n as i64).contains(&i) {
                Some(i as usize)
            } else {
                None
            }
        };
        let lists: Vec<Vec<(u32, u8)>> = (0..count)
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .map(|i| {
                let (ix, iy, iz) = (i % nx, (i / nx) % ny, i / (nx * ny));
                let mut l = Vec::with_capacity(stencil.len());
                for (e, o) in stencil.iter().enumerate() {
                    let jx = wrap(ix as i64 + o.cells[0] as i64, nx, spec.periodic[0]);
                    let jy = wrap(iy as i64 + o.cells[1] as i64, ny, spec.periodic[1]);
                    let jz = wrap(iz as i64 + o.cells[2] as i64, nz, false);
                    if let (Some(jx), Some(jy), Some(jz)) = (jx, jy, jz) {
                        l.push(((jx + nx * (jy + ny * jz)) as u32, e as u8));
                    }
                }
                l
            })
            .collect();
        let mut offsets = Vec::with_capacity(count + 1);
        offsets.push(0);
        for l in &lists {
            offsets.push(offsets.last().unwrap() + l.len());
        }
        let bonds = *offsets.last().unwrap();
        let mut neighbour = Vec::with_capacity(bonds);
        let mut entry = Vec::with_capacity(bonds);
        for l in lists {
            for (j, e) in l {
                neighbour.push(j);
                entry.push(e);
            }
        }
        let o = spec.origin;
        let x0 = (0..count)
            .map(|i| {
                let (ix, iy, iz) = (i % nx, (i / nx) % ny, i / (nx * ny));
                [
                    o[0] + (ix as f64 + 0.5) * ds,
                    o[1] + (iy as f64 + 0.5) * ds,
                    o[2] + (iz as f64 + 0.5) * ds,
                ]
            })
            .collect();
        let zero = vec![[0.0; 3]; count];
        Ok(Bed {
            spec,
            horizon,
            x0,
            u: zero.clone(),
            v: zero.clone(),
            a: zero.clone(),
            body_force: zero.clone(),
            damping: 0.0,
            stencil_bins: [Dim::Two, Dim::Three].map(|dim| {
                stencil
                    .iter()
                    .map(|o| surface::bin(o.xi, dim) as u8)
                    .collect()
            }),
            stencil,
            offsets,
            neighbour,
            entry,
            broken: (0..bonds).map(|_| AtomicU8::new(0)).collect(),
            cracked: (0..count).map(|_| AtomicU8::new(0)).collect(),
            old_v: zero.clone(),
            old_a: zero,
            detached: vec![false; count],
            time: 0.0,
            scratch: Vec::new(),
        })
    }

    /// The family stencil of a spec: every offset within the quadrature's reach.
    pub fn stencil(spec: &BedSpec) -> Vec<Offset> {
        let ds = spec.spacing;
        let horizon = spec.horizon_ratio * ds;
        let reach = spec.quadrature.reach(ds, horizon) * (1.0 + 1e-9);
        let r = (reach / ds).floor() as i32;
        let vol = ds * ds * ds;
        let mut stencil = Vec::new();
        for c in -r..=r {
            for b in -r..=r {
                for a in -r..=r {
                    let xi = [a as f64 * ds, b as f64 * ds, c as f64 * ds];
                    let len = norm(xi);
                    if (a, b, c) != (0, 0, 0) && len <= reach {
                        stencil.push(Offset {
                            cells: [a, b, c],
                            xi,
                            length: len,
                            weight: vol * spec.quadrature.factor(len, ds, horizon),
                        });
                    }
                }
            }
        }
        stencil
    }

    /// Bonds (counted from both ends) the lattice of a spec will have, without building it:
    /// along each axis an offset a pairs n particles when periodic, n − |a| otherwise.
    pub fn bond_count_of(spec: &BedSpec) -> f64 {
        let per_axis = |n: usize, a: i32, periodic: bool| {
            if periodic {
                n as f64
            } else {
                (n as f64 - a.unsigned_abs() as f64).max(0.0)
            }
        };
        Self::stencil(spec)
            .iter()
            .map(|o| {
                per_axis(spec.cells[0], o.cells[0], spec.periodic[0])
                    * per_axis(spec.cells[1], o.cells[1], spec.periodic[1])
                    * per_axis(spec.cells[2], o.cells[2], false)
            })
            .sum()
    }

    /// Resident bytes of a bed of `particles` and `bonds`: seven 3-vectors, the CSR offset
    /// and the eroded and cracked flags per particle, the force pass's buffers (reach + 1 = 4
    /// layers of 3-vectors per layer at δ ≤ 3Δs, 5 at δ = 4Δs), neighbour, stencil entry and
    /// broken flag per bond.
    pub fn state_bytes(particles: f64, bonds: f64) -> f64 {
        particles * (11.0 * 24.0 + 8.0 + 2.0) + bonds * 6.0
    }

    pub fn len(&self) -> usize {
        self.x0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x0.is_empty()
    }

    pub fn bond_count(&self) -> usize {
        self.neighbour.len()
    }

    /// Particles of the fixed bottom layers: the first `fixed()` indices.
    pub fn fixed(&self) -> usize {
        self.spec.cells[0] * self.spec.cells[1] * self.spec.fixed_layers
    }

    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        self.offsets[i]..self.offsets[i + 1]
    }

    pub fn is_broken(&self, k: usize) -> bool {
        self.broken[k].load(Relaxed) != 0
    }

    /// Breaks bond k of particle i and its twin (tests and pre-cracks).
    pub fn break_bond(&self, i: usize, k: usize) {
        self.broken[k].store(1, Relaxed);
        let j = self.neighbour[k] as usize;
        let back = self.range(j).find(|&q| self.neighbour[q] as usize == i);
        if let Some(q) = back {
            self.broken[q].store(1, Relaxed);
        }
        self.cracked[i].store(1, Relaxed);
        self.cracked[j].store(1, Relaxed);
    }

    /// The particles that have lost a bond since the last call (both ends of every bond
    /// broken since), in index order; clears the marks.
    pub fn take_cracked(&self) -> Vec<usize> {
        (0..self.len())
            .into_par_iter()
            .with_min_len(4096)
            .filter(|&i| {
                // Read before writing: most particles are not cracked.
                let c = &self.cracked[i];
                c.load(Relaxed) != 0 && c.swap(0, Relaxed) != 0
            })
            .collect()
    }

    pub fn broken_count(&self) -> usize {
        self.broken.iter().filter(|b| b.load(Relaxed) != 0).count()
    }

    /// Current position of particle i.
    #[inline]
    pub fn position(&self, i: usize) -> [f64; 3] {
        let (x, u) = (self.x0[i], self.u[i]);
        [x[0] + u[0], x[1] + u[1], x[2] + u[2]]
    }

    /// Current bond vector η = ξ + u_j − u_i of bond k of particle i.
    #[inline]
    pub fn bond_vector(&self, i: usize, k: usize) -> [f64; 3] {
        let xi = self.stencil[self.entry[k] as usize].xi;
        let (ui, uj) = (self.u[i], self.u[self.neighbour[k] as usize]);
        [
            xi[0] + (uj[0] - ui[0]),
            xi[1] + (uj[1] - ui[1]),
            xi[2] + (uj[2] - ui[2]),
        ]
    }

    /// Largest stable RK3 step: √3/ω_max (the scheme's imaginary-axis bound; with a damping ζ
    /// also below 2.5/ζ, its real-axis bound), with
    /// ω_max² = 2 Σ_j c V_j β/(ρ |ξ|) the full family's bound of Silling & Askari (2005) for
    /// velocity Verlet (whose bound is 2/ω_max).
    pub fn stable_dt(&self) -> f64 {
        let omega = self.omega_max();
        // The damping's decay is stable for ζΔt below RK3's real-axis bound, 2.51.
        let damped = if self.damping > 0.0 {
            2.5 / self.damping
        } else {
            f64::INFINITY
        };
        (3f64.sqrt() / omega).min(damped)
    }

    /// ω_max = √(2 Σ_j c V_j β/(ρ |ξ|)) [1/s].
    fn omega_max(&self) -> f64 {
        omega_max_of(&self.spec.material, &self.stencil)
    }

    /// Largest stable velocity-Verlet step: 2/ω_max, with a damping ζ also below 1/ζ (its
    /// explicit kicks halve the velocity's decay error there).
    pub fn verlet_stable_dt(&self) -> f64 {
        verlet_bound(self.omega_max(), self.damping)
    }

    /// [`Bed::verlet_stable_dt`] of a spec and damping, without building the lattice (the
    /// scene check's bound on `bed_interval`).
    pub fn verlet_stable_dt_of(spec: &BedSpec, damping: f64) -> f64 {
        verlet_bound(omega_max_of(&spec.material, &Self::stencil(spec)), damping)
    }

    /// A kick of the free particles by the last force pass: v += h a (velocity Verlet).
    pub fn kick(&mut self, h: f64) {
        let fixed = self.fixed();
        add_scaled(&mut self.v[fixed..], &self.a[fixed..], h);
    }

    /// A drift of the free particles: u += h v.
    pub fn drift(&mut self, h: f64) {
        let fixed = self.fixed();
        add_scaled(&mut self.u[fixed..], &self.v[fixed..], h);
    }

    /// Accelerations at the current displacements; bonds stretched beyond s0 break first
    /// (for good). With a damping ζ, a = (f + b)/ρ − ζ v: a bed at rest (v = 0) feels
    /// nothing of it, so its static answer under a steady load is the undamped one. Returns
    /// the bonds broken (counted from both ends).
    ///
    /// Each bond is evaluated once, from the end whose stencil entry is the larger (the
    /// stencil is point-symmetric and ordered by (c, b, a), so entry e's twin is S − 1 − e and
    /// the upper half points up or along the layer), and its force goes to both ends: half
    /// the bond-updates of sweeping every family from both ends. The sweep runs one layer
    /// per parallel job, each into its own buffer of the layers it reaches (its own and `reach`
    /// above), and the buffers are summed per particle in layer order, so the result does
    /// not depend on the thread count. Fixed particles deeper than a horizon below the free
    /// ones are skipped (no free neighbour); the upper fixed layers evaluate their bonds to
    /// free particles only (a fixed–fixed bond never stretches), and fixed particles keep
    /// a zero acceleration.
    pub fn compute_forces(&mut self) -> usize {
        let (c, s0, rho) = (
            self.spec.material.c,
            self.spec.material.s0,
            self.spec.material.density,
        );
        let fixed = self.fixed();
        let [_, _, nz] = self.spec.cells;
        let reach = self.stencil.iter().map(|o| o.cells[2]).max().unwrap_or(0) as usize;
        let layer = self.spec.cells[0] * self.spec.cells[1];
        let first = self.spec.fixed_layers.saturating_sub(reach);
        let span = (reach + 1) * layer;
        let twin_of = self.stencil.len() - 1;
        let half = (self.stencil.len() / 2) as u8;
        let zeta = self.damping;
        // Per stencil entry: c V_j β and 1/|ξ| (one division per bond, not two).
        let coef: Vec<(f64, f64)> = self
            .stencil
            .iter()
            .map(|o| (c * o.weight, 1.0 / o.length))
            .collect();
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.resize((nz - first) * span, [0.0; 3]);
        let (u, v, st, nb, en, br, off, bf, cr) = (
            &self.u,
            &self.v,
            &self.stencil,
            &self.neighbour,
            &self.entry,
            &self.broken,
            &self.offsets,
            &self.body_force,
            &self.cracked,
        );
        let broke: usize = scratch
            .par_chunks_mut(span)
            .enumerate()
            .map(|(b, buf)| {
                let base = (first + b) * layer;
                buf.fill([0.0; 3]);
                let mut broke = 0;
                for i in base..base + layer {
                    let ui = u[i];
                    let mut acc = [0.0; 3];
                    let list = off[i]..off[i + 1];
                    // The upper half of the family; for a fixed particle, its bonds to free
                    // particles: those of the upper layers, the tail of the list.
                    let mut start = list.start + en[list.clone()].partition_point(|&e| e < half);
                    if i < fixed {
                        start += nb[start..list.end].partition_point(|&j| (j as usize) < fixed);
                    }
                    for k in start..list.end {
                        if br[k].load(Relaxed) != 0 {
                            continue;
                        }
                        let e = en[k] as usize;
                        let o = &st[e];
                        let j = nb[k] as usize;
                        let uj = u[j];
                        let d = [
                            o.xi[0] + (uj[0] - ui[0]),
                            o.xi[1] + (uj[1] - ui[1]),
                            o.xi[2] + (uj[2] - ui[2]),
                        ];
                        let l = norm(d);
                        let (cw, inv) = coef[e];
                        let s = (l - o.length) * inv;
                        if s > s0 {
                            br[k].store(1, Relaxed);
                            let back = off[j]..off[j + 1];
                            let q = en[back.clone()]
                                .binary_search(&((twin_of - e) as u8))
                                .expect("a lattice family holds the twin of each bond");
                            br[back.start + q].store(1, Relaxed);
                            cr[i].store(1, Relaxed);
                            cr[j].store(1, Relaxed);
                            broke += 2;
                            continue;
                        }
                        let g = cw * s / l;
                        let bj = &mut buf[j - base];
                        for r in 0..3 {
                            acc[r] += g * d[r];
                            bj[r] -= g * d[r];
                        }
                    }
                    let bi = &mut buf[i - base];
                    for r in 0..3 {
                        bi[r] += acc[r];
                    }
                }
                broke
            })
            .sum();
        let scratch_ref = &scratch;
        self.a[fixed..]
            .par_iter_mut()
            .enumerate()
            .with_min_len(MIN_LEN)
            .for_each(|(q, ai)| {
                let i = q + fixed;
                let z = i / layer;
                let mut f = [0.0; 3];
                for b in z.saturating_sub(reach).max(first)..=z {
                    let p = scratch_ref[(b - first) * span + i - b * layer];
                    for r in 0..3 {
                        f[r] += p[r];
                    }
                }
                for r in 0..3 {
                    ai[r] = (f[r] + bf[i][r]) / rho - zeta * v[i][r];
                }
            });
        for ai in &mut self.a[..fixed] {
            *ai = [0.0; 3];
        }
        self.scratch = scratch;
        broke
    }

    /// Sub-stage s of Wray's RK3 over (u, v): the forces at the current state, then
    /// u += Δt(α_s v + β_s v_old), v += Δt(α_s a + β_s a_old). Fixed particles stay at rest.
    /// Returns the bonds broken by the force pass.
    pub fn stage(&mut self, s: usize, dt: f64) -> usize {
        let broke = self.compute_forces();
        let (alpha, beta) = RK3[s];
        let (ad, bd) = (alpha * dt, beta * dt);
        let fixed = self.fixed();
        (
            &mut self.u[fixed..],
            &mut self.v[fixed..],
            &mut self.old_v[fixed..],
            &mut self.old_a[fixed..],
        )
            .into_par_iter()
            .zip(&self.a[fixed..])
            .with_min_len(MIN_LEN)
            .for_each(|((u, v, ov, oa), a)| {
                for r in 0..3 {
                    let v0 = v[r];
                    u[r] += ad * v0 + bd * ov[r];
                    v[r] += ad * a[r] + bd * oa[r];
                    ov[r] = v0;
                    oa[r] = a[r];
                }
            });
        if s == RK3.len() - 1 {
            self.time += dt;
        }
        broke
    }

    /// One full RK3 step of the bed on its own.
    pub fn step(&mut self, dt: f64) -> usize {
        (0..RK3.len()).map(|s| self.stage(s, dt)).sum()
    }

    /// Σ ½ ρ V |v|² [J], summed in order: a parallel sum's rounding depends on how the work
    /// was split, and a probe must read the same on every run.
    pub fn kinetic_energy(&self) -> f64 {
        let rho = self.spec.material.density;
        let vol = self.spec.spacing.powi(3);
        self.v
            .iter()
            .map(|v| 0.5 * rho * vol * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
            .sum()
    }

    /// Marks the free particles that have lost every bond as eroded and freezes them where
    /// they came loose: zero velocity and tendencies, so that with no bond and no load (an
    /// eroded particle is no marker) every later sub-stage leaves them in place. Returns the
    /// particles newly eroded.
    pub fn detach_loose(&mut self) -> usize {
        let fixed = self.fixed();
        let loose: Vec<usize> = (fixed..self.len())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .filter(|&i| !self.detached[i] && self.range(i).all(|k| self.is_broken(k)))
            .collect();
        for &i in &loose {
            self.detached[i] = true;
            for f in [
                &mut self.v,
                &mut self.a,
                &mut self.old_v,
                &mut self.old_a,
                &mut self.body_force,
            ] {
                f[i] = [0.0; 3];
            }
        }
        loose.len()
    }

    /// Eroded particles so far.
    pub fn detached_count(&self) -> usize {
        self.detached.iter().filter(|&&d| d).count()
    }

    /// The state a restart needs (the last sub-stage's tendencies too: the first sub-stage
    /// multiplies them by β₁ = 0, which keeps the sign of a zero).
    pub fn state(&self) -> BedState {
        BedState {
            u: self.u.clone(),
            v: self.v.clone(),
            old_v: self.old_v.clone(),
            old_a: self.old_a.clone(),
            a: self.a.clone(),
            body_force: self.body_force.clone(),
            broken: self.broken.iter().map(|b| b.load(Relaxed)).collect(),
            detached: self.detached.clone(),
            time: self.time,
        }
    }

    pub fn set_state(&mut self, s: BedState) -> Result<(), String> {
        let n = self.len();
        let sizes = [
            s.u.len(),
            s.v.len(),
            s.old_v.len(),
            s.old_a.len(),
            s.a.len(),
            s.body_force.len(),
            s.detached.len(),
        ];
        if sizes.iter().any(|&m| m != n) {
            return Err(format!(
                "the saved bed has {} particles, this one {n}",
                s.u.len()
            ));
        }
        if s.broken.len() != self.bond_count() {
            return Err(format!(
                "the saved bed has {} bonds, this one {}",
                s.broken.len(),
                self.bond_count()
            ));
        }
        for (b, &v) in self.broken.iter().zip(&s.broken) {
            b.store(v, Relaxed);
        }
        // A saved state comes with the surface detected after its last broken bond.
        for c in &self.cracked {
            c.store(0, Relaxed);
        }
        self.u = s.u;
        self.v = s.v;
        self.old_v = s.old_v;
        self.old_a = s.old_a;
        self.a = s.a;
        self.body_force = s.body_force;
        self.detached = s.detached;
        self.time = s.time;
        Ok(())
    }

    /// Damage φ_i = 1 − (intact bond weight)/(initial bond weight).
    pub fn damage(&self) -> Vec<f64> {
        (0..self.len())
            .into_par_iter()
            .with_min_len(MIN_LEN)
            .map(|i| {
                let (mut all, mut intact) = (0.0, 0.0);
                for k in self.range(i) {
                    let w = self.stencil[self.entry[k] as usize].weight;
                    all += w;
                    if !self.is_broken(k) {
                        intact += w;
                    }
                }
                if all > 0.0 { 1.0 - intact / all } else { 1.0 }
            })
            .collect()
    }
}

/// ω_max = √(2 Σ_j c V_j β/(ρ |ξ|)) of a material over a stencil [1/s].
fn omega_max_of(m: &Pmb, stencil: &[Offset]) -> f64 {
    let stiff: f64 = stencil.iter().map(|o| m.c * o.weight / o.length).sum();
    (2.0 * stiff / m.density).sqrt()
}

/// 2/ω_max, and below 1/ζ with a damping ζ.
fn verlet_bound(omega: f64, damping: f64) -> f64 {
    let damped = if damping > 0.0 {
        1.0 / damping
    } else {
        f64::INFINITY
    };
    (2.0 / omega).min(damped)
}

/// y += h x, component by component, in parallel (a Verlet kick or drift).
fn add_scaled(y: &mut [[f64; 3]], x: &[[f64; 3]], h: f64) {
    y.par_iter_mut()
        .zip(x)
        .with_min_len(MIN_LEN)
        .for_each(|(y, x)| {
            for r in 0..3 {
                y[r] += h * x[r];
            }
        });
}
