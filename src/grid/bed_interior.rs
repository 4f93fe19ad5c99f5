//! The bed's interior held at the solid's velocity: direct forcing on the grid points inside
//! the bed, below its surface markers.
//!
//! The markers impose no-slip on the bed's surface only; the fluid below them is otherwise
//! free, and a channel whose flow rate is held over the whole box (bed included) then drives
//! a flow through a periodic bed. Every velocity point whose position lies in the cell
//! (edge Δs) of a bed particle that is not eroded and not a marker (an interior or fixed
//! particle) is set to that particle's velocity in each forcing pass, u*_n = v_p, the force
//! per unit mass (v_p − u*_n)/(c_s Δt) on the fluid there being the interior's share of the
//! force on the bed. A point is assigned by the particle's reference cell (the bed moves by
//! a small fraction of Δs), a point on a face to the upper cell. The set is rebuilt whenever
//! the markers change, so cells of eroded particles open to the flow and cells of newly
//! exposed particles are left to their markers.
//!
//! With the bed loaded by the forcing ([`super::bed_coupling::BedLoad::Forcing`]) the set
//! also lists, for every marker particle, the points of its cell behind the surface (the
//! particle's centre plane normal to n̂, where the effective wall of retracted markers lies),
//! each weighted by the share of its control volume (a slab of one cell across n̂) behind
//! that plane: with the held points they make up the fluid inside the bed whose momentum
//! enters the internal-fluid correction.

use std::ops::Range;

use rayon::prelude::*;

use super::bc::YBoundary;
use super::fluid::Fluid;
use super::ibm::Shared;
use super::mesh::Mesh;
use crate::peri::bed::Bed;

/// The held points of each velocity component, (grid index, bed particle) in grid order,
/// cut into chunks for the parallel sets, and, listed per free particle ([`Inside`]), the
/// points inside it: its held points and the measured ones (those of the marker particles'
/// cells behind their surface, weighted, and the interior's when it is not held).
#[derive(Debug, Clone, Default)]
pub struct Interior {
    points: [Vec<(u32, u32)>; 3],
    /// Where each chunk of a component's points starts, and its points' count last.
    chunks: [Vec<usize>; 3],
    inside: Inside,
}

/// The points inside each free particle (from the bed's first free one), per particle and
/// component in the order of the component's lists (its held points, then its measured
/// ones): the fluid whose momentum the load by the forcing needs, read particle by particle
/// in one pass (the fixed layers' points, whose sums no one reads, left out).
#[derive(Debug, Clone, Default)]
struct Inside {
    /// The bed's first free particle.
    first: usize,
    /// Start of particle p's list of component c at 3 (p − first) + c, one more at the end.
    start: Vec<u32>,
    /// Grid index and weight (1 for a held point) of each listed point.
    index: Vec<u32>,
    weight: Vec<f64>,
}

impl Inside {
    /// The lists of the particles from `first` on (of `particles`), held points first.
    fn build(
        first: usize,
        particles: usize,
        points: &[Vec<(u32, u32)>; 3],
        measured: &[Vec<(usize, usize, f64)>; 3],
    ) -> Self {
        let slots = 3 * particles.saturating_sub(first);
        let slot = |p: usize, c: usize| (p >= first).then(|| 3 * (p - first) + c);
        let mut count = vec![0u32; slots + 1];
        for c in 0..3 {
            let held = points[c].iter().map(|q| q.1 as usize);
            for p in held.chain(measured[c].iter().map(|q| q.1)) {
                if let Some(k) = slot(p, c) {
                    count[k + 1] += 1;
                }
            }
        }
        for k in 0..slots {
            count[k + 1] += count[k];
        }
        let total = count[slots] as usize;
        let (mut index, mut weight) = (vec![0u32; total], vec![0.0; total]);
        let mut next = count.clone();
        let grid = |n: usize| u32::try_from(n).expect("a grid of fewer than 2³² points");
        for c in 0..3 {
            let held = points[c]
                .iter()
                .map(|&(n, p)| (n as usize, p as usize, 1.0));
            for (n, p, w) in held.chain(measured[c].iter().copied()) {
                if let Some(k) = slot(p, c) {
                    let at = next[k] as usize;
                    (index[at], weight[at]) = (grid(n), w);
                    next[k] += 1;
                }
            }
        }
        Inside {
            first,
            start: count,
            index,
            weight,
        }
    }
}

