//! Supports, prescribed motions and initial conditions of shell parts from the scene:
//! degree-of-freedom lists against the named supports, displacement and velocity histories,
//! a free vibration started by an initial velocity (Timoshenko & Woinowsky-Krieger's ω_11 of
//! the simply supported plate), and the keys' errors.

use std::f64::consts::PI;

use super::common;
use super::shell::{A, H, RHO, omega_11, plate_scene};

fn plate_text() -> String {
    std::fs::read_to_string(common::root().join("inputs/plate_pressure_elastic.toml")).unwrap()
}

/// The clamped plate of inputs/plate_pressure_elastic.toml with `supports` instead of its
/// boundary, 4 × 4 quarter or 8 × 8 full; the centre deflection series.
fn run_plate(text: &str, supports: &str, cells: &str, end: &str) -> Vec<f64> {
    let text = text
        .replace("boundary = \"clamped\"\n", "")
        .replace("layers = 5\n", &format!("layers = 5\n\n{supports}"));
    let out = common::tempdir();
    let mut sim = common::build(
        &text,
        &["output.vtk=false", &format!("run.end_time={end}"), cells],
        out.path(),
    );
    sim.run().unwrap();
    common::probe(&sim, "centre.z")
}

fn support(nodes: &str, fix: &str) -> String {
    format!("[[part.support]]\nnodes = {nodes}\nfix = {fix}\n\n")
}

/// A list of degrees of freedom is the named support it spells: the quarter plate with
/// symmetry planes given as `["ux", "ry", "rz"]` (on the nodes of the plane x = a/2, by a
/// plane selector) and `["uy", "rx", "rz"]`, and its clamped edges as a translation-only plus
/// a rotation-only support on the same nodes, follows the named supports bit for bit.
#[test]
fn dof_lists_equal_the_named_supports() {
    let text = plate_text().replace("size = [0.05, 0.05]", "size = [0.025, 0.025]");
    let cells = "part[0].mesh.rectangle.cells=[4, 4]";
    let named = [
        support("{ edge = \"-x\" }", "\"clamped\""),
        support("{ edge = \"-y\" }", "\"clamped\""),
        support("{ edge = \"+x\" }", "\"symmetry_x\""),
        support("{ edge = \"+y\" }", "\"symmetry_y\""),
    ]
    .concat();
    let listed = [
        support("{ edge = \"-x\" }", "[\"ux\", \"uy\", \"uz\"]"),
        support("{ edge = \"-x\" }", "[\"rx\", \"ry\", \"rz\"]"),
        support(
            "{ edge = \"-y\" }",
            "[\"uz\", \"uy\", \"ux\", \"rz\", \"ry\", \"rx\"]",
        ),
        support(
            "{ plane = { point = [0.025, 0.3, 0.0], normal = [2.0, 0.0, 0.0] } }",
            "[\"ux\", \"ry\", \"rz\"]",
        ),
        support("{ edge = \"+y\" }", "[\"uy\", \"rx\", \"rz\"]"),
    ]
    .concat();
    let a = run_plate(&text, &named, cells, "2e-4");
    let b = run_plate(&text, &listed, cells, "2e-4");
    assert!(a.iter().any(|w| w.abs() > 0.0));
    assert_eq!(a, b);
    // Leaving the rotations of the -x edge free is a different support: the lists are read.
    let hinged = listed.replacen(
        &support("{ edge = \"-x\" }", "[\"rx\", \"ry\", \"rz\"]"),
        "",
        1,
    );
    assert_ne!(a, run_plate(&text, &hinged, cells, "2e-4"));
}

