//! The bed's interior held at the solid's velocity (`rupture::grid::bed_interior`): a laminar
//! channel with its flow rate held over the whole box, bed included, over an intact bed.

use super::common;
use rupture::grid::bed_bench;
use rupture::grid::bed_coupling::BedCoupling;
use rupture::grid::bed_interior::Interior;
use rupture::grid::bed_part::BedPart;
use rupture::grid::ibm::Ibm;
use rupture::grid::part::GridPart;
use rupture::peri::bed::Bed;
use rupture::sim::Simulation;

/// A channel of 8 × 8 × 16 cells of Δ = 1/16 m (ν = 1 m²/s, ρ_f = 1 kg/m³), periodic in x and
/// y, its flow rate held at 0.75 m/s over the box, over a bed of 8 × 8 × 5 particles of the
/// grid spacing (3 fixed, unbreakable, E = 1e4 Pa): Re_b = U_b H/ν ≈ 0.8 above the bed, a
/// Poiseuille flow between the bed and the top wall. Probes every step.
const CHANNEL: &str = r#"[run]
dimension = 3
end_time = 0.5
output_interval = 0.5
probe_interval = 1e-6

[[material]]
name = "bed"
kind = "peri"
density = 5.0
young = 1e4

[[part]]
name = "fluid"
kind = "grid_fluid"
cells = [8, 8, 16]
size = [0.5, 0.5, 1.0]
viscosity = 1.0
cfl = 0.9
z_walls = [{ kind = "no_slip" }, { kind = "no_slip" }]
flow_rate = 0.75

[[part]]
name = "bed"
kind = "bed"
material = "bed"
cells = [8, 8, 5]
spacing = 0.0625
fixed_layers = 3

[[interaction]]
kind = "ibm"
between = ["fluid", "bed"]
iterations = 3
fluid_density = 1.0

[[probe]]
name = "ch"
kind = "channel"
part = "fluid"

[[probe]]
name = "bed"
kind = "erosion"
part = "bed"
window = 0.1

[output]
vtk = false
"#;

fn parts(sim: &Simulation) -> (&GridPart, &BedPart) {
    let f = sim.parts.iter().find_map(|p| p.as_any().downcast_ref());
    let b = sim.parts.iter().find_map(|p| p.as_any().downcast_ref());
    (f.expect("a grid fluid"), b.expect("a bed"))
}

/// What the held-flow-rate channel measured at its end.
struct Channel {
    /// Mean and largest |u| over the u points inside the bed's interior and fixed cells, over
    /// the bulk velocity above the bed.
    inside_mean: f64,
    inside_max: f64,
    /// Floor and top-wall shear over density [m²/s²].
    floor: f64,
    top: f64,
    /// Over the last 0.1 s (the elastic bed rings, and the forces with it): the forcing's x
    /// force on the bed [N], the top wall's shear over density and the mean pressure
    /// gradient's x force on the box's fluid, G V ρ_f [N].
    on_bed: f64,
    top_mean: f64,
    driving: f64,
    /// The held interior's share of the force on the bed at the end [N].
    held: f64,
    /// The box's plan area [m²].
    area: f64,
    /// The channel probe's lower wall (the bed): height [m] and shear over density.
    wall: (f64, f64),
    /// Re_τ and C_f of the channel probe, U_b above the bed, Re_b = U_b H/ν.
    re_tau: f64,
    cf: f64,
    re_b: f64,
    /// Roots of a parabola fitted to the plane means above the bed [m].
    roots: [f64; 2],
    /// The shear a probe of length l_p from the particles reads on that parabola,
    /// ν u(z_w + l_p)/l_p [m²/s²].
    probe_reading: f64,
    /// The fitted parabola's −2ν c₂ and the forcing's mean gradient G [m/s²].
    curvature: f64,
    gradient: f64,
    /// The statistics over the last 0.1 s: the lower wall's mean height [m]
    /// and shear over density, the probe's `tau_lower` over the same rows, and the wall-law
    /// points' y⁺ and the y⁺ column's values below the bed's surface.
    stats_wall: (f64, f64),
    probe_lower: f64,
    wall_law_y: Vec<f64>,
    y_plus_inside: Vec<f64>,
}

