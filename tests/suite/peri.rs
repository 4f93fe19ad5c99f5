//! Bond-based peridynamics (PMB): calibration identities, elastic energy, dynamics, fracture.
//!
//! Lattice tolerances. The PMB constants are calibrated on horizon integrals (∫ |ξ| dV for c,
//! the crossing-bond integral for s0); a lattice replaces each by a sum over the points of a
//! disc/ball of radius m = δ/dx, a deterministic quadrature error that depends on m only (not
//! on dx) and oscillates with m as lattice shells enter the horizon. Measured (ratio − 1):
//!
//! | m                        | 3       | 4       | 5       | 20      |
//! |--------------------------|---------|---------|---------|---------|
//! | G 2-D, full volumes      | +2.6 %  | −7.1 %  | +7.0 %  | +0.26 % |
//! | G 2-D, partial volume    | +3.4 %  | +2.1 %  | +2.4 %  | −0.04 % |
//! | G 3-D, full volumes      | +14.8 % | −8.7 %  | −3.4 %  | −0.57 % |
//! | G 3-D, partial volume    | +7.1 %  | +3.0 %  | +2.6 %  | +0.11 % |
//! | W 2-D isotropic, full    | +4.1 %  |         |         |         |
//! | W 2-D isotropic, partial | +2.0 %  |         |         |         |
//! | W 2-D uniaxial, full     | +5.3 %  |         |         |         |
//! | W 2-D uniaxial, partial  | +3.3 %  |         |         |         |
//! | W 3-D isotropic, full    | +12.1 % |         |         |         |
//! | W 3-D isotropic, partial | +6.2 %  |         |         |         |
//!
//! Each bound is the measured error plus a margin of a third of it (at least 0.5 points), so it
//! catches a change of quadrature; the m = 20 sums show the lattice sums converge to the
//! continuum integral the constants come from. A wrong constant (the other dimension's
//! formula, a lost ½ or π, t or δ to the wrong power) moves these ratios by ≥ 40 %.

use std::f64::consts::PI;

use rupture::peri::{Body, BranchingSpec, Pmb, Quadrature};

const E: f64 = 72e9;
const RHO: f64 = 2440.0;
const G0: f64 = 3.8;
const T: f64 = 1e-3;

fn plate(nx: usize, ny: usize, m: f64, q: Quadrature) -> Body {
    let dx = 1e-3;
    let mat = Pmb::plane_stress(E, G0, T, m * dx, RHO);
    Body::plate(nx, ny, dx, T, [0.0, 0.0], m * dx, mat, q)
}

fn block(n: [usize; 3], m: f64, q: Quadrature) -> Body {
    let dx = 1e-3;
    let mat = Pmb::solid_3d_from_youngs(E, G0, m * dx, RHO);
    Body::block(n, dx, [0.0; 3], m * dx, mat, q)
}

/// Energy per unit crack area to break every bond crossing a lattice plane, over G0: the bonds
/// from the particles of one column (a dx² or dx·t patch of the plane) below it to all above.
fn crossing_energy_ratio(body: &Body, column: &[usize], axis: usize, plane: f64, area: f64) -> f64 {
    let f = &body.families;
    let (c, s0) = (body.material.c, body.material.s0);
    let mut w = 0.0;
    for &i in column {
        assert!(body.x0[i][axis] < plane);
        for k in f.range(i) {
            let j = f.neighbour[k] as usize;
            if body.x0[j][axis] > plane {
                w += 0.5 * c * s0 * s0 * f.length[k] * body.volume[i] * f.weight[k];
            }
        }
    }
    w / area / G0
}

/// The same ratio as a direct lattice sum (dx = 1, so only m matters), for large m where a
/// body would be too big: c s0² = 4 G0/(t δ⁴) in 2-D and 10 G0/(π δ⁵) in 3-D.
fn crossing_sum(m: usize, dim: usize, q: Quadrature) -> f64 {
    let delta = m as f64;
    let reach = q.reach(1.0, delta) * (1.0 + 1e-9);
    let r = reach.ceil() as i64;
    let lateral = if dim == 2 { 0 } else { r };
    let cs2 = if dim == 2 {
        4.0 / delta.powi(4)
    } else {
        10.0 / (PI * delta.powi(5))
    };
    let mut w = 0.0;
    for below in 0..=r {
        for above in 0..=r {
            let dz = (below + above + 1) as f64;
            for a in -r..=r {
                for b in -lateral..=lateral {
                    let l = ((a * a + b * b) as f64 + dz * dz).sqrt();
                    if l <= reach {
                        w += 0.5 * cs2 * l * q.factor(l, 1.0, delta);
                    }
                }
            }
        }
    }
    w
}