/// Held points per chunk, at least: a chunk ends only where no particle has points on both
/// sides, so that chunks set their points and book their particles' changes in parallel.
const CHUNK: usize = 16384;

/// The chunks' starts of a list of (point, particle), and its length last.
fn chunks(points: &[(u32, u32)], particles: usize) -> Vec<usize> {
    let mut last = vec![0usize; particles];
    for (q, &(_, p)) in points.iter().enumerate() {
        last[p as usize] = q;
    }
    let mut starts = vec![0];
    // The furthest last point of the particles met so far.
    let mut reach = 0;
    for (q, &(_, p)) in points.iter().enumerate() {
        reach = reach.max(last[p as usize]);
        if reach == q && q + 1 - starts[starts.len() - 1] >= CHUNK && q + 1 < points.len() {
            starts.push(q + 1);
        }
    }
    starts.push(points.len());
    starts
}

/// Staggered offset of each component along each axis, in cells (as the forcing's): point i
/// of component c sits at (i − OFFSET[c][q]) h along axis q.
const OFFSET: [[f64; 3]; 3] = [[0.0, 0.5, 0.5], [0.5, 0.0, 0.5], [0.5, 0.5, 0.0]];

impl Interior {
    /// The points inside the cells of the bed's particles that are not eroded and not in
    /// `markers` (sorted particle indices).
    pub fn build(m: &Mesh, y_periodic: bool, bed: &Bed, markers: &[usize]) -> Self {
        Self::build_with(m, y_periodic, bed, markers, None, true)
    }

