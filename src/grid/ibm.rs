//! Immersed boundary by multi-direct forcing (Luo, Wang, Fan & Cen 2007; Breugem 2012,
//! *J. Comput. Phys.* 231, 4469) with the three-point regularised delta of Roma, Peskin &
//! Berger (1999, *J. Comput. Phys.* 153, 509), as the grid pathway's coupling to a solid.
//!
//! In every RK3 sub-stage, between the predicted velocity u* and the projection, the no-slip
//! condition at the Lagrangian markers X_l (velocity V_l, volume ΔV_l) is imposed by
//! `iterations` passes of
//!
//!   U_l = Σ_n u*_n δ_h(x_n − X_l) Δx Δy Δz,    F_l = (V_l − U_l)/(c_s Δt),
//!   u*_n += c_s Δt Σ_l F_l δ_h(x_n − X_l) ΔV_l,
//!
//! for each velocity component on its own staggered points (c_s = α_s + β_s). Each pass
//! removes most of the slip the spreading of neighbouring markers left; the force F_l summed
//! over the passes is the force per unit mass the boundary exerts on the fluid.
//!
//! The delta is the product of φ(r/Δ) over the three axes, φ the Roma kernel, which spans
//! three points per axis. It needs equal spacing along each axis, so an IBM needs a uniform z
//! grid. Along periodic axes the stencil wraps; points on a wall or beyond it are left out of
//! both interpolation and spreading (the two stay transposes of one another).

use std::marker::PhantomData;
use std::ops::Range;
use std::time::{Duration, Instant};

use rayon::prelude::*;

use super::bc::YBoundary;
use super::fluid::{Fluid, RK3};
use super::mesh::Mesh;
use crate::shell::element::dot;

/// Roma et al.'s three-point kernel φ(r), r in grid spacings: ∫φ = 1, Σ_i φ(i − ξ) = 1 and
/// Σ_i (i − ξ) φ(i − ξ) = 0 for every ξ.
pub fn roma(r: f64) -> f64 {
    let r = r.abs();
    if r <= 0.5 {
        (1.0 + (1.0 - 3.0 * r * r).sqrt()) / 3.0
    } else if r <= 1.5 {
        let q = 1.0 - r;
        (5.0 - 3.0 * r - (1.0 - 3.0 * q * q).max(0.0).sqrt()) / 6.0
    } else {
        0.0
    }
}

/// φ(r₀ − 1), φ(r₀), φ(r₀ + 1) for r₀ in [−½, ½], the kernel at the three points about the
/// one nearest ξ (r₀ = round(ξ) − ξ): with s = √(1 − 3r₀²), φ(r₀) = (1 + s)/3 and φ(r₀ ∓ 1) =
/// (1 − φ(r₀) ± r₀)/2, one square root for the three instead of one each ([`roma`]'s values to
/// round-off; they sum to 1 and Σ rφ = 0 as the kernel's).
pub fn roma3(r0: f64) -> [f64; 3] {
    let mid = (1.0 + (1.0 - 3.0 * r0 * r0).sqrt()) / 3.0;
    let rest = 1.0 - mid;
    [0.5 * (rest + r0), mid, 0.5 * (rest - r0)]
}

/// Lagrangian markers: where the boundary is and how it moves.
#[derive(Debug, Clone, Default)]
pub struct Markers {
    pub x: Vec<[f64; 3]>,
    pub v: Vec<[f64; 3]>,
    /// ΔV_l: the boundary area the marker stands for times the grid spacing [m³].
    pub volume: Vec<f64>,
}

impl Markers {
    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    /// A flat plate of nx × ny markers at height z, spaced Δx × Δy from (x0, y0), each
    /// standing for Δx Δy Δz, moving with `velocity`.
    pub fn plane(m: &Mesh, z: f64, origin: [f64; 2], velocity: [f64; 3]) -> Self {
        let [nx, ny, _] = m.n;
        let dz = m.dzf[1];
        let mut s = Markers::default();
        for j in 0..ny {
            for i in 0..nx {
                s.x.push([origin[0] + i as f64 * m.dx, origin[1] + j as f64 * m.dy, z]);
                s.v.push(velocity);
                s.volume.push(m.dx * m.dy * dz);
            }
        }
        s
    }
}