fn channel(hold: bool) -> Channel {
    let dir = common::tempdir();
    // Unheld, the flow under the markers is set up within (4.5Δz)²/ν = 0.08 s.
    let end = if hold { 0.5 } else { 0.2 };
    let set = [
        format!("interaction[0].hold_interior={hold}"),
        format!("run.end_time={end}"),
        format!("part[0].statistics={{ start = {} }}", end - 0.1),
    ];
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    let mut sim = common::build(CHANNEL, &set, dir.path());
    sim.run().expect("run");
    let (gp, bp) = parts(&sim);
    let c = bp.coupling.as_ref().expect("coupled");
    let f = &gp.fluid;
    let m = &f.mesh;
    let lz = m.length[2];
    let wall = c.lower_wall(&bp.bed);
    let ub = f.bulk_velocity() * lz / (lz - wall.0);
    // The bed's interior and fixed cells, whether held or not.
    let inside = Interior::build(m, true, &bp.bed, &c.markers);
    let u: Vec<f64> = inside.points(0).map(|(n, _)| f.u[n].abs()).collect();
    let ws = f.wall_shear();
    let area = m.length[0] * m.length[1];
    let (re_tau, cf, _) = gp.wall_figures();
    // Plane means more than 1.5Δz from the bed's markers and the top wall: the parabola.
    let dz = m.dzf[1];
    let pts: Vec<(f64, f64)> = (1..=m.n[2])
        .filter(|&k| m.zc[k] > wall.0 + 1.5 * dz && m.zc[k] < lz - 1.5 * dz)
        .map(|k| {
            let mut s = 0.0;
            for j in 1..=m.n[1] {
                for i in 1..=m.n[0] {
                    s += f.u[m.idx(i, j, k)];
                }
            }
            (m.zc[k], s / (m.n[0] * m.n[1]) as f64)
        })
        .collect();
    let [c0, c1, c2] = quadratic(&pts);
    let disc = (c1 * c1 - 4.0 * c2 * c0).sqrt();
    let mut roots = [(-c1 + disc) / (2.0 * c2), (-c1 - disc) / (2.0 * c2)];
    roots.sort_by(f64::total_cmp);
    let prof = gp.stats.profiles(f).expect("statistics sampled");
    let nu = f.cfg.nu;
    // Written at output times: the held run's end (the unheld run ends before one).
    let csv = std::fs::read_to_string(dir.path().join("fluid_statistics.csv"));
    let y_plus_inside = csv
        .as_deref()
        .unwrap_or("")
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .filter(|r| r[0] < wall.0)
        .map(|r| r[8])
        .collect();
    Channel {
        stats_wall: (prof.lower, prof.tau[0]),
        probe_lower: late(&sim, "ch.tau_lower"),
        wall_law_y: prof.wall_law_points(nu, lz).iter().map(|p| p.0).collect(),
        y_plus_inside,
        inside_mean: u.iter().sum::<f64>() / u.len() as f64 / ub,
        inside_max: u.iter().cloned().fold(0.0, f64::max) / ub,
        floor: ws[0],
        top: ws[1],
        on_bed: late(&sim, "bed.force_x"),
        top_mean: late(&sim, "ch.tau_upper"),
        driving: late(&sim, "ch.dpdx") * m.volume(),
        held: c.held_force_on_bed()[0],
        area,
        wall,
        re_tau,
        cf,
        re_b: ub * (lz - wall.0) / f.cfg.nu,
        roots,
        probe_reading: {
            let lp = c.probe_length;
            let z = wall.0 + lp;
            f.cfg.nu * (c0 + c1 * z + c2 * z * z) / lp
        },
        curvature: -2.0 * c2 * f.cfg.nu,
        gradient: late(&sim, "ch.dpdx"),
    }
}

/// Mean of a probe column over the rows after t = 0.4 s.
fn late(sim: &Simulation, column: &str) -> f64 {
    let t = common::probe(sim, "time");
    let v = common::probe(sim, column);
    let late: Vec<f64> = t
        .iter()
        .zip(&v)
        .filter(|p| *p.0 > 0.4)
        .map(|p| *p.1)
        .collect();
    late.iter().sum::<f64>() / late.len() as f64
}

/// Least-squares parabola c₀ + c₁z + c₂z² through the points (normal equations, 3 × 3).
fn quadratic(pts: &[(f64, f64)]) -> [f64; 3] {
    let mut a = [[0.0; 4]; 3];
    for &(z, u) in pts {
        let r = [1.0, z, z * z];
        for i in 0..3 {
            for j in 0..3 {
                a[i][j] += r[i] * r[j];
            }
            a[i][3] += r[i] * u;
        }
    }
    for c in 0..3 {
        for r in 0..3 {
            if r != c {
                let q = a[r][c] / a[c][c];
                let pivot = a[c];
                for (x, p) in a[r].iter_mut().zip(&pivot) {
                    *x -= q * p;
                }
            }
        }
    }
    std::array::from_fn(|i| a[i][3] / a[i][i])
}

