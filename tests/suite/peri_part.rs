//! The PD membrane as a scene part on the common driver: Hencky's membrane, restart, rupture,
//! SPH contact.

use super::common;
use rupture::peri::hencky::{HENCKY_S, HenckySpec};
use rupture::peri::{Body, PeriPart, Quadrature};

/// Hencky's clamped disc (src/peri/hencky.rs: E 1 GPa, ρ 1000, t 1 mm, a = 0.1 m,
/// q a/(E h) = 1e-3) as a scene at a/dx = `cells`: the pressure ramped over two periods of the
/// loaded fundamental mode, damped at α = ω1, held six more periods.
fn hencky_scene(cells: usize) -> (String, f64) {
    let spec = HenckySpec::new(cells);
    let sigma = HENCKY_S * 1e9 * spec.load.powf(2.0 / 3.0);
    let omega = 2.405 * (sigma / 1000.0).sqrt() / 0.1;
    let period = 2.0 * std::f64::consts::PI / omega;
    let ramp = 2.0 * period;
    let end = ramp + 6.0 * period;
    let text = format!(
        r#"
[run]
dimension = 3
end_time = {end:e}
output_interval = {end:e}
probe_interval = {pi:e}

[[material]]
name = "film"
kind = "peri"
density = 1000.0
young = 1.0e9
poisson = 0.3333

[[part]]
name = "disc"
kind = "peri"
material = "film"
thickness = 1.0e-3
lattice.disc = {{ centre = [0.0, 0.0, 0.0], radius = 0.1, spacing = {dx:e} }}
boundary = "clamped"
pressure = {{ value = {q:e}, history = "ramp", ramp_time = {ramp:e} }}
damping = {omega:e}

[[probe]]
name = "centre"
kind = "node_displacement"
part = "disc"
position = [0.0, 0.0, 0.0]

[output]
vtk = false
"#,
        pi = 0.5 * period,
        dx = spec.dx(),
        q = spec.pressure(),
    );
    (text, spec.reference_w0())
}

/// Hencky's membrane through the scene and the driver (docs/validation.md: C = 0.6448 at ν = 1/3,
/// within 3 %). a/dx = 30, δ = 3 dx: the library relaxation gives +1.7 % there
/// (tests/suite/peri.rs: the clamp's O(dx) boundary layer), and so does the driver (measured
/// +1.68 %) with its fixed schedule of six damped periods after the ramp, each shrinking the
/// transient by e^(−π); the last two half-period samples must agree to 1e-4 w0 (settled).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn hencky_membrane_through_the_driver() {
    let (text, w_ref) = hencky_scene(30);
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    let t0 = std::time::Instant::now();
    sim.run().expect("the Hencky run");
    let w = common::probe(&sim, "centre.z");
    let n = w.len();
    let w0 = w[n - 1];
    let part = sim.parts[0].as_any().downcast_ref::<PeriPart>().unwrap();
    eprintln!(
        "Hencky via the driver: {} particles, {} steps, w0 {w0:.6e} m vs {w_ref:.6e} m: {:+.4}, {:.1} s",
        part.membrane.len(),
        sim.step_count(),
        w0 / w_ref - 1.0,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        ((w[n - 1] - w[n - 2]) / w_ref).abs() < 1e-4,
        "not settled: {:?}",
        &w[n - 4..]
    );
    assert!(
        (w0 / w_ref - 1.0).abs() < 0.03,
        "Hencky error {}",
        w0 / w_ref - 1.0
    );
}

/// A clamped 50 × 50 mm steel membrane, 1 mm, dx = 2.5 mm (20 spacings), G0 = 5e4 J/m², under
/// a sudden pressure.
pub const SQUARE: &str = r#"
[run]
dimension = 3
end_time = 1.0e-4
output_interval = 1.0e-4
probe_interval = 1.0e-6

[[material]]
name = "steel"
kind = "peri"
density = 7860.0
young = 200e9
fracture_energy = 5.0e4

