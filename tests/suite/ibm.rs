//! Immersed boundary (`rupture::grid::ibm`) and normal probes (`rupture::grid::normal_probe`)
//! on the grid fluid: the Roma kernel's moments, interpolation and spreading as transposes,
//! laminar Poiseuille flow between two IBM walls, Couette flow driven by a moving IBM plate,
//! and the probed wall stresses of exact laminar fields.

use rupture::grid::bc::pressure_ghosts;
use rupture::grid::ibm::{Ibm, Markers, roma, roma3};
use rupture::grid::normal_probe::{local, traction};
use rupture::grid::{Boundaries, Config, Fluid, Forcing, Wall, YBoundary};

const NO_SLIP: Wall = Wall::NoSlip([0.0, 0.0]);

fn channel(cells: [usize; 3], lz: f64, top: Wall, forcing: Forcing) -> Fluid {
    let dz = lz / cells[2] as f64;
    Fluid::new(Config {
        cells,
        length: [cells[0] as f64 * dz, cells[1] as f64 * dz, lz],
        stretching: 0.0,
        nu: 1.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [NO_SLIP, top],
        },
        forcing,
        cfl: 0.9,
    })
}

/// Σ_i φ(i − ξ) = 1 and Σ_i (i − ξ) φ(i − ξ) = 0 for any ξ (Roma et al. 1999), and the kernel
/// vanishes beyond 1.5 cells: to 1e-14.
#[test]
fn roma_kernel_moments() {
    for q in 0..=40 {
        let xi = q as f64 / 40.0 * 3.7 - 1.1;
        let pts = (xi.floor() as i64 - 3)..=(xi.floor() as i64 + 3);
        let m0: f64 = pts.clone().map(|i| roma(i as f64 - xi)).sum();
        let m1: f64 = pts.map(|i| (i as f64 - xi) * roma(i as f64 - xi)).sum();
        assert!((m0 - 1.0).abs() < 1e-14, "ξ {xi}: Σφ = {m0}");
        assert!(m1.abs() < 1e-14, "ξ {xi}: Σrφ = {m1}");
    }
    assert_eq!(roma(1.5), 0.0);
    assert_eq!(roma(-2.0), 0.0);
}

/// The kernel's three weights about the nearest point from one square root (`roma3`, as the
/// forcing's stencils take them) are `roma`'s at r₀ − 1, r₀, r₀ + 1 to round-off, and keep
/// the moments: Σφ = 1 and Σ rφ = 0 (Roma et al. 1999). Each value is a few roundings of
/// numbers below 1 (a square root, a division, two additions, in either form), so the two
/// forms differ by a few ε = 2⁻⁵²; the bound is 4ε, and 4ε for the moments (three terms).
#[test]
fn roma3_is_the_kernel_with_one_square_root() {
    let eps = f64::EPSILON;
    let (mut worst, mut m0_worst, mut m1_worst) = (0.0f64, 0.0f64, 0.0f64);
    for q in 0..=2000 {
        let r0 = q as f64 / 2000.0 - 0.5;
        let w = roma3(r0);
        for (p, wp) in w.iter().enumerate() {
            worst = worst.max((wp - roma(r0 + p as f64 - 1.0)).abs());
        }
        m0_worst = m0_worst.max((w[0] + w[1] + w[2] - 1.0).abs());
        m1_worst = m1_worst.max(((r0 - 1.0) * w[0] + r0 * w[1] + (r0 + 1.0) * w[2]).abs());
    }
    println!(
        "roma3 − roma ≤ {:.2} ε, |Σφ − 1| ≤ {:.2} ε, |Σrφ| ≤ {:.2} ε",
        worst / eps,
        m0_worst / eps,
        m1_worst / eps
    );
    assert!(worst <= 4.0 * eps && m0_worst <= 4.0 * eps && m1_worst <= 4.0 * eps);
    assert_eq!(roma3(0.5)[2], 0.0);
    assert_eq!(roma3(-0.5)[0], 0.0);
}

/// The delta stencil of component c at x written out directly (Roma et al.'s kernel, the
/// component's staggered offsets, x and a periodic y wrapped, points on or beyond a wall left
/// out with weight 0 at index 0 along that axis): the 27 (grid index, (φ_x φ_y) φ_z), z
/// outermost, x innermost, the order the forcing's sums keep.
fn direct_stencil(f: &Fluid, c: usize, x: [f64; 3]) -> Vec<(usize, f64)> {
    let m = &f.mesh;
    let h = [m.dx, m.dy, m.dzf[1]];
    let stride = [1, m.sy(), m.sz()];
    let wrap = [true, f.cfg.boundaries.y == YBoundary::Periodic, false];
    let axis = |q: usize| -> Vec<(usize, f64)> {
        let xi = x[q] / h[q] + if c == q { 0.0 } else { 0.5 };
        let n = m.n[q] as i64;
        let top = if c == q { n - 1 } else { n };
        (0..3)
            .map(|p| {
                let i = xi.round() as i64 - 1 + p;
                if wrap[q] {
                    let k = (i - 1).rem_euclid(n) + 1;
                    (k as usize * stride[q], roma(i as f64 - xi))
                } else if (1..=top).contains(&i) {
                    (i as usize * stride[q], roma(i as f64 - xi))
                } else {
                    (0, 0.0)
                }
            })
            .collect()
    };
    let (ax, ay, az) = (axis(0), axis(1), axis(2));
    let mut pts = Vec::new();
    for &(kz, wz) in &az {
        for &(ky, wy) in &ay {
            for &(kx, wx) in &ax {
                pts.push((kx + (ky + kz), wx * wy * wz));
            }
        }
    }
    pts
}