    /// [`Interior::build`], and with the particles' outward normals also the points of each
    /// marker's cell behind its surface, weighted by clamp(½ − (x − x₀)·n̂/Δs, 0, 1); `hold`
    /// false measures the interior's points (weight 1) instead of holding them.
    pub fn build_with(
        m: &Mesh,
        y_periodic: bool,
        bed: &Bed,
        markers: &[usize],
        normals: Option<&[[f64; 3]]>,
        hold: bool,
    ) -> Self {
        let spec = &bed.spec;
        let [bx, by, bz] = spec.cells;
        let ds = spec.spacing;
        let o = spec.origin;
        let mut is_marker = vec![false; bed.len()];
        for &i in markers {
            is_marker[i] = true;
        }
        let held: Vec<bool> = (0..bed.len())
            .map(|i| !bed.detached[i] && !is_marker[i])
            .collect();
        let h = [m.dx, m.dy, m.dzf[1]];
        // Lattice index along one axis of a coordinate; None outside a non-periodic extent.
        let cell = |x: f64, q: usize, n: usize, periodic: bool| -> Option<usize> {
            let l = ((x - o[q]) / ds + 1e-9).floor() as i64;
            if periodic {
                Some(l.rem_euclid(n as i64) as usize)
            } else {
                (0..n as i64).contains(&l).then_some(l as usize)
            }
        };
        let [nx, ny, nz] = m.n;
        // The components' lists in parallel (each in grid order, as one at a time).
        let lists: Vec<_> = (0..3)
            .into_par_iter()
            .map(|c| {
                let top_y = if y_periodic || c != 1 { ny } else { ny - 1 };
                let top_z = if c == 2 { nz - 1 } else { nz };
                let z_of = |k: usize| (k as f64 - OFFSET[c][2]) * h[2];
                let (mut pts, mut measured) = (Vec::new(), Vec::new());
                // Each x and y point's lattice index, once (not once per plane and row).
                let at = |i: usize, q: usize| (i as f64 - OFFSET[c][q]) * h[q];
                let lxs: Vec<Option<usize>> = (1..=nx)
                    .map(|i| cell(at(i, 0), 0, bx, spec.periodic[0]))
                    .collect();
                for k in 1..=top_z {
                    let Some(lz) = cell(z_of(k), 2, bz, false) else {
                        continue;
                    };
                    for j in 1..=top_y {
                        let y = at(j, 1);
                        let Some(ly) = cell(y, 1, by, spec.periodic[1]) else {
                            continue;
                        };
                        for (i, lx) in (1..=nx).zip(&lxs) {
                            let Some(lx) = *lx else {
                                continue;
                            };
                            let x = at(i, 0);
                            let p = lx + bx * (ly + by * lz);
                            if held[p] && hold {
                                // In 32 bits: the grid's points are checked by `Ibm::new`.
                                let point = u32::try_from(m.idx(i, j, k)).expect("grid points");
                                pts.push((point, u32::try_from(p).expect("bed particles")));
                            } else if held[p] {
                                measured.push((m.idx(i, j, k), p, 1.0));
                            } else if let Some(n) = normals
                                && is_marker[p]
                            {
                                // From the particle's reference centre, within its cell (so
                                // a periodic image of the cell reads the same).
                                let r = [x - o[0], y - o[1], z_of(k) - o[2]].map(|d| {
                                    let s = d / ds + 1e-9;
                                    s - s.floor() - 0.5
                                });
                                let d = r[0] * n[p][0] + r[1] * n[p][1] + r[2] * n[p][2];
                                let w = (0.5 - d).clamp(0.0, 1.0);
                                if w > 1e-9 {
                                    measured.push((m.idx(i, j, k), p, w));
                                }
                            }
                        }
                    }
                }
                (pts, measured)
            })
            .collect();
        let [a, b, c]: [_; 3] = lists.try_into().expect("three components");
        let (points, measured) = ([a.0, b.0, c.0], [a.1, b.1, c.1]);
        let (inside, chunks) = rayon::join(
            || Inside::build(bed.fixed(), bed.len(), &points, &measured),
            || {
                let each: Vec<_> = (0..3)
                    .into_par_iter()
                    .map(|c| chunks(&points[c], bed.len()))
                    .collect();
                <[_; 3]>::try_from(each).expect("three components")
            },
        );
        Interior {
            chunks,
            points,
            inside,
        }
    }

    /// No point held.
    pub fn is_empty(&self) -> bool {
        self.points.iter().all(Vec::is_empty)
    }

    /// Σ w u_n ΔV over the points inside free particle p (held, w = 1, or measured), per
    /// component [m⁴/s]: each summed in its points' order, the held points first; zero for
    /// a fixed particle. `fields` are the fluid's u, v, w and `cell` ΔV.
    #[inline]
    pub fn momentum_of(&self, fields: [&[f64]; 3], cell: f64, p: usize) -> [f64; 3] {
        let l = &self.inside;
        let Some(start) = p
            .checked_sub(l.first)
            .and_then(|q| l.start.get(3 * q..3 * q + 4))
        else {
            return [0.0; 3];
        };
        let mut m = [0.0; 3];
        for c in 0..3 {
            let (a, b) = (start[c] as usize, start[c + 1] as usize);
            let f = fields[c];
            let mut s = 0.0;
            for (&n, &w) in l.index[a..b].iter().zip(&l.weight[a..b]) {
                s += w * f[n as usize] * cell;
            }
            m[c] = s;
        }
        m
    }