const QS: [(Quadrature, &str); 2] = [
    (Quadrature::Full, "full"),
    (Quadrature::PartialVolume, "partial"),
];

#[test]
fn critical_stretch_energy_2d() {
    // Bounds per (quadrature, m = 3, 4, 5) from the table in the module docs.
    let bounds = [[0.035, 0.095, 0.093], [0.045, 0.028, 0.032]];
    for (qi, (q, name)) in QS.iter().enumerate() {
        for (mi, m) in [3usize, 4, 5].into_iter().enumerate() {
            let (nx, ny) = (2 * m + 5, 2 * m + 4);
            let body = plate(nx, ny, m as f64, *q);
            let half = ny / 2;
            let dx = body.spacing;
            let column: Vec<usize> = (0..half).map(|iy| nx / 2 + nx * iy).collect();
            let ratio = crossing_energy_ratio(&body, &column, 1, half as f64 * dx, dx * T);
            println!("G 2-D {name} m={m}: {:+.4}", ratio - 1.0);
            assert!(
                (ratio - 1.0).abs() < bounds[qi][mi],
                "{name} m={m}: {ratio}"
            );
            let direct = crossing_sum(m, 2, *q);
            assert!((direct - ratio).abs() < 1e-12, "body vs direct sum");
        }
        // Convergence to the continuum integral: the lattice error falls as the horizon holds
        // more points (|err| ≲ 1/m² here); 0.5 % is twice the larger m = 20 error.
        let r20 = crossing_sum(20, 2, *q);
        println!("G 2-D {name} m=20: {:+.4}", r20 - 1.0);
        assert!((r20 - 1.0).abs() < 0.005, "{name} m=20: {r20}");
    }
}

#[test]
fn critical_stretch_energy_3d() {
    let bounds = [[0.20, 0.117, 0.046], [0.095, 0.04, 0.035]];
    for (qi, (q, name)) in QS.iter().enumerate() {
        for (mi, m) in [3usize, 4, 5].into_iter().enumerate() {
            let n = 2 * m + 5;
            let nz = 2 * m + 4;
            let body = block([n, n, nz], m as f64, *q);
            let half = nz / 2;
            let dx = body.spacing;
            let column: Vec<usize> = (0..half).map(|iz| n / 2 + n * (n / 2 + n * iz)).collect();
            let ratio = crossing_energy_ratio(&body, &column, 2, half as f64 * dx, dx * dx);
            println!("G 3-D {name} m={m}: {:+.4}", ratio - 1.0);
            assert!(
                (ratio - 1.0).abs() < bounds[qi][mi],
                "{name} m={m}: {ratio}"
            );
            let direct = crossing_sum(m, 3, *q);
            assert!((direct - ratio).abs() < 1e-12, "body vs direct sum");
        }
        // 1 % is twice the larger m = 20 error (full volumes, −0.57 %).
        let r20 = crossing_sum(20, 3, *q);
        println!("G 3-D {name} m=20: {:+.4}", r20 - 1.0);
        assert!((r20 - 1.0).abs() < 0.012, "{name} m=20: {r20}");
    }
}