[[part]]
name = "membrane"
kind = "peri"
material = "steel"
thickness = 1.0e-3
lattice.rectangle = { origin = [0.0, 0.0, 0.1], size = [0.05, 0.05], spacing = 2.5e-3 }
boundary = "clamped"
pressure = { value = 1.0e8 }

[[probe]]
name = "centre"
kind = "node_displacement"
part = "membrane"
position = [0.025, 0.025, 0.1]

[[probe]]
name = "rupture"
kind = "rupture"
part = "membrane"

[output]
vtk = false
"#;

fn last(sim: &rupture::sim::Simulation, col: &str) -> f64 {
    *common::probe(sim, col).last().unwrap()
}

/// A sudden 100 MPa ruptures the membrane (the static membrane stress would exceed the bond
/// strength E s0 ≈ 1.4 GPa from about 16 MPa on, Hencky's σ = S (E q² a²/h²)^(1/3)): material
/// fails (φ ≥ 0.5), the first failure has a time inside the run and an origin in [0, 1], and
/// the failed area, damage and broken bonds grow from zero. At 1 MPa, far below, no bond
/// breaks and every column keeps its "no failure" value.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn sudden_pressure_ruptures_a_clamped_membrane() {
    let out = common::tempdir();
    let mut sim = common::build(SQUARE, &[], out.path());
    sim.run().expect("the rupture run");
    let (area, time, origin) = (
        last(&sim, "rupture.failed_area"),
        last(&sim, "rupture.first_failure_time"),
        last(&sim, "rupture.failure_origin"),
    );
    let (damage, broken) = (
        last(&sim, "rupture.max_damage"),
        last(&sim, "rupture.broken_bonds"),
    );
    eprintln!(
        "100 MPa: failed area {area:.4}, first failure at {time:.3e} s, origin {origin:.3}, \
         max damage {damage:.3}, broken bonds {broken:.4}, centre w {:.3e} m",
        last(&sim, "centre.z")
    );
    assert!(area > 0.0, "no failed material");
    assert!(time > 0.0 && time < 1.0e-4, "first failure at {time}");
    assert!((0.0..=1.0).contains(&origin), "origin {origin}");
    assert!(damage >= 0.5 && broken > 0.0);
    // Before the first failure every row says so.
    let t = common::probe(&sim, "time");
    let first = common::probe(&sim, "rupture.first_failure_time");
    for (ti, fi) in t.iter().zip(&first) {
        assert!(
            if *ti < time { *fi == -1.0 } else { *fi == time },
            "t {ti}: {fi}"
        );
    }

    let mut low = common::build(
        &SQUARE.replace("value = 1.0e8", "value = 1.0e6"),
        &[],
        &out.path().join("low"),
    );
    low.run().expect("the low-pressure run");
    for (col, none) in [
        ("failed_area", 0.0),
        ("first_failure_time", -1.0),
        ("failure_origin", -1.0),
        ("max_damage", 0.0),
        ("broken_bonds", 0.0),
    ] {
        assert_eq!(
            last(&low, &format!("rupture.{col}")),
            none,
            "{col} at 1 MPa"
        );
    }
    assert!(last(&low, "centre.z") > 0.0, "the pressure pushes along +z");
}

fn states(sim: &rupture::sim::Simulation) -> Vec<Vec<u8>> {
    sim.parts.iter().map(|p| p.save()).collect()
}