    /// The held points of component c: (grid index, bed particle).
    pub fn points(&self, c: usize) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.points[c]
            .iter()
            .map(|&(n, p)| (n as usize, p as usize))
    }

    /// Per component, 1 on its held points and 0 elsewhere, over fields of `len` values
    /// (into `out`, its allocations kept).
    pub fn held_flags(&self, len: usize, out: &mut [Vec<u8>; 3]) {
        out.par_iter_mut().enumerate().for_each(|(c, m)| {
            m.clear();
            m.resize(len, 0);
            for &(n, _) in &self.points[c] {
                m[n as usize] = 1;
            }
        });
    }

    /// Held points of all components.
    pub fn len(&self) -> usize {
        self.points.iter().map(Vec::len).sum()
    }

    /// The z planes of each component's held points (they are listed in grid order).
    pub fn planes(&self, m: &Mesh) -> [Range<usize>; 3] {
        std::array::from_fn(|c| match (self.points[c].first(), self.points[c].last()) {
            (Some(a), Some(b)) => a.0 as usize / m.sz()..b.0 as usize / m.sz() + 1,
            _ => 0..0,
        })
    }

    /// Sets every held point to its particle's velocity, or with `within` only the points of
    /// component c whose grid index lies in `within[c]`, and returns the velocity change
    /// summed over the points set times the cell volume, Σ (v_p − u*_n) ΔV [m⁴/s]; with
    /// `per_particle`, each particle's share is added into it too (per component, indexed by
    /// particle). The chunks of each component's points run in parallel, each in its points'
    /// order, and their sums are added in the chunks' order (the same bits on any number of
    /// threads; a run of points within takes the chunks' cuts of the whole list, so the
    /// others would add exact zeros to the same sums).
    pub fn hold(
        &self,
        fluid: &mut Fluid,
        bed: &Bed,
        per_particle: Option<&mut [Vec<f64>; 3]>,
        within: Option<&[Range<usize>; 3]>,
    ) -> [f64; 3] {
        let m = &fluid.mesh;
        let cell = m.dx * m.dy * m.dzf[1];
        let mut none: [Vec<f64>; 3] = Default::default();
        let keep = per_particle.is_some();
        let acc = per_particle.unwrap_or(&mut none);
        if keep {
            assert!(
                acc.iter().all(|a| a.len() >= bed.len()),
                "a sum per particle"
            );
        }
        // Each component's points within (in grid order, a contiguous run) cut at its chunks.
        let mut jobs = Vec::new();
        for c in 0..3 {
            let all = &self.points[c];
            let (a, b) = match within {
                Some(r) => {
                    let a = all.partition_point(|q| (q.0 as usize) < r[c].start);
                    (a, all.partition_point(|q| (q.0 as usize) < r[c].end).max(a))
                }
                None => (0, all.len()),
            };
            let starts = &self.chunks[c];
            let mut lo = a;
            for &e in &starts[starts.partition_point(|&e| e <= a)..] {
                if lo >= b {
                    break;
                }
                let hi = e.min(b);
                jobs.push((c, lo..hi));
                lo = hi;
            }
        }
        let fields = [
            Shared::new(&mut fluid.u),
            Shared::new(&mut fluid.v),
            Shared::new(&mut fluid.w),
        ];
        let [au, av, aw] = acc;
        let accs = [Shared::new(au), Shared::new(av), Shared::new(aw)];
        let sums: Vec<f64> = jobs
            .par_iter()
            .map(|(c, run)| {
                let c = *c;
                let (f, acc) = (fields[c], accs[c]);
                let mut s = 0.0;
                for &(n, p) in &self.points[c][run.clone()] {
                    let (n, p) = (n as usize, p as usize);
                    let v = bed.v[p][c];
                    // SAFETY: n is a grid point of the fields, listed once; p < bed.len(), at
                    // most the sums' length; a particle's points lie in one chunk. So no other
                    // job touches either.
                    unsafe {
                        let d = v - *f.at(n);
                        s += d;
                        if keep {
                            *acc.at(p) += d * cell;
                        }
                        *f.at(n) = v;
                    }
                }
                s
            })
            .collect();
        let mut change = [0.0; 3];
        for ((c, _), s) in jobs.iter().zip(sums) {
            change[*c] += s;
        }
        change.map(|s| s * cell)
    }
}

/// Whether the fluid's y boundary wraps (the forcing's stencils and the held points follow
/// it).
pub fn y_periodic(fluid: &Fluid) -> bool {
    fluid.cfg.boundaries.y == YBoundary::Periodic
}
