//! Second-order central operators of the MAC mesh: the momentum tendency (advection in
//! divergence form with arithmetic-mean interpolation, which conserves kinetic energy on a
//! uniform mesh; Harlow & Welch 1965, Morinishi et al. 1998), the viscous term, the
//! divergence and the pressure-gradient correction.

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

/// Spacings of plane k a stencil needs: Δz_f(k), Δz_c(k), Δz_c(k−1), Δz_f(k+1).
#[derive(Clone, Copy)]
struct Dz {
    f: f64,
    c: f64,
    c_m: f64,
    f_p: f64,
}

/// out[n] = cell(n, Δz) at the unknowns (rows jr, planes kr), zero elsewhere; one closure per
/// component, so the cell loop carries no branch.
fn sweep(
    m: &Mesh,
    (jr, kr): ([usize; 2], [usize; 2]),
    out: &mut [f64],
    cell: impl Fn(usize, Dz) -> f64 + Sync,
) {
    let nx = m.n[0];
    let (sy, sz) = (m.sy(), m.sz());
    out.par_chunks_mut(sz).enumerate().for_each(|(k, plane)| {
        plane.fill(0.0);
        if k < kr[0] || k >= kr[1] {
            return;
        }
        let dz = Dz {
            f: m.dzf[k],
            c: m.dzc[k],
            c_m: m.dzc[k - 1],
            f_p: m.dzf[k + 1],
        };
        for j in jr[0]..jr[1] {
            let row = sy * j;
            for i in 1..=nx {
                plane[row + i] = cell(row + i + sz * k, dz);
            }
        }
    });
}

/// −∇·(u u) + ν∇²u for the component `c` at its unknowns; zero elsewhere.
pub fn tendency(m: &Mesh, b: &Boundaries, nu: f64, vel: Velocity, c: Component, out: &mut [f64]) {
    let (sy, sz) = (m.sy(), m.sz());
    let (idx, idy) = (1.0 / m.dx, 1.0 / m.dy);
    let (nu_x, nu_y) = (nu * idx * idx, nu * idy * idy);
    let Velocity { u, v, w } = vel;
    let range = b.unknowns(m, c);
    match c {
        Component::U => sweep(m, range, out, |n, dz| {
            let (e, wst, nn, s, t, bt) = (n + 1, n - 1, n + sy, n - sy, n + sz, n - sz);
            let uc = u[n];
            let adv_x = 0.25 * ((uc + u[e]).powi(2) - (u[wst] + uc).powi(2)) * idx;
            let adv_y =
                0.25 * ((v[n] + v[e]) * (uc + u[nn]) - (v[s] + v[s + 1]) * (u[s] + uc)) * idy;
            let adv_z =
                0.25 * ((w[n] + w[e]) * (uc + u[t]) - (w[bt] + w[bt + 1]) * (u[bt] + uc)) / dz.f;
            let diff = nu_x * (u[e] - 2.0 * uc + u[wst])
                + nu_y * (u[nn] - 2.0 * uc + u[s])
                + nu * ((u[t] - uc) / dz.c - (uc - u[bt]) / dz.c_m) / dz.f;
            diff - adv_x - adv_y - adv_z
        }),
        Component::V => sweep(m, range, out, |n, dz| {
            let (e, wst, nn, s, t, bt) = (n + 1, n - 1, n + sy, n - sy, n + sz, n - sz);
            let vc = v[n];
            let adv_x = 0.25
                * ((u[n] + u[nn]) * (vc + v[e]) - (u[wst] + u[wst + sy]) * (v[wst] + vc))
                * idx;
            let adv_y = 0.25 * ((vc + v[nn]).powi(2) - (v[s] + vc).powi(2)) * idy;
            let adv_z =
                0.25 * ((w[n] + w[nn]) * (vc + v[t]) - (w[bt] + w[bt + sy]) * (v[bt] + vc)) / dz.f;
            let diff = nu_x * (v[e] - 2.0 * vc + v[wst])
                + nu_y * (v[nn] - 2.0 * vc + v[s])
                + nu * ((v[t] - vc) / dz.c - (vc - v[bt]) / dz.c_m) / dz.f;
            diff - adv_x - adv_y - adv_z
        }),
        Component::W => sweep(m, range, out, |n, dz| {
            let (e, wst, nn, s, t, bt) = (n + 1, n - 1, n + sy, n - sy, n + sz, n - sz);
            let wc = w[n];
            let adv_x =
                0.25 * ((u[n] + u[t]) * (wc + w[e]) - (u[wst] + u[wst + sz]) * (w[wst] + wc)) * idx;
            let adv_y =
                0.25 * ((v[n] + v[t]) * (wc + w[nn]) - (v[s] + v[s + sz]) * (w[s] + wc)) * idy;
            let adv_z = 0.25 * ((wc + w[t]).powi(2) - (w[bt] + wc).powi(2)) / dz.c;
            let diff = nu_x * (w[e] - 2.0 * wc + w[wst])
                + nu_y * (w[nn] - 2.0 * wc + w[s])
                + nu * ((w[t] - wc) / dz.f_p - (wc - w[bt]) / dz.f) / dz.c;
            diff - adv_x - adv_y - adv_z
        }),
    }
}

