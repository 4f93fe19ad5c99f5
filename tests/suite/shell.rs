//! Shell FEM (Belytschko–Lin–Tsay quads) against plate theory: static deflection of square
//! plates (Timoshenko & Woinowsky-Krieger), the dynamic load factor 2 of a suddenly applied
//! pressure, rigid-body motion, energy balance, scene keys and VTU output.
//!
//! Plate: a = 1 m, h = 10 mm (a/h = 100, so the Mindlin shear correction to the Kirchhoff
//! deflection, ≈ 2π²h²/(6κ(1−ν)a²) ≈ 0.06 %, is negligible), steel E 200 GPa, ν 0.3,
//! ρ 7860, q = 1 kPa: w0/h ≈ 0.02, where the membrane (von Kármán) stiffening is ≈ 0.05 %.

use std::f64::consts::PI;

use super::common;
use rupture::scene::schema::ShellBoundary;
use rupture::shell::element::{self, Section};
use rupture::shell::mesh::RectangleGrid;
use rupture::shell::{ShellPart, ShellSpec};
use rupture::sim::part::{Part, Timers};

const A: f64 = 1.0;
const H: f64 = 0.01;
const E: f64 = 200e9;
const NU: f64 = 0.3;
const RHO: f64 = 7860.0;
const Q: f64 = 1000.0;

fn plate_d() -> f64 {
    E * H.powi(3) / (12.0 * (1.0 - NU * NU))
}

/// ω_11 of the simply supported square plate.
fn omega_11() -> f64 {
    2.0 * PI * PI / (A * A) * (plate_d() / (RHO * H)).sqrt()
}

fn scene(n: usize, boundary: &str, pressure: &str, damping: f64, end: f64, probe: f64) -> String {
    format!(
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
density = {RHO}
young = {E}
poisson = {NU}

[[part]]
name = "plate"
kind = "shell"
material = "steel"
thickness = {H}
mesh.rectangle = {{ origin = [0.0, 0.0, 0.0], size = [{A}, {A}], cells = [{n}, {n}] }}
boundary = "{boundary}"
pressure = {pressure}
damping = {damping}

[[probe]]
name = "centre"
kind = "node_displacement"
part = "plate"
position = [{c}, {c}, 0.0]

[[probe]]
name = "energy"
kind = "shell_energy"
part = "plate"
"#,
        c = 0.5 * A
    )
}

/// Centre deflection after a ramp over one period of ω_11 and critical damping of that
/// mode for 2.5 periods more: the lag at the ramp's end (≈ w_s/π) decays as
/// (1 + ωt) e^(−ωt), to ≈ 1e-6 of the static answer.
fn static_deflection(n: usize, boundary: &str) -> f64 {
    let w = omega_11();
    let period = 2.0 * PI / w;
    let text = scene(
        n,
        boundary,
        &format!("{{ value = {Q}, history = \"ramp\", ramp_time = {period} }}"),
        2.0 * w,
        3.5 * period,
        period / 10.0,
    );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    sim.run().unwrap();
    let w = common::probe(&sim, "centre.z");
    let (a, b) = (w[w.len() - 2], w[w.len() - 1]);
    // Settled to 2e-4 per 0.1 period: a residual drift well below the 2 % tolerance.
    assert!((a - b).abs() < 2e-4 * b.abs(), "not settled: {a} {b}");
    b
}

