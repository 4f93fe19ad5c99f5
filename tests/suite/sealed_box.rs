//! A liquid held by a shell through contact alone keeps its pressure when the surface mirrors
//! the liquid's cut-off kernel support (`mirror = true`, src/contact/mirror.rs).

use rupture::contact::mirror::PlaneKernel;
use rupture::sph::kernel::{CubicSpline, Kernel, WendlandC2};

use super::common;

/// F(y) sums the kernel's normal gradient over particle layers beyond a plane; as the layers'
/// spacing goes to 0 it tends to 2π ∫_y^R W r dr, the kernel's weight beyond the plane, whose
/// integral over y from 0 to R is half the kernel's (1/2). With layers R/2000 apart the
/// midpoint sums' error is O(10⁻⁷); asserted 1e-5. F vanishes at R and falls with y.
#[test]
fn plane_kernel_holds_half_the_kernel() {
    let h = 1.3e-3;
    let (wendland, spline) = (WendlandC2::new(h, 3), CubicSpline::new(h, 3));
    let r = 2.0 * h;
    for (name, f) in [
        (
            "wendland_c2",
            PlaneKernel::new(|x| wendland.w(x), r, r / 2000.0),
        ),
        (
            "cubic_spline",
            PlaneKernel::new(|x| spline.w(x), r, r / 2000.0),
        ),
    ] {
        let n = 4000;
        let dy = r / n as f64;
        let half: f64 = (0..n).map(|k| f.at((k as f64 + 0.5) * dy) * dy).sum();
        eprintln!("{name}: ∫ F dy = {half:.8}, F(0) = {:.5e}", f.at(0.0));
        assert!((half - 0.5).abs() < 1e-5, "{name}: {half}");
        assert_eq!(f.at(r), 0.0);
        assert!(f.at(0.0) > f.at(0.5 * r) && f.at(0.5 * r) > 0.0);
    }
}

/// The mirror stands in for the particles beyond the surface: for a particle of a cubic
/// lattice (spacing dx, h = 1.3 dx, Wendland C2) at y = (k + ½) dx from a plane, the sum
/// Σ V ∇W over the lattice sites beyond the plane is F(y) along the normal. F integrates
/// each layer of sites over its plane, so the two differ by the in-plane quadrature only:
/// measured 0.04 % and 0.13 % of F(dx/2) for the two layers the kernel reaches (the plane
/// integral 2π ∫ W r dr instead: +3.3 % and −5.4 %); asserted 1 %.
#[test]
fn mirror_matches_the_cut_off_lattice_sum() {
    let dx = 1e-3;
    let k = WendlandC2::new(1.3 * dx, 3);
    let f = PlaneKernel::new(|r| k.w(r), k.radius(), dx);
    let m = (k.radius() / dx).ceil() as i64 + 1;
    let f0 = f.at(0.5 * dx);
    let mut errs: Vec<f64> = Vec::new();
    for layer in 0..3 {
        let y = (layer as f64 + 0.5) * dx;
        let mut sum = 0.0;
        for i in -m..=m {
            for j in -m..=m {
                for l in 0..=m {
                    // Sites beyond the plane z = 0; the particle at z = y.
                    let d = [i as f64 * dx, j as f64 * dx, y + (l as f64 + 0.5) * dx];
                    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                    // ∇_i W along −z (towards the plane) = −d_z F(r) > 0.
                    sum += -(d[2]) * k.grad_factor(r) * dx * dx * dx;
                }
            }
        }
        let err = (sum - f.at(y)) / f0;
        eprintln!(
            "layer {layer}: lattice {sum:.5e}, F(y) {:.5e} ({err:+.4})",
            f.at(y)
        );
        errs.push(err);
    }
    assert!(errs.iter().all(|e| e.abs() < 0.01), "{errs:?}");
}