/// Sets directly held grid points and returns Σ (V − u*) ΔV [m⁴/s] (see
/// [`Ibm::force_holding`]): all of them with `None`, with `Some(reach)` only those whose grid
/// index of component c lies in `reach[c]` (the others have not changed since they were last
/// set, so setting them again would change nothing).
pub type Hold<'a> = dyn FnMut(&mut Fluid, Option<&[Range<usize>; 3]>) -> [f64; 3] + 'a;

/// What one or more passes of a set of stencils touch, per component: the grid indices
/// (lowest, one past the highest) and the planes along z.
#[derive(Clone)]
struct Reach {
    index: [Range<usize>; 3],
    planes: [Range<usize>; 3],
}

/// One marker's stencils for the three velocity components, kept separable (the passes read
/// them again and again): per axis, the three points' offsets into the field (i, s_y j, s_z
/// k; 32 bits, [`Ibm::new`] checks the fields fit) and weights φ, once for the component on
/// the faces normal to the axis and once for the two at cell centres along it, which share it
/// (six axes instead of nine, a third less memory than a stencil per component and a ninth of
/// the 27 products). A point on or beyond a wall has weight 0 along that axis and the offset
/// of the nearest counted point, so that it reads and writes only points the stencil holds
/// anyway.
#[derive(Debug, Clone, Copy, Default)]
struct Stencil {
    /// Per axis q: [the face component's (c = q), the centred ones' (c ≠ q)].
    idx: [[[u32; 3]; 2]; 3],
    w: [[[f64; 3]; 2]; 3],
}

impl Stencil {
    /// Component c's axis q: its offsets and weights.
    #[inline(always)]
    fn axis(&self, q: usize, c: usize) -> (&[u32; 3], &[f64; 3]) {
        let v = usize::from(c != q);
        (&self.idx[q][v], &self.w[q][v])
    }

    /// Σ u_n φ_x φ_y φ_z over the 27 points of each component's stencil, z outermost, x
    /// innermost, the weight formed as (φ_x φ_y) φ_z; the three components' sums are
    /// interleaved so that their additions overlap, each in that order. With flags (0 or 1)
    /// for u the sum is the share of the stencil on the flagged points, to the bit the sum
    /// over a field of 0.0 and 1.0.
    #[inline]
    fn interpolate3<T: Copy + Into<f64>>(fields: [&[T]; 3], s: &Stencil) -> [f64; 3] {
        let mut sum = [0.0; 3];
        for r in 0..3 {
            for b in 0..3 {
                for a in 0..3 {
                    for c in 0..3 {
                        let ((ix, wx), (iy, wy), (iz, wz)) =
                            (s.axis(0, c), s.axis(1, c), s.axis(2, c));
                        let n = (ix[a] + (iy[b] + iz[r])) as usize;
                        sum[c] += fields[c][n].into() * (wx[a] * wy[b] * wz[r]);
                    }
                }
            }
        }
        sum
    }

    /// Adds g_c φ_x φ_y φ_z to the points of each component c's stencil, in the order of
    /// [`Stencil::interpolate3`], the three components interleaved (their additions overlap).
    ///
    /// # Safety
    /// No other thread reads or writes these points meanwhile.
    #[inline]
    unsafe fn spread3(s: &Stencil, g: [f64; 3], f: Fields) {
        for r in 0..3 {
            for b in 0..3 {
                for a in 0..3 {
                    for c in 0..3 {
                        let ((ix, wx), (iy, wy), (iz, wz)) =
                            (s.axis(0, c), s.axis(1, c), s.axis(2, c));
                        let n = (ix[a] + (iy[b] + iz[r])) as usize;
                        // SAFETY: the stencil's points lie in the fields (the grid's indices),
                        // and the caller has them to itself.
                        unsafe { *f[c].at(n) += g[c] * (wx[a] * wy[b] * wz[r]) };
                    }
                }
            }
        }
    }
}

/// A slice written from several threads, each at points no other thread touches meanwhile
/// (the spreading's bands, the held interior's chunks).
#[derive(Clone, Copy)]
pub(crate) struct Shared<'a> {
    ptr: *mut f64,
    len: usize,
    _slice: PhantomData<&'a mut [f64]>,
}

// SAFETY: its users write each point from one thread at a time (see `Shared::at`).
unsafe impl Send for Shared<'_> {}
unsafe impl Sync for Shared<'_> {}