/// A run of the rupturing membrane restarted from a checkpoint written after the first bonds
/// broke continues to the same state, bit for bit (positions, velocities, accelerations,
/// loads, broken flags, first failure), with the same probe history.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn restart_of_a_peri_part_is_bit_exact() {
    let dir = common::tempdir();
    let a_dir = dir.path().join("a");
    let mut a = common::build(SQUARE, &["run.checkpoint_interval=6.0e-5"], &a_dir);
    a.run().expect("uninterrupted run");
    let checkpoint = a_dir.join("checkpoint.bin");
    let b_dir = dir.path().join("b");
    std::fs::create_dir_all(&b_dir).unwrap();
    let mut b = common::build(SQUARE, &[], &b_dir);
    b.restore(&checkpoint).expect("restore");
    let part = b.parts[0].as_any().downcast_ref::<PeriPart>().unwrap();
    assert!(
        part.membrane.body.families.broken_count() > 0,
        "the checkpoint should hold broken bonds"
    );
    b.run().expect("continued run");
    assert_eq!(a.step_count(), b.step_count());
    assert!(states(&a) == states(&b), "the continued run differs");
    let rows = |s: &rupture::sim::Simulation| s.probe_series.as_ref().unwrap().rows().to_vec();
    assert_eq!(rows(&a), rows(&b), "probe histories differ");
}

/// tests/suite/coupling.rs's water column (5 cm of water, c0 = 14 m/s, in a 10 × 10 cm tube
/// open at both ends) resting on a clamped PD membrane in place of the plate: a rubber-like
/// film, E = 1 MPa, 1 cm thick, dx = 1 cm, unbreakable bonds, damped to rest.
const COLUMN: &str = r#"
[run]
dimension = 3
end_time = 0.3
cfl = 0.25
output_interval = 0.3
probe_interval = 0.002
domain = { min = [-0.05, -0.05, -0.1], max = [0.15, 0.15, 0.2] }

[sph]
spacing = 0.01
kernel = "wendland_c2"
smoothing_ratio = 1.3
alpha = 0.1
density_diffusion = 0.1

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 14.0

[[material]]
name = "film"
kind = "peri"
density = 1000.0
young = 1.0e6

[[part]]
name = "column"
kind = "sph"
material = "water"
hydrostatic = true
region.box = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.05] }

[[part]]
name = "sides"
kind = "walls"
tank = { min = [0.0, 0.0, 0.0], max = [0.1, 0.1, 0.1] }
open = ["-z", "+z"]

[[part]]
name = "membrane"
kind = "peri"
material = "film"
thickness = 0.01
lattice.rectangle = { origin = [0.0, 0.0, -0.005], size = [0.1, 0.1], spacing = 0.01 }
boundary = "clamped"
damping = 100.0

[[interaction]]
kind = "gravity"
acceleration = [0.0, 0.0, -9.81]

[[interaction]]
kind = "contact"
method = "lagrange"
between = ["column", "membrane"]

[[probe]]
name = "centre"
kind = "node_displacement"
part = "membrane"
position = [0.05, 0.05, -0.005]

[output]
vtk = false
"#;

/// The same membrane under the uniform pressure q = ρ g H = 490.5 Pa, without liquid (gravity
/// does not act on a peri part, so neither run has the film's own weight).
fn membrane_alone() -> String {
    let start = COLUMN.find("[[part]]\nname = \"membrane\"").unwrap();
    let end = COLUMN.find("[[interaction]]").unwrap();
    let probe = COLUMN.find("[[probe]]").unwrap();
    format!(
        "{}{}pressure = {{ value = -490.5 }}\n\n{}",
        &COLUMN[..COLUMN.find("domain").unwrap()],
        COLUMN[COLUMN.find("[[material]]\nname = \"film\"").unwrap()
            ..COLUMN.find("[[part]]").unwrap()]
            .to_string()
            + &COLUMN[start..end],
        &COLUMN[probe..]
    )
}

/// The column rests on the membrane through the contact impulses alone (the same interaction
/// as for a shell, on the membrane's triangulation) and deflects it as the uniform pressure
/// ρgH does: within 10 % (measured −1.4 %), the shell version's 5 % widened because the
/// membrane's stiffness grows with its deflection (w ∝ q^(1/3)), so the side walls' share of
/// the weight and the discrete bottom layer count for more; no particle passes the film.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn water_column_on_a_pd_membrane() {
    let (wc, wp, zmin) = super::coupling::column_and_alone(COLUMN, &membrane_alone());
    eprintln!(
        "PD membrane centre deflection: under the column {wc:e} m, uniform pressure {wp:e} m, ratio {:.4}",
        wc / wp
    );
    assert!(
        wp < 0.0 && (wc / wp - 1.0).abs() < 0.10,
        "coupled {wc:e} m, uniform pressure {wp:e} m"
    );
    assert!(
        zmin > -0.005 + 1.5 * wc,
        "a particle at z = {zmin} is below the deflected membrane"
    );
}