/// The forcing's interpolation and spreading (separable stencils, two components sharing
/// each axis, the kernel's three weights from one square root, the three components' sums
/// interleaved, the spreading band by band along y) equal the direct sums over the stencils
/// above in the markers' order to round-off, and give the same bits on 1, 2 and 5 threads,
/// with walls along z and y periodic or walled, markers near the walls, outside the box and
/// on many z planes. Bounds, with ε = 2⁻⁵²: each axis weight within 4ε of the kernel's
/// (`roma3_is_the_kernel_with_one_square_root`), so a 27-point product within 3·4ε + 2ε of
/// the direct one (weights ≤ 1); a sum of k terms in any order within (k − 1)ε Σ|terms| of
/// the exact one, so two orders within 2(k − 1)ε of each other. Interpolation: |U − U_direct|
/// ≤ (14 + 52)ε Σ|u_n|; spreading, per point with k increments g w:
/// |u − u_direct| ≤ 14ε Σ|g| + 2kε (|u⁰| + Σ|g w|).
#[test]
fn interpolation_and_spreading_are_the_direct_sums_to_round_off() {
    let noise = |n: u64| rupture::grid::part::hash_noise(n);
    let eps = f64::EPSILON;
    for y in [YBoundary::Periodic, YBoundary::Walls([NO_SLIP; 2])] {
        let make = || {
            let mut f = Fluid::new(Config {
                cells: [7, 13, 9],
                length: [7.0 / 9.0, 13.0 / 9.0, 1.0],
                stretching: 0.0,
                nu: 1.0,
                boundaries: Boundaries { y, z: [NO_SLIP; 2] },
                forcing: Forcing::None,
                cfl: 0.9,
            });
            f.set_velocity(|p| [(3.0 * p[2]).sin() + p[0], p[1] * p[2], (2.0 * p[0]).cos()]);
            f
        };
        let f = make();
        let m = f.mesh.clone();
        let n = 120u64;
        let mk = Markers {
            x: (0..n)
                .map(|l| {
                    [
                        (noise(3 * l) * 0.7 + 0.5) * m.length[0],
                        (noise(3 * l + 1) * 0.6 + 0.5) * m.length[1],
                        (noise(3 * l + 2) * 0.55 + 0.5) * m.length[2],
                    ]
                })
                .collect(),
            v: vec![[0.0; 3]; n as usize],
            volume: (0..n).map(|l| 1e-3 * (2.0 + noise(100 + l))).collect(),
        };
        let d: Vec<[f64; 3]> = (0..n)
            .map(|l| std::array::from_fn(|c| noise(200 + 3 * l + c as u64)))
            .collect();
        let cell = m.dx * m.dy * m.dzf[1];
        let st: Vec<[Vec<(usize, f64)>; 3]> =
            mk.x.iter()
                .map(|x| std::array::from_fn(|c| direct_stencil(&f, c, *x)))
                .collect();
        let fields = [&f.u, &f.v, &f.w];
        // The direct sums and Σ|u_n| per marker and component.
        let at: Vec<[(f64, f64); 3]> = st
            .iter()
            .map(|s| {
                std::array::from_fn(|c| {
                    let (mut sum, mut abs) = (0.0, 0.0);
                    for &(i, w) in &s[c] {
                        sum += fields[c][i] * w;
                        abs += fields[c][i].abs();
                    }
                    (sum, abs)
                })
            })
            .collect();
        // The direct spreading in the markers' order, and per point Σ|g|, Σ|g w| and k.
        let mut spread = make();
        let len = spread.u.len();
        let mut bound: [Vec<(f64, f64, f64)>; 3] =
            std::array::from_fn(|_| vec![(0.0, 0.0, 0.0); len]);
        for (l, s) in st.iter().enumerate() {
            let fs = [&mut spread.u, &mut spread.v, &mut spread.w];
            for (c, fc) in fs.into_iter().enumerate() {
                let g = d[l][c] * mk.volume[l] / cell;
                for &(i, w) in &s[c] {
                    fc[i] += g * w;
                    let b = &mut bound[c][i];
                    *b = (b.0 + g.abs(), b.1 + (g * w).abs(), b.2 + 1.0);
                }
            }
        }
        spread.apply_bc();
        let before = [&f.u, &f.v, &f.w];
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        let mut first: Option<Vec<Vec<u64>>> = None;
        for threads in [1, 2, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let (got, g) = pool.install(|| {
                let mut g = make();
                Ibm::spread(&mut g, &mk, &d);
                (Ibm::velocity_at(&f, &mk), g)
            });
            for (l, (u, a)) in got.iter().zip(&at).enumerate() {
                for c in 0..3 {
                    let tol = 66.0 * eps * a[c].1;
                    assert!(
                        (u[c] - a[c].0).abs() <= tol,
                        "interpolation, marker {l}, component {c}: {} against {}",
                        u[c],
                        a[c].0
                    );
                }
            }
            let mut worst = 0.0f64;
            for (c, (a, b)) in [(&g.u, &spread.u), (&g.v, &spread.v), (&g.w, &spread.w)]
                .into_iter()
                .enumerate()
            {
                // Interior points only: the ghosts are set from them (apply_bc).
                for k in 1..=m.n[2] {
                    for j in 1..=m.n[1] {
                        for i in 1..=m.n[0] {
                            let p = m.idx(i, j, k);
                            let (sg, sgw, k) = bound[c][p];
                            let tol = 14.0 * eps * sg + 2.0 * k * eps * (before[c][p].abs() + sgw);
                            let e = (a[p] - b[p]).abs();
                            assert!(
                                e <= tol,
                                "spreading, component {c}, point {p}: {e:e} > {tol:e}"
                            );
                            if tol > 0.0 {
                                worst = worst.max(e / tol);
                            }
                        }
                    }
                }
            }
            println!("{y:?}, {threads} threads: spreading's largest error / bound {worst:.3}");
            let mut out: Vec<Vec<u64>> = [&g.u, &g.v, &g.w].map(|x| bits(x)).to_vec();
            out.push(bits(&got.iter().flatten().copied().collect::<Vec<_>>()));
            match &first {
                None => first = Some(out),
                Some(one) => assert!(&out == one, "{threads} threads differ from one"),
            }
        }
    }
}