impl<'a> Shared<'a> {
    pub(crate) fn new(s: &'a mut [f64]) -> Self {
        Shared {
            ptr: s.as_mut_ptr(),
            len: s.len(),
            _slice: PhantomData,
        }
    }

    /// Point n.
    ///
    /// # Safety
    /// n < the slice's length, and no other thread reads or writes point n meanwhile.
    #[inline]
    pub(crate) unsafe fn at(self, n: usize) -> *mut f64 {
        debug_assert!(n < self.len);
        // SAFETY: in bounds (the caller's promise).
        unsafe { self.ptr.add(n) }
    }
}

/// The three velocity fields, written by bands of markers that share no point
/// ([`Ibm::spread_into`]).
type Fields<'a> = [Shared<'a>; 3];

/// The markers bucketed into fixed bands of rows along y, for the parallel spreading: a
/// marker's stencils reach from two rows below the row of its centre point to one above, so
/// two bands of at least 3 rows with a band between them share no point. The bands follow
/// the grid (n_b = ⌊n_y/3⌋, one fewer if that is odd and y wraps, so that the first and the
/// last band differ in parity), not the number of threads.
#[derive(Debug, Clone, Default)]
struct Bands {
    /// Marker indices, band by band, each band in the markers' order.
    order: Vec<usize>,
    /// Where each band starts in `order` (one entry more than bands).
    start: Vec<usize>,
}

impl Bands {
    const ROWS: usize = 3;

    /// Each row's band along y (the middle of u's y axis, cell-centred, j in 1..=n_y, with
    /// the ghosts at 0 and n_y + 1 in the first and last): band ⌊(j − 1) n_b / n_y⌋, whose
    /// rows number at least ⌊n_y/n_b⌋ ≥ 3.
    fn of_rows(m: &Mesh, y_periodic: bool) -> Vec<u32> {
        let ny = m.n[1];
        let mut nb = (ny / Self::ROWS).max(1);
        if y_periodic && nb > 1 && nb % 2 == 1 {
            nb -= 1;
        }
        (0..ny + 2)
            .map(|j| ((j.clamp(1, ny) - 1) * nb / ny) as u32)
            .collect()
    }

    /// Buckets the markers by their bands (`band`, from [`Bands::of_rows`] of `nb` bands).
    fn sort(&mut self, nb: usize, band: &[u32]) {
        self.start.clear();
        self.start.resize(nb + 1, 0);
        for &b in band {
            self.start[b as usize + 1] += 1;
        }
        for b in 0..nb {
            self.start[b + 1] += self.start[b];
        }
        let mut next = self.start[..nb].to_vec();
        self.order.resize(band.len(), 0);
        for (l, &b) in band.iter().enumerate() {
            let b = b as usize;
            self.order[next[b]] = l;
            next[b] += 1;
        }
    }
}

/// The markers' stencils of a sub-stage and what the passes take from them (buffers kept
/// from one sub-stage to the next).
#[derive(Debug, Clone, Default)]
struct Stencils {
    each: Vec<Stencil>,
    /// Per marker and component, the share of its stencil on the flagged points (see
    /// [`Ibm::held_share`]).
    share: Vec<[f64; 3]>,
    /// Each marker's band and the markers bucketed by band, for the spreading.
    band: Vec<u32>,
    bands: Bands,
}

/// One axis of a [`Stencil`]: offsets and weights of its three points.
type Axis = ([u32; 3], [f64; 3]);

/// The multi-direct forcing and what it measured in the last sub-stage.
#[derive(Debug, Clone)]
pub struct Ibm {
    pub iterations: usize,
    /// Force per unit mass on the fluid at each marker, summed over the passes of the last
    /// sub-stage [m/s²].
    pub force: Vec<[f64; 3]>,
    /// Σ_s c_s F_l,s over the sub-stages of the current step (Σ c_s = 1): the momentum the
    /// forcing added over the step per Δt. The last sub-stage's force alone is off by the
    /// slip the stages leave (≈ 5 % for a bed under Couette flow).
    pub step_force: Vec<[f64; 3]>,
    /// Force per unit mass times volume of the directly held points (the bed's interior,
    /// [`super::bed_interior`]) on the fluid, summed over the passes of the last sub-stage,
    /// and its Σ_s c_s average over the step [m⁴/s²].
    pub held_force: [f64; 3],
    pub held_step_force: [f64; 3],
    /// Largest and root-mean-square |V_l − U_l| after the last pass of the last sub-stage,
    /// before the projection [m/s].
    pub slip_max: f64,
    pub slip_rms: f64,
    /// Wall time of the forcing's parts since the last reset (`rupture bench --grid-bed`).
    pub times: ForcingTimes,
    /// Whether the next sub-stage measures the slip left after its last pass (`slip_max`,
    /// `slip_rms`; default true). Without, that pass's interpolation is skipped (its force is
    /// still added) and the slips keep the values of the last sub-stage that measured them.
    pub measure_slip: bool,
    /// Per component, 1 on points whose share of each marker's spreading is wanted (the held
    /// interior's, [`Ibm::held_share`]) and 0 elsewhere; empty for none.
    pub held_flags: [Vec<u8>; 3],
    /// The stencils and slips of the last sub-stage (buffers kept between sub-stages).
    stencils: Stencils,
    slip: Vec<[f64; 3]>,
}