/// The held interior stops the flow through the bed. From rest to t = 0.5 s, 0.97 viscous
/// times H²/ν of the 11.5-cell gap above the bed (the start-up's slowest mode has decayed to
/// below 1e-4), with the flow rate held:
/// - inside the bed (the u points in the cells of interior and fixed particles) the mean
///   |u| ≤ 2e-3 U_b and the largest ≤ 5e-3 U_b: the held points are exact before each
///   projection, and what is left is the projection's correction and the flow-rate shift of
///   the last sub-stage, G c₃ Δt ≈ 1e-3 U_b (unheld, the fluid under the markers runs at
///   about 0.2 U_b);
/// - the floor under the bed carries ≤ 1 % of the top wall's shear (the same shift over
///   Δz/2);
/// - the momentum budget closes: the mean pressure gradient's force on the box's fluid
///   equals the forcing's force on the bed plus the two walls' shear, to 0.5 % (the flow rate
///   is held exactly, so the momentum gain is 0; the rest is the sub-stages' slip);
/// - the profile above the bed is the parabola of the measured gradient (curvature to 1 %)
///   with its lower root, the effective wall, within 0.25Δz of the surface particles (the
///   markers are retracted 0.3Δz);
/// - the channel probe's lower wall is the bed: its shear is the normal probes' mean, which
///   equals the reading ν u(z_w + l_p)/l_p of probes on the fitted parabola to 3 % (their
///   root at the particles, z_w); with l_p = 2Δz in an 11.5-cell gap that secant reads
///   about 2.1Δz/H = 18 % below the wall's slope (see `normal_probe_flat_bed_stresses`), so
///   its C_f is the laminar 12/Re_b to 15 %, against 100 % off if it read the floor;
/// - the plane statistics (`statistics.csv`) take the same lower wall: their mean lower shear
///   is the probe's `tau_lower` over the window to 1 % (it lags one step: the coupling sets
///   the wall after the fluid's last sub-stage), not the floor's ≤ 1 % of it, their wall
///   height the bed's surface (intact: to 1e-6Δz), wall units count from it (y⁺ < 0 inside
///   the bed) and the wall-law points lie above it.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn held_bed_interior_stops_the_flow_through_the_bed() {
    let dz = 1.0 / 16.0;
    let h = channel(true);
    let free = channel(false);
    println!(
        "held interior: |u| inside mean {:.2e}, max {:.2e} U_b (unheld {:.3}, {:.3}); floor \
         shear {:.3e} vs top {:.4} (unheld floor {:.4}); force on the bed {:.5} N (held part \
         {:.5}), walls {:.5}, driving {:.5} N; effective walls {:.3}Δz (particles {:.3}Δz) and \
         {:.3}Δz, gradient {:.4} vs {:.4}; probe: lower shear {:.4} (reading of the parabola {:.4}), Re_τ {:.4}, C_f {:.4} vs \
         12/Re_b {:.4}",
        h.inside_mean,
        h.inside_max,
        free.inside_mean,
        free.inside_max,
        h.floor,
        h.top,
        free.floor,
        h.on_bed,
        h.held,
        (h.floor + h.top_mean) * h.area,
        h.driving,
        h.roots[0] / dz,
        h.wall.0 / dz,
        h.roots[1] / dz,
        h.curvature,
        h.gradient,
        h.wall.1,
        h.probe_reading,
        h.re_tau,
        h.cf,
        12.0 / h.re_b
    );
    assert!(h.inside_mean <= 2e-3 && h.inside_max <= 5e-3, "flow inside");
    assert!(
        free.inside_mean > 0.02,
        "unheld: the test sees the flow through the bed"
    );
    assert!(h.floor.abs() <= 0.01 * h.top, "floor shear");
    let budget = h.on_bed + (h.floor + h.top_mean) * h.area;
    assert!(
        (budget - h.driving).abs() <= 5e-3 * h.driving,
        "momentum {budget} vs {}",
        h.driving
    );
    assert!(
        (h.curvature - h.gradient).abs() <= 0.01 * h.gradient,
        "curvature"
    );
    assert!((h.roots[0] - h.wall.0).abs() <= 0.25 * dz, "effective wall");
    assert!(
        (h.wall.1 - h.probe_reading).abs() <= 0.03 * h.probe_reading,
        "probed lower shear"
    );
    assert!((h.cf * h.re_b / 12.0 - 1.0).abs() <= 0.15, "C_f");
    println!(
        "statistics: lower wall at {:.4}Δz, shear {:.5} (probe {:.5}, floor {:.2e})",
        h.stats_wall.0 / dz,
        h.stats_wall.1,
        h.probe_lower,
        h.floor
    );
    assert!(
        (h.stats_wall.1 - h.probe_lower).abs() <= 0.01 * h.probe_lower,
        "statistics' lower shear"
    );
    assert!(
        (h.stats_wall.0 - h.wall.0).abs() <= 1e-6 * dz,
        "statistics' wall"
    );
    assert!(!h.y_plus_inside.is_empty() && h.y_plus_inside.iter().all(|&y| y < 0.0));
    assert!(!h.wall_law_y.is_empty() && h.wall_law_y.iter().all(|&y| y > 0.0));
}