/// Spreading is the transpose of interpolation: Σ_n Δu_n u_n ΔV_cell = Σ_l d_l · U(X_l) ΔV_l
/// for any field u and marker increments d (each component on its own staggered points,
/// stencils wrapped across x and y and cut at the walls), to round-off (1e-12 relative).
#[test]
fn interpolation_and_spreading_are_transposes() {
    let mut f = channel([6, 5, 8], 1.0, NO_SLIP, Forcing::None);
    let noise = |n: u64| rupture::grid::part::hash_noise(n);
    let m = f.mesh.clone();
    let mk = Markers {
        x: (0..9u64)
            .map(|l| {
                [
                    (noise(3 * l) + 1.0) * 0.5 * m.length[0],
                    (noise(3 * l + 1) + 1.0) * 0.5 * m.length[1],
                    // Some markers near the walls, where the stencil is cut.
                    (noise(3 * l + 2) + 1.0) * 0.5,
                ]
            })
            .collect(),
        v: vec![[0.0; 3]; 9],
        volume: (0..9u64).map(|l| 1e-3 * (2.0 + noise(100 + l))).collect(),
    };
    f.set_velocity(|p| [(3.0 * p[2]).sin() + p[0], p[1] * p[2], (2.0 * p[0]).cos()]);
    let before = [f.u.clone(), f.v.clone(), f.w.clone()];
    let d: Vec<[f64; 3]> = (0..9u64)
        .map(|l| std::array::from_fn(|c| noise(200 + 3 * l + c as u64)))
        .collect();
    let at = Ibm::velocity_at(&f, &mk);
    let mut lagrangian = 0.0;
    for l in 0..9 {
        for c in 0..3 {
            lagrangian += d[l][c] * at[l][c] * mk.volume[l];
        }
    }
    let mut g = channel([6, 5, 8], 1.0, NO_SLIP, Forcing::None);
    Ibm::spread(&mut g, &mk, &d);
    let cell = m.dx * m.dy * m.dzf[1];
    let mut eulerian = 0.0;
    for (c, (after, old)) in [&g.u, &g.v, &g.w].iter().zip(&before).enumerate() {
        let ((j0, j1), (k0, k1)) = match c {
            2 => ((1, m.n[1]), (1, m.n[2] - 1)),
            _ => ((1, m.n[1]), (1, m.n[2])),
        };
        for k in k0..=k1 {
            for j in j0..=j1 {
                for i in 1..=m.n[0] {
                    let n = m.idx(i, j, k);
                    eulerian += after[n] * old[n] * cell;
                }
            }
        }
    }
    println!("⟨spread d, u⟩ = {eulerian:.15e}, ⟨d, interp u⟩ = {lagrangian:.15e}");
    assert!((eulerian - lagrangian).abs() <= 1e-12 * lagrangian.abs().max(1e-3));
}

/// Plane means of u at the cell centres.
fn profile(f: &Fluid) -> Vec<(f64, f64)> {
    let m = &f.mesh;
    let a = (m.n[0] * m.n[1]) as f64;
    (1..=m.n[2])
        .map(|k| {
            let mut s = 0.0;
            for j in 1..=m.n[1] {
                for i in 1..=m.n[0] {
                    s += f.u[m.idx(i, j, k)];
                }
            }
            (m.zc[k], s / a)
        })
        .collect()
}

/// Advances the fluid with the IBM forcing in every sub-stage (before the projection).
fn run(f: &mut Fluid, ibm: &mut Ibm, mk: &Markers, t_end: f64) {
    let dt = f.stable_dt();
    for _ in 0..(t_end / dt).ceil() as usize {
        for s in 0..3 {
            f.predict_stage(s, dt);
            ibm.force(f, mk, s, dt);
            f.project_stage(s, dt);
        }
    }
}

/// Least-squares polynomial of degree 1 or 2 through (z, u): coefficients c₀, c₁(, c₂).
fn fit(pts: &[(f64, f64)], degree: usize) -> Vec<f64> {
    let n = degree + 1;
    let mut a = vec![vec![0.0; n + 1]; n];
    for &(z, u) in pts {
        let r: Vec<f64> = (0..n).map(|p| z.powi(p as i32)).collect();
        for i in 0..n {
            for j in 0..n {
                a[i][j] += r[i] * r[j];
            }
            a[i][n] += r[i] * u;
        }
    }
    for c in 0..n {
        for r in 0..n {
            if r != c {
                let q = a[r][c] / a[c][c];
                let pivot = a[c].clone();
                for (x, p) in a[r].iter_mut().zip(&pivot).skip(c) {
                    *x -= q * p;
                }
            }
        }
    }
    (0..n).map(|i| a[i][n] / a[i][i]).collect()
}