/// Prescribed histories by component: the +x edge of the plate follows a displacement table
/// in x exactly at every probe time (the drift lands each step on the history), and a
/// velocity rising linearly in z, whose midpoint rule is exact: u_z = −a t²/2. 1e-12 m is
/// round-off on displacements of 1e-6 m.
#[test]
fn prescribed_histories_are_followed() {
    let (t1, t2) = (4e-6, 1e-5);
    let table = format!("[[0.0, 0.0], [{t1}, 1.0e-6], [{t2}, 3.0e-6]]");
    let a = 5.0e4; // m/s²: v_z = −a t
    let text = plate_text().replace(
        "position = [0.025, 0.025, 0.0]",
        "position = [0.05, 0.025, 0.0]",
    );
    let supports = [
        support("{ edge = \"-x\" }", "\"clamped\""),
        support(
            "{ edge = \"+x\" }",
            &format!(
                "{{ displacement = {{ ux = {table} }}, velocity = {{ uz = [[0.0, 0.0], [1.0, {}]] }} }}",
                -a
            ),
        ),
    ]
    .concat();
    let text = text
        .replace("boundary = \"clamped\"\n", "")
        .replace("layers = 5\n", &format!("layers = 5\n\n{supports}"));
    let out = common::tempdir();
    let mut sim = common::build(
        &text,
        &[
            "output.vtk=false",
            "run.end_time=1.2e-5",
            "run.probe_interval=5e-7",
        ],
        out.path(),
    );
    sim.run().unwrap();
    let t = common::probe(&sim, "time");
    let (ux, uz) = (
        common::probe(&sim, "centre.x"),
        common::probe(&sim, "centre.z"),
    );
    let history = |t: f64| {
        if t <= t1 {
            1e-6 * t / t1
        } else if t <= t2 {
            1e-6 + 2e-6 * (t - t1) / (t2 - t1)
        } else {
            3e-6
        }
    };
    assert!(t.len() > 5 && *t.last().unwrap() > t2);
    for k in 0..t.len() {
        assert!(
            (ux[k] - history(t[k])).abs() < 1e-12,
            "t {}: ux {} vs {}",
            t[k],
            ux[k],
            history(t[k])
        );
        assert!(
            (uz[k] + 0.5 * a * t[k] * t[k]).abs() < 1e-12,
            "t {}: uz {}",
            t[k],
            uz[k]
        );
    }
}

/// Free vibration from a uniform initial velocity, no load: the simply supported plate of
/// tests/suite/shell.rs (16 × 16, a/h = 100) given w' = v0 everywhere (the supported edges
/// stay at rest). The modes the uniform field excites (m, n odd) have ω_mn/ω_11 =
/// (m² + n²)/2 odd, so in plate theory every one of them crosses zero at t = k π/ω_11. On the
/// mesh the higher modes drift in phase (dispersion), which moves single crossings: measured
/// +2.3 %, −0.6 %, −0.2 %, +0.3 % for k = 1…4, so each crossing within 3 % and the fourth,
/// two periods, within 1 % (the fundamental's own error, rotary-inertia scaling included).
/// The kinetic energy at t = 0 is ½ v0² (M − M_edge), M_edge = ρ h a² 31/256, to round-off.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn initial_velocity_vibrates_at_omega_11() {
    let w = omega_11();
    let period = 2.0 * PI / w;
    let v0 = 0.01;
    let text = plate_scene(
        "bt",
        16,
        "simply_supported",
        "{ value = 0.0 }",
        0.0,
        2.1 * period,
        period / 400.0,
    )
    .replacen(
        "\n[[probe]]",
        &format!("\n[[part.initial]]\nvelocity = [0.0, 0.0, {v0}]\n\n[[probe]]"),
        1,
    );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    sim.run().unwrap();
    let t = common::probe(&sim, "time");
    let wz = common::probe(&sim, "centre.z");
    let ke = common::probe(&sim, "energy.kinetic");
    let ke0 = 0.5 * v0 * v0 * RHO * H * A * A * (1.0 - 31.0 / 256.0);
    assert!(
        t[0] == 0.0 && (ke[0] / ke0 - 1.0).abs() < 1e-12,
        "{} vs {ke0}",
        ke[0]
    );
    // Zero crossings after the start, linearly interpolated.
    let crossings: Vec<f64> = (1..t.len())
        .filter(|&k| k > 1 && wz[k - 1] * wz[k] < 0.0)
        .map(|k| t[k - 1] + (t[k] - t[k - 1]) * wz[k - 1] / (wz[k - 1] - wz[k]))
        .collect();
    assert!(crossings.len() >= 4, "{crossings:?}");
    let errors: Vec<f64> = (0..4)
        .map(|k| {
            let exact = (k + 1) as f64 * 0.5 * period;
            let e = crossings[k] / exact - 1.0;
            eprintln!(
                "zero crossing {}: t = {:.6e} s, k π/ω_11 = {exact:.6e} s, {e:+.4}",
                k + 1,
                crossings[k]
            );
            e
        })
        .collect();
    for (k, e) in errors.iter().enumerate() {
        assert!(e.abs() < 0.03, "crossing {} off by {e:+.4}", k + 1);
    }
    assert!(
        errors[3].abs() < 0.01,
        "two periods off by {:+.4}",
        errors[3]
    );
}

