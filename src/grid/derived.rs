//! Cell-centred quantities for output: velocity, vorticity and the Q-criterion
//! Q = ½(‖Ω‖² − ‖S‖²) = −½ ∂ᵢuⱼ ∂ⱼuᵢ (Hunt, Wray & Moin 1988), from second-order differences
//! of the staggered fields (ghosts set).

use rayon::prelude::*;

use super::fluid::Fluid;

/// Cell-centred fields of the interior, x fastest.
pub struct Centred {
    pub velocity: Vec<[f64; 3]>,
    pub vorticity: Vec<[f64; 3]>,
    pub q: Vec<f64>,
    pub pressure: Vec<f64>,
}

pub fn centred(f: &Fluid) -> Centred {
    let m = &f.mesh;
    let [nx, ny, nz] = m.n;
    let (sy, sz) = (m.sy(), m.sz());
    let (u, v, w) = (&f.u, &f.v, &f.w);
    // Centre values of each component at padded index n.
    let uc = |n: usize| 0.5 * (u[n] + u[n - 1]);
    let vc = |n: usize| 0.5 * (v[n] + v[n - sy]);
    let wc = |n: usize| 0.5 * (w[n] + w[n - sz]);
    let rows: Vec<_> = (1..=nz)
        .into_par_iter()
        .map(|k| {
            let dz2 = m.zc[k + 1] - m.zc[k - 1];
            let mut out = Vec::with_capacity(nx * ny);
            for j in 1..=ny {
                for i in 1..=nx {
                    let n = m.idx(i, j, k);
                    // a[r][c] = ∂u_r/∂x_c
                    let a = [
                        [
                            (u[n] - u[n - 1]) / m.dx,
                            (uc(n + sy) - uc(n - sy)) / (2.0 * m.dy),
                            (uc(n + sz) - uc(n - sz)) / dz2,
                        ],
                        [
                            (vc(n + 1) - vc(n - 1)) / (2.0 * m.dx),
                            (v[n] - v[n - sy]) / m.dy,
                            (vc(n + sz) - vc(n - sz)) / dz2,
                        ],
                        [
                            (wc(n + 1) - wc(n - 1)) / (2.0 * m.dx),
                            (wc(n + sy) - wc(n - sy)) / (2.0 * m.dy),
                            (w[n] - w[n - sz]) / m.dzf[k],
                        ],
                    ];
                    let om = [a[2][1] - a[1][2], a[0][2] - a[2][0], a[1][0] - a[0][1]];
                    let mut q = 0.0;
                    for r in 0..3 {
                        for c in 0..3 {
                            q -= 0.5 * a[r][c] * a[c][r];
                        }
                    }
                    out.push(([uc(n), vc(n), wc(n)], om, q, f.p[n]));
                }
            }
            out
        })
        .collect();
    let cells = m.cells();
    let mut c = Centred {
        velocity: Vec::with_capacity(cells),
        vorticity: Vec::with_capacity(cells),
        q: Vec::with_capacity(cells),
        pressure: Vec::with_capacity(cells),
    };
    for (vel, om, q, p) in rows.into_iter().flatten() {
        c.velocity.push(vel);
        c.vorticity.push(om);
        c.q.push(q);
        c.pressure.push(p);
    }
    c
}