/// Steady Poiseuille flow between two flat IBM walls (markers at z = 2.3Δz and 13.8Δz of a
/// 16-cell channel, off the grid points and shifted in x and y) under −dp/dx = g, from rest
/// over one diffusion time H²/ν (the slowest mode has decayed to e^{−π²} ≈ 5e-5). A
/// parabola fitted to the cell values more than 1.5Δz inside the walls has the exact
/// curvature −g/(2ν) (0.1 %) and its roots, the effective walls, lie within half a cell of
/// the markers (the bound; measured 0.35Δz inside, 0.31–0.33Δz at 32 and 64 cells:
/// the displacement of a direct-forcing wall that Breugem 2012 corrects by retraction). The
/// no-slip error after the last of 3 iterations is ≤ 2e-3 of the centreline velocity
/// (measured 1.5e-3; 6.5e-4 at 32 cells), and 3 iterations leave at most a third of the slip
/// of 1 (measured 1.0e-2 with 1).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn ibm_poiseuille_between_two_walls() {
    let dz = 1.0 / 16.0;
    let (za, zb) = (2.3 * dz, 13.8 * dz);
    let mut slips = Vec::new();
    for iterations in [1, 3] {
        let w = poiseuille_walls(za, zb, 0.0, iterations);
        println!(
            "IBM Poiseuille, {iterations} iterations: walls at {:.3} and {:.3} Δz (markers \
             {:.1}, {:.1}), curvature {:.5} (exact −0.5), slip max {:.2e} rms {:.2e} of U_c",
            w.walls[0] / dz,
            w.walls[1] / dz,
            za / dz,
            zb / dz,
            w.curvature,
            w.slip_max,
            w.slip_rms
        );
        assert!((w.walls[0] - za).abs() < 0.5 * dz && (w.walls[1] - zb).abs() < 0.5 * dz);
        assert!(
            (w.curvature + 0.5).abs() < 5e-4,
            "curvature {}",
            w.curvature
        );
        slips.push(w.slip_max);
    }
    assert!(slips[1] <= 2e-3, "slip {}", slips[1]);
    assert!(slips[1] <= slips[0] / 3.0, "slips {slips:?}");
}

/// What a Poiseuille run between two IBM walls gives: the fitted parabola's roots and
/// curvature, and the slip over the centreline velocity.
struct PoiseuilleWalls {
    walls: [f64; 2],
    curvature: f64,
    slip_max: f64,
    slip_rms: f64,
}

/// Poiseuille flow under −dp/dx = 1 in a 16-cell channel (ν = 1) between plane markers at
/// za − r and zb + r (retracted by r away from the fluid), from rest over (zb − za)²/ν.
fn poiseuille_walls(za: f64, zb: f64, r: f64, iterations: usize) -> PoiseuilleWalls {
    let nz = 16;
    let dz = 1.0 / nz as f64;
    let mut f = channel([4, 4, nz], 1.0, NO_SLIP, Forcing::PressureGradient(1.0));
    f.set_velocity(|_| [0.0; 3]);
    let m = f.mesh.clone();
    let mut mk = Markers::plane(&m, za - r, [0.3 * dz, 0.7 * dz], [0.0; 3]);
    let b = Markers::plane(&m, zb + r, [0.1 * dz, 0.2 * dz], [0.0; 3]);
    mk.x.extend(b.x);
    mk.v.extend(b.v);
    mk.volume.extend(b.volume);
    let mut ibm = Ibm::new(&m, iterations).unwrap();
    run(&mut f, &mut ibm, &mk, (zb - za).powi(2));
    let pts: Vec<_> = profile(&f)
        .into_iter()
        .filter(|p| p.0 > za + 1.5 * dz && p.0 < zb - 1.5 * dz)
        .collect();
    let c = fit(&pts, 2);
    let disc = (c[1] * c[1] - 4.0 * c[2] * c[0]).sqrt();
    let roots = [(-c[1] + disc) / (2.0 * c[2]), (-c[1] - disc) / (2.0 * c[2])];
    let umax = pts.iter().map(|p| p.1).fold(0.0, f64::max);
    PoiseuilleWalls {
        walls: [roots[0].min(roots[1]), roots[0].max(roots[1])],
        curvature: c[2],
        slip_max: ibm.slip_max / umax,
        slip_rms: ibm.slip_rms / umax,
    }
}

/// Couette flow driven by an IBM plate moving at U along x at z_p = 10.2Δz over a no-slip
/// wall at z = 0 (free-slip lid above the plate), from rest over 1.2 z_p²/ν: the profile
/// below the plate is linear through the wall (intercept within 0.01Δz of z = 0) and
/// reaches U at an effective plate height within half a cell of the markers (measured
/// 0.26Δz below them, 0.27Δz at 32 cells); slip after 3 iterations ≤ 1e-3 U (measured
/// 2.8e-4; 1.4e-4 at 32 cells); the profile deviates from its line by ≤ 1e-3 U (measured
/// 3.4e-6: the flow is steady).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn ibm_couette_moving_plate() {
    let nz = 16;
    let dz = 1.0 / nz as f64;
    let zp = 10.2 * dz;
    let mut f = channel([4, 4, nz], 1.0, Wall::FreeSlip, Forcing::None);
    f.set_velocity(|_| [0.0; 3]);
    let m = f.mesh.clone();
    let mk = Markers::plane(&m, zp, [0.3 * dz, 0.7 * dz], [1.0, 0.0, 0.0]);
    let mut ibm = Ibm::new(&m, 3).unwrap();
    run(&mut f, &mut ibm, &mk, 1.2 * zp * zp);
    let pts: Vec<_> = profile(&f)
        .into_iter()
        .filter(|p| p.0 > 1.0 * dz && p.0 < zp - 1.5 * dz)
        .collect();
    let c = fit(&pts, 1);
    let (wall, plate) = (-c[0] / c[1], (1.0 - c[0]) / c[1]);
    let dev = pts
        .iter()
        .map(|p| (p.1 - c[0] - c[1] * p.0).abs())
        .fold(0.0, f64::max);
    println!(
        "IBM Couette: wall at {:.4} Δz, plate at {:.3} Δz (markers {:.1}), deviation from the \
         line {dev:.2e} U, slip max {:.2e} rms {:.2e} U",
        wall / dz,
        plate / dz,
        zp / dz,
        ibm.slip_max,
        ibm.slip_rms
    );
    assert!(wall.abs() < 0.01 * dz, "wall at {wall}");
    assert!((plate - zp).abs() < 0.5 * dz, "plate at {plate}");
    assert!(dev < 1e-3, "profile not linear: {dev}");
    assert!(ibm.slip_max < 1e-3, "slip {}", ibm.slip_max);
}