/// Strain energy density and force at the centre particle after x = x0 + ε·(scale ∘ x0).
fn affine_centre(body: &mut Body, centre: usize, eps: f64, scale: [f64; 3]) -> (f64, f64) {
    let c0 = body.x0[centre];
    for i in 0..body.len() {
        for k in 0..3 {
            body.x[i][k] = body.x0[i][k] + eps * scale[k] * (body.x0[i][k] - c0[k]);
        }
    }
    body.compute_forces();
    let w = body.strain_energy_density()[centre];
    let a = body.a[centre];
    (w, (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt())
}

#[test]
fn uniform_stretch_energy_density() {
    // ε = 1e-5: the stretch differs from its linearisation by O(ε), far below the bounds.
    let eps = 1e-5;
    let nu = 1.0 / 3.0;
    let k3 = E / (3.0 * (1.0 - 2.0 * 0.25));
    // (case, quadrature) → bound: measured lattice error + a third (module docs).
    let cases: [(&str, f64, [f64; 2]); 3] = [
        ("2-D isotropic", E * eps * eps / (1.0 - nu), [0.055, 0.027]),
        (
            "2-D uniaxial",
            E * eps * eps / (2.0 * (1.0 - nu * nu)),
            [0.071, 0.044],
        ),
        ("3-D isotropic", 4.5 * k3 * eps * eps, [0.16, 0.083]),
    ];
    for (qi, (q, name)) in QS.iter().enumerate() {
        for (ci, (case, classical, bound)) in cases.iter().enumerate() {
            let m = 3.0;
            let (mut body, centre, scale) = match ci {
                0 => (plate(15, 15, m, *q), 7 + 15 * 7, [1.0, 1.0, 0.0]),
                1 => (plate(15, 15, m, *q), 7 + 15 * 7, [1.0, 0.0, 0.0]),
                _ => (block([11; 3], m, *q), 5 + 11 * (5 + 11 * 5), [1.0; 3]),
            };
            let (w, a) = affine_centre(&mut body, centre, eps, scale);
            let err = w / classical - 1.0;
            println!("W {case} {name}: {err:+.4}");
            assert!(err.abs() < bound[qi], "{case} {name}: {err}");
            // A full interior horizon is point-symmetric, so the affine field exerts no net
            // force there: compare with one bond's share c ε |ξ| V / ρ, up to rounding.
            let f = &body.families;
            let k = f.range(centre).start;
            let one = body.material.c * eps * f.weight[k] / RHO;
            assert!(a < 1e-9 * one, "{case} {name}: net force {a} vs bond {one}");
        }
    }
}

#[test]
fn damage_intact_isolated_and_no_fail() {
    let mut body = plate(16, 16, 3.0, Quadrature::Full);
    body.compute_forces();
    assert!(body.damage().iter().all(|&p| p == 0.0), "intact body");
    // Pull one particle far out of the plate: every bond it has stretches past s0.
    let i = 7 + 16 * 7;
    body.x[i][0] += 10.0 * body.horizon;
    body.compute_forces();
    let phi = body.damage();
    assert_eq!(phi[i], 1.0, "isolated particle");
    let f = &body.families;
    for k in f.range(i) {
        assert!(
            f.is_broken(k) && f.is_broken(f.reverse(i, k)),
            "both halves of a pair"
        );
        // Its neighbour lost exactly the one bond to it.
        let j = f.neighbour[k] as usize;
        let all: f64 = f.range(j).map(|q| f.weight[q]).sum();
        let lost = f.weight[f.reverse(i, k)];
        assert!((phi[j] - lost / all).abs() < 1e-14, "neighbour damage");
    }
    assert_eq!(f.broken_count(), 2 * f.range(i).len());
    // A particle in the no-fail set keeps its bonds however far it is pulled.
    let mut body = plate(16, 16, 3.0, Quadrature::Full);
    body.set_no_fail(&[i]);
    body.x[i][0] += 10.0 * body.horizon;
    body.compute_forces();
    assert_eq!(body.families.broken_count(), 0);
    assert_eq!(body.damage()[i], 0.0);
}

#[test]
fn notch_breaks_exactly_the_crossing_bonds() {
    let mut body = plate(30, 20, 3.0, Quadrature::Full);
    let dx = body.spacing;
    // The mid-line y = 10 dx runs between lattice rows; the end x = 10.3 dx lies between
    // columns, so no bond merely touches the notch and "crossing" is unambiguous.
    let (y, end) = (10.0 * dx, 10.3 * dx);
    let count = body.notch([-dx, y], [end, y]);
    let f = &body.families;
    let mut expected = 0;
    for i in 0..body.len() {
        for k in f.range(i) {
            let j = f.neighbour[k] as usize;
            let (p, q) = (body.x0[i], body.x0[j]);
            let crosses = (p[1] - y) * (q[1] - y) < 0.0 && {
                let xc = p[0] + (q[0] - p[0]) * (y - p[1]) / (q[1] - p[1]);
                xc <= end
            };
            assert_eq!(f.is_broken(k), crosses, "bond {i}→{j}");
            expected += crosses as usize;
        }
    }
    assert_eq!(2 * count, expected);
    assert!(count > 0);
    // Particles next to the notch are damaged, those beyond δ from it are not.
    let phi = body.damage();
    assert!(phi[5 + 30 * 9] > 0.3 && phi[5 + 30 * 10] > 0.3);
    assert_eq!(phi[5 + 30 * 5], 0.0);
    assert_eq!(phi[20 + 30 * 9], 0.0);
}

/// Plane-strain-like longitudinal wave: all particles held to v_y = 0, the left strip driven at
/// v0. Interior rows carry the uniaxial-strain modulus M = E/(1 − ν²) = 9E/8, so the front
/// travels at √(M/ρ) and the stress behind it is ρ c v0.
#[test]
fn longitudinal_wave_speed() {
    let (nx, ny, m) = (240, 24, 3.0);
    let mut body = plate(nx, ny, m, Quadrature::PartialVolume);
    let dx = body.spacing;
    let all: Vec<usize> = (0..body.len()).collect();
    body.prescribe_velocity(&all, [false, true, true], [0.0; 3]);
    let v0 = 0.1;
    let left = body.select(|p| p[0] < 3.0 * dx);
    body.prescribe_velocity(&left, [true, false, false], [v0, 0.0, 0.0]);
    let c = (9.0 * E / (8.0 * RHO)).sqrt();
    let dt = 0.5 * body.stable_dt();
    let row = ny / 2;
    // x where the centre row's velocity first drops below v0/2, scanning from the driven end.
    let front = |b: &Body| {
        (0..nx)
            .map(|ix| ix + nx * row)
            .find(|&i| b.v[i][0] < 0.5 * v0)
            .map(|i| b.x0[i][0])
            .unwrap()
    };
    let (t1, t2) = (0.25 * nx as f64 * dx / c, 0.75 * nx as f64 * dx / c);
    let mut samples = vec![];
    for t in [t1, t2] {
        while body.time < t {
            body.step(dt);
        }
        samples.push((body.time, front(&body)));
    }
    let speed = (samples[1].1 - samples[0].1) / (samples[1].0 - samples[0].0);
    let err = speed / c - 1.0;
    println!("wave speed {speed:.1} m/s vs {c:.1}: {err:+.4}");
    // The quadrature stiffens M by 3.3 % (uniaxial row of the table): +1.6 % in speed; the front
    // is located to ±dx at each end over 0.5·nx·dx = 120 dx of travel: ±1.7 %. Bound 4 %; the
    // plane-stress bar speed √(E/ρ) is 5.7 % below c.
    assert!(err.abs() < 0.04, "front speed {speed} vs {c}");
}

/// Work of a step traction equals kinetic + strain energy (no fracture): checks the loads, the
/// strain energy and the integrator together. Velocity Verlet conserves a shadow energy, so the
/// balance error is O(Δt²): halving Δt must cut it by about 4.
fn energy_balance_error(fraction: f64) -> f64 {
    let (nx, ny) = (40, 20);
    let mut body = plate(nx, ny, 3.0, Quadrature::Full);
    body.material = body.material.unbreakable();
    let dx = body.spacing;
    let top: Vec<usize> = (0..nx).map(|ix| ix + nx * (ny - 1)).collect();
    let bottom: Vec<usize> = (0..nx).collect();
    body.add_traction(&top, [0.0, 1e6, 0.0], dx);
    body.add_traction(&bottom, [0.0, -1e6, 0.0], dx);
    let dt = fraction * body.stable_dt();
    // Three transits of the longitudinal wave across the plate height: a state with all modes
    // excited, not the first steps where the work itself is O(Δt²).
    let end = 3.0 * ny as f64 * dx / (9.0 * E / (8.0 * RHO)).sqrt();
    let steps = (end / dt).round() as usize;
    let mut worst = 0.0f64;
    for n in 0..steps {
        body.step(dt);
        if n >= steps / 2 {
            let (k, w) = (body.kinetic_energy(), body.strain_energy());
            worst = worst.max(((k + w) / body.external_work - 1.0).abs());
        }
    }
    assert!(body.external_work > 0.0);
    worst
}

#[test]
fn energy_balance_under_step_traction() {
    let (e1, e2) = (energy_balance_error(0.4), energy_balance_error(0.2));
    println!("energy balance: {e1:.2e} at 0.4 Δt_stable, {e2:.2e} at 0.2");
    assert!(e1 < 0.02, "energy balance {e1}");
    // Second order: ratio 4; 3 allows for the phase of the bounded oscillation.
    assert!(e1 / e2 > 3.0, "energy error ratio {}", e1 / e2);
}

#[test]
fn stable_step_matches_formula() {
    // Interior particle at δ = 3 dx: Σ_j V c/|ξ| over the 28 lattice neighbours, by hand.
    let body = plate(15, 15, 3.0, Quadrature::Full);
    let dx = body.spacing;
    let mut sum = 0.0;
    for a in -3i32..=3 {
        for b in -3i32..=3 {
            let r2 = a * a + b * b;
            if r2 > 0 && r2 <= 9 {
                sum += dx * dx * T * body.material.c / ((r2 as f64).sqrt() * dx);
            }
        }
    }
    let expected = (2.0 * RHO / sum).sqrt();
    assert_eq!(body.families.range(7 + 15 * 7).len(), 28);
    // Edge particles have fewer bonds, so the minimum is the interior value.
    assert!((body.stable_dt() / expected - 1.0).abs() < 1e-12);
}

fn check_branching(spec: &BranchingSpec) {
    let r = spec.run();
    let speed = r.max_tip_speed(2e-6);
    println!(
        "branching {}×{}: {} steps, {:.1} s ({:.2e} bond-updates/s), initiation {:?} s, tip \
         {:.4} m, max tip speed (2 µs windows) {speed:.0} m/s, mean {:?} m/s, runs at 80 mm {}, \
         asymmetry {:.3}",
        spec.nx,
        spec.ny,
        r.steps,
        r.seconds,
        (r.bonds * r.steps) as f64 / r.seconds,
        r.initiation(),
        r.tip.last().unwrap().1,
        r.mean_tip_speed(0.095),
        r.runs_at(0.08),
        r.asymmetry(),
    );
    if std::env::var("PERI_MAP").is_ok() {
        for iy in (0..spec.ny).rev().step_by(2) {
            let line: String = (0..spec.nx)
                .step_by(2)
                .map(|ix| {
                    if r.phi(ix, iy) > spec.threshold {
                        '#'
                    } else if r.phi(ix, iy) > 0.1 {
                        '.'
                    } else {
                        ' '
                    }
                })
                .collect();
            println!("|{line}|");
        }
    }
    for (t, x) in r.tip.iter().step_by(10) {
        println!("  t {:.2} µs tip {:.2} mm", t * 1e6, x * 1e3);
    }
    // Grows from the notch tip (x = 50 mm) ...
    assert!(
        r.tip[0].1 <= 0.0505 && r.tip[0].1 >= 0.049,
        "initial tip {}",
        r.tip[0].1
    );
    assert!(r.initiation().is_some(), "no growth");
    // ... and branches: two separate cracked runs on the vertical line x = 80 mm.
    assert!(r.runs_at(0.08) >= 2, "no branching at 80 mm");
    // Symmetric about the mid-line: plate, notch and load are bit-exact mirror images and the
    // force sums are ordered mirror-invariantly (`Families`), so the pattern is exactly
    // symmetric; any cracked particle without a cracked mirror image is a defect.
    assert_eq!(r.asymmetry(), 0.0, "asymmetric damage");
    // Below the Rayleigh speed.
    assert!(
        speed < rupture::peri::cases::GLASS_RAYLEIGH,
        "tip speed {speed}"
    );
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn crack_branching_glass() {
    check_branching(&BranchingSpec::full());
}

// ---------------------------------------------------------------- surface detection

use rupture::peri::surface::{self, Dim};
use rupture::peri::{HenckySpec, Membrane, box_points, hencky_convergence, observed_orders};

fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let l = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
        * (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
    (d / l).clamp(-1.0, 1.0).acos().to_degrees()
}

/// A lattice ball of radius `r_cells`·dx about a lattice-cell corner (dx = 1 mm, δ = 3 dx).
fn ball(r_cells: usize) -> (Body, f64) {
    let dx = 1e-3;
    let r = r_cells as f64 * dx;
    let n = 2 * r_cells + 2;
    let o = -(n as f64) * dx / 2.0;
    let x0: Vec<[f64; 3]> = box_points([n; 3], dx, [o; 3])
        .into_iter()
        .filter(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() <= r)
        .collect();
    let vol = vec![dx * dx * dx; x0.len()];
    let mat = Pmb::solid_3d_from_youngs(E, G0, 3.0 * dx, RHO);
    (Body::new(x0, vol, dx, 3.0 * dx, mat, Quadrature::Full), r)
}

/// Surface detection and normals on a lattice ball, R = 20 dx ≈ 6.7 δ (δ = 3 dx); depth is
/// measured from the outermost particle. The bounds are the brief's (docs/validation.md): every
/// particle within dx of the surface found, none deeper than 2δ, normals within 5° of radial.
#[test]
fn sphere_surface_and_normals() {
    let (body, r) = ball(20);
    let dx = body.spacing;
    let delta = body.horizon;
    let s = surface::detect(&body, Dim::Three);
    let radius = |p: &[f64; 3]| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    let rmax = body.x0.iter().map(radius).fold(0.0, f64::max);
    let (mut missed, mut deep, mut count) = (0, 0, 0);
    let (mut worst, mut worst_raw, mut deepest) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..body.len() {
        let depth = rmax - radius(&body.x0[i]);
        if s.on_surface[i] {
            count += 1;
            deepest = deepest.max(depth);
            worst = worst.max(angle_deg(s.normal[i], body.x0[i]));
            if depth < dx {
                worst_raw = worst_raw.max(angle_deg(s.raw_normal[i], body.x0[i]));
            }
            if depth > 2.0 * delta {
                deep += 1;
            }
        } else if depth < dx {
            missed += 1;
        }
    }
    println!(
        "sphere R = {:.0} dx: {} particles, {count} on the surface, deepest {:.2} dx, worst \
         normal {worst:.2}° (raw seed formula, outer layer: {worst_raw:.2}°), missed {missed}",
        r / dx,
        body.len(),
        deepest / dx
    );
    assert_eq!(missed, 0, "particles within dx of the surface not detected");
    assert_eq!(deep, 0, "particles deeper than 2δ detected");
    assert!(worst < 5.0, "normal {worst}° off radial");
}

/// A cube of 16³ particles: the particles of each face are found, nothing deeper than 2δ, and
/// away from edges (≥ δ from the other faces, where the family is cut by one face only) the
/// normal is the face normal; by the family's mirror symmetry about the face-normal line it is
/// exact up to rounding, so 5° (the brief's bound) is loose, 1e-6° would also hold.
#[test]
fn cube_surface_and_normals() {
    let n = 16;
    let body = block([n; 3], 3.0, Quadrature::Full);
    let dx = body.spacing;
    let delta = body.horizon;
    let s = surface::detect(&body, Dim::Three);
    let side = n as f64 * dx;
    let (mut worst, mut worst_raw, mut deep, mut count) = (0.0f64, 0.0f64, 0, 0);
    for i in 0..body.len() {
        let p = body.x0[i];
        // Distance to each face, and the outward normal of each.
        let faces = [
            (p[0], [-1.0, 0.0, 0.0]),
            (side - p[0], [1.0, 0.0, 0.0]),
            (p[1], [0.0, -1.0, 0.0]),
            (side - p[1], [0.0, 1.0, 0.0]),
            (p[2], [0.0, 0.0, -1.0]),
            (side - p[2], [0.0, 0.0, 1.0]),
        ];
        let depth = faces.iter().map(|f| f.0).fold(f64::INFINITY, f64::min);
        if depth < dx {
            assert!(s.on_surface[i], "face particle {p:?} not detected");
        }
        if s.on_surface[i] {
            count += 1;
            if depth > 2.0 * delta {
                deep += 1;
            }
            let near: Vec<_> = faces.iter().filter(|f| f.0 < delta).collect();
            if near.len() == 1 && depth < dx {
                worst_raw = worst_raw.max(angle_deg(s.raw_normal[i], near[0].1));
            }
            // The averaged normal mixes in neighbours up to δ away, so it needs 2δ.
            let near: Vec<_> = faces.iter().filter(|f| f.0 < 2.0 * delta).collect();
            if near.len() == 1 && depth < dx {
                worst = worst.max(angle_deg(s.normal[i], near[0].1));
            }
        }
    }
    let outer = n * n * n - (n - 2) * (n - 2) * (n - 2);
    println!(
        "cube {n}³: {count} on the surface ({outer} in the outer layer), face normals {worst:.2e}°"
    );
    assert_eq!(deep, 0);
    assert!(worst < 5.0, "face normal {worst}°");
}

/// 2-D: a lattice disc (R = 20 dx, δ = 3 dx), 8 sectors, one empty sector flags a particle:
/// the rim is found, the interior beyond δ is not, normals within 5° of radial.
#[test]
fn disc_surface_and_normals_2d() {
    let dx = 1e-3;
    let rc = 20usize;
    let n = 2 * rc + 2;
    let o = -(n as f64) * dx / 2.0;
    let r = |p: &[f64; 3]| p[0].hypot(p[1]);
    let x0: Vec<[f64; 3]> = rupture::peri::plate_points(n, n, dx, [o, o])
        .into_iter()
        .filter(|p| r(p) <= rc as f64 * dx)
        .collect();
    let vol = vec![dx * dx * T; x0.len()];
    let mat = Pmb::plane_stress(E, G0, T, 3.0 * dx, RHO);
    let body = Body::new(x0, vol, dx, 3.0 * dx, mat, Quadrature::Full);
    let s = surface::detect(&body, Dim::Two);
    let rmax = body.x0.iter().map(r).fold(0.0, f64::max);
    let (mut worst, mut count, mut deepest) = (0.0f64, 0, 0.0f64);
    let mut seed_missed = 0;
    for i in 0..body.len() {
        let depth = rmax - r(&body.x0[i]);
        if depth < dx {
            assert!(
                s.on_surface[i],
                "rim particle {:?} not detected",
                body.x0[i]
            );
            let run = surface::empty_run_2d(surface::filled_bins(&body, i, Dim::Two));
            seed_missed += (run < 2) as usize;
        }
        if s.on_surface[i] {
            count += 1;
            deepest = deepest.max(depth);
            worst = worst.max(angle_deg(s.normal[i], body.x0[i]));
        }
    }
    println!(
        "disc R = {rc} dx: {count} on the rim, deepest {:.2} dx, worst normal {worst:.2}°; \
         the seed's 2 empty sectors miss {seed_missed} rim particles",
        deepest / dx
    );
    assert!(deepest <= 2.0 * body.horizon);
    assert!(worst < 5.0, "normal {worst}°");
}

// ---------------------------------------------------------------- PD membrane

fn flat_membrane(n: usize) -> Membrane {
    let dx = 1e-3;
    let mat = Pmb::plane_stress(E, G0, T, 3.0 * dx, RHO);
    Membrane::new(
        n,
        n,
        dx,
        T,
        [0.0, 0.0],
        3.0 * dx,
        mat,
        Quadrature::Full,
        |_| true,
    )
}

/// Mass-proportional damping only removes energy: with α > 0 the kinetic energy of the same
/// release is lower at every sample than undamped (`step` is `step_with` at α = 0), and far
/// lower after 200 steps.
#[test]
fn damping_only_removes_energy() {
    let make = || {
        let mut b = plate(12, 12, 3.0, Quadrature::Full);
        for i in 0..b.len() {
            b.x[i][2] = 1e-6 * (b.x0[i][0] / b.spacing).sin();
        }
        b
    };
    let (mut a, mut c) = (make(), make());
    let dt = 0.5 * a.stable_dt();
    for _ in 0..200 {
        a.step(dt);
        c.step_with(dt, 1.0 / (50.0 * dt), |_, _| {});
        assert!(c.kinetic_energy() <= a.kinetic_energy());
    }
    assert!(a.kinetic_energy() > 0.0);
    assert!(c.kinetic_energy() < 0.5 * a.kinetic_energy());
}

/// Follower pressure: on the flat lattice an interior node takes exactly p dx² along +z (six
/// triangles of dx²/2, a third each) and the total is p times the area; after a rigid rotation
/// of the membrane every nodal force rotates with it (it follows the current normal), to
/// rounding.
#[test]
fn membrane_pressure_is_a_follower_load() {
    let n = 9;
    let m = flat_membrane(n);
    let dx = m.body.spacing;
    let p = 1e5;
    let inv_v: Vec<f64> = m.body.volume.iter().map(|v| 1.0 / v).collect();
    let mut b = vec![[0.0; 3]; m.len()];
    rupture::peri::membrane::pressure_load(&m.tris, &inv_v, p, &m.body.x, &mut b);
    let force = |i: usize, b: &[[f64; 3]]| b[i].map(|c| c * m.body.volume[i]);
    let centre = m.at(4, 4).unwrap();
    let fc = force(centre, &b);
    assert!((fc[2] / (p * dx * dx) - 1.0).abs() < 1e-12 && fc[0] == 0.0 && fc[1] == 0.0);
    let total: f64 = (0..m.len()).map(|i| force(i, &b)[2]).sum();
    let area = ((n - 1) as f64 * dx).powi(2);
    assert!((total / (p * area) - 1.0).abs() < 1e-12, "total {total}");
    // Rotate by 30° about x: z' = y sin + z cos, y' = y cos − z sin.
    let (sn, cs) = (30f64.to_radians().sin(), 30f64.to_radians().cos());
    let rot = |v: [f64; 3]| [v[0], v[1] * cs - v[2] * sn, v[1] * sn + v[2] * cs];
    let xr: Vec<[f64; 3]> = m.body.x.iter().map(|&v| rot(v)).collect();
    let mut br = vec![[0.0; 3]; m.len()];
    rupture::peri::membrane::pressure_load(&m.tris, &inv_v, p, &xr, &mut br);
    for i in 0..m.len() {
        let (want, got) = (rot(force(i, &b)), force(i, &br));
        for k in 0..3 {
            assert!((want[k] - got[k]).abs() < 1e-9 * p * dx * dx, "node {i}");
        }
    }
}

/// Triangles go inactive exactly where a crack cuts one of their edges: a notch between rows 3
/// and 4 across the whole width cuts both triangles of every square of that strip and no other.
/// The output plugs straight into the contact code's facets.
#[test]
fn membrane_surface_triangles_drop_broken_regions() {
    let n = 10;
    let mut m = flat_membrane(n);
    let dx = m.body.spacing;
    let (tris, active) = m.surface_triangles();
    assert_eq!(tris.len(), 2 * (n - 1) * (n - 1));
    assert!(active.iter().all(|&a| a));
    let y = 4.0 * dx; // between rows 3 (y = 3.5 dx) and 4
    m.body.notch([-dx, y], [(n as f64 + 1.0) * dx, y]);
    let (tris, active) = m.surface_triangles();
    let row = |i: u32| (m.body.x0[i as usize][1] / dx) as usize;
    for (t, &a) in tris.iter().zip(&active) {
        let in_strip = t.iter().any(|&i| row(i) == 3) && t.iter().any(|&i| row(i) == 4);
        assert_eq!(a, !in_strip, "triangle {t:?}");
    }
    assert_eq!(active.iter().filter(|a| !**a).count(), 2 * (n - 1));
    let facets = rupture::contact::Facets {
        tris: &tris,
        active: &active,
        half_thickness: m.half_thickness(),
    };
    assert_eq!(facets.half_thickness, 0.5 * T);
}

/// Hencky's clamped circular membrane (docs/validation.md, Shells): w0 = C a (q a/(E h))^(1/3),
/// C = 0.6448 at ν = 1/3. a/dx = 30, δ = 3 dx, q a/(E h) = 1e-3 (w0 ≈ 0.064 a), pressure ramped
/// over two fundamental periods with α = ω1 damping, held until w0 moves < 1e-6 w0 per half
/// period; no pre-tension (explicit dynamics needs no initial stiffness). Measured +1.7 %: the
/// error falls with dx (+6.7, +3.1, +1.7, +1.1 % at a/dx = 10, 20, 30, 40), the nonlocal clamp
/// acting as if the membrane were ≈ 0.3 δ wider, towards ≈ −0.9 % from the δ = 3 dx lattice's
/// 4 % over-stiffness (module docs table: w0 ∝ E^(−1/3)); q a/(E h) = 1e-4 moves it by 0.2 %, so
/// the moderate-rotation reference holds. Bound 3 % (docs/validation.md). A factor 2 in c or in the
/// load moves w0 by 26 %, the 3-D constants' ν = 1/4 (C = 0.6658) by 3.3 %.
#[test]
fn hencky_membrane_centre_deflection() {
    let r = HenckySpec::new(30).run();
    println!(
        "Hencky a/dx = 30, δ = 3 dx: {} particles, w0 {:.5e} m vs {:.5e} m: {:+.4}, {} steps, \
         {:.1} s",
        r.particles, r.w0, r.reference, r.error, r.steps, r.seconds
    );
    assert!(r.converged, "relaxation did not settle");
    assert!(r.error.abs() < 0.03, "Hencky w0 error {}", r.error);
}

/// Resolution study at δ = 3 dx, a/dx = 10, 20, 30. The error is the clamp's O(dx) boundary
/// layer plus a δ/dx-fixed lattice offset (≈ −0.9 %), so the observed order (≈ 1.1, then 1.5)
/// is not a clean asymptotic one and is only reported. Asserted: the finest error is below half
/// the coarsest (measured 0.25 of it; even half-order convergence over a 3× refinement would
/// give 0.58).
#[test]
fn hencky_convergence_study() {
    let rows = hencky_convergence(&[10, 20, 30].map(HenckySpec::new));
    for r in &rows {
        println!(
            "dx {:.3e} δ {:.3e}: {} particles, error {:.4}, {:.2} s",
            r.spacing, r.horizon, r.particles, r.error, r.wall_seconds
        );
    }
    let orders = observed_orders(&rows);
    println!("observed orders {orders:.2?}");
    assert!(
        rows[2].error < 0.5 * rows[0].error,
        "no convergence: {rows:?}"
    );
}