/// The erosion channel of `rupture bench --grid-bed` on 24 × 12 × 16 cells over 5 bed layers.
const BENCH: ([usize; 3], usize) = ([24, 12, 16], 5);

/// [`BENCH`] after 3 coupled steps, so that the bed is deformed and moving, and the
/// predicted velocity of the next step's second sub-stage: the bed, the fluid, the coupling
/// and the step.
fn deformed_bench_bed() -> (Bed, rupture::grid::Fluid, BedCoupling, f64) {
    let (cells, layers) = BENCH;
    let mut bed = bed_bench::bed(cells, layers).unwrap();
    let mut a = bed_bench::fluid(cells, layers);
    let mut c = BedCoupling::new(&a, &bed, 3, 1.0).unwrap();
    c.retraction = 0.3 * a.mesh.dx;
    let dt = a.stable_dt().min(0.9 * bed.stable_dt());
    for _ in 0..3 {
        c.step(&mut a, &mut bed, dt);
    }
    let moving = (bed.fixed()..bed.len()).any(|i| bed.v[i][0] != 0.0);
    assert!(moving && !c.interior.is_empty());
    a.predict_stage(1, dt);
    (bed, a, c, dt)
}

/// The forcing sets the held interior in full before its first pass only, then just the held
/// points within the markers' stencils, and sets the ghosts once, over the planes that
/// changed: bit for bit what setting every held point before every pass and then every ghost
/// gives (on [`BENCH`], the bed deformed and moving).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn restricted_holding_is_bit_identical_to_holding_everything() {
    use rupture::grid::Fluid;
    use std::ops::Range;
    let (bed, mut a, c, dt) = deformed_bench_bed();
    let mut b = bed_bench::fluid(BENCH.0, BENCH.1);
    b.set_state(a.state()).unwrap();
    let markers = c.marker_set(&bed);
    let planes = c.interior.planes(&a.mesh);
    let (mut ia, mut ib) = (c.ibm.clone(), c.ibm.clone());
    let zero: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; bed.len()]);
    let (mut ga, mut gb) = (zero.clone(), zero);
    let interior = &c.interior;
    let mut restricted = |f: &mut Fluid, within: Option<&[Range<usize>; 3]>| {
        interior.hold(f, &bed, Some(&mut ga), within)
    };
    ia.force_holding(
        &mut a,
        &markers,
        Some((&mut restricted, planes.clone())),
        1,
        dt,
    );
    let mut every =
        |f: &mut Fluid, _: Option<&[Range<usize>; 3]>| interior.hold(f, &bed, Some(&mut gb), None);
    ib.force_holding(&mut b, &markers, Some((&mut every, planes)), 1, dt);
    b.apply_bc();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    for (p, q) in [(&a.u, &b.u), (&a.v, &b.v), (&a.w, &b.w)] {
        assert_eq!(bits(p), bits(q), "velocity");
    }
    for q in 0..3 {
        assert_eq!(bits(&ga[q]), bits(&gb[q]), "per-particle gain");
    }
    let flat = |f: &[[f64; 3]]| {
        f.iter()
            .flatten()
            .map(|x| x.to_bits())
            .collect::<Vec<u64>>()
    };
    assert_eq!(flat(&ia.force), flat(&ib.force), "marker forces");
    assert_eq!(bits(&ia.held_force), bits(&ib.held_force), "held force");
    assert_eq!(ia.slip_max.to_bits(), ib.slip_max.to_bits());
}

