//! Second-order central operators of the MAC mesh: the momentum tendency (advection in
//! divergence form with arithmetic-mean interpolation, which conserves kinetic energy on a
//! uniform mesh; Harlow & Welch 1965, Morinishi et al. 1998), the viscous term, the
//! divergence and the pressure-gradient correction.
//!
//! The loops run plane by plane (rayon over z) and row by row; each row is a set of
//! equal-length slices shifted by the neighbours' offsets, so the inner loop is contiguous,
//! free of bounds checks and branches, and vectorises. Walls enter through the ghosts only.

use rayon::prelude::*;

use super::bc::{Boundaries, Component};
use super::mesh::Mesh;

/// Velocity components, padded fields with their ghosts set.
#[derive(Clone, Copy)]
pub struct Velocity<'a> {
    pub u: &'a [f64],
    pub v: &'a [f64],
    pub w: &'a [f64],
}

/// The nx values of `a` from `start` on.
#[inline(always)]
fn row(a: &[f64], start: usize, nx: usize) -> &[f64] {
    &a[start..start + nx]
}

/// Reciprocal spacings of plane k: 1/Δz_f(k), 1/Δz_c(k), 1/Δz_c(k−1), 1/Δz_f(k+1).
#[derive(Clone, Copy)]
struct InvDz {
    f: f64,
    c: f64,
    c_m: f64,
    f_p: f64,
}

/// Constants of the tendency kernels.
#[derive(Clone, Copy)]
struct Coef {
    nx: usize,
    sy: usize,
    sz: usize,
    idx: f64,
    idy: f64,
    nu: f64,
    nu_x: f64,
    nu_y: f64,
}

/// H_u = −∇·(u u) + ν∇²u along the row of padded index `b` (its first interior cell).
fn row_u(c: &Coef, dz: InvDz, vel: Velocity, b: usize, out: &mut [f64]) {
    let Coef { nx, sy, sz, .. } = *c;
    let Velocity { u, v, w } = vel;
    let (uc, ue, uw) = (row(u, b, nx), row(u, b + 1, nx), row(u, b - 1, nx));
    let (un, us) = (row(u, b + sy, nx), row(u, b - sy, nx));
    let (ut, ub) = (row(u, b + sz, nx), row(u, b - sz, nx));
    let (vc, ve) = (row(v, b, nx), row(v, b + 1, nx));
    let (vs, vse) = (row(v, b - sy, nx), row(v, b - sy + 1, nx));
    let (wc, we) = (row(w, b, nx), row(w, b + 1, nx));
    let (wb, wbe) = (row(w, b - sz, nx), row(w, b - sz + 1, nx));
    let out = &mut out[..nx];
    for i in 0..nx {
        let x = uc[i];
        let adv_x = 0.25 * ((x + ue[i]) * (x + ue[i]) - (uw[i] + x) * (uw[i] + x)) * c.idx;
        let adv_y = 0.25 * ((vc[i] + ve[i]) * (x + un[i]) - (vs[i] + vse[i]) * (us[i] + x)) * c.idy;
        let adv_z = 0.25 * ((wc[i] + we[i]) * (x + ut[i]) - (wb[i] + wbe[i]) * (ub[i] + x)) * dz.f;
        let diff = c.nu_x * (ue[i] - 2.0 * x + uw[i])
            + c.nu_y * (un[i] - 2.0 * x + us[i])
            + c.nu * ((ut[i] - x) * dz.c - (x - ub[i]) * dz.c_m) * dz.f;
        out[i] = diff - adv_x - adv_y - adv_z;
    }
}