/// An IBM needs a uniform z grid (the delta's spacing) and one iteration at least.
#[test]
fn ibm_refuses_a_stretched_grid() {
    let mut cfg = channel([4, 4, 8], 1.0, NO_SLIP, Forcing::None).cfg;
    cfg.stretching = 1.5;
    let f = Fluid::new(cfg);
    assert!(Ibm::new(&f.mesh, 3).is_err());
    let uniform = channel([4, 4, 8], 1.0, NO_SLIP, Forcing::None);
    assert!(Ibm::new(&uniform.mesh, 3).is_ok());
    assert!(Ibm::new(&uniform.mesh, 0).is_err());
}

/// Normal probes on a flat bed (the lower wall z = 0, normal +z, at rest) under exact fields
/// set on the grid. Couette u = U z/L: the probe's difference quotient is exact for a linear
/// profile and trilinear interpolation reproduces it, so τ_zx = νU/L to round-off (the
/// issue asks 2 %). Poiseuille u = a z(L − z): the tip at 2Δz lies halfway between the
/// centres at 1.5Δz and 2.5Δz, so it reads their mean a(2ΔzL − 4.25Δz²) and the probe sees
/// the slope a(L − 2.125Δz), a relative error −2.125Δz/L = −1.7 % at 128 cells (within the
/// issue's 2 %; asserted to be that value to 1e-9). Uniform pressure p₀: the normal stress
/// is −p₀ (1e-12 relative). The traction is the local-frame one rotated back: the local
/// components (τ_ξ, τ_η, τ_ζ) are (τ_zx, τ_zz, τ_zy) for n = +z (t̂ = x̂, b̂ = n̂ × t̂ = ŷ).
#[test]
fn normal_probe_flat_bed_stresses() {
    let nz = 128;
    let l = 1.0;
    let dz = l / nz as f64;
    let mut f = channel([4, 4, nz], l, Wall::NoSlip([1.0, 0.0]), Forcing::None);
    f.set_velocity(|p| [p[2] / l, 0.0, 0.0]);
    let n = [0.0, 0.0, 1.0];
    let worst = |f: &Fluid, exact: [f64; 3]| {
        let mut w = 0.0f64;
        for q in 0..7 {
            let x = [0.13 + 0.011 * q as f64, 0.007 * q as f64, 0.0];
            let x = [x[0] * f.mesh.length[0], x[1] * f.mesh.length[1], 0.0];
            let t = traction(f, x, n, [0.0; 3]);
            for c in 0..3 {
                w = w.max((t[c] - exact[c]).abs());
            }
        }
        w
    };
    let nu = f.cfg.nu;
    let couette = worst(&f, [nu / l, 0.0, 0.0]);
    let a = 1.0;
    let mut g = channel([4, 4, nz], l, NO_SLIP, Forcing::None);
    g.set_velocity(|p| [a * p[2] * (l - p[2]), 0.0, 0.0]);
    let secant = nu * a * (l - 2.125 * dz);
    let pois = worst(&g, [secant, 0.0, 0.0]);
    let rel = (secant - nu * a * l) / (nu * a * l);
    let p0 = 3.5;
    let mut h = channel([4, 4, 8], 1.0, NO_SLIP, Forcing::None);
    h.p.iter_mut().for_each(|p| *p = p0);
    pressure_ghosts(&h.mesh, &h.cfg.boundaries, &mut h.p);
    let pressure = worst(&h, [0.0, 0.0, -p0]);
    let loc = local([0.3, -0.2, 0.7], n);
    println!(
        "normal probe: Couette error {couette:.1e}, Poiseuille secant error {rel:.4} (deviation \
         from it {pois:.1e}), uniform pressure error {pressure:.1e}"
    );
    assert!(couette < 1e-12 * nu / l);
    assert!(rel.abs() < 0.02);
    assert!(pois < 1e-9 * nu * a * l);
    assert!(pressure < 1e-12 * p0);
    for (x, e) in loc.iter().zip([0.3, 0.7, -0.2]) {
        assert!((x - e).abs() < 1e-15, "local {loc:?}");
    }
}