/// A node set's initial velocity: only the selected nodes move at t = 0, and a later table
/// overrides an earlier one.
#[test]
fn initial_velocity_by_node_set() {
    let text = plate_text().replace(
        "layers = 5\n",
        "layers = 5\n\n[[part.initial]]\nvelocity = [0.0, 0.0, 1.0]\n\n\
         [[part.initial]]\nnodes = { box = { min = [0.0, 0.0, -1.0], max = [0.025, 0.05, 1.0] } }\n\
         velocity = [0.0, 0.0, 0.0]\nangular_velocity = [0.0, 0.0, 0.0]\n",
    );
    let out = common::tempdir();
    let mut sim = common::build(
        &text,
        &["output.vtk=false", "run.end_time=1e-6"],
        out.path(),
    );
    sim.initialise().unwrap();
    let shell = sim.parts[0]
        .as_any()
        .downcast_ref::<rupture::shell::ShellPart>()
        .unwrap();
    for (x, v) in shell.x0.iter().zip(&shell.v) {
        let on_edge =
            x[0] <= 1e-12 || x[0] >= 0.05 - 1e-12 || x[1] <= 1e-12 || x[1] >= 0.05 - 1e-12;
        let want = if on_edge || x[0] <= 0.025 + 1e-12 {
            0.0
        } else {
            1.0
        };
        assert_eq!(v[2], want, "node at {x:?}");
    }
}

/// A plane selector picks the nodes within its distance of the plane: on a 4 × 4 grid of the
/// unit square, the diagonal plane x = y takes the 5 diagonal nodes, and with d = 0.2 the
/// neighbouring diagonals too (at 0.25/√2 ≈ 0.177), 13 nodes; the next ones are at 0.354.
#[test]
fn plane_selects_a_slab_of_nodes() {
    use rupture::scene::schema::{NodeSelector, PlaneSpec};
    let mesh = rupture::shell::mesh::RectangleGrid {
        origin: [0.0; 3],
        size: [1.0, 1.0],
        cells: [4, 4],
    }
    .mesh();
    let pick = |distance: f64| {
        let sel = NodeSelector {
            plane: Some(PlaneSpec {
                point: vec![0.0, 0.0, 0.0],
                normal: vec![1.0, -1.0, 0.0],
                distance,
            }),
            ..Default::default()
        };
        rupture::shell::nodeset::select(&mesh, &sel)
    };
    let on = pick(0.0);
    assert_eq!(on.len(), 5);
    assert!(
        on.iter()
            .all(|&i| (mesh.nodes[i][0] - mesh.nodes[i][1]).abs() < 1e-12)
    );
    assert_eq!(pick(0.2).len(), 13);
}