/// Wall time of the parts of [`Ibm::force_holding`], summed over sub-stages.
#[derive(Debug, Clone, Copy, Default)]
pub struct ForcingTimes {
    /// The markers' delta stencils, their reach, their shares on the held points and, in the
    /// same sweep, the first pass's interpolation.
    pub stencils: Duration,
    /// The later interpolations of the fluid's velocity at the markers (the last one
    /// measures the slip left).
    pub interpolation: Duration,
    /// The spreading of the forces to the grid.
    pub spreading: Duration,
    /// The directly held points (the bed's interior): the first set and the later ones
    /// within the stencils' reach.
    pub holding: Duration,
    /// The ghosts over the changed planes.
    pub ghosts: Duration,
}

impl Ibm {
    /// Checks that the mesh allows the delta (uniform z) and the marker count.
    pub fn new(m: &Mesh, iterations: usize) -> Result<Self, String> {
        let dz = m.dzf[1];
        let uniform = m.dzf[1..=m.n[2]]
            .iter()
            .all(|d| (d - dz).abs() <= 1e-9 * dz);
        if !uniform {
            return Err(
                "an immersed boundary needs a uniform grid along z (stretching = 0)".into(),
            );
        }
        if iterations == 0 {
            return Err("an immersed boundary needs at least one forcing iteration".into());
        }
        if m.len() > u32::MAX as usize {
            return Err(format!(
                "an immersed boundary indexes the grid with 32 bits: {} × {} × {} cells have \
                 too many points; use fewer cells",
                m.n[0], m.n[1], m.n[2]
            ));
        }
        Ok(Ibm {
            iterations,
            force: Vec::new(),
            step_force: Vec::new(),
            held_force: [0.0; 3],
            held_step_force: [0.0; 3],
            slip_max: 0.0,
            slip_rms: 0.0,
            times: ForcingTimes::default(),
            measure_slip: true,
            held_flags: Default::default(),
            stencils: Stencils::default(),
            slip: Vec::new(),
        })
    }

    /// One axis of a stencil: the three points' offsets (index times `stride`) and weights
    /// about `xh`, the coordinate in spacings, for a component at `offset` cells along the
    /// axis; along an n-periodic axis the indices wrap, else only the points 1..=top count
    /// (the others weigh 0 at the nearest of those).
    fn axis(xh: f64, offset: f64, n: usize, wrap: bool, top: usize, stride: usize) -> Axis {
        // Index coordinate: point i of the component sits at (i − offset) h.
        let xi = xh + offset;
        let centre = xi.round();
        let base = centre as i64 - 1;
        let phi = roma3(centre - xi);
        let first = if wrap {
            // (base − 1) mod n, without the division where it already lies in 0..n.
            let f = base - 1;
            (if (0..n as i64).contains(&f) {
                f
            } else {
                f.rem_euclid(n as i64)
            }) as usize
        } else {
            0
        };
        let (mut idx, mut w) = ([0; 3], [0.0; 3]);
        for p in 0..3 {
            let i = base + p as i64;
            let k = if wrap {
                // (i − 1) mod n + 1, one division per axis.
                let v = first + p;
                (if v >= n { v % n } else { v }) + 1
            } else {
                i.clamp(1, top as i64) as usize
            };
            idx[p] = (k * stride) as u32;
            if wrap || (1..=top as i64).contains(&i) {
                w[p] = phi[p];
            }
        }
        (idx, w)
    }