/// A square tube, section a = 5 cm, of 16 × 16 × 8 shell cells (a/16), every node clamped (a
/// rigid shell), the liquid periodic along z inside (a sealed box without caps), particles of
/// the cell's size, the liquid at rest at p0 = 10 kPa. A soft liquid (ρc² = 1e5 Pa) makes the
/// leak visible: a density error ε costs ρc² ε of pressure, ten times p0 ε.
fn sealed_tube(method: &str, end: f64) -> String {
    format!(
        r#"
[run]
dimension = 3
end_time = {end:e}
output_interval = {end:e}
probe_interval = 1.0e-5
cfl = 0.25
periodic = ["z"]
domain = {{ min = [-0.01, -0.01, 0.0], max = [0.06, 0.06, 0.025] }}

[sph]
spacing = 3.125e-3
kernel = "wendland_c2"
smoothing_ratio = 1.3
alpha = 0.1
density_diffusion = 0.1

[[material]]
name = "soft"
kind = "liquid"
density = 0.1
sound_speed = 1000.0

[[material]]
name = "iron"
kind = "elastic"
density = 7860
young = 200e9
poisson = 0.33

[[part]]
name = "liquid"
kind = "sph"
material = "soft"
region.box = {{ min = [0.0, 0.0, 0.0], max = [0.05, 0.05, 0.025] }}
initial_pressure = 1e4

[[part]]
name = "walls"
kind = "shell"
material = "iron"
thickness = 1e-3
layers = 5
mesh.channel = {{ origin = [0.0, 0.0, 0.0], size = [0.05, 0.05, 0.025], cells = [16, 16, 8] }}

[[part.support]]
nodes = {{ box = {{ min = [-1, -1, -1], max = [1, 1, 1] }} }}
fix = "clamped"

[[interaction]]
kind = "contact"
method = "{method}"
between = ["liquid", "walls"]
surface = "mid"
hold = true
mirror = true

[[probe]]
name = "p"
kind = "point"
position = [0.025, 0.025, 0.0125]
quantity = "pressure"

[[probe]]
name = "pw"
kind = "point"
position = [0.025, 0.0025, 0.0125]
quantity = "pressure"
"#
    )
}

/// The liquid at rest in a rigid sealed box keeps p0: the exact answer is p0 for all time.
/// Run 0.4 ms, eight acoustic crossings of the section (a/c = 50 µs), by both contact
/// methods. What moves the probes is the start: the lattice's first layers relax to the
/// mirror (the lattice sum and F differ by 0.13 % of the wall's load,
/// `mirror_matches_the_cut_off_lattice_sum`; a corner's quadrant is mirrored twice) and that
/// rings across the section, little damped (α = 0.1). Measured after the first 0.1 ms at the
/// centre and a spacing off the wall: Lagrange −1.1 %/+0.9 %, penalty −1.3 %/+0.6 %; means
/// over the last 0.1 ms −0.1 % (centre) and −0.1 % (wall) with Lagrange, −0.5 % and −0.8 %
/// with penalty. Asserted: every sample after 0.1 ms within 3 % of p0, the mean over the
/// last 0.1 ms within 1.5 %. A leak fails the second: without the mirror the same box kept
/// 80 % of p0 at 0.4 ms with `hold` and none without it.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn sealed_liquid_box_held_by_a_shell_keeps_its_pressure() {
    let (p0, end) = (1e4, 4e-4);
    for method in ["lagrange", "penalty"] {
        let out = common::tempdir();
        let mut sim = common::build(&sealed_tube(method, end), &["output.vtk=false"], out.path());
        sim.run().unwrap();
        let t = common::probe(&sim, "time");
        for probe in ["p", "pw"] {
            let p = common::probe(&sim, probe);
            // After the start's focusing (see above).
            let (lo, hi) = p
                .iter()
                .zip(&t)
                .filter(|(_, t)| **t >= 1e-4)
                .map(|(p, _)| p)
                .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &x| {
                    (lo.min(x), hi.max(x))
                });
            let last: Vec<f64> = (0..t.len())
                .filter(|&k| t[k] >= end - 1e-4)
                .map(|k| p[k])
                .collect();
            let mean = last.iter().sum::<f64>() / last.len() as f64;
            eprintln!(
                "{method} {probe}: min {:+.4}, max {:+.4}, mean of the last 0.1 ms {:+.4}",
                lo / p0 - 1.0,
                hi / p0 - 1.0,
                mean / p0 - 1.0
            );
            assert!(
                (lo / p0 - 1.0).abs() < 0.03 && (hi / p0 - 1.0).abs() < 0.03,
                "{method} {probe}: {lo}..{hi} vs {p0}"
            );
            assert!(
                (mean / p0 - 1.0).abs() < 0.015,
                "{method} {probe}: {mean} vs {p0}"
            );
        }
    }
}