/// One forcing with the held interior on the deformed [`BENCH`] bed from its fluid `a`, by
/// `ibm`: the bits of the velocity, the per-particle gain, the markers' forces (and their step
/// mean), the held force and the slips; and the forcing itself.
fn forced_bits(
    bed: &Bed,
    a: &rupture::grid::Fluid,
    c: &BedCoupling,
    mut ibm: Ibm,
    dt: f64,
) -> (Vec<Vec<u64>>, Ibm) {
    use rupture::grid::Fluid;
    use std::ops::Range;
    let markers = c.marker_set(bed);
    let planes = c.interior.planes(&a.mesh);
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
    let flat = |v: &[[f64; 3]]| bits(&v.iter().flatten().copied().collect::<Vec<_>>());
    let mut f = bed_bench::fluid(BENCH.0, BENCH.1);
    f.set_state(a.state()).unwrap();
    let mut gain: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; bed.len()]);
    let mut hold = |f: &mut Fluid, within: Option<&[Range<usize>; 3]>| {
        c.interior.hold(f, bed, Some(&mut gain), within)
    };
    ibm.force_holding(&mut f, &markers, Some((&mut hold, planes)), 1, dt);
    let mut out: Vec<Vec<u64>> = [&f.u, &f.v, &f.w].map(|x| bits(x)).to_vec();
    out.extend(gain.iter().map(|g| bits(g)));
    out.extend([
        flat(&ibm.force),
        flat(&ibm.step_force),
        bits(&ibm.held_force),
    ]);
    (out, ibm)
}

/// The forcing with the held interior (interpolations over the markers, spreading over bands
/// of rows, holding over chunks of points, in parallel) gives the same bits on 1, 2 and 5
/// threads:
/// velocity, the per-particle gain, the markers' and held forces, the slip (on [`BENCH`], the
/// bed deformed and moving).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn forcing_does_not_depend_on_the_thread_count() {
    let (bed, a, c, dt) = deformed_bench_bed();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let (mut out, ibm) = forced_bits(&bed, &a, &c, c.ibm.clone(), dt);
            out.push([ibm.slip_max, ibm.slip_rms].map(f64::to_bits).to_vec());
            out
        })
    };
    let one = run(1);
    for threads in [2, 5] {
        assert!(run(threads) == one, "{threads} threads differ from one");
    }
}

/// A sub-stage that does not measure the slip (`Ibm::measure_slip` false: the last pass's
/// interpolation skipped, its force still added) leaves the same velocity, marker and held
/// forces and per-particle gain, bit for bit, and keeps the slips of the last measurement (on
/// [`BENCH`], the bed deformed and moving).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn a_forcing_that_skips_the_slip_changes_nothing_else() {
    let (bed, a, c, dt) = deformed_bench_bed();
    let run = |measure: bool| {
        let mut ibm = c.ibm.clone();
        ibm.slip_max = -1.0;
        ibm.measure_slip = measure;
        let (out, ibm) = forced_bits(&bed, &a, &c, ibm, dt);
        (out, ibm.slip_max)
    };
    let (measured, slip) = run(true);
    let (skipped, kept) = run(false);
    assert!(skipped == measured, "the forcing differs without the slip");
    assert!(slip > 0.0 && kept == -1.0, "slip {slip}, kept {kept}");
}

/// The fluid's momentum inside a free particle that is not a marker (what the load by the
/// forcing's kick reads, one pass over the free particles) is its held points' u_n ΔV summed
/// in the held list's order, to the bit; a fixed particle's is zero (no one reads it), a
/// marker particle's comes from the measured points of its cell behind the surface.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn momentum_inside_a_particle_is_its_points_summed_in_order() {
    let (bed, f, c, _) = deformed_bench_bed();
    let m = &f.mesh;
    let cell = m.dx * m.dy * m.dzf[1];
    let fields = [&f.u[..], &f.v[..], &f.w[..]];
    let mut held = vec![[0.0f64; 3]; bed.len()];
    for (q, field) in fields.iter().enumerate() {
        for (n, p) in c.interior.points(q) {
            held[p][q] += field[n] * cell;
        }
    }
    let bits = |v: [f64; 3]| v.map(f64::to_bits);
    let (mut interior, mut measured) = (0, 0);
    for (p, &h) in held.iter().enumerate() {
        let got = c.interior.momentum_of(fields, cell, p);
        if p < bed.fixed() {
            assert_eq!(got, [0.0; 3], "fixed particle {p}");
        } else if c.markers.binary_search(&p).is_ok() {
            assert_eq!(h, [0.0; 3], "a marker's cell is not held");
            measured += usize::from(got.iter().any(|&x| x != 0.0));
        } else {
            assert_eq!(bits(got), bits(h), "particle {p}");
            interior += 1;
        }
    }
    assert!(interior > 0 && measured > 0, "{interior} {measured}");
}