    /// The three components' stencils at x. Along each axis the component on the faces
    /// normal to it sits at offset 0 (a wall-normal component's unknowns are 1..n−1) and the
    /// other two at cell centres, offset ½ (unknowns 1..n), so those two share that axis.
    fn stencil3(m: &Mesh, y_periodic: bool, x: [f64; 3]) -> Stencil {
        let n = m.n;
        let h = [m.dx, m.dy, m.dzf[1]];
        let stride = [1, m.sy(), m.sz()];
        let wrap = [true, y_periodic, false];
        let mut s = Stencil::default();
        for q in 0..3 {
            let xh = x[q] / h[q];
            let on = |offset, top| Self::axis(xh, offset, n[q], wrap[q], top, stride[q]);
            for (v, (offset, top)) in [(0.0, n[q] - 1), (0.5, n[q])].into_iter().enumerate() {
                (s.idx[q][v], s.w[q][v]) = on(offset, top);
            }
        }
        s
    }

    /// The markers' stencils into `out` and, in the same parallel pass, their bands, their
    /// shares on the flagged points of `flags` (zeros without), their reach (the grid
    /// indices and z planes they read and write, per component: the planes of each index
    /// range's ends, a superset of the planes touched) and, with `fields`, the first pass's
    /// slip V_l − U_l into `slip` (the stencil read once for the share and the velocity
    /// while it is in cache; `slip` is left as it is without).
    fn stencils_into(
        m: &Mesh,
        y_periodic: bool,
        markers: &Markers,
        flags: &[Vec<u8>; 3],
        out: &mut Stencils,
        fields: Option<[&[f64]; 3]>,
        slip: &mut Vec<[f64; 3]>,
    ) -> Reach {
        let none = [(u32::MAX, 0); 3];
        let join = |a: [(u32, u32); 3], b: [(u32, u32); 3]| {
            std::array::from_fn(|c| (a[c].0.min(b[c].0), a[c].1.max(b[c].1)))
        };
        let n = markers.len();
        // Every entry is written below: no clearing.
        out.each.resize(n, Stencil::default());
        out.share.resize(n, [0.0; 3]);
        out.band.resize(n, 0);
        slip.resize(n, [0.0; 3]);
        // The markers' velocities matter only for the slip (helpers may leave them out).
        let still;
        let v = match fields {
            Some(_) => {
                assert_eq!(markers.v.len(), n, "a velocity per marker");
                &markers.v
            }
            None => {
                still = vec![[0.0; 3]; n];
                &still
            }
        };
        let row_band = Bands::of_rows(m, y_periodic);
        let (sy, flagged) = (m.sy() as u32, !flags[0].is_empty());
        let flags = [&flags[0][..], &flags[1], &flags[2]];
        let ends = out
            .each
            .par_iter_mut()
            .zip(&mut out.share)
            .zip(&mut out.band)
            .zip(&markers.x)
            .zip(&mut slip[..])
            .zip(v)
            .fold(
                || none,
                |acc, (((((s, share), band), x), d), v)| {
                    *s = Self::stencil3(m, y_periodic, *x);
                    *band = row_band[(s.axis(1, 0).0[1] / sy) as usize];
                    // Both read the stencil just built, while it is in cache.
                    *share = if flagged {
                        Stencil::interpolate3(flags, s)
                    } else {
                        [0.0; 3]
                    };
                    let u = fields.map(|f| Stencil::interpolate3(f, s));
                    if let Some(u) = u {
                        *d = std::array::from_fn(|c| v[c] - u[c]);
                    }
                    let one = std::array::from_fn(|c| {
                        let (ix, iy, iz) = (s.axis(0, c).0, s.axis(1, c).0, s.axis(2, c).0);
                        let lo = |a: &[u32; 3]| a[0].min(a[1]).min(a[2]);
                        let hi = |a: &[u32; 3]| a[0].max(a[1]).max(a[2]);
                        (lo(ix) + lo(iy) + lo(iz), hi(ix) + hi(iy) + hi(iz) + 1)
                    });
                    join(acc, one)
                },
            )
            .reduce(|| none, join);
        let nb = row_band.last().map_or(1, |&b| b as usize + 1);
        out.bands.sort(nb, &out.band);
        let sz = m.sz();
        let index: [Range<usize>; 3] = ends.map(|(lo, hi)| (lo.min(hi) as usize)..hi as usize);
        let planes = index
            .clone()
            .map(|r| r.start / sz..r.end.div_ceil(sz).max(r.start / sz));
        Reach { index, planes }
    }

