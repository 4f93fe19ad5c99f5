//! `mesh.channel`: the four side walls of a rectangular tube as one conforming quad mesh.
//! Its topology (counts, shared edges, corner edges, area, outward normals, end rings), its
//! scene keys, and a square steel tube under internal pressure against the clamped plate
//! strip and the hoop force p a / 2.

use std::collections::HashMap;
use std::f64::consts::PI;

use rupture::scene::schema::NodeSelector;
use rupture::shell::element::{V3, cross, dot, sub};
use rupture::shell::mesh::{ChannelGrid, Mesh};
use rupture::shell::nodeset;

use super::common;

/// Twice the vector area of a quad: the cross product of its diagonals.
fn diagonal_cross(m: &Mesh, q: &[u32; 4]) -> V3 {
    let p = q.map(|i| m.nodes[i as usize]);
    cross(sub(p[2], p[0]), sub(p[3], p[1]))
}

fn edge_selector(e: &str) -> NodeSelector {
    NodeSelector {
        region: None,
        edge: Some(e.to_string()),
        ..Default::default()
    }
}

/// A 5 × 3 × 20 tube (a ≠ b, off the origin, so that a swapped axis shows) on 5 × 3 × 8
/// cells: 2(na + nb)(nl + 1) nodes, 2(na + nb) nl quads; every interior edge shared by
/// exactly two quads that run it in opposite directions (one orientation for the whole
/// mesh), the four vertical corner edges among them, shared by quads of two perpendicular
/// walls; the one-quad edges are the two end rings; area 2(a + b)L to round-off; every normal
/// is the outward normal of its wall; the `-z` and `+z` edge selectors pick the end rings.
#[test]
fn channel_mesh_is_a_closed_tube_with_outward_normals() {
    let (o, [a, b, l]) = ([0.1, -0.2, 0.3], [0.05, 0.03, 0.2]);
    let [na, nb, nl] = [5, 3, 8];
    let m = ChannelGrid {
        origin: o,
        size: [a, b, l],
        cells: [na, nb, nl],
    }
    .mesh();
    let ring = 2 * (na + nb);
    assert_eq!(m.nodes.len(), ring * (nl + 1));
    assert_eq!(m.quads.len(), ring * nl);

    // Directed uses of every undirected edge.
    let mut uses: HashMap<[u32; 2], Vec<[u32; 2]>> = HashMap::new();
    for q in &m.quads {
        for c in 0..4 {
            let e = [q[c], q[(c + 1) % 4]];
            uses.entry([e[0].min(e[1]), e[0].max(e[1])])
                .or_default()
                .push(e);
        }
    }
    let tol = 1e-12;
    let at_end = |i: u32| {
        let z = m.nodes[i as usize][2];
        (z - o[2]).abs() < tol || (z - o[2] - l).abs() < tol
    };
    let is_corner = |i: u32| {
        let x = m.nodes[i as usize];
        let on = |v: f64, lo: f64, w: f64| (v - lo).abs() < tol || (v - lo - w).abs() < tol;
        on(x[0], o[0], a) && on(x[1], o[1], b)
    };
    let mut corner_edges = 0;
    let mut once = 0;
    for (key, u) in &uses {
        match u.len() {
            1 => {
                once += 1;
                let z = |i: u32| m.nodes[i as usize][2];
                assert!(at_end(key[0]) && (z(key[0]) - z(key[1])).abs() < tol);
            }
            2 => {
                assert_eq!(u[0], [u[1][1], u[1][0]], "orientation flips at {key:?}");
                let vertical =
                    (m.nodes[key[0] as usize][2] - m.nodes[key[1] as usize][2]).abs() > tol;
                if vertical && is_corner(key[0]) && is_corner(key[1]) {
                    corner_edges += 1;
                }
            }
            n => panic!("edge {key:?} used by {n} quads"),
        }
    }
    assert_eq!(once, 2 * ring, "the two end rings");
    assert_eq!(corner_edges, 4 * nl, "four corner lines of nl edges each");
    assert_eq!(m.boundary_edges().len(), 2 * ring);

    // Outward: the unit normal of every quad is its wall's outward normal exactly, and the
    // areas add up to the four walls'.
    let c = [o[0] + 0.5 * a, o[1] + 0.5 * b];
    let mut area = 0.0;
    let mut per_wall = [0usize; 4];
    for q in &m.quads {
        let n = diagonal_cross(&m, q);
        let len = dot(n, n).sqrt();
        area += 0.5 * len;
        let mid: V3 =
            std::array::from_fn(|k| 0.25 * q.iter().map(|&i| m.nodes[i as usize][k]).sum::<f64>());
        let (wall, out): (usize, V3) = if (mid[1] - o[1]).abs() < tol {
            (0, [0.0, -1.0, 0.0])
        } else if (mid[0] - o[0] - a).abs() < tol {
            (1, [1.0, 0.0, 0.0])
        } else if (mid[1] - o[1] - b).abs() < tol {
            (2, [0.0, 1.0, 0.0])
        } else {
            assert!((mid[0] - o[0]).abs() < tol, "quad off the walls at {mid:?}");
            (3, [-1.0, 0.0, 0.0])
        };
        assert!(dot(n, out) / len > 1.0 - 1e-12, "normal {n:?} at {mid:?}");
        assert!((mid[0] - c[0]) * out[0] + (mid[1] - c[1]) * out[1] > 0.0);
        per_wall[wall] += 1;
    }
    assert_eq!(per_wall, [na * nl, nb * nl, na * nl, nb * nl]);
    let want = 2.0 * (a + b) * l;
    assert!((area - want).abs() < 1e-12 * want, "area {area} vs {want}");

    // The end rings as node sets; the whole boundary is both.
    for (e, z) in [("-z", o[2]), ("+z", o[2] + l)] {
        let set = nodeset::select(&m, &edge_selector(e));
        assert_eq!(set.len(), ring, "{e}");
        assert!(set.iter().all(|&i| (m.nodes[i][2] - z).abs() < tol));
    }
    let all = m.boundary_nodes();
    assert_eq!(all.iter().filter(|&&b| b).count(), 2 * ring);
}