/// A negative `cavitation_pressure` (a liquid that holds tension down to −1 MPa) on a block
/// of water at rest on a mirroring plate (2 mm particles, Lagrange contact without `hold`):
/// the mirror's pull on a cavitated particle takes p/ρ at the floor's density, as the SPH
/// momentum equation takes its p/ρ² (`compression::a_cavitated_spray_pulls_as_the_liquid_at_a_negative_floor`),
/// so a spray (densities 15 and 30 kg/m³ alternating on the lattice) is pulled towards the
/// plate as the liquid just below the floor is: the contact's change of every acceleration
/// (the mirror's push and its compression term) the same within 1e-12 of the largest (the
/// compression's Δρ/ρ may round differently at another density; measured equal), 4.63e5 m/s²
/// onto the plate at most (the first layer: 2|p_min|/ρ_floor F(dx/2)). With the particle's own
/// density in 2p/ρ the spray was pulled ρ_floor/ρ = 33–66 times as hard.
#[test]
fn a_cavitated_particle_is_pulled_by_the_mirror_as_the_liquid_at_the_floor() {
    // The water block of `common::WATER_BLOCK`, 1 cm high, with the floor at −1 MPa, on a
    // clamped steel plate with the mirror.
    const PLATE: &str = r#"
[[material]]
name = "steel"
kind = "elastic"
density = 7850
young = 200e9
poisson = 0.3

[[part]]
name = "plate"
kind = "shell"
material = "steel"
thickness = 1e-3
mesh.rectangle = { origin = [-0.01, -0.01, -0.0005], size = [0.04, 0.04], cells = [20, 20] }
boundary = "clamped"

[[interaction]]
kind = "contact"
method = "lagrange"
between = ["block", "plate"]
hold = false
mirror = true
"#;
    let (p_min, rho0, c0, dx) = (-1.0e6, 1000.0, 1450.0, 2.0e-3);
    let rho_floor = rho0 + p_min / (c0 * c0);
    // The contact's change of every acceleration (by particle id) at rest with densities
    // `rho(x)`, and the least pressure.
    let pull = |rho: &dyn Fn(&[f64; 3]) -> f64| {
        let out = common::tempdir();
        let scene = format!("{}{PLATE}", common::WATER_BLOCK);
        let set = [
            "sph.cavitation_pressure=-1.0e6",
            "part.0.region.box.max=[0.02, 0.02, 0.01]",
        ];
        let mut sim = common::build(&scene, &set, out.path());
        common::set_block_densities(&mut sim, rho);
        sim.initialise().unwrap();
        let dt = sim.dt();
        let before = common::water_block(&mut sim).liquid.a.clone();
        assert_eq!(sim.interactions.len(), 1, "the contact alone");
        sim.interactions[0].apply(&mut sim.parts, dt);
        let l = &common::water_block(&mut sim).liquid;
        let mut da = vec![[0.0; 3]; l.len()];
        for (i, &id) in l.id.iter().enumerate() {
            da[id as usize] = std::array::from_fn(|k| l.a[i][k] - before[i][k]);
        }
        let p = l.p.iter().fold(f64::INFINITY, |m, &p| m.min(p));
        (da, p)
    };
    let (liquid, p_liquid) = pull(&|_| rho_floor * (1.0 - 1e-12));
    let spray = |x: &[f64; 3]| {
        let parity: i64 = x.iter().map(|x| (x / dx).floor() as i64).sum();
        if parity % 2 == 0 { 15.0 } else { 30.0 }
    };
    let (sprayed, p_spray) = pull(&spray);
    assert_eq!(
        (p_liquid, p_spray),
        (p_min, p_min),
        "pressures at the floor"
    );
    let norm = |a: &[f64; 3]| a.iter().map(|x| x * x).sum::<f64>().sqrt();
    let largest = liquid.iter().map(norm).fold(0.0, f64::max);
    let towards = liquid.iter().map(|a| -a[2]).fold(0.0, f64::max);
    let worst = liquid
        .iter()
        .zip(&sprayed)
        .map(|(a, b)| norm(&std::array::from_fn(|k| a[k] - b[k])))
        .fold(0.0, f64::max);
    let sprayed_largest = sprayed.iter().map(norm).fold(0.0, f64::max);
    eprintln!(
        "mirror's pull at the floor {p_min:e} Pa: liquid {largest:.4e} m/s² (towards the plate \
         {towards:.4e}), spray {sprayed_largest:.4e}, largest difference {worst:.3e}"
    );
    // The liquid at the floor is pulled onto the plate by its tension.
    assert!(towards > 0.0, "no pull onto the plate: {towards}");
    assert!(
        worst <= 1e-12 * largest,
        "spray against liquid: {worst} of {largest}"
    );
}