/// An absurd pressure (1e300 Pa) overflows the state within a few steps: the run stops with a
/// "non-finite" message naming the part and writes its particles, culprits flagged.
#[test]
fn non_finite_state_stops_the_run_cleanly() {
    let out = common::tempdir();
    let text = SQUARE.replace("value = 1.0e8", "value = 1.0e300");
    let mut sim = common::build(&text, &[], out.path());
    let err = sim.run().expect_err("the run must stop").to_string();
    assert!(
        err.contains("membrane: ")
            && err.contains("non-finite")
            && err.contains("failure_membrane.vtp"),
        "{err}"
    );
    assert!(out.path().join("failure_membrane.vtp").is_file());
}

/// A pre-notch from the scene (in scene coordinates, the membrane at z = 0.1 and offset in x, y)
/// breaks exactly the bonds whose reference segment crosses it, counted here by brute force
/// over all particle pairs within the horizon, and nothing else.
#[test]
fn scene_notch_breaks_the_crossing_bonds() {
    let text = SQUARE
        .replace("origin = [0.0, 0.0, 0.1]", "origin = [0.1, -0.2, 0.1]")
        .replace(
            "pressure = { value = 1.0e8 }",
            "notches = [{ from = [0.115, -0.175], to = [0.135, -0.175] }]",
        );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    sim.initialise().unwrap();
    let part = sim.parts[0].as_any().downcast_ref::<PeriPart>().unwrap();
    let body = &part.membrane.body;
    let (a, b) = ([0.115, -0.175], [0.135, -0.175]);
    let cross = |p: [f64; 3], q: [f64; 3]| {
        let side = |o: [f64; 2], u: [f64; 2], w: [f64; 2]| {
            (u[0] - o[0]) * (w[1] - o[1]) - (u[1] - o[1]) * (w[0] - o[0])
        };
        let (p2, q2) = ([p[0], p[1]], [q[0], q[1]]);
        let (s1, s2) = (side(a, b, p2), side(a, b, q2));
        let (s3, s4) = (side(p2, q2, a), side(p2, q2, b));
        s1 * s2 <= 0.0 && s3 * s4 <= 0.0 && !(s1 == 0.0 && s2 == 0.0)
    };
    let reach = body.horizon * (1.0 + 1e-9);
    let mut expected = 0;
    for i in 0..body.len() {
        for j in i + 1..body.len() {
            let (p, q) = (body.x0[i], body.x0[j]);
            let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
            if d <= reach && cross(p, q) {
                expected += 2;
            }
        }
    }
    let broken = body.families.broken_count();
    eprintln!("notch: {broken} broken bond ends, {expected} expected");
    assert!(expected > 0);
    assert_eq!(broken, expected);
}

/// The first peri part of a run.
fn peri(sim: &rupture::sim::Simulation) -> &PeriPart {
    sim.parts
        .iter()
        .find_map(|p| p.as_any().downcast_ref::<PeriPart>())
        .expect("a peri part")
}

/// Mean x displacement of the particles whose reference x lies within dx/2 of `x`.
fn slice_ux(part: &PeriPart, x: f64) -> f64 {
    let b = &part.membrane.body;
    let ids = b.select(|p| (p[0] - x).abs() < 0.5 * b.spacing);
    assert!(!ids.is_empty());
    ids.iter().map(|&i| part.displacement(i)[0]).sum::<f64>() / ids.len() as f64
}