/// Simply supported: w0 = 0.0040624 q a⁴/D (Navier). Two supports, both w = 0 with the
/// edge fixed in-plane: "soft" (all rotations free, the scene's simply_supported) and "hard"
/// (also the twist about the edge normal fixed, the Kirchhoff condition ∂w/∂s = 0 the Navier
/// series assumes). Both within 2 % at 16 × 16 and 32 × 32 (the brief's bound). The soft
/// support converges to ≈ +0.7 % above Kirchhoff (the Mindlin twisting boundary layer, a
/// modelling difference, not a discretisation error), so the convergence check uses the hard
/// one: its error must at least halve from 8 × 8 to 16 × 16 (first order or better; the
/// element is second order, but the 16 × 16 error is already at the level of the Mindlin
/// and membrane corrections, ≈ 0.05 %, so the ratio says little beyond that).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn simply_supported_square_plate_static_deflection() {
    let exact = 0.0040624 * Q * A.powi(4) / plate_d();
    for n in [16, 32] {
        let w = static_deflection(n, "simply_supported");
        let e = (w - exact) / exact;
        eprintln!("soft simply supported {n}×{n}: w0 = {w:.6e}, exact {exact:.6e}, error {e:+.4}");
        assert!(e.abs() < 0.02, "soft {n}×{n} error {e:+.4}");
    }
    let errs: Vec<f64> = [8, 16, 32]
        .iter()
        .map(|&n| {
            let w = static_deflection(n, "simply_supported_hard");
            let e = (w - exact) / exact;
            eprintln!("hard simply supported {n}×{n}: w0 = {w:.6e}, error {e:+.5}");
            e
        })
        .collect();
    for (k, e) in errs.iter().enumerate().skip(1) {
        assert!(e.abs() < 0.02, "hard mesh #{k} error {e:+.4}");
    }
    eprintln!(
        "observed order 8→16: {:.2}",
        (errs[0].abs() / errs[1].abs()).log2()
    );
    assert!(errs[1].abs() < 0.5 * errs[0].abs(), "{errs:?}");
}

/// Clamped: w0 = 0.0012655 q a⁴/D, within 2 % at 16 × 16.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn clamped_square_plate_static_deflection() {
    let exact = 0.0012655 * Q * A.powi(4) / plate_d();
    for n in [16, 32] {
        let w = static_deflection(n, "clamped");
        let e = (w - exact) / exact;
        eprintln!("clamped {n}×{n}: w0 = {w:.6e}, exact {exact:.6e}, error {e:+.4}");
        assert!(e.abs() < 0.02, "{n}×{n} error {e:+.4}");
    }
}

/// Suddenly applied pressure, undamped, simply supported: every mode (m, n odd) has
/// ω_mn/ω_11 = (m² + n²)/2 odd, so all peak together at t = π/ω_11 and the centre reaches
/// exactly twice the static deflection. 3 % covers the 16 × 16 static error (< 2 %) and the
/// mesh's dispersion of the higher modes; the peak time may shift by the rotary-inertia
/// scaling (≈ 0.5 %) and the discrete frequency error, within 3 %. Energy balance:
/// |E_kin + E_int + E_hg − W_ext| < 1 % of W_ext, hourglass < 10 % of internal (VALIDATION.md).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn suddenly_applied_pressure_peaks_at_twice_static() {
    let w = omega_11();
    let t_peak = PI / w;
    let text = scene(
        16,
        "simply_supported",
        &format!("{{ value = {Q} }}"),
        0.0,
        1.5 * t_peak,
        t_peak / 400.0,
    );
    let out = common::tempdir();
    let mut sim = common::build(&text, &[], out.path());
    sim.run().unwrap();
    let t = common::probe(&sim, "time");
    let wz = common::probe(&sim, "centre.z");
    let (k, peak) =
        wz.iter().enumerate().fold(
            (0, f64::NEG_INFINITY),
            |b, (i, &v)| if v > b.1 { (i, v) } else { b },
        );
    let exact = 2.0 * 0.0040624 * Q * A.powi(4) / plate_d();
    let e = (peak - exact) / exact;
    let et = (t[k] - t_peak) / t_peak;
    eprintln!(
        "peak {peak:.6e} (2 × static {exact:.6e}, error {e:+.4}) at t = {:.5e} (π/ω {t_peak:.5e}, {et:+.4})",
        t[k]
    );
    assert!(e.abs() < 0.03, "peak error {e:+.4}");
    assert!(et.abs() < 0.03, "peak time error {et:+.4}");

    let ke = common::probe(&sim, "energy.kinetic");
    let ie = common::probe(&sim, "energy.internal");
    let hg = common::probe(&sim, "energy.hourglass");
    let wx = common::probe(&sim, "energy.external_work");
    let wmax = wx.iter().cloned().fold(0.0, f64::max);
    let worst = (0..ke.len())
        .map(|i| (ke[i] + ie[i] + hg[i] - wx[i]).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "energy balance: worst {:.3e} of W_ext {wmax:.3e}; hourglass/internal at the end {:.3e}",
        worst / wmax,
        hg[hg.len() - 1] / ie[ie.len() - 1]
    );
    assert!(worst < 0.01 * wmax, "energy balance {:.3e}", worst / wmax);
    assert!(hg[hg.len() - 1].abs() < 0.1 * ie[ie.len() - 1]);
}