/// H_v along a row (see [`row_u`]).
fn row_v(c: &Coef, dz: InvDz, vel: Velocity, b: usize, out: &mut [f64]) {
    let Coef { nx, sy, sz, .. } = *c;
    let Velocity { u, v, w } = vel;
    let (vc, ve, vw) = (row(v, b, nx), row(v, b + 1, nx), row(v, b - 1, nx));
    let (vn, vs) = (row(v, b + sy, nx), row(v, b - sy, nx));
    let (vt, vb) = (row(v, b + sz, nx), row(v, b - sz, nx));
    let (uc, un) = (row(u, b, nx), row(u, b + sy, nx));
    let (uw, uwn) = (row(u, b - 1, nx), row(u, b - 1 + sy, nx));
    let (wc, wn) = (row(w, b, nx), row(w, b + sy, nx));
    let (wb, wbn) = (row(w, b - sz, nx), row(w, b - sz + sy, nx));
    let out = &mut out[..nx];
    for i in 0..nx {
        let x = vc[i];
        let adv_x = 0.25 * ((uc[i] + un[i]) * (x + ve[i]) - (uw[i] + uwn[i]) * (vw[i] + x)) * c.idx;
        let adv_y = 0.25 * ((x + vn[i]) * (x + vn[i]) - (vs[i] + x) * (vs[i] + x)) * c.idy;
        let adv_z = 0.25 * ((wc[i] + wn[i]) * (x + vt[i]) - (wb[i] + wbn[i]) * (vb[i] + x)) * dz.f;
        let diff = c.nu_x * (ve[i] - 2.0 * x + vw[i])
            + c.nu_y * (vn[i] - 2.0 * x + vs[i])
            + c.nu * ((vt[i] - x) * dz.c - (x - vb[i]) * dz.c_m) * dz.f;
        out[i] = diff - adv_x - adv_y - adv_z;
    }
}

/// H_w along a row (see [`row_u`]); w sits on the +z face, so the roles of Δz_f and Δz_c swap.
fn row_w(c: &Coef, dz: InvDz, vel: Velocity, b: usize, out: &mut [f64]) {
    let Coef { nx, sy, sz, .. } = *c;
    let Velocity { u, v, w } = vel;
    let (wc, we, ww) = (row(w, b, nx), row(w, b + 1, nx), row(w, b - 1, nx));
    let (wn, ws) = (row(w, b + sy, nx), row(w, b - sy, nx));
    let (wt, wb) = (row(w, b + sz, nx), row(w, b - sz, nx));
    let (uc, ut) = (row(u, b, nx), row(u, b + sz, nx));
    let (uw, uwt) = (row(u, b - 1, nx), row(u, b - 1 + sz, nx));
    let (vc, vt) = (row(v, b, nx), row(v, b + sz, nx));
    let (vs, vst) = (row(v, b - sy, nx), row(v, b - sy + sz, nx));
    let out = &mut out[..nx];
    for i in 0..nx {
        let x = wc[i];
        let adv_x = 0.25 * ((uc[i] + ut[i]) * (x + we[i]) - (uw[i] + uwt[i]) * (ww[i] + x)) * c.idx;
        let adv_y = 0.25 * ((vc[i] + vt[i]) * (x + wn[i]) - (vs[i] + vst[i]) * (ws[i] + x)) * c.idy;
        let adv_z = 0.25 * ((x + wt[i]) * (x + wt[i]) - (wb[i] + x) * (wb[i] + x)) * dz.c;
        let diff = c.nu_x * (we[i] - 2.0 * x + ww[i])
            + c.nu_y * (wn[i] - 2.0 * x + ws[i])
            + c.nu * ((wt[i] - x) * dz.f_p - (x - wb[i]) * dz.f) * dz.c;
        out[i] = diff - adv_x - adv_y - adv_z;
    }
}

/// A component's tendency along one row.
type RowKernel = fn(&Coef, InvDz, Velocity, usize, &mut [f64]);

/// Work arrays of one component for [`predict`]: the new tendency (written) and the previous
/// one, which is read and overwritten by the predicted velocity u*.
pub struct Stage<'a> {
    pub h: &'a mut [f64],
    pub h_old_then_star: &'a mut [f64],
}