/// A 3-D PMB bar (E = 1 GPa, ν = 1/4, 32 × 8 × 8 cells of 1 mm, δ = 3 dx) held at x ≤ 3 dx
/// and pulled by a force on its last three layers, critically damped on its fundamental
/// axial mode (α = 2 ω1 = π c/L) for 12/ω1, so the transient is below e^(−12).
///
/// Reference. Bond-based PD has no Poisson freedom: E = 3K(1 − 2ν) = 1.5 K at ν = 1/4, and c is
/// calibrated on a full family. A particle within δ of a lateral face misses bonds (the PD
/// surface effect), and in an 8 × 8 section 7/16 of the particles are within δ of a face, so
/// the bar is softer than E. The expected apparent modulus is the energy of the uniform
/// uniaxial-stress field u = ε (x, −y/4, −z/4) on the same lattice, E_u = 2 W̄/ε² over the
/// middle particles, an upper bound (the true field relaxes, minimum potential energy), and
/// E_u/E measures the surface effect. The measured σ/ε (σ = F/A, ε from the mean axial
/// displacement of two slices L/4 and 3L/4 from the ends) must lie within 3 % below E_u and
/// not above it by more than the 0.1 % that the residual transient can leave.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn bar_in_tension_has_the_3d_bond_modulus() {
    let (dx, n, e, rho): (f64, [usize; 3], f64, f64) = (1.0e-3, [32, 8, 8], 1.0e9, 1000.0);
    let len = n[0] as f64 * dx;
    let area = (n[1] * n[2]) as f64 * dx * dx;
    let sigma = 1.0e6;
    let omega = std::f64::consts::PI / 2.0 * (e / rho).sqrt() / len;
    let end = 12.0 / omega;
    let text = format!(
        r#"
[run]
dimension = 3
end_time = {end:e}
output_interval = {end:e}

[[material]]
name = "solid"
kind = "peri"
density = {rho:e}
young = {e:e}
poisson = 0.25

[[part]]
name = "bar"
kind = "peri"
material = "solid"
lattice.box = {{ min = [0.0, 0.0, 0.0], max = [{len:e}, {w:e}, {w:e}], spacing = {dx:e} }}
damping = {alpha:e}
fixed = [{{ box = {{ min = [0.0, 0.0, 0.0], max = [{x3:e}, {w:e}, {w:e}] }} }}]

[[part.traction]]
nodes = {{ box = {{ min = [{xl:e}, 0.0, 0.0], max = [{len:e}, {w:e}, {w:e}] }} }}
force = [{f:e}, 0.0, 0.0]

[output]
vtk = false
"#,
        w = n[1] as f64 * dx,
        alpha = 2.0 * omega,
        x3 = 3.0 * dx,
        xl = len - 3.0 * dx,
        f = sigma * area,
    );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    let t0 = std::time::Instant::now();
    sim.run().expect("the bar run");
    let part = peri(&sim);
    let (x1, x2) = (0.25 * len + 0.5 * dx, 0.75 * len - 0.5 * dx);
    let strain = (slice_ux(part, x2) - slice_ux(part, x1)) / (x2 - x1);
    let measured = sigma / strain;

    // E_u of the same lattice: the uniform field on a twin body, over the middle particles.
    let b = &part.membrane.body;
    let mut twin = Body::block(n, dx, [0.0; 3], b.horizon, b.material, Quadrature::Full);
    let eps = 1.0e-4;
    for (x, x0) in twin.x.iter_mut().zip(&twin.x0) {
        *x = [
            x0[0] * (1.0 + eps),
            x0[1] * (1.0 - 0.25 * eps),
            x0[2] * (1.0 - 0.25 * eps),
        ];
    }
    let w = twin.strain_energy_density();
    let mid = twin.select(|p| p[0] > x1 && p[0] < x2);
    let e_u = 2.0 * mid.iter().map(|&i| w[i]).sum::<f64>() / mid.len() as f64 / (eps * eps);
    // Far from every face the lattice sum of the same field is the bulk modulus of the
    // discrete family (the continuum calibration of c, to the lattice error at δ = 3 dx).
    let centre =
        twin.select(|p| (0..3).all(|k| p[k] > 3.0 * dx && p[k] < n[k] as f64 * dx - 3.0 * dx));
    let e_bulk =
        2.0 * centre.iter().map(|&i| w[i]).sum::<f64>() / centre.len() as f64 / (eps * eps);
    eprintln!(
        "PD bar: σ/ε = {measured:.4e} Pa, E_u = {e_u:.4e} ({:+.4} of E), bulk {e_bulk:.4e}: measured/E_u {:+.4}, {} steps, {:.1} s",
        e_u / e - 1.0,
        measured / e_u - 1.0,
        sim.step_count(),
        t0.elapsed().as_secs_f64()
    );
    // The lattice sum at δ = 3 dx happens to land within 1e-4 of E (measured +1.0e-4).
    assert!(
        !centre.is_empty() && (e_bulk / e - 1.0).abs() < 1e-3,
        "bulk {e_bulk}"
    );
    assert!(e_u < e, "the surface effect softens the bar");
    let r = measured / e_u;
    assert!(r > 0.97 && r < 1.001, "σ/ε = {measured:e} vs E_u = {e_u:e}");
}