    /// Fluid velocity at each marker, interpolated with the delta.
    pub fn velocity_at(fluid: &Fluid, markers: &Markers) -> Vec<[f64; 3]> {
        let y_periodic = fluid.cfg.boundaries.y == YBoundary::Periodic;
        let mut st = Stencils::default();
        let none = Default::default();
        let mut slip = Vec::new();
        Self::stencils_into(
            &fluid.mesh,
            y_periodic,
            markers,
            &none,
            &mut st,
            None,
            &mut slip,
        );
        let fields = [&fluid.u[..], &fluid.v, &fluid.w];
        st.each
            .par_iter()
            .map(|s| Stencil::interpolate3(fields, s))
            .collect()
    }

    /// Per marker of the last forcing and component, Σ_n h_n δ_h(x_n − X_l) ΔxΔyΔz with h
    /// the [`Ibm::held_flags`]: the share of the marker's spreading that lands on the flagged
    /// points (zeros without flags).
    pub fn held_share(&self) -> &[[f64; 3]] {
        &self.stencils.share
    }

    /// Adds Σ_l d_l δ_h(x_n − X_l) ΔV_l to each velocity component (the transpose of
    /// [`Ibm::velocity_at`] up to the cell volume): velocity increments d_l at the markers
    /// spread to the grid, ghosts updated.
    pub fn spread(fluid: &mut Fluid, markers: &Markers, d: &[[f64; 3]]) {
        let m = &fluid.mesh;
        let y_periodic = fluid.cfg.boundaries.y == YBoundary::Periodic;
        let mut st = Stencils::default();
        let (none, mut slip) = (Default::default(), Vec::new());
        Self::stencils_into(m, y_periodic, markers, &none, &mut st, None, &mut slip);
        let cell = m.dx * m.dy * m.dzf[1];
        Self::spread_into(fluid, &st, d, &markers.volume, cell);
        fluid.apply_bc();
    }

    /// Spreading band by band ([`Bands`]): the even bands in parallel, then the odd ones, each
    /// band's markers in their order. Bands of one parity share no point, so a point takes its
    /// increments from at most two bands, in a fixed order, whatever the number of threads:
    /// the same bits on any number, the direct sum in the markers' order to round-off. (One job
    /// per velocity component left one of two cores idle a third of the time; cutting each
    /// component's rows into slabs that each read every marker's stencil doubled the memory
    /// traffic.)
    fn spread_into(fluid: &mut Fluid, st: &Stencils, d: &[[f64; 3]], volume: &[f64], cell: f64) {
        let fields: Fields = [
            Shared::new(&mut fluid.u),
            Shared::new(&mut fluid.v),
            Shared::new(&mut fluid.w),
        ];
        let (bands, each) = (&st.bands, &st.each);
        let nb = bands.start.len() - 1;
        for parity in 0..2 {
            (0..(nb - parity).div_ceil(2))
                .into_par_iter()
                .for_each(|k| {
                    let b = 2 * k + parity;
                    for &l in &bands.order[bands.start[b]..bands.start[b + 1]] {
                        let g = std::array::from_fn(|c| d[l][c] * volume[l] / cell);
                        // SAFETY: only this band writes its rows in this parity's sweep.
                        unsafe { Stencil::spread3(&each[l], g, fields) };
                    }
                });
        }
    }

    /// The forcing of sub-stage s on the predicted velocity (call between
    /// [`Fluid::predict_stage`] and [`Fluid::project_stage`]).
    pub fn force(&mut self, fluid: &mut Fluid, markers: &Markers, s: usize, dt: f64) {
        self.force_holding(fluid, markers, None, s, dt);
    }