/// A PD bed under Couette flow, coupled in every RK3 sub-stage (`BedCoupling`): a bed of
/// 8 × 8 × 5 particles of the grid spacing (3 fixed layers, E = 1e4 in the test's
/// units, so the bed's strain is ~1e-4 and its step ≥ the fluid's) under a lid moving at U
/// 16 cells above the ground, from rest over two diffusion times of the gap.
/// - The markers are the 64 particles of the top layer (a flat face flags one layer).
/// - Momentum: the forcing's force on the bed over the last step, −ρΣ_l F̄_lΔV_l with F̄ the
///   sub-stage average Σ_s c_s F_s, equals the walls' shear force on the fluid,
///   −ρ(τ_lower + τ_upper)A, less the fluid's momentum gain dM/dt over that step, within 1 %
///   (the flow is steady: the gain is ~1e-7 of the force; the last sub-stage's force alone
///   reads 5 % low, by the slip the sub-stages leave).
/// - Probes: the mean probed shear on the top layer reads the lid's shear times
///   (l_p − s)/l_p, s ≈ Δz/3 the direct-forcing wall's shift into the fluid (docs/ibm.md):
///   ≈ 0.83; asserted in [0.75, 1.0], which a wrong density, probe length or sign misses.
/// - The bed is sheared forward: the top layer's mean x displacement is positive and below 3
///   times the static estimate τ·2Δs/μ_s (μ_s = 0.4E at ν_s = ¼; an undamped start overshoots
///   up to 2×, the lattice's surface layers are softer than the continuum).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn bed_under_couette_flow_coupled() {
    use rupture::grid::bed_coupling::BedCoupling;
    let nz = 16;
    let dz = 1.0 / nz as f64;
    let mut f = channel([8, 8, nz], 1.0, Wall::NoSlip([1.0, 0.0]), Forcing::None);
    f.set_velocity(|_| [0.0; 3]);
    let young = 1e4;
    let mut bed = couette_bed(dz, young);
    let mut c = BedCoupling::new(&f, &bed, 3, 1.0).unwrap();
    assert_eq!(c.markers.len(), 64);
    assert!(c.markers.iter().all(|&i| i >= 4 * 64));
    let dt = f.stable_dt().min(bed.stable_dt());
    let gap = 1.0 - 5.0 * dz;
    let steps = (2.0 * gap * gap / dt).ceil() as usize;
    for _ in 1..steps {
        c.step(&mut f, &mut bed, dt);
    }
    let volume = f.mesh.volume();
    let m0 = f.bulk_velocity() * volume;
    c.step(&mut f, &mut bed, dt);
    let gain = (f.bulk_velocity() * volume - m0) / dt;
    let ws = f.wall_shear();
    let area = f.mesh.length[0] * f.mesh.length[1];
    let balance = -(ws[0] + ws[1]) * area;
    let on_bed = c.ibm_force_on_bed();
    let lid = -ws[1];
    let probed = c.traction.iter().map(|t| t[0]).sum::<f64>() / c.traction.len() as f64;
    let top: f64 = (4 * 64..5 * 64).map(|i| bed.u[i][0]).sum::<f64>() / 64.0;
    let estimate = lid * 2.0 * dz / (0.4 * young);
    println!(
        "coupled bed: {steps} steps; force on the bed {:.5} vs wall balance {balance:.5} less \
         the momentum gain {gain:.2e}; probed \
         shear / lid shear {:.4}; top-layer displacement {top:.3e} (static estimate \
         {estimate:.3e}); slip max {:.2e}",
        on_bed[0],
        probed / lid,
        c.ibm.slip_max
    );
    assert!(
        (on_bed[0] - balance).abs() < 0.01 * balance.abs(),
        "momentum"
    );
    assert!((0.75..=1.0).contains(&(probed / lid)), "probe ratio");
    assert!(top > 0.0 && top < 3.0 * estimate, "displacement {top}");
}

/// Breugem's retraction: the Poiseuille walls of `ibm_poiseuille_between_two_walls` with
/// their markers moved 0.3Δz away from the fluid (below the lower wall, above the upper one)
/// put the effective walls within 0.1Δz of the intended positions 2.3Δz and 13.8Δz
/// (unretracted, they sit 0.31–0.35Δz inside the markers: the residual is that spread about
/// 0.3, a few hundredths of a cell).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn retracted_poiseuille_walls_sit_at_their_positions() {
    let dz = 1.0 / 16.0;
    let (za, zb) = (2.3 * dz, 13.8 * dz);
    let w = poiseuille_walls(za, zb, 0.3 * dz, 3);
    println!(
        "retracted IBM Poiseuille: walls at {:.3} and {:.3} Δz (intended {:.1}, {:.1})",
        w.walls[0] / dz,
        w.walls[1] / dz,
        za / dz,
        zb / dz
    );
    assert!((w.walls[0] - za).abs() < 0.1 * dz && (w.walls[1] - zb).abs() < 0.1 * dz);
}

/// Markers on a circle of radius r about (y_c, z_c) in the y-z plane, about one grid spacing
/// apart along the arc, in every x plane of cells, rotating rigidly at Ω about the x axis
/// through the centre (velocity Ω e_x × (X − c)); each stands for its arc length × Δx × Δx.
fn circle(m: &rupture::grid::Mesh, centre: [f64; 2], r: f64, omega: f64) -> Markers {
    let count = (std::f64::consts::TAU * r / m.dx).round() as usize;
    let arc = std::f64::consts::TAU * r / count as f64;
    let mut s = Markers::default();
    for i in 0..m.n[0] {
        for q in 0..count {
            // Staggered by half a marker from one plane to the next, off the grid lines.
            let a = (q as f64 + 0.5 * (i % 2) as f64 + 0.25) * std::f64::consts::TAU / count as f64;
            let (y, z) = (r * a.cos(), r * a.sin());
            s.x.push([(i as f64 + 0.5) * m.dx, centre[0] + y, centre[1] + z]);
            s.v.push([0.0, -omega * z, omega * y]);
            s.volume.push(arc * m.dx * m.dx);
        }
    }
    s
}

/// Torque about the x axis through `centre` that the forcing exerts on the fluid, from the
/// step's sub-stage average of the force of markers `range` (ρ = 1) [N m].
fn torque(ibm: &Ibm, mk: &Markers, range: std::ops::Range<usize>, centre: [f64; 2]) -> f64 {
    range
        .map(|l| {
            let (y, z) = (mk.x[l][1] - centre[0], mk.x[l][2] - centre[1]);
            let f = ibm.step_force[l];
            (y * f[2] - z * f[1]) * mk.volume[l]
        })
        .sum()
}