/// A body force f on a clamped membrane is the pressure q = f t on it: Hencky's disc at
/// a/dx = 15 under a step load held for eight periods of the loaded fundamental mode, damped at
/// α = ω1 (transient e^(−8π)), once as `pressure` and once as `body_force = [0, 0, q/t]`. The
/// pressure follows the normal, the body force keeps its direction, so they differ by the
/// in-plane share of the pressure, O(slope²) ≈ (w0/a)² ≈ 0.4 % here: within 1 % (measured
/// −0.08 %).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn body_force_on_a_membrane_is_the_pressure_f_times_t() {
    let (text, w_ref) = hencky_scene(15);
    let line = text
        .lines()
        .find(|l| l.starts_with("pressure = "))
        .expect("a pressure line")
        .to_string();
    let q = HenckySpec::new(15).pressure();
    let run = |load: String| {
        let out = common::tempdir();
        let mut sim = common::build(&text.replace(&line, &load), &[], out.path());
        sim.run().expect("the membrane run");
        *common::probe(&sim, "centre.z").last().unwrap()
    };
    let by_pressure = run(format!("pressure = {{ value = {q:e} }}"));
    let by_force = run(format!("body_force = [0.0, 0.0, {:e}]", q / 1.0e-3));
    eprintln!(
        "body force vs pressure: w0 {by_force:.6e} vs {by_pressure:.6e} m: {:+.4} (Hencky {w_ref:.6e})",
        by_force / by_pressure - 1.0
    );
    assert!(by_pressure > 0.0 && (by_force / by_pressure - 1.0).abs() < 0.01);
}