/// A square steel tube (the study's channel section, 50 × 50 mm, h = 1 mm, E = 200 GPa,
/// ν = 0.3) `cells`, under a follower internal pressure `p`, as a scene: the channel mesh with
/// symmetry_z supports on both end rings (u_z = 0 and no rotation about x or y: the state of
/// an infinitely long tube, plane strain along z), damped to rest. Returns the mid-wall
/// deflection relative to the wall's corners, the extension of that wall between its corners
/// (both along the -y wall at mid-length), the same deflection on the +x wall, and the
/// hourglass/internal energy ratio at the end.
fn square_tube(cells: [usize; 3], p: f64) -> (f64, f64, f64, f64) {
    run_tube(&tube_scene(cells, p))
}

/// Runs a scene of [`tube_scene`] and measures as [`square_tube`] says.
fn run_tube(text: &str) -> (f64, f64, f64, f64) {
    let out = common::tempdir();
    let mut sim = common::build(text, &["output.vtk=false"], out.path());
    sim.run().unwrap();
    let last = |c: &str| *common::probe(&sim, c).last().unwrap();
    let w = -(last("mid.y") - 0.5 * (last("c0.y") + last("c1.y")));
    let stretch = last("c1.x") - last("c0.x");
    let w_side = last("side.x") - 0.5 * (last("c1.x") + last("c2.x"));
    let hourglass = last("energy.hourglass") / last("energy.internal");
    (w, stretch, w_side, hourglass)
}