/// The RK3 predictor of every component in one pass over the planes: H = −∇·(u u) + ν∇²u at
/// the unknowns (zero elsewhere) and u* = u + (a H + b H_old + push) in the same loop, so the
/// velocity is read once per sub-stage. Values off the unknowns get u + push (their ghosts and
/// wall faces are set afterwards by the boundary conditions).
pub fn predict(
    m: &Mesh,
    bnd: &Boundaries,
    nu: f64,
    vel: Velocity,
    (a, bb, push): (f64, f64, [f64; 3]),
    stages: [Stage; 3],
) {
    let [nx, _, _] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    let (idx, idy) = (1.0 / m.dx, 1.0 / m.dy);
    let coef = Coef {
        nx,
        sy,
        sz,
        idx,
        idy,
        nu,
        nu_x: nu * idx * idx,
        nu_y: nu * idy * idy,
    };
    let comps = [Component::U, Component::V, Component::W];
    let ranges = comps.map(|c| bnd.unknowns(m, c));
    let fields = [vel.u, vel.v, vel.w];
    let kernels: [RowKernel; 3] = [row_u, row_v, row_w];
    // Planes of the six output arrays, zipped per plane.
    let [s0, s1, s2] = stages;
    let mut planes: Vec<_> =
        s0.h.chunks_mut(sz)
            .zip(s0.h_old_then_star.chunks_mut(sz))
            .zip(s1.h.chunks_mut(sz).zip(s1.h_old_then_star.chunks_mut(sz)))
            .zip(s2.h.chunks_mut(sz).zip(s2.h_old_then_star.chunks_mut(sz)))
            .map(|((p0, p1), p2)| [p0, p1, p2])
            .collect();
    planes
        .par_iter_mut()
        .enumerate()
        .for_each(|(k, comp_planes)| {
            let dz = (k >= 1 && k < m.n[2] + 1).then(|| InvDz {
                f: 1.0 / m.dzf[k],
                c: 1.0 / m.dzc[k],
                c_m: 1.0 / m.dzc[k - 1],
                f_p: 1.0 / m.dzf[k + 1],
            });
            for (c, (h, star)) in comp_planes.iter_mut().enumerate() {
                let f = &fields[c][k * sz..(k + 1) * sz];
                let (jr, kr) = ranges[c];
                let active = k >= kr[0] && k < kr[1];
                for j in 0..m.n[1] + 2 {
                    let r = j * sy;
                    let (hr, sr, fr) = (&mut h[r..r + sy], &mut star[r..r + sy], &f[r..r + sy]);
                    match dz {
                        Some(dz) if active && j >= jr[0] && j < jr[1] => {
                            kernels[c](&coef, dz, vel, r + 1 + k * sz, &mut hr[1..]);
                            hr[0] = 0.0;
                            hr[nx + 1] = 0.0;
                            for ((s, h), u) in sr.iter_mut().zip(hr.iter()).zip(fr) {
                                *s = u + (a * h + bb * *s + push[c]);
                            }
                        }
                        _ => {
                            hr.fill(0.0);
                            for (s, u) in sr.iter_mut().zip(fr) {
                                *s = u + push[c];
                            }
                        }
                    }
                }
            }
        });
}

/// ∇·u along the row of padded index `b` into `out` (nx values), times `scale`.
#[inline(always)]
pub fn divergence_row(m: &Mesh, vel: Velocity, b: usize, idz: f64, scale: f64, out: &mut [f64]) {
    let nx = m.n[0];
    let (sy, sz) = (m.sy(), m.sz());
    let (idx, idy) = (1.0 / m.dx, 1.0 / m.dy);
    let Velocity { u, v, w } = vel;
    let (uc, uw) = (row(u, b, nx), row(u, b - 1, nx));
    let (vc, vs) = (row(v, b, nx), row(v, b - sy, nx));
    let (wc, wb) = (row(w, b, nx), row(w, b - sz, nx));
    let out = &mut out[..nx];
    for i in 0..nx {
        out[i] = ((uc[i] - uw[i]) * idx + (vc[i] - vs[i]) * idy + (wc[i] - wb[i]) * idz) * scale;
    }
}

/// ∇·u at every interior cell centre (ghosts of `out` zero).
pub fn divergence(m: &Mesh, vel: Velocity, out: &mut [f64]) {
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    out.par_chunks_mut(sz).enumerate().for_each(|(k, plane)| {
        plane.fill(0.0);
        if k == 0 || k > nz {
            return;
        }
        let idz = 1.0 / m.dzf[k];
        for j in 1..=ny {
            let o = sy * j + 1;
            divergence_row(m, vel, o + sz * k, idz, 1.0, &mut plane[o..o + nx]);
        }
    });
}