/// A rigid motion (translation plus rotation) of an element in a rotated position gives no
/// strain rate, hence no internal force: 1e-9 of the force a strain rate of |ω| would give
/// (E h L |ω| dt), i.e. round-off.
#[test]
fn rigid_body_motion_gives_no_internal_force() {
    let el = rupture::material::Elastic::new(E, NU).unwrap();
    let sec = Section::new(H, 5, el, 0.1);
    // A distorted quad, rotated 40° about an oblique axis and moved.
    let flat = [
        [0.0, 0.0, 0.0],
        [0.11, 0.01, 0.0],
        [0.12, 0.1, 0.0],
        [-0.01, 0.09, 0.0],
    ];
    let axis = {
        let a = [1.0, 2.0, 0.5];
        let n = a[0] * a[0] + a[1] * a[1] + a[2] * a[2];
        a.map(|c: f64| c / n.sqrt())
    };
    let th = 40f64.to_radians();
    let rot = |p: [f64; 3]| {
        // Rodrigues.
        let k = axis;
        let kxp = element::cross(k, p);
        let kp = element::dot(k, p);
        std::array::from_fn::<f64, 3, _>(|i| {
            p[i] * th.cos() + kxp[i] * th.sin() + k[i] * kp * (1.0 - th.cos())
        })
    };
    let x: [[f64; 3]; 4] = flat.map(|p| {
        let r = rot(p);
        [r[0] + 0.3, r[1] - 0.2, r[2] + 1.0]
    });
    let omega = [3.0, -1.5, 2.0];
    let v0 = [0.7, 0.2, -0.4];
    let c = [0.3, -0.2, 1.0];
    let v = x.map(|p| {
        let r = element::cross(omega, element::sub(p, c));
        [v0[0] + r[0], v0[1] + r[1], v0[2] + r[2]]
    });
    let w = [omega; 4];
    let dt = 1e-5;
    let mut stress = vec![[0.0; 5]; 5];
    let mut hg = [0.0; 5];
    let out = element::update(&sec, &x, &v, &w, dt, &mut stress, &mut hg);
    let scale = E * H * 0.1 * 3.9 * dt;
    let worst = out
        .force
        .iter()
        .flatten()
        .fold(0.0f64, |m, f| m.max(f.abs()));
    assert!(worst < 1e-9 * scale, "force {worst:e} vs scale {scale:e}");
    assert!(out.d_internal.abs() < 1e-12 * scale * 0.1);

    // A free plate translating steadily stays unstrained over many steps.
    let mut part = ShellPart::new(ShellSpec {
        name: "free",
        elastic: el,
        density: RHO,
        thickness: H,
        layers: 5,
        hourglass: 0.1,
        grid: RectangleGrid {
            origin: [0.0; 3],
            size: [0.1, 0.1],
            cells: [4, 4],
        },
        boundary: ShellBoundary::Free,
        pressure: None,
        damping: 0.0,
    });
    let mut timers = Timers::default();
    part.init(&mut timers).unwrap();
    for v in &mut part.v {
        *v = v0;
    }
    let dt = part.stable_dt();
    for _ in 0..200 {
        part.predict(dt);
        part.forces(&mut timers).unwrap();
        part.correct(dt);
    }
    let e = part.energies();
    let ke = 0.5 * RHO * H * 0.01 * element::dot(v0, v0);
    assert!((e[0] - ke).abs() < 1e-12 * ke, "kinetic {} vs {ke}", e[0]);
    assert!(e[1].abs() < 1e-20 * ke && e[2].abs() < 1e-20 * ke, "{e:?}");
}

