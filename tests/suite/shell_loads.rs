//! Distributed loads on shells (`[[part.surface_load]]`): a traction of fixed direction on a
//! graded, skewed mesh lumped by ∫ N_a dA (its total exact, the Navier deflection of the
//! simply supported plate), and a follower pressure on a cylinder (the membrane answer
//! u_r = p R²/(E h), and forces that sum to zero around it).

use std::f64::consts::PI;
use std::fmt::Write as _;

use super::common;
use super::shell::{A, Q, omega_11, plate_d, plate_scene};
use rupture::shell::ShellPart;

/// A Gmsh 2.2 file of the given nodes and quads (0-based indices).
fn msh(nodes: &[[f64; 3]], quads: &[[usize; 4]]) -> String {
    let mut s = String::from("$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n");
    writeln!(s, "{}", nodes.len()).unwrap();
    for (i, x) in nodes.iter().enumerate() {
        writeln!(s, "{} {:.17e} {:.17e} {:.17e}", i + 1, x[0], x[1], x[2]).unwrap();
    }
    writeln!(s, "$EndNodes\n$Elements\n{}", quads.len()).unwrap();
    for (e, q) in quads.iter().enumerate() {
        writeln!(
            s,
            "{} 3 2 1 1 {} {} {} {}",
            e + 1,
            q[0] + 1,
            q[1] + 1,
            q[2] + 1,
            q[3] + 1
        )
        .unwrap();
    }
    s + "$EndElements\n"
}

/// Grid quads of an (n + 1) × (m + 1) node array numbered i + (n + 1) j, counter-clockwise.
fn grid_quads(n: usize, m: usize) -> Vec<[usize; 4]> {
    let k = |i: usize, j: usize| i + (n + 1) * j;
    (0..m)
        .flat_map(|j| (0..n).map(move |i| [k(i, j), k(i + 1, j), k(i + 1, j + 1), k(i, j + 1)]))
        .collect()
}

/// The unit plate on an n × n mesh graded in x and y (spacings 0.75–1.25 × the mean) and
/// skewed (the x-lines lean by up to ±6°, so elements are trapezoids); the centre node stays
/// at (a/2, a/2).
fn graded_plate(n: usize) -> String {
    let nodes: Vec<[f64; 3]> = (0..=n)
        .flat_map(|j| {
            (0..=n).map(move |i| {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let grade = |s: f64| s + 0.04 * (2.0 * PI * s).sin();
                let x = grade(u) + 0.4 * u * (1.0 - u) * (v - 0.5);
                [A * x, A * grade(v), 0.0]
            })
        })
        .collect();
    msh(&nodes, &grid_quads(n, n))
}

/// The plate scene of tests/suite/shell.rs on the graded mesh, loaded by a traction −q e_z on
/// every element instead of its pressure, critically damped in its first mode from t = 0.
fn graded_scene(dir: &std::path::Path, n: usize, end: f64) -> String {
    let file = dir.join("graded.msh");
    std::fs::write(&file, graded_plate(n)).unwrap();
    let w = omega_11();
    plate_scene(
        "bt",
        n,
        "simply_supported",
        "{ value = 0.0 }",
        2.0 * w,
        end,
        end / 35.0,
    )
    .replace(
        &format!(
            "mesh.rectangle = {{ origin = [0.0, 0.0, 0.0], size = [{A}, {A}], cells = [{n}, {n}] }}"
        ),
        &format!("mesh.gmsh = {{ file = {:?} }}", file.display().to_string()),
    )
    .replacen(
        "\n[[probe]]",
        &format!(
            "\n[[part.surface_load]]\ntraction = [0.0, 0.0, {}]\n\n[[probe]]",
            -Q
        ),
        1,
    )
}

/// A uniform traction on the graded, skewed 16 × 16 mesh: the lumped nodal forces add up to
/// q a² to round-off (1e-12), and the simply supported plate, critically damped for 3.5
/// periods of ω_11 (the start transient decays to (1 + ωt) e^(−ωt) ≈ 7e-9), deflects as
/// Navier's w0 = 0.0040624 q a⁴/D within 2 % (the uniform 16 × 16 mesh under `pressure` is
/// +0.7 % above it, tests/suite/shell.rs). Shared equally among the nodes, the same total
/// would put 12 % more load on the small edge elements than on the large central ones.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn traction_on_a_graded_mesh() {
    let dir = common::tempdir();
    let period = 2.0 * PI / omega_11();
    let text = graded_scene(dir.path(), 16, 3.5 * period);
    let mut sim = common::build(&text, &[], &dir.path().join("out"));
    let shell = sim.parts[0].as_any().downcast_ref::<ShellPart>().unwrap();
    let total = shell.load_total();
    assert!(shell.x0.iter().map(|x| x[0]).fold(0.0, f64::max) > 0.99 * A);
    assert!(
        (total[2] + Q * A * A).abs() < 1e-12 * Q * A * A,
        "{total:?}"
    );
    assert!(total[0].abs() < 1e-12 * Q && total[1].abs() < 1e-12 * Q);
    sim.run().unwrap();
    let w = common::probe(&sim, "centre.z");
    let (a, b) = (w[w.len() - 2], w[w.len() - 1]);
    let exact = -0.0040624 * Q * A.powi(4) / plate_d();
    let e = b / exact - 1.0;
    eprintln!("graded 16×16 under a traction: w0 = {b:.6e} m, Navier {exact:.6e} m, {e:+.4}");
    assert!((a - b).abs() < 2e-4 * b.abs(), "not settled: {a} {b}");
    assert!(e.abs() < 0.02, "{e:+.4}");
}