/// The scene of [`square_tube`]: probes at mid-length on the mid-line of the -y wall (`mid`),
/// its corners (`c0` at -x, `c1` at +x), the +x wall's other corner (`c2`) and mid-line
/// (`side`), and the energies.
fn tube_scene(cells: [usize; 3], p: f64) -> String {
    let (a, h, rho, e, nu): (f64, f64, f64, f64, f64) = (0.05, 1e-3, 7860.0, 200e9, 0.3);
    let l = a * cells[2] as f64 / cells[0] as f64;
    let d = e * h.powi(3) / (12.0 * (1.0 - nu * nu));
    // Breathing mode of the section: each wall a clamped–clamped strip (the corners do not
    // rotate), ω = 22.37/a² √(D/ρh). Ramp over one period, damp it critically, and hold six
    // periods more: the transient decays as (1 + ωt) e^(−ωt) < 1e-14.
    let omega = 22.37 / (a * a) * (d / (rho * h)).sqrt();
    let period = 2.0 * PI / omega;
    format!(
        r#"
[run]
dimension = 3
end_time = {end:e}
output_interval = {end:e}
probe_interval = {end:e}

[[material]]
name = "steel"
kind = "elastic"
density = {rho}
young = {e:e}
poisson = {nu}

[[part]]
name = "tube"
kind = "shell"
material = "steel"
thickness = {h:e}
mesh.channel = {{ origin = [-0.025, -0.025, 0.0], size = [{a}, {a}, {l:e}], cells = {cells:?} }}
pressure = {{ value = {p:e}, history = "ramp", ramp_time = {period:e} }}
damping = {damping:e}
layers = 5

[[part.support]]
nodes = {{ edge = "-z" }}
fix = "symmetry_z"

[[part.support]]
nodes = {{ edge = "+z" }}
fix = "symmetry_z"

[[probe]]
name = "mid"
kind = "node_displacement"
part = "tube"
position = [0.0, -0.025, {zm:e}]

[[probe]]
name = "c0"
kind = "node_displacement"
part = "tube"
position = [-0.025, -0.025, {zm:e}]

[[probe]]
name = "c1"
kind = "node_displacement"
part = "tube"
position = [0.025, -0.025, {zm:e}]

[[probe]]
name = "c2"
kind = "node_displacement"
part = "tube"
position = [0.025, 0.025, {zm:e}]

[[probe]]
name = "side"
kind = "node_displacement"
part = "tube"
position = [0.025, 0.0, {zm:e}]

[[probe]]
name = "energy"
kind = "shell_energy"
part = "tube"
"#,
        end = 7.0 * period,
        damping = 2.0 * omega,
        zm = 0.5 * l,
    )
}

/// A long square tube under internal pressure p = 20 Pa: by symmetry the corners do not
/// rotate, so each wall is a clamped–clamped plate strip, w = p a⁴/(384 D) (Kirchhoff), to
/// which the Mindlin element adds the strip's shear deflection p a²/(8 κ G h) (κ = 5/6;
/// +0.55 % at a/h = 50). The four walls carry the hoop force N = p a / 2 (half the pressure's
/// push on the opposite wall), which in plane strain stretches each wall between its corners
/// by N a (1 − ν²)/(E h). p is small so that the chord shortening of the bent wall,
/// ∫ w'²/2 ds = (256/105) w²/a for the clamped strip's shape, stays near 1e-4 of that stretch
/// (it is linear in p, the shortening quadratic). Measured on 8, 16, 32 cells across a wall:
/// −6.2 %, −1.56 %, −0.39 % from the Mindlin strip (order 2.0), +0.16 % from Kirchhoff's at
/// 32. Asserted: within 0.5 % of the Mindlin strip and 1 % of Kirchhoff's at 32 cells,
/// observed order ≥ 1.8 between 16 and 32 (the element's second-order convergence), the -y
/// and +x walls equal to 1e-6 (the mesh is symmetric), hourglass energy below 1e-6 of the
/// internal energy (cylindrical bending excites no hourglass mode), the hoop force within
/// 0.1 % at every mesh (membrane strain is constant along a wall, so the mesh does not
/// enter).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn square_tube_under_internal_pressure_bends_its_walls_as_clamped_strips() {
    let (p, a, h, e, nu): (f64, f64, f64, f64, f64) = (20.0, 0.05, 1e-3, 200e9, 0.3);
    let d = e * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let g = e / (2.0 * (1.0 + nu));
    let kirchhoff = p * a.powi(4) / (384.0 * d);
    let mindlin = kirchhoff + p * a * a / (8.0 * 5.0 / 6.0 * g * h);
    let mut errors = Vec::new();
    for n in [8, 16, 32] {
        let (w, stretch, w_side, hourglass) = square_tube([n, n, 2], p);
        let hoop = stretch * e * h / ((1.0 - nu * nu) * a);
        let (ek, em, eh) = (
            w / kirchhoff - 1.0,
            w / mindlin - 1.0,
            hoop / (0.5 * p * a) - 1.0,
        );
        eprintln!(
            "square tube {n}×{n}×2: w_mid {w:.5e} m, p a⁴/(384 D) {kirchhoff:.5e} ({ek:+.4}), \
             with shear {mindlin:.5e} ({em:+.4}); +x wall {w_side:.5e}; hoop force {hoop:.5} N/m \
             vs p a/2 = {} ({eh:+.5}); hourglass/internal {hourglass:.1e}",
            0.5 * p * a,
        );
        assert!((w_side / w - 1.0).abs() < 1e-6, "{w_side} vs {w}");
        assert!(hourglass < 1e-6, "{hourglass}");
        assert!(eh.abs() < 1e-3, "hoop force {hoop}");
        errors.push((ek, em));
    }
    let (ek, em) = errors[2];
    let order = (errors[1].1 / em).log2();
    eprintln!("observed order 16 → 32: {order:.2}");
    assert!(em.abs() < 0.005 && ek.abs() < 0.01, "{errors:?}");
    assert!(order >= 1.8, "{order}");
}