/// The new keys' errors: at their key, with a fix.
#[test]
fn support_and_initial_keys_validate() {
    let base = std::fs::read_to_string(common::root().join("inputs/cantilever.toml")).unwrap();
    let set: Vec<String> = Vec::new();
    let bad = |text: String, want: &[&str]| {
        let e = rupture::scene::parse("c.toml", &text, &set).unwrap_err();
        let s = e.to_string();
        for w in want {
            assert!(s.contains(w), "`{w}` not in: {s}");
        }
        assert!(s.contains("c.toml:"), "{s}");
        assert!(s.contains("fix:"), "{s}");
    };
    let fix = |new: &str| base.replace("fix = \"clamped\"", &format!("fix = {new}"));
    rupture::scene::parse("c.toml", &fix("[\"ux\", \"rz\"]"), &set).unwrap();
    bad(
        fix("[\"ux\", \"uw\"]"),
        &["support[0].fix", "unknown variant `uw`"],
    );
    bad(fix("[]"), &["support[0].fix", "fixes nothing"]);
    bad(
        fix("{ displacement = { rx = 0.0 } }"),
        &[
            "support[0].fix.displacement.rx",
            "unknown displacement component",
        ],
    );
    bad(
        fix("{ displacement = { uz = [[0.0, 1.0e-3]] } }"),
        &["support[0].fix.displacement.uz", "at t = 0"],
    );
    bad(
        fix("{ displacement = { uz = [[0.0, 0.0], [0.0, 1.0]] } }"),
        &["support[0].fix.displacement.uz", "increasing times"],
    );
    bad(
        fix("{ displacement = { uz = [[0.0, 0.0]] }, velocity = { uz = 1.0 } }"),
        &["support[0].fix.", "`uz` is prescribed twice"],
    );
    bad(
        fix("{ velocity = { uz = \"fast\" } }"),
        &["support[0].fix", "a number or a table"],
    );
    let plane = |p: &str| base.replace("{ edge = \"-x\" }", &format!("{{ plane = {p} }}"));
    rupture::scene::parse(
        "c.toml",
        &plane("{ point = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0] }"),
        &set,
    )
    .unwrap();
    bad(
        plane("{ point = [0.0, 0.0, 0.0], normal = [0.0, 0.0, 0.0] }"),
        &["support[0].nodes.plane.normal", "zero normal"],
    );
    bad(
        plane("{ point = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0], distance = -1.0 }"),
        &["support[0].nodes.plane.distance", "zero or positive"],
    );
    bad(
        plane("{ point = [5.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0] }"),
        &["support[0].nodes", "selects no node"],
    );
    let init = |body: &str| {
        base.replace(
            "[[part.load]]",
            &format!("[[part.initial]]\n{body}\n\n[[part.load]]"),
        )
    };
    rupture::scene::parse("c.toml", &init("velocity = [0.0, 0.0, 1.0]"), &set).unwrap();
    bad(
        init("nodes = { edge = \"+x\" }"),
        &["part[0].initial[0]", "needs velocity"],
    );
    bad(
        init("angular_velocity = [1.0, 0.0]"),
        &["initial[0].angular_velocity", "2 components"],
    );
    bad(
        init(
            "velocity = [1.0, 0.0, 0.0]\nnodes = { box = { min = [5.0, 5.0, 5.0], max = [6.0, 6.0, 6.0] } }",
        ),
        &["initial[0].nodes", "selects no node"],
    );
}

// ---------------------------------------------------------------------------------------------
// Gmsh physical groups as node and element sets.

/// tests/data/panel_groups.msh: a 40° cylinder panel (R 1, length 2) of 4 × 2 quads in Gmsh
/// 4.1, its physical groups a point "tip" (the corner at x = 2, 40°), a curve "clamped" (the
/// edge x = 0), surfaces "root half" (x ≤ 1, 4 quads) and "panel" (all 8; an entity in two
/// groups), the names quoted, one with a space.
fn panel_file() -> String {
    common::root()
        .join("tests/data/panel_groups.msh")
        .display()
        .to_string()
}

/// The groups are the file's sets: their dimensions, nodes and elements, and the same nodes as
/// the geometric selections of the same places (the plane x = 0, the box x ≤ 1); a curve group
/// holds no element.
#[test]
fn gmsh_physical_groups_are_node_and_element_sets() {
    use rupture::scene::schema::{BoxSpec, NodeSelector, PlaneSpec};
    use rupture::shell::nodeset::{elements_within, select, select_elements};
    let mesh = rupture::shell::gmsh::read(std::path::Path::new(&panel_file())).unwrap();
    let summary: Vec<(&str, u8, usize, usize)> = mesh
        .groups
        .iter()
        .map(|g| (g.name.as_str(), g.dim, g.nodes.len(), g.elements.len()))
        .collect();
    assert_eq!(
        summary,
        [
            ("tip", 0, 1, 0),
            ("clamped", 1, 3, 0),
            ("root half", 2, 9, 4),
            ("panel", 2, 15, 8)
        ]
    );
    let group = |name: &str| NodeSelector {
        group: Some(name.into()),
        ..Default::default()
    };
    let tip = mesh.nodes[select(&mesh, &group("tip"))[0]];
    let a = 40f64.to_radians();
    assert!((tip[0] - 2.0).abs() < 1e-12 && (tip[1] - a.sin()).abs() < 1e-9);
    let plane = NodeSelector {
        plane: Some(PlaneSpec {
            point: vec![0.0; 3],
            normal: vec![1.0, 0.0, 0.0],
            distance: 0.0,
        }),
        ..Default::default()
    };
    assert_eq!(select(&mesh, &group("clamped")), select(&mesh, &plane));
    let half = NodeSelector {
        region: Some(BoxSpec {
            min: vec![-0.1, -2.0, -2.0],
            max: vec![1.1, 2.0, 2.0],
        }),
        ..Default::default()
    };
    assert_eq!(select(&mesh, &group("root half")), select(&mesh, &half));
    let e = select_elements(&mesh, &group("root half"));
    assert_eq!(e, elements_within(&mesh, &select(&mesh, &half)));
    assert_eq!(e.len(), 4);
    assert_eq!(select_elements(&mesh, &group("panel")).len(), 8);
    assert!(select_elements(&mesh, &group("clamped")).is_empty());
}