/// Taylor–Couette flow between two IBM cylinders with their axis along x (the periodic
/// direction, 4 cells long): the inner one of radius R₁ = 8Δ turning at Ω, the outer one of
/// R₂ = 18Δ at rest, ν = 1, Re = ΩR₁(R₂ − R₁)/ν = 0.04 on a 44 × 44-cell section (walls at
/// z, periodic in y, both beyond the outer cylinder). The steady circular Couette flow's
/// torque per unit length on either cylinder is 4πμΩR₁²R₂²/(R₂² − R₁²) (e.g. Landau &
/// Lifshitz, Fluid Mechanics §18). The markers are retracted by Breugem's 0.3Δ into the
/// solids (R₁ − 0.3Δ, R₂ + 0.3Δ), the correction `retracted_poiseuille_walls_sit_at_their_positions`
/// checks on flat walls; from rest over 1.2 (R₂ − R₁)²/ν (the slowest mode of the gap has
/// decayed to e^{−π²·1.2} ≈ 7e-6). The torque the inner cylinder's forcing exerts on the
/// fluid, L_x times the analytic value, within 3 % (the bound; on a curved wall the
/// retraction's residual and the kernel's curvature error are O(Δ/R₁)), and the azimuthal
/// velocity across the gap (2.5Δ from either wall and at mid-gap) the analytic
/// A r + B/r within 2 % of ΩR₁ (interpolation error O(Δ²) of a curved profile). The outer
/// ring's forcing torque is printed, not asserted: it reads 8.5 % above the inner one in
/// the steady state while the gap's profile is right, so the excess acts outside the
/// annulus (the fluid between the ring and the box's walls).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn ibm_taylor_couette_torque() {
    let n = 44;
    let d = 1.0 / n as f64;
    let mut f = channel([4, n, n], 1.0, NO_SLIP, Forcing::None);
    f.set_velocity(|_| [0.0; 3]);
    let m = f.mesh.clone();
    let centre = [0.5 + 0.13 * d, 0.5 - 0.21 * d];
    let (r1, r2, omega) = (8.0 * d, 18.0 * d, 0.5);
    let rd = 0.3 * d;
    let mut mk = circle(&m, centre, r1 - rd, omega);
    let inner = mk.len();
    let outer = circle(&m, centre, r2 + rd, 0.0);
    mk.x.extend(outer.x);
    mk.v.extend(outer.v);
    mk.volume.extend(outer.volume);
    let mut ibm = Ibm::new(&m, 3).unwrap();
    run(&mut f, &mut ibm, &mk, 1.2 * (r2 - r1).powi(2));
    let exact =
        4.0 * std::f64::consts::PI * omega * (r1 * r2).powi(2) / (r2 * r2 - r1 * r1) * m.length[0];
    let t_inner = torque(&ibm, &mk, 0..inner, centre);
    let t_outer = -torque(&ibm, &mk, inner..mk.len(), centre);
    // u_θ(r) = A r + B/r across the gap, probed at 3 radii × 16 angles in the mid x plane.
    let k = omega * r1 * r1 / (r2 * r2 - r1 * r1);
    let exact_u = |r: f64| -k * r + k * r2 * r2 / r;
    let mut probes = Markers::default();
    let mut expected = Vec::new();
    for r in [r1 + 2.5 * d, 0.5 * (r1 + r2), r2 - 2.5 * d] {
        for q in 0..16 {
            let a = q as f64 * std::f64::consts::TAU / 16.0;
            probes
                .x
                .push([2.0 * d, centre[0] + r * a.cos(), centre[1] + r * a.sin()]);
            probes.v.push([0.0; 3]);
            probes.volume.push(0.0);
            expected.push((a, exact_u(r)));
        }
    }
    let u = Ibm::velocity_at(&f, &probes);
    let profile_error = u
        .iter()
        .zip(&expected)
        .map(|(u, (a, e))| (-u[1] * a.sin() + u[2] * a.cos() - e).abs())
        .fold(0.0, f64::max)
        / (omega * r1);
    println!(
        "Taylor–Couette: torque on the fluid at the inner cylinder {t_inner:.5e}, at the outer \
         {t_outer:.5e}, analytic {exact:.5e} ({:+.2} %, {:+.2} %); u_θ in the gap within \
         {profile_error:.2e} ΩR₁; slip max {:.2e} ΩR₁",
        100.0 * (t_inner / exact - 1.0),
        100.0 * (t_outer / exact - 1.0),
        ibm.slip_max / (omega * r1)
    );
    assert!((t_inner / exact - 1.0).abs() < 0.03, "inner torque");
    assert!(profile_error < 0.02, "gap profile");
}

/// The Couette bed of `bed_under_couette_flow_coupled`, damped (ζ = 20/s, so that over the run's
/// 0.95 s any ringing decays by e⁻¹⁹), advanced by the fluid's RK3 and by velocity Verlet over
/// the fluid's step (`bed_integrator = "verlet"`, one bond-force pass per step instead of 3),
/// at the same step. Settled, both beds carry the same steady load, so they must agree:
/// - the top layer's mean x displacement within 0.5 % (measured 0.09 %: the static balance is
///   the same, what differs is when in the step each scheme takes the load's three kicks and
///   the bond forces, an O(Δt) share of the settled state);
/// - with Verlet too, the forcing's force on the bed equals the walls' shear balance within
///   1 % (the bound of the RK3 test: momentum passes to the bed in full either way).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn verlet_bed_settles_as_the_rk3_bed_under_couette_flow() {
    use rupture::grid::bed_coupling::{BedCoupling, BedIntegrator};
    let nz = 16;
    let dz = 1.0 / nz as f64;
    let young = 1e4;
    let run = |integrator: BedIntegrator| {
        let mut f = channel([8, 8, nz], 1.0, Wall::NoSlip([1.0, 0.0]), Forcing::None);
        f.set_velocity(|_| [0.0; 3]);
        let mut bed = couette_bed(dz, young);
        bed.damping = 20.0;
        let mut c = BedCoupling::new(&f, &bed, 3, 1.0).unwrap();
        c.integrator = integrator;
        let dt = f.stable_dt().min(bed.stable_dt());
        let gap = 1.0 - 5.0 * dz;
        let steps = (2.0 * gap * gap / dt).ceil() as usize;
        for _ in 0..steps {
            c.step(&mut f, &mut bed, dt);
        }
        let ws = f.wall_shear();
        let area = f.mesh.length[0] * f.mesh.length[1];
        let balance = -(ws[0] + ws[1]) * area;
        let top: f64 = (4 * 64..5 * 64).map(|i| bed.u[i][0]).sum::<f64>() / 64.0;
        (top, c.ibm_force_on_bed()[0], balance, steps)
    };
    let (top_r, _, _, steps) = run(BedIntegrator::Rk3);
    let (top_v, on_bed, balance, _) = run(BedIntegrator::Verlet);
    println!(
        "damped Couette bed, {steps} steps: top-layer displacement RK3 {top_r:.6e}, Verlet \
         {top_v:.6e} ({:+.2e}); Verlet force on the bed {on_bed:.5} vs wall balance \
         {balance:.5}",
        top_v / top_r - 1.0
    );
    assert!(
        top_r > 0.0 && (top_v - top_r).abs() < 5e-3 * top_r,
        "displacement"
    );
    assert!((on_bed - balance).abs() < 0.01 * balance.abs(), "momentum");
}