/// A scene with only a shell part needs no [sph]; wrong references are reported at the key.
#[test]
fn shell_scene_keys_validate() {
    let ok = scene(2, "clamped", "{ value = 1.0 }", 0.0, 1e-4, 1e-5);
    let set: Vec<String> = Vec::new();
    rupture::scene::parse("t.toml", &ok, &set).unwrap();
    let bad = |text: String, want: &str| {
        let e = rupture::scene::parse("t.toml", &text, &set).unwrap_err();
        let s = e.to_string();
        assert!(s.contains(want), "{s}");
    };
    bad(
        ok.replace("part = \"plate\"", "part = \"nope\""),
        "no shell part named `nope`",
    );
    bad(
        ok.replace("thickness = 0.01", "thickness = -0.01"),
        "thickness",
    );
    bad(
        ok.replace("{ value = 1.0 }", "{ value = 1.0, history = \"ramp\" }"),
        "needs ramp_time",
    );
    bad(
        ok.replace("dimension = 3", "dimension = 2"),
        "needs a 3-D scene",
    );
    bad(ok.replace("poisson = 0.3", "poisson = 0.7"), "poisson");
    bad(
        ok.replace("boundary = \"clamped\"", "boundary = \"hinged\""),
        "unknown variant",
    );
}

/// inputs/plate_pressure_elastic.toml reaches its stated deflection (1.692e-5 m) within 2 %
/// (20 × 20 mesh error < 0.5 % plus the ≈ 0.8 % Mindlin correction at a/h = 50), and its
/// VTU frames, listed in the .pvd, open in VTK with one quad per element.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn plate_input_reaches_static_deflection_and_writes_vtu() {
    let out = common::tempdir();
    let mut sim = common::build_file("inputs/plate_pressure_elastic.toml", &[], out.path());
    sim.run().unwrap();
    let w = common::probe(&sim, "centre.z");
    let w0 = *w.last().unwrap();
    let e = (w0 - 1.692e-5) / 1.692e-5;
    eprintln!("input plate: w0 = {w0:.5e}, error {e:+.4}");
    assert!(e.abs() < 0.02, "{e:+.4}");
    let pvd = std::fs::read_to_string(out.path().join("frames.pvd")).unwrap();
    assert!(pvd.contains("plate_000010.vtu"), "{pvd}");
    let script = "import sys, vtkmodules.vtkIOXML as x\n\
                  r = x.vtkXMLUnstructuredGridReader(); r.SetFileName(sys.argv[1]); r.Update()\n\
                  g = r.GetOutput(); cd = g.GetCellData(); pd = g.GetPointData()\n\
                  print(g.GetNumberOfCells(), g.GetNumberOfPoints(), g.GetCellType(0),\n\
                  cd.GetArray('thickness').GetValue(0), pd.GetArray('displacement').GetRange(2)[1])";
    let run = std::process::Command::new("python3")
        .args(["-c", script])
        .arg(out.path().join("plate_000010.vtu"))
        .output()
        .expect("python3 with vtk (run scripts/setup.sh)");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8_lossy(&run.stdout);
    let f: Vec<f64> = text
        .split_whitespace()
        .map(|t| t.parse().unwrap())
        .collect();
    assert_eq!(&f[..3], &[400.0, 441.0, 9.0], "{text}");
    assert_eq!(f[3], 1.0e-3);
    assert!((f[4] - w0).abs() < 1e-3 * w0, "{text}");
}