/// A scene whose support, point load and surface load name the Gmsh groups runs exactly as the
/// same scene with geometric selections (plane, boxes) of those places: the tip's motion
/// agrees to round-off (1e-12 of its largest value, which is not zero).
#[test]
fn gmsh_groups_drive_supports_and_loads_in_a_scene() {
    let scene = |sup: &str, tip: &str, half: &str| {
        format!(
            r#"[run]
dimension = 3
end_time = 0.01
output_interval = 0.01
probe_interval = 0.001

[[material]]
name = "polymer"
kind = "elastic"
density = 1000.0
young = 1.0e9
poisson = 0.3

[[part]]
name = "panel"
kind = "shell"
material = "polymer"
thickness = 0.02
mesh.gmsh = {{ file = {file:?} }}

[[part.support]]
nodes = {sup}
fix = "clamped"

[[part.load]]
nodes = {tip}
force = [0.0, 0.0, -100.0]

[[part.surface_load]]
nodes = {half}
traction = [0.0, 0.0, -50.0]

[[probe]]
name = "tip"
kind = "node_displacement"
part = "panel"
position = [2.0, 0.6428, 0.7660]
"#,
            file = panel_file()
        )
    };
    let run = |text: String| {
        let out = common::tempdir();
        let mut sim = common::build(&text, &["output.vtk=false"], out.path());
        sim.run().unwrap();
        common::probe(&sim, "tip.z")
    };
    let by_group = run(scene(
        r#"{ group = "clamped" }"#,
        r#"{ group = "tip" }"#,
        r#"{ group = "root half" }"#,
    ));
    let by_place = run(scene(
        "{ plane = { point = [0.0, 0.0, 0.0], normal = [1.0, 0.0, 0.0] } }",
        "{ box = { min = [1.9, 0.6, 0.7], max = [2.1, 0.7, 0.8] } }",
        "{ box = { min = [-0.1, -2.0, -2.0], max = [1.1, 2.0, 2.0] } }",
    ));
    let scale = by_place.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 0.0 && by_group.len() == by_place.len());
    for (a, b) in by_group.iter().zip(&by_place) {
        assert!((a - b).abs() <= 1e-12 * scale, "{a} vs {b}");
    }
}

/// A group key's errors: an unknown name lists the file's groups; a group on a generated mesh
/// is refused; both at the key, with a fix.
#[test]
fn gmsh_group_keys_validate() {
    let base = std::fs::read_to_string(common::root().join("inputs/cantilever.toml")).unwrap();
    let set: Vec<String> = Vec::new();
    let bad = |text: String, want: &[&str]| {
        let e = rupture::scene::parse("c.toml", &text, &set).unwrap_err();
        let s = e.to_string();
        for w in want {
            assert!(s.contains(w), "`{w}` not in: {s}");
        }
        assert!(s.contains("c.toml:") && s.contains("fix:"), "{s}");
    };
    let gmsh = base.replace(
        "mesh.rectangle = { origin = [0.0, 0.0, 0.0], size = [1.0, 0.05], cells = [20, 1] }",
        &format!("mesh.gmsh = {{ file = {:?} }}", panel_file()),
    );
    let good = gmsh.replace("{ edge = \"-x\" }", "{ group = \"clamped\" }");
    rupture::scene::parse("c.toml", &good, &set).unwrap();
    bad(
        gmsh.replace("{ edge = \"-x\" }", "{ group = \"root\" }"),
        &[
            "support[0].nodes.group",
            "no physical group `root`",
            "tip, clamped, root half, panel",
        ],
    );
    bad(
        base.replace("{ edge = \"-x\" }", "{ group = \"clamped\" }"),
        &["support[0].nodes.group", "generated"],
    );
    bad(
        gmsh.replace(
            "{ edge = \"-x\" }",
            "{ group = \"clamped\", edge = \"-x\" }",
        ),
        &[
            "support[0].nodes",
            "exactly one of box, edge, boundary, plane, group",
        ],
    );
}