/// The same tube, 4a long, clamped at both open ends by `boundary = "clamped"` (the channel's
/// boundary is its two end rings), 8 × 8 × 32 cells (square elements): at mid-length, 2a from
/// either end, the end effects have decayed (a clamped plate's edge disturbance decays about
/// as e^(−4.2 z/a), e^(−8.4) ≈ 2e-4 there, times an amplitude of order one), so the mid-wall
/// deflection equals the long tube's on the same section mesh. Measured: +5.4e-4. Asserted
/// within 0.2 %, and the -y and +x walls equal to 1e-6.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn clamped_tube_matches_the_long_tube_at_mid_length() {
    let p = 20.0;
    let (long, ..) = square_tube([8, 8, 2], p);
    let supports = "[[part.support]]\nnodes = { edge = \"-z\" }\nfix = \"symmetry_z\"\n\n\
                    [[part.support]]\nnodes = { edge = \"+z\" }\nfix = \"symmetry_z\"\n";
    let text = tube_scene([8, 8, 32], p);
    assert!(text.contains(supports));
    let clamped = text.replace(supports, "boundary = \"clamped\"\n");
    let (w, _, w_side, _) = run_tube(&clamped);
    eprintln!(
        "clamped tube 4a long, 8×8×32: w_mid {w:.5e} m, long tube {long:.5e} ({:+.2e}), +x wall \
         {w_side:.5e}",
        w / long - 1.0
    );
    assert!((w / long - 1.0).abs() < 2e-3, "{w} vs {long}");
    assert!((w_side / w - 1.0).abs() < 1e-6, "{w_side} vs {w}");
}

/// The channel's keys are checked where they stand, with a fix: an x or y edge on a channel
/// (its boundary is the two end rings), cell counts and sizes, the hard support (it needs a
/// rectangle's edges along x and y), and two meshes at once.
#[test]
fn channel_keys_validate() {
    let base = tube_scene([4, 4, 2], 1.0);
    let set: Vec<String> = Vec::new();
    rupture::scene::parse("c.toml", &base, &set).unwrap();
    let bad = |text: String, want: &[&str]| {
        let e = rupture::scene::parse("c.toml", &text, &set).unwrap_err();
        let s = e.to_string();
        for w in want {
            assert!(s.contains(w), "`{w}` not in: {s}");
        }
        assert!(s.contains("c.toml:") && s.contains("fix:"), "{s}");
    };
    bad(
        base.replacen("edge = \"-z\"", "edge = \"-x\"", 1),
        &[
            "part[0].support[0].nodes.edge",
            "`-x` is not an edge of a channel mesh",
            "\"-z\" or \"+z\"",
        ],
    );
    bad(
        base.replacen("edge = \"+z\"", "edge = \"+w\"", 1),
        &["part[0].support[1].nodes.edge", "`+w` is not an edge"],
    );
    bad(
        base.replace("cells = [4, 4, 2]", "cells = [4, 4]"),
        &["part[0].mesh.channel.cells", "[na, nb, nl]"],
    );
    bad(
        base.replace("cells = [4, 4, 2]", "cells = [4, 0, 2]"),
        &["part[0].mesh.channel.cells"],
    );
    bad(
        base.replace("size = [0.05, 0.05,", "size = [0.05, -0.05,"),
        &["part[0].mesh.channel.size[1]"],
    );
    bad(
        base.replace(
            "layers = 5",
            "layers = 5\nboundary = \"simply_supported_hard\"",
        ),
        &["part[0].mesh.channel", "needs a rectangle"],
    );
    bad(
        base.replace(
            "mesh.channel",
            "mesh.circle = { centre = [0.0, 0.0, 0.0], radius = 0.05, cells = [2, 2] }\nmesh.channel",
        ),
        &["part[0].mesh", "exactly one of rectangle, circle, gmsh, channel"],
    );
}