/// An open circular cylinder (R = 0.1 m, L = 0.2 m, h = 1 mm, 32 × 8 flat facets, free ends)
/// under an internal follower pressure by `[[part.surface_load]]`: the lumped forces cancel
/// around it (1e-12 of p × area) and, critically damped in its breathing mode for 3.5
/// periods, it expands with free ends (no axial stress) by u_r = p R²/(E h) × cos(π/n): the
/// facets of the inscribed n-gon face the pressure at R cos(π/n), so the polygon's hoop force
/// is p R cos(π/n) (−0.48 % at n = 32). Within 1e-3 of that (the follower change of R is
/// u/R = 5e-5), and within 1 % of the smooth cylinder's answer.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn follower_pressure_on_a_cylinder() {
    let (r, l, h, e, nu, rho, p): (f64, f64, f64, f64, f64, f64, f64) =
        (0.1, 0.2, 1e-3, 200e9, 0.3, 7860.0, 1e5);
    let (nt, nz) = (32, 8);
    let nodes: Vec<[f64; 3]> = (0..=nz)
        .flat_map(|j| {
            (0..nt).map(move |i| {
                let t = 2.0 * PI * i as f64 / nt as f64;
                [r * t.cos(), r * t.sin(), l * j as f64 / nz as f64]
            })
        })
        .collect();
    // Around the circle, closing on itself; normals e_θ × e_z point outwards.
    let k = |i: usize, j: usize| i % nt + nt * j;
    let quads: Vec<[usize; 4]> = (0..nz)
        .flat_map(|j| (0..nt).map(move |i| [k(i, j), k(i + 1, j), k(i + 1, j + 1), k(i, j + 1)]))
        .collect();
    let dir = common::tempdir();
    let file = dir.path().join("cylinder.msh");
    std::fs::write(&file, msh(&nodes, &quads)).unwrap();
    let c = (e / (rho * (1.0 - nu * nu))).sqrt();
    let omega = c / r;
    let end = 3.5 * 2.0 * PI / omega;
    let text = format!(
        r#"
[run]
dimension = 3
end_time = {end}
output_interval = {end}
probe_interval = {probe}

[output]
vtk = false

[[material]]
name = "steel"
kind = "elastic"
density = {rho}
young = {e}
poisson = {nu}

[[part]]
name = "tube"
kind = "shell"
material = "steel"
thickness = {h}
mesh.gmsh = {{ file = {file:?} }}
boundary = "free"
damping = {damping}

[[part.surface_load]]
pressure = {{ value = {p} }}

[[probe]]
name = "side"
kind = "node_displacement"
part = "tube"
position = [{r}, 0.0, {zc}]
"#,
        probe = end / 35.0,
        file = file.display().to_string(),
        damping = 2.0 * omega,
        zc = 0.5 * l,
    );
    let mut sim = common::build(&text, &[], &dir.path().join("out"));
    sim.run().unwrap();
    let shell = sim.parts[0].as_any().downcast_ref::<ShellPart>().unwrap();
    let area = 2.0 * PI * r * l;
    let net = shell.external_force_total();
    assert!(net.iter().all(|f| f.abs() < 1e-12 * p * area), "{net:?}");
    let ur = *common::probe(&sim, "side.x").last().unwrap();
    let smooth = p * r * r / (e * h);
    let polygon = smooth * (PI / nt as f64).cos();
    eprintln!(
        "cylinder under a follower pressure: u_r = {ur:.6e} m, polygon {polygon:.6e} m ({:+.2e}), \
         p R²/(E h) = {smooth:.6e} m ({:+.4})",
        ur / polygon - 1.0,
        ur / smooth - 1.0
    );
    assert!((ur / polygon - 1.0).abs() < 1e-3, "{ur} vs {polygon}");
    assert!((ur / smooth - 1.0).abs() < 0.01, "{ur} vs {smooth}");
}

/// The surface-load keys' errors: at their key, with a fix.
#[test]
fn surface_load_keys_validate() {
    let base = std::fs::read_to_string(common::root().join("inputs/cantilever.toml")).unwrap();
    let set: Vec<String> = Vec::new();
    let with = |body: &str| {
        base.replace(
            "[[part.load]]",
            &format!("[[part.surface_load]]\n{body}\n\n[[part.load]]"),
        )
    };
    rupture::scene::parse("c.toml", &with("traction = [0.0, 0.0, -1.0]"), &set).unwrap();
    rupture::scene::parse("c.toml", &with("pressure = { value = 1.0 }"), &set).unwrap();
    let bad = |text: String, want: &[&str]| {
        let e = rupture::scene::parse("c.toml", &text, &set).unwrap_err();
        let s = e.to_string();
        for w in want {
            assert!(s.contains(w), "`{w}` not in: {s}");
        }
        assert!(s.contains("c.toml:") && s.contains("fix:"), "{s}");
    };
    bad(
        with("nodes = { edge = \"+x\" }"),
        &["surface_load[0]", "exactly one of traction and pressure"],
    );
    bad(
        with("traction = [0.0, 1.0]\npressure = { value = 1.0 }"),
        &["surface_load[0]", "exactly one"],
    );
    bad(
        with("traction = [0.0, 1.0]"),
        &["surface_load[0].traction", "2 components"],
    );
    bad(
        with("pressure = { value = 1.0, history = \"ramp\" }"),
        &["surface_load[0].pressure", "needs ramp_time"],
    );
    bad(
        with("traction = [0.0, 0.0, 1.0]\nnodes = { edge = \"+x\" }"),
        &["surface_load[0].nodes", "no element has all four corners"],
    );
}