/// ∇·u at every interior cell centre (ghosts of `out` zero).
pub fn divergence(m: &Mesh, vel: Velocity, out: &mut [f64]) {
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    let (idx, idy) = (1.0 / m.dx, 1.0 / m.dy);
    let Velocity { u, v, w } = vel;
    out.par_chunks_mut(sz).enumerate().for_each(|(k, plane)| {
        plane.fill(0.0);
        if k == 0 || k > nz {
            return;
        }
        let idz = 1.0 / m.dzf[k];
        for j in 1..=ny {
            for i in 1..=nx {
                let o = i + sy * j;
                let n = o + sz * k;
                plane[o] =
                    (u[n] - u[n - 1]) * idx + (v[n] - v[n - sy]) * idy + (w[n] - w[n - sz]) * idz;
            }
        }
    });
}

/// Largest g(n, 1/Δz_f) over the interior cells, reduced plane by plane; NaN if any value is
/// NaN (so that a blown-up field is not hidden by `max`).
pub fn plane_max(m: &Mesh, g: impl Fn(usize, f64) -> f64 + Sync) -> f64 {
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    let nan_max = |a: f64, b: f64| {
        if a.is_nan() || b.is_nan() {
            f64::NAN
        } else {
            a.max(b)
        }
    };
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

/// Largest |∇·u| over the cells.
pub fn max_divergence(m: &Mesh, vel: Velocity) -> f64 {
    let (sy, sz) = (m.sy(), m.sz());
    let (idx, idy) = (1.0 / m.dx, 1.0 / m.dy);
    let Velocity { u, v, w } = vel;
    plane_max(m, |n, idz| {
        ((u[n] - u[n - 1]) * idx + (v[n] - v[n - sy]) * idy + (w[n] - w[n - sz]) * idz).abs()
    })
}

/// u −= c ∂φ/∂x (and v, w alike) at the unknowns; `phi` has its ghosts set.
pub fn correct(m: &Mesh, b: &Boundaries, c: f64, phi: &[f64], comp: Component, f: &mut [f64]) {
    let nx = m.n[0];
    let (sy, sz) = (m.sy(), m.sz());
    let (jr, kr) = b.unknowns(m, comp);
    f.par_chunks_mut(sz).enumerate().for_each(|(k, plane)| {
        if k < kr[0] || k >= kr[1] {
            return;
        }
        let (step, inv) = match comp {
            Component::U => (1, 1.0 / m.dx),
            Component::V => (sy, 1.0 / m.dy),
            Component::W => (sz, 1.0 / m.dzc[k]),
        };
        for j in jr[0]..jr[1] {
            for i in 1..=nx {
                let o = i + sy * j;
                let n = o + sz * k;
                plane[o] -= c * inv * (phi[n + step] - phi[n]);
            }
        }
    });
}