/// The same damped Couette bed, softer (E = 2e3 Pa, so that 4 of the fluid's steps fit in
/// 0.9 × its Verlet bound 2/ω_max), by velocity Verlet with a bond-force pass every step and
/// every 4 steps (`bed_interval = 4`), at the same step and for a whole number of cycles.
/// Settled, both carry the same steady load:
/// - the top layer's mean x displacement within ζ(K − Δt)/2 + 0.5 % (K = 4Δt). Within a
///   cycle the load's kicks and the two half kicks of the bond forces make the velocity a
///   sawtooth of amplitude ½K F/m about its mean, and the damping reads it at the force pass,
///   at the sawtooth's top: the settled bond force is F(1 − ζK/2) rather than F(1 − ζΔt/2),
///   a shift of at most ζ(K − Δt)/2 = 1.45 % (the top layer's share, the lower layer's load
///   being smaller); the 0.5 % is the bound of the Verlet-against-RK3 test for the rest. An
///   undamped bed has no such shift;
/// - the forcing's force on the bed, averaged over the last cycle's steps (the sawtooth moves
///   the markers, so the force of a single step swings about the mean), equals the walls'
///   shear balance within 1 %: between force passes all the momentum the forcing takes still
///   goes to the bed.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn verlet_bed_every_4_steps_settles_as_every_step_under_couette_flow() {
    use rupture::grid::bed_coupling::{BedCoupling, BedIntegrator};
    let nz = 16;
    let dz = 1.0 / nz as f64;
    let young = 2e3;
    let k = 4;
    let run = |interval: usize| {
        let mut f = channel([8, 8, nz], 1.0, Wall::NoSlip([1.0, 0.0]), Forcing::None);
        f.set_velocity(|_| [0.0; 3]);
        let mut bed = couette_bed(dz, young);
        bed.damping = 20.0;
        let mut c = BedCoupling::new(&f, &bed, 3, 1.0).unwrap();
        c.integrator = BedIntegrator::Verlet;
        c.interval = interval;
        let dt = f
            .stable_dt()
            .min(bed.stable_dt())
            .min(0.9 * bed.verlet_stable_dt() / k as f64);
        let gap = 1.0 - 5.0 * dz;
        let steps = (2.0 * gap * gap / dt / k as f64).ceil() as usize * k;
        let mut on_bed = 0.0;
        for n in 0..steps {
            c.step(&mut f, &mut bed, dt);
            if n + k >= steps {
                on_bed += c.ibm_force_on_bed()[0] / k as f64;
            }
        }
        assert_eq!(c.cycle.steps, 0, "the run ends with a whole cycle");
        let ws = f.wall_shear();
        let area = f.mesh.length[0] * f.mesh.length[1];
        let balance = -(ws[0] + ws[1]) * area;
        let top: f64 = (4 * 64..5 * 64).map(|i| bed.u[i][0]).sum::<f64>() / 64.0;
        let shift = bed.damping * (k - 1) as f64 * dt / 2.0;
        (top, on_bed, balance, steps, shift)
    };
    let (top_1, _, _, steps, shift) = run(1);
    let (top_k, on_bed, balance, _, _) = run(k);
    println!(
        "damped Couette bed, {steps} steps: top-layer displacement every step {top_1:.6e}, \
         every {k} steps {top_k:.6e} ({:+.2e}; the damping's shift at most {shift:.2e}); force \
         on the bed over the last cycle {on_bed:.5} vs wall balance {balance:.5}",
        top_k / top_1 - 1.0
    );
    assert!(
        top_1 > 0.0 && (top_k - top_1).abs() < (shift + 5e-3) * top_1,
        "displacement"
    );
    assert!((on_bed - balance).abs() < 0.01 * balance.abs(), "momentum");
}

/// The Couette tests' unbreakable bed: 8 × 8 × 5 particles of edge dz, the lower 3 fixed,
/// horizon 3dz, periodic in x and y, density 5 (the fluid's is 1), unbreakable.
fn couette_bed(dz: f64, young: f64) -> rupture::peri::bed::Bed {
    use rupture::peri::bed::{Bed, BedSpec};
    use rupture::peri::{Pmb, Quadrature};
    Bed::new(BedSpec {
        cells: [8, 8, 5],
        spacing: dz,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: 3,
        material: Pmb::solid_3d_from_youngs(young, 1.0, 3.0 * dz, 5.0).unbreakable(),
        periodic: [true; 2],
        quadrature: Quadrature::Full,
    })
    .unwrap()
}