/// A notched 3-D plate pulled apart: a crack runs from the notch along its plane. The plate
/// (E = 1 GPa, G0 = 3.6 J/m², s0 ≈ 1e-3 at δ = 3 dx; 30 × 24 × 6 cells of 1 mm) has a notch
/// through its thickness along y = 12 mm over x < 12 mm; three rows at each y end move apart at
/// 0.05 m/s each for 1.2 ms (a nominal stretch of 5 s0 over the height).
///
/// Asserted: (1) at least 99 % of the energy of the bonds crossing the plane over the ligament
/// is in broken bonds (the plate separated there; measured 99.8 %, 12 pairs still hold at the
/// far edge); (2) at least 90 % of all broken pairs lie within δ of the plane (one crack, not
/// diffuse damage; measured 97.3 %); (3) the crossing energy Σ ½ c s0² |ξ| V_i V_j over G0 ×
/// ligament area, the critical-stretch identity on this lattice, lies in [0.6, 1.2]: the
/// δ = 3 dx lattice error (+20 % at most, tests/suite/peri.rs) less the bonds that the faces
/// z = 0 and 6 mm cut (a third of the section lies within δ of one); measured 0.897. The energy
/// of all broken bonds is 1.67 × the crossing energy (measured): the damage band of a dynamic
/// PD crack is about δ wide, so it is reported and bounded by 2, not equated with G0 A.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn notched_plate_breaks_across_the_notch_plane() {
    let dx = 1.0e-3;
    let (lx, ly, lz) = (30.0 * dx, 24.0 * dx, 6.0 * dx);
    let (g0, notch) = (3.6, 12.0 * dx);
    let text = format!(
        r#"
[run]
dimension = 3
end_time = 1.2e-3
output_interval = 1.2e-3

[[material]]
name = "brittle"
kind = "peri"
density = 1000.0
young = 1.0e9
fracture_energy = {g0}

[[part]]
name = "plate"
kind = "peri"
material = "brittle"
lattice.box = {{ min = [0.0, 0.0, 0.0], max = [{lx:e}, {ly:e}, {lz:e}], spacing = {dx:e} }}
notches = [{{ from = [-1.0, {ym:e}], to = [{notch:e}, {ym:e}] }}]
fixed = [
  {{ box = {{ min = [0.0, 0.0, 0.0], max = [{lx:e}, {y3:e}, {lz:e}] }}, velocity = [0.0, -0.05, 0.0] }},
  {{ box = {{ min = [0.0, {y13:e}, 0.0], max = [{lx:e}, {ly:e}, {lz:e}] }}, velocity = [0.0, 0.05, 0.0] }},
]

[output]
vtk = false
"#,
        ym = 0.5 * ly,
        y3 = 3.0 * dx,
        y13 = ly - 3.0 * dx,
    );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    let t0 = std::time::Instant::now();
    sim.run().expect("the pulled plate");
    let b = &peri(&sim).membrane.body;
    let f = &b.families;
    let pair = |i: usize, k: usize| {
        0.5 * b.material.c * b.material.s0.powi(2) * f.length[k] * b.volume[i] * f.weight[k]
    };
    let plane = 0.5 * ly;
    let (mut crossing, mut broken, mut cut, mut intact) = (0.0, 0.0, 0.0, 0usize);
    let (mut near, mut count) = (0.0, 0usize);
    for i in 0..b.len() {
        for k in f.range(i) {
            let j = f.neighbour[k] as usize;
            if j <= i {
                continue; // each pair once
            }
            let crosses = (b.x0[i][1] - plane) * (b.x0[j][1] - plane) < 0.0;
            // Over the ligament: the bond meets the plane at x > notch.
            let t = (plane - b.x0[i][1]) / (b.x0[j][1] - b.x0[i][1]);
            let at = b.x0[i][0] + t * (b.x0[j][0] - b.x0[i][0]);
            if crosses && at > notch {
                crossing += pair(i, k);
                if f.is_broken(k) {
                    cut += pair(i, k);
                } else {
                    intact += 1;
                }
            }
            if f.is_broken(k) && !(crosses && at <= notch) {
                broken += pair(i, k);
                count += 1;
                let y = 0.5 * (b.x0[i][1] + b.x0[j][1]);
                if (y - plane).abs() < b.horizon {
                    near += 1.0;
                }
            }
        }
    }
    let area = (lx - notch) * lz;
    eprintln!(
        "notched plate: {intact} ligament pairs intact, {:.4} of the crossing energy cut, {near} of {count} broken pairs within δ of the plane, broken-bond energy / crossing energy {:.4}, crossing energy / (G0 A) {:.4}, {} steps, {:.1} s",
        cut / crossing,
        broken / crossing,
        crossing / (g0 * area),
        sim.step_count(),
        t0.elapsed().as_secs_f64()
    );
    assert!(
        cut >= 0.99 * crossing,
        "only {:.3} of the ligament broke",
        cut / crossing
    );
    assert!(
        near >= 0.9 * count as f64,
        "{near} of {count} broken pairs near the plane"
    );
    assert!(broken / crossing >= 0.99 && broken / crossing < 2.0);
    let identity = crossing / (g0 * area);
    assert!(identity > 0.6 && identity < 1.2, "{identity}");
}