/// Largest g(n, 1/Δz_f) over the interior cells, reduced plane by plane; NaN if any value is
/// NaN (so that a blown-up field is not hidden by `max`).
pub fn plane_max(m: &Mesh, g: impl Fn(usize, f64) -> f64 + Sync) -> f64 {
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    (1..=nz)
        .into_par_iter()
        .map(|k| {
            let idz = 1.0 / m.dzf[k];
            let mut mx = 0.0f64;
            for j in 1..=ny {
                for i in 1..=nx {
                    mx = nan_max(mx, g(i + sy * j + sz * k, idz));
                }
            }
            mx
        })
        .reduce(|| 0.0, nan_max)
}

fn nan_max(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

/// Largest |a| over a slice, NaN if any value is NaN: four independent lanes of compare and
/// select (which vectorise), a NaN caught by a self-comparison folded into one flag.
fn abs_max(a: &[f64]) -> f64 {
    let mut lanes = [0.0f64; 4];
    let mut nan = false;
    let chunks = a.chunks_exact(4);
    let tail = chunks.remainder();
    for c in chunks {
        for l in 0..4 {
            let x = c[l].abs();
            lanes[l] = if x > lanes[l] { x } else { lanes[l] };
            nan |= x.is_nan();
        }
    }
    for &x in tail {
        let x = x.abs();
        lanes[0] = if x > lanes[0] { x } else { lanes[0] };
        nan |= x.is_nan();
    }
    if nan {
        f64::NAN
    } else {
        lanes[0].max(lanes[1]).max(lanes[2].max(lanes[3]))
    }
}

/// Largest |∇·u| over the cells (NaN if any is NaN): the divergence row by row into a
/// per-task buffer, then a vectorised max.
pub fn max_divergence(m: &Mesh, vel: Velocity) -> f64 {
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    (1..=nz)
        .into_par_iter()
        .map_init(
            || vec![0.0; nx],
            |buf, k| {
                let idz = 1.0 / m.dzf[k];
                let mut mx = 0.0f64;
                for j in 1..=ny {
                    divergence_row(m, vel, sy * j + sz * k + 1, idz, 1.0, buf);
                    mx = nan_max(mx, abs_max(buf));
                }
                mx
            },
        )
        .reduce(|| 0.0, nan_max)
}

/// u −= c ∂φ/∂x, v −= c ∂φ/∂y, w −= c ∂φ/∂z at their unknowns in one pass over the planes;
/// `phi` has its ghosts set.
pub fn correct(m: &Mesh, b: &Boundaries, c: f64, phi: &[f64], vel: [&mut [f64]; 3]) {
    let nx = m.n[0];
    let (sy, sz) = (m.sy(), m.sz());
    let comps = [Component::U, Component::V, Component::W];
    let ranges = comps.map(|comp| b.unknowns(m, comp));
    let [u, v, w] = vel;
    let mut planes: Vec<_> = u
        .chunks_mut(sz)
        .zip(v.chunks_mut(sz))
        .zip(w.chunks_mut(sz))
        .map(|((a, b), c)| [a, b, c])
        .collect();
    planes.par_iter_mut().enumerate().for_each(|(k, fields)| {
        for (ci, plane) in fields.iter_mut().enumerate() {
            let (jr, kr) = ranges[ci];
            if k < kr[0] || k >= kr[1] {
                continue;
            }
            let (step, inv) = match ci {
                0 => (1, 1.0 / m.dx),
                1 => (sy, 1.0 / m.dy),
                _ => (sz, 1.0 / m.dzc[k]),
            };
            let g = c * inv;
            for j in jr[0]..jr[1] {
                let o = sy * j + 1;
                let n = o + sz * k;
                let (p0, p1) = (row(phi, n, nx), row(phi, n + step, nx));
                for ((f, a), b) in plane[o..o + nx].iter_mut().zip(p0).zip(p1) {
                    *f -= g * (b - a);
                }
            }
        }
    });
}