    /// [`Ibm::force`] with points held directly: `hold` sets them (the bed's interior) and
    /// returns Σ (V − u*) ΔV, before every pass and once after the last, so the held points
    /// enter the projection at their velocity and the last slip is measured beside them.
    /// After the first pass only the held points within the stencils' reach can have moved
    /// away from their values, so only those are set again; and since the stencils and the
    /// held points are interior points, the ghosts are set once at the end, over the planes
    /// that changed. `held_planes` are the z planes of the held points (the first set's
    /// reach).
    pub fn force_holding(
        &mut self,
        fluid: &mut Fluid,
        markers: &Markers,
        mut hold: Option<(&mut Hold, [Range<usize>; 3])>,
        s: usize,
        dt: f64,
    ) {
        let t = Instant::now();
        let m = &fluid.mesh;
        let y_periodic = fluid.cfg.boundaries.y == YBoundary::Periodic;
        let mut st = std::mem::take(&mut self.stencils);
        let cdt = (RK3[s].0 + RK3[s].1) * dt;
        let cell = m.dx * m.dy * m.dzf[1];
        self.force.clear();
        self.force.resize(markers.len(), [0.0; 3]);
        let mut slip = std::mem::take(&mut self.slip);
        self.held_force = [0.0; 3];
        self.times.stencils += t.elapsed();
        // The stencils' reach, from the first pass on (the first set of the held points is
        // the whole set).
        let mut reach = None;
        for pass in 0..=self.iterations {
            if let Some((hold, _)) = hold.as_mut() {
                let t = Instant::now();
                let within = reach.as_ref().map(|r: &Reach| &r.index);
                let held = hold(fluid, within);
                for (f, d) in self.held_force.iter_mut().zip(held) {
                    *f += d / cdt;
                }
                self.times.holding += t.elapsed();
            }
            let t = Instant::now();
            let fields = [&fluid.u[..], &fluid.v, &fluid.w];
            if pass == 0 {
                // The stencils with the first interpolation, which sets every slip.
                let flags = &self.held_flags;
                let r = Self::stencils_into(
                    &fluid.mesh,
                    y_periodic,
                    markers,
                    flags,
                    &mut st,
                    Some(fields),
                    &mut slip,
                );
                reach = Some(r);
                self.times.stencils += t.elapsed();
            } else if pass == self.iterations && !self.measure_slip {
                // The last pass's force, F_l += (V_l − U_l)/(c_s Δt), without the
                // interpolation that would measure the slip it leaves.
                self.force.par_iter_mut().zip(&slip).for_each(|(f, d)| {
                    for c in 0..3 {
                        f[c] += d[c] / cdt;
                    }
                });
                self.times.interpolation += t.elapsed();
                break;
            } else {
                // The force of the previous pass, F_l += (V_l − U_l)/(c_s Δt), taken before
                // its slip is overwritten.
                slip.par_iter_mut()
                    .zip(&mut self.force)
                    .zip(&st.each)
                    .zip(&markers.v)
                    .for_each(|(((d, f), s), v)| {
                        for c in 0..3 {
                            f[c] += d[c] / cdt;
                        }
                        let u = Stencil::interpolate3(fields, s);
                        for c in 0..3 {
                            d[c] = v[c] - u[c];
                        }
                    });
                self.times.interpolation += t.elapsed();
            }
            if pass == self.iterations {
                break; // the last interpolation only measures the slip left
            }
            let t = Instant::now();
            Self::spread_into(fluid, &st, &slip, &markers.volume, cell);
            self.times.spreading += t.elapsed();
        }
        let reach = reach.expect("at least one pass");
        self.stencils = st;
        let t = Instant::now();
        let changed: [Range<usize>; 3] = std::array::from_fn(|c| {
            let (r, h) = (&reach.planes[c], hold.as_ref().map(|h| &h.1[c]));
            match h {
                Some(h) if !h.is_empty() => r.start.min(h.start)..r.end.max(h.end),
                _ => r.clone(),
            }
        });
        fluid.apply_bc_planes(&changed);
        self.times.ghosts += t.elapsed();
        if s == 0 || self.step_force.len() != markers.len() {
            self.step_force = vec![[0.0; 3]; markers.len()];
        }
        let cs = RK3[s].0 + RK3[s].1;
        if s == 0 {
            self.held_step_force = [0.0; 3];
        }
        for (a, f) in self.held_step_force.iter_mut().zip(self.held_force) {
            *a += cs * f;
        }
        for (a, f) in self.step_force.iter_mut().zip(&self.force) {
            for c in 0..3 {
                a[c] += cs * f[c];
            }
        }
        if self.measure_slip {
            let n = markers.len().max(1) as f64;
            let mag = |d: &[f64; 3]| dot(*d, *d).sqrt();
            self.slip_max = slip.iter().map(mag).fold(0.0, f64::max);
            self.slip_rms = (slip.iter().map(|d| mag(d).powi(2)).sum::<f64>() / n).sqrt();
        }
        self.slip = slip;
    }
}
