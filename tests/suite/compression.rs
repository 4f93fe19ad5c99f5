//! Strong compression under the linear EOS (the membrane-rupture study starts water at 12 %
//! and 190 % compression, 250 MPa and 4 GPa): release stays finite, mass exact, energy bounded.

use super::common;

const RELEASE: &str = r#"
[run]
dimension = 2
end_time = 2.5e-5
cfl = 0.25
output_interval = 5.0e-6
probe_interval = 1.0e-6

[sph]
spacing = 1.0e-3
kernel = "cubic_spline"
smoothing_ratio = 1.3
alpha = 0.5
beta = 1.0
cavitation_pressure = 0.0

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 1450.0

[[part]]
name = "compressed"
kind = "sph"
material = "water"
initial_pressure = 4.0e9
region.box = { min = [0.0, 0.0], max = [0.05, 0.05] }

[[part]]
name = "box"
kind = "walls"
tank = { min = [0.0, 0.0], max = [0.3, 0.3] }

[output]
vtk = false
"#;

/// Elastic energy per unit mass stored by the linear EOS at density ρ:
/// ∫ p/ρ² dρ from ρ0 = c² (ln(ρ/ρ0) + ρ0/ρ − 1).
fn stored_energy(rho: f64, rho0: f64, c: f64) -> f64 {
    c * c * ((rho / rho0).ln() + rho0 / rho - 1.0)
}

/// A compressed block released into empty space in the corner of a closed box: the run
/// finishes without NaN, no particle leaves, mass is exact, and the kinetic energy never
/// exceeds the elastic energy stored at the start (energy is only dissipated: artificial
/// viscosity, cavitation floor at 0). Ended before the fastest particles reach the far walls.
fn release(pressure: f64) {
    let out = common::tempdir();
    let p = format!("part[0].initial_pressure={pressure:e}");
    let mut sim = common::build(RELEASE, &[p.as_str()], out.path());
    sim.run()
        .unwrap_or_else(|e| panic!("release from {pressure:e} Pa: {e}"));
    let (rho0, c) = (1000.0, 1450.0);
    let rho = rho0 + pressure / (c * c);
    let mass = common::global(&sim, "mass");
    // Particle masses never change; the sum is rounded in the current particle order.
    assert!(
        mass.iter().all(|m| (m - mass[0]).abs() <= 1e-12 * mass[0]),
        "mass changed"
    );
    let e0 = mass[0] * stored_energy(rho, rho0, c);
    let ke = common::global(&sim, "kinetic");
    let peak = ke.iter().fold(0.0f64, |a, b| a.max(*b));
    // 1 %: the time-integration error of the energy over the run.
    assert!(
        peak <= 1.01 * e0,
        "kinetic energy {peak:e} J/m exceeds the stored {e0:e} J/m"
    );
    assert!(
        peak > 0.2 * e0,
        "the block hardly moved: {peak:e} of {e0:e} J/m"
    );
    let pmax = common::global(&sim, "max_pressure");
    assert!(pmax.iter().all(|p| p.is_finite()));
    let speed = common::global(&sim, "max_speed");
    assert!(
        speed.iter().all(|v| v.is_finite() && *v < 3.0 * c),
        "speeds {speed:?}"
    );
}

#[test]
fn release_from_12_percent_compression() {
    release(2.5e8);
}

#[test]
fn release_from_190_percent_compression() {
    release(4.0e9);
}

/// A 250 MPa half of a closed box next to water at 1 kPa (shock tube): the shock and the
/// rarefaction cross the box and reflect from its walls; the run finishes with mass exact and
/// every particle inside.
#[test]
fn shock_tube_at_12_percent_compression() {
    let out = common::tempdir();
    let text = RELEASE.replace(
        "[[part]]\nname = \"box\"",
        "[[part]]\nname = \"ambient\"\nkind = \"sph\"\nmaterial = \"water\"\ninitial_pressure = 1.0e3\nregion.box = { min = [0.05, 0.0], max = [0.1, 0.05] }\n\n[[part]]\nname = \"box\"",
    );
    let mut sim = common::build(
        &text,
        &[
            "part[0].initial_pressure=2.5e8",
            "part[2].tank.max=[0.1, 0.05]",
            "run.end_time=1e-4",
        ],
        out.path(),
    );
    sim.run().expect("the shock tube runs");
    let mass = common::global(&sim, "mass");
    assert!(mass.iter().all(|m| (m - mass[0]).abs() <= 1e-12 * mass[0]));
    // The volume the compressed half releases (Σ m/ρ, `volume.<part>`) is the volume the
    // other half gives up: the box is closed and rigid. Each half changes by up to 10 %; the
    // sum stays within 0.3 % of the box (measured 0.16 % at most).
    let (a, b) = (
        common::global(&sim, "volume.compressed"),
        common::global(&sim, "volume.ambient"),
    );
    let half = 0.05 * 0.05;
    let released = a.iter().fold(0.0f64, |m, v| m.max(v / half - 1.0));
    assert!(released > 0.05, "the compressed half released {released}");
    for (va, vb) in a.iter().zip(&b) {
        let sum = (va + vb) / (2.0 * half) - 1.0;
        assert!(sum.abs() < 3e-3, "{va} + {vb} against the box: {sum:+e}");
    }
    let pmax = common::global(&sim, "max_pressure");
    // Reflection at a rigid wall at most doubles the shock's jump (half the initial jump for
    // equal impedances); overshoot of the artificial viscosity stays well within 2×.
    assert!(
        pmax.iter().all(|p| p.is_finite() && *p < 2.0 * 2.5e8),
        "max pressure {pmax:?}"
    );
}

/// A free block of water (3-D, 20³ particles) at its rest density set stretching uniformly,
/// v = ε̇ (x − x_c), ε̇ = 1000 1/s, for 20 µs (2 % strain per axis: the linear EOS alone would
/// put it at −1.2 × 10⁸ Pa). With `cavitation_pressure = 0` the liquid cannot pull: no pressure ever falls
/// below the floor, so no force acts (no viscosity, and the artificial viscosity only acts on
/// approaching pairs), every velocity stays what it was, and the interior follows the
/// kinematics of the uniform stretch, ρ = ρ₀/(1 + ε̇t)³, within 5 % of the density change (the
/// lattice sum Σ V_j r_ij ⊗ ∇W_ij = −I that continuity relies on holds to about 1 % at
/// h/dx = 1.3). Without the floor the same block goes into tension below −10⁷ Pa.
#[test]
fn cavitation_floor_holds_a_stretched_liquid() {
    use rupture::sph::kernel::CubicSpline;
    use rupture::sph::system::System;
    const STRETCHED: &str = r#"
[run]
dimension = 3
end_time = 2.0e-5
cfl = 0.25
output_interval = 1.0e-5
probe_interval = 1.0e-6
domain = { min = [-0.1, -0.1, -0.1], max = [0.15, 0.15, 0.15] }

[sph]
spacing = 2.0e-3
kernel = "cubic_spline"
smoothing_ratio = 1.3
alpha = 0.1
FLOOR

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 1450.0

[[part]]
name = "block"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0, 0.0], max = [0.04, 0.04, 0.04] }

[output]
vtk = false
"#;
    fn block(sim: &rupture::sim::Simulation) -> &System<3, CubicSpline> {
        sim.parts[0]
            .as_any()
            .downcast_ref::<System<3, CubicSpline>>()
            .unwrap()
    }
    let (rate, centre, half) = (1000.0, 0.02, 0.02);
    let run = |floor: &str| -> (f64, f64, f64, f64) {
        let out = common::tempdir();
        let mut sim = common::build(&STRETCHED.replace("FLOOR", floor), &[], out.path());
        {
            let pts = sim.parts[0].contact_points().unwrap();
            for (v, x) in pts.v.iter_mut().zip(pts.x) {
                *v = x.map(|x| rate * (x - centre));
            }
        }
        let v0: Vec<[f64; 3]> = {
            let l = &block(&sim).liquid;
            let mut v = vec![[0.0; 3]; l.len()];
            for (i, &id) in l.id.iter().enumerate() {
                v[id as usize] = l.v[i];
            }
            v
        };
        sim.initialise().unwrap();
        let (mut p_low, mut rho_low) = (f64::INFINITY, f64::INFINITY);
        while sim.time() < 2.0e-5 {
            let dt = sim.dt();
            sim.step_once(dt).unwrap_or_else(|e| panic!("{e}"));
            let l = &block(&sim).liquid;
            p_low = l.p.iter().fold(p_low, |a, &b| a.min(b));
            rho_low = l.rho.iter().fold(rho_low, |a, &b| a.min(b));
        }
        let t = sim.time();
        let l = &block(&sim).liquid;
        // Velocity change (relative to the edge speed) and the interior density error
        // relative to the density change of the uniform stretch.
        let mut dv: f64 = 0.0;
        for (i, &id) in l.id.iter().enumerate() {
            let w = v0[id as usize];
            dv = (0..3).fold(dv, |d, k| d.max((l.v[i][k] - w[k]).abs()));
        }
        let stretch = 1.0 + rate * t;
        let exact = 1000.0 / stretch.powi(3);
        let inner = (half - 4.0 * 1.3 * 2.0e-3) * stretch;
        let mut err: f64 = 0.0;
        let mut n = 0;
        for (x, rho) in l.x.iter().zip(&l.rho) {
            if x.iter().all(|x| (x - centre).abs() < inner) {
                err = err.max((rho - exact).abs() / (1000.0 - exact));
                n += 1;
            }
        }
        assert!(n > 500, "{n} interior particles");
        (p_low, rho_low, dv / (rate * half), err)
    };
    let (p_low, rho_low, dv, err) = run("cavitation_pressure = 0.0");
    assert!(p_low >= 0.0, "pressure {p_low:e} Pa below the floor");
    assert!(rho_low > 0.0, "density {rho_low}");
    assert!(dv < 1e-12, "velocities changed by {dv:e} of the edge speed");
    assert!(err < 0.05, "interior density off by {err} of its change");
    let (p_free, _, dv_free, _) = run("");
    assert!(p_free < -1e7, "no tension without the floor: {p_free:e} Pa");
    assert!(
        dv_free > 1e-3,
        "tension should slow the stretch: {dv_free:e}"
    );
}

/// A piston closing a box of liquid at a known rate: the liquid's volume Σ m/ρ (the
/// `volume.<part>` column of `globals.csv`) is the box's volume below the piston, and the
/// mean pressure the linear EOS gives for that compression, ρ0 c² (V0/V − 1).
///
/// 2-D, 5 × 5 cm of liquid (c = 50 m/s, so that 10 % compression takes 0.28 MPa and a few
/// hundred steps) in a tank of dummy walls open at the top, closed there by a piston block
/// moving down at 0.5 m/s (Mach 0.01: the liquid follows it quasi-statically, the acoustic
/// transient of its start is a density jump of v/c = 1 %) until it has swept 10 % of the box.
#[test]
fn the_liquid_volume_follows_a_closing_piston() {
    const PISTON: &str = r#"
[run]
dimension = 2
end_time = 1.0e-2
cfl = 0.25
output_interval = 1.0e-2
probe_interval = 5.0e-4

[sph]
spacing = 1.0e-3
kernel = "wendland_c2"
smoothing_ratio = 1.3
alpha = 0.1
density_diffusion = 0.1

[[material]]
name = "water"
kind = "liquid"
density = 1000.0
sound_speed = 50.0

[[part]]
name = "water"
kind = "sph"
material = "water"
region.box = { min = [0.0, 0.0], max = [0.05, 0.05] }

[[part]]
name = "box"
kind = "walls"
tank = { min = [0.0, 0.0], max = [0.05, 0.06] }
open = ["+y"]

[[part]]
name = "piston"
kind = "walls"
block = { min = [0.0, 0.05], max = [0.05, 0.053] }
velocity = [0.0, -0.5]

[output]
vtk = false
"#;
    let out = common::tempdir();
    let mut sim = common::build(PISTON, &[], out.path());
    sim.run().unwrap_or_else(|e| panic!("{e}"));
    let (rho0, c, width, height, speed) = (1000.0, 50.0, 0.05, 0.05, 0.5);
    let time = common::global(&sim, "time");
    let volume = common::global(&sim, "volume.water");
    let v0 = width * height;
    // The lattice fills the box exactly: N dx² at the start.
    assert!((volume[0] / v0 - 1.0).abs() < 1e-12, "{}", volume[0]);
    let l = &sim.parts[0]
        .as_any()
        .downcast_ref::<rupture::sph::system::System<2, rupture::sph::kernel::WendlandC2>>()
        .unwrap()
        .liquid;
    let mut worst: f64 = 0.0;
    for (t, v) in time.iter().zip(&volume) {
        let swept = width * speed * t;
        worst = worst.max((v - (v0 - swept)).abs() / (width * speed * time.last().unwrap()));
    }
    let t_end = *time.last().unwrap();
    let v_end = *volume.last().unwrap();
    let v_box = v0 - width * speed * t_end;
    let p_eos = rho0 * c * c * (v0 / v_box - 1.0);
    let p_mean = l.p.iter().sum::<f64>() / l.p.len() as f64;
    eprintln!(
        "piston: V/V_box {:.5}, worst volume error {:.4} of the swept volume, p̄ {:.1} Pa against the EOS's {:.1} Pa",
        v_end / v_box,
        worst,
        p_mean,
        p_eos
    );
    // The liquid's volume falls at 0.95 of the piston's rate from the first millisecond on
    // (measured 4.4–5.1 % of the swept volume, 0.5 % of the box at the end): next to the
    // moving dummy wall the continuity sum sees less than the wall's whole normal velocity,
    // so the liquid is compressed a little less than the box. 6 % of the swept volume bounds
    // it; the mean pressure is then 5 % below the EOS's for the box's volume (measured 4.9 %).
    assert!(worst < 0.06, "volume error {worst} of the swept volume");
    assert!(
        (v_end / v_box - 1.0).abs() < 6e-3,
        "{v_end} against {v_box}"
    );
    assert!(
        (p_mean / p_eos - 1.0).abs() < 0.06,
        "{p_mean} against {p_eos}"
    );
}

/// A cavitated liquid at rest: its continuity density, a few % of ρ0 where the pressure lies
/// on the floor (the spray ahead of a GPa jet), alternates between two values from particle to
/// particle at lattice spacing. Nothing moves (no pressure, no velocity), so only the density
/// diffusion acts, and a diffusion obeys the maximum principle: every density stays between the
/// two initial values and the contrast decays. With the neighbours' volumes m/ρ (33 to 67
/// lattice cells here) its explicit number would be 4–7 on the acoustic step and the densities
/// would overshoot through zero within a few steps; a particle below the floor's density counts
/// with its volume at that density (here ρ0: the floor is at 0 Pa), which gives the number of
/// the liquid (docs/sph.md, "Cavitated particles' volumes"). With one c0 and equal volumes the
/// pair terms cancel in Σ m ρ, so the mean density is kept as well.
#[test]
fn density_diffusion_keeps_a_cavitated_spray_positive() {
    let (low, high, dx) = (15.0, 30.0, 2.0e-3);
    let out = common::tempdir();
    let mut sim = common::build(
        common::WATER_BLOCK,
        &["sph.density_diffusion=0.1", "sph.cavitation_pressure=0.0"],
        out.path(),
    );
    common::set_block_densities(&mut sim, |x| {
        let parity: i64 = x.iter().map(|x| (x / dx).floor() as i64).sum();
        if parity % 2 == 0 { low } else { high }
    });
    sim.initialise().unwrap();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut steps = 0;
    let (contrast, mean) = loop {
        let dt = sim.dt();
        sim.step_once(dt)
            .unwrap_or_else(|e| panic!("step {steps}: {e}"));
        steps += 1;
        let l = &common::water_block(&mut sim).liquid;
        let (a, b) = l
            .rho
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
                (a.min(r), b.max(r))
            });
        (lo, hi) = (lo.min(a), hi.max(b));
        if steps == 200 {
            break (b - a, l.rho.iter().sum::<f64>() / l.len() as f64);
        }
    };
    eprintln!(
        "spray: densities within {lo:.4}..{hi:.4} kg/m³ over {steps} steps (from {low}..{high}), contrast at the end {contrast:.3e}, mean {mean:.3}, t = {:.3e} s",
        sim.time()
    );
    // The maximum principle, to round-off of the sums.
    assert!(lo >= low * (1.0 - 1e-9), "density fell to {lo}");
    let mean0 = 0.5 * (low + high);
    assert!(
        (mean / mean0 - 1.0).abs() < 1e-9,
        "mean density {mean} from {mean0}"
    );
    assert!(hi <= high * (1.0 + 1e-9), "density rose to {hi}");
    assert!(
        contrast < 0.1 * (high - low),
        "contrast {contrast} after {steps} steps"
    );
}

/// A cavitated clump (the jets' failure): water particles back at the liquid's lattice spacing
/// whose continuity densities stayed at 1 % of ρ0 (the floor at 0 Pa), compressed uniformly,
/// v = −ε̇ (x − x_c). The particles' arrangement compresses at Dρ/ρ = 3ε̇ whatever their
/// densities, and the continuity with the neighbours' volumes taken at the floor's density
/// gives that at the interior particles (within 3 %: the lattice's first-moment error of the
/// kernel at h/dx = 1.3); with V_j = m_j/ρ_j it would be 100 times that, which drove the jets'
/// densities through zero (docs/sph.md, "Cavitated particles' volumes").
#[test]
fn a_cavitated_clump_compresses_at_its_particles_rate() {
    let (rho, rate, centre, reach) = (10.0, 100.0, 0.012, 2.0 * 1.3 * 2.0e-3);
    let out = common::tempdir();
    let mut sim = common::build(
        common::WATER_BLOCK,
        &[
            "sph.density_diffusion=0.1",
            "sph.cavitation_pressure=0.0",
            "part.0.region.box.max=[0.024, 0.024, 0.024]",
        ],
        out.path(),
    );
    {
        let l = &mut common::water_block(&mut sim).liquid;
        for i in 0..l.len() {
            l.rho[i] = rho;
            l.rhop[i] = rho;
            l.v[i] = l.x[i].map(|x| -rate * (x - centre));
        }
    }
    sim.initialise().unwrap();
    let l = &common::water_block(&mut sim).liquid;
    let interior: Vec<f64> = (0..l.len())
        .filter(|&i| l.x[i].iter().all(|&x| (x - centre).abs() < centre - reach))
        .map(|i| l.drho[i] / l.rho[i] / (3.0 * rate))
        .collect();
    let (lo, hi) = interior
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &r| {
            (a.min(r), b.max(r))
        });
    eprintln!(
        "clump: Dρ/ρ over 3ε̇ at {} interior particles within {lo:.4}..{hi:.4}",
        interior.len()
    );
    assert!(interior.len() >= 27);
    assert!(lo > 0.97 && hi < 1.03, "{lo}..{hi}");
}

/// A negative `cavitation_pressure` (a liquid that holds tension down to −1 MPa): a cavitated
/// particle keeps the floor's pressure, and its p/ρ² in the momentum equation is taken at the
/// floor's density, as its volume is (docs/sph.md, "Cavitated particles' volumes"). A spray
/// far below the floor (densities 15 and 30 kg/m³ alternating on water's 2 mm lattice, at rest)
/// then pulls on its neighbours exactly as the liquid just below the floor does: every
/// acceleration is the same to the bit, and so is the step (5.12e5 m/s² at the block's
/// corners). With its own density in p/ρ² the spray pulled with (ρ_floor/ρ)² = 1100–4400
/// times the liquid's tension: 1.83e9 m/s² (a direct sum over the same lattice, which gives
/// the liquid's 5.12e5 to four digits), 550 m/s gained in one step, the continuity's failure
/// of the floor at 0 Pa again.
#[test]
fn a_cavitated_spray_pulls_as_the_liquid_at_a_negative_floor() {
    let (p_min, rho0, c0, dx) = (-1.0e6, 1000.0, 1450.0, 2.0e-3);
    let rho_floor = rho0 + p_min / (c0 * c0);
    // Accelerations (by particle id), the step and the least pressure of the block at rest
    // with densities `rho(x)`.
    let at_rest = |rho: &dyn Fn(&[f64; 3]) -> f64| {
        let out = common::tempdir();
        let mut sim = common::build(
            common::WATER_BLOCK,
            &["sph.cavitation_pressure=-1.0e6"],
            out.path(),
        );
        common::set_block_densities(&mut sim, rho);
        sim.initialise().unwrap();
        let dt = sim.dt();
        let l = &common::water_block(&mut sim).liquid;
        let mut a = vec![[0.0; 3]; l.len()];
        for (i, &id) in l.id.iter().enumerate() {
            a[id as usize] = l.a[i];
        }
        let p = l.p.iter().fold(f64::INFINITY, |m, &p| m.min(p));
        (a, dt, p)
    };
    let norm = |a: &[[f64; 3]]| {
        a.iter()
            .map(|a| a.iter().map(|x| x * x).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
    };
    // The liquid just below the floor: the floor's pressure, its own density within 1e-12.
    let (a_liquid, dt_liquid, p_liquid) = at_rest(&|_| rho_floor * (1.0 - 1e-12));
    let spray = |x: &[f64; 3]| {
        let parity: i64 = x.iter().map(|x| (x / dx).floor() as i64).sum();
        if parity % 2 == 0 { 15.0 } else { 30.0 }
    };
    let (a_spray, dt_spray, p_spray) = at_rest(&spray);
    let (n_liquid, n_spray) = (norm(&a_liquid), norm(&a_spray));
    eprintln!(
        "floor {p_min:e} Pa (ρ_floor {rho_floor:.4}): largest acceleration {n_liquid:.4e} m/s² in the liquid, {n_spray:.4e} in the spray; step {dt_liquid:.4e} s, {dt_spray:.4e} s"
    );
    assert_eq!(
        (p_liquid, p_spray),
        (p_min, p_min),
        "pressures at the floor"
    );
    // The tension at the block's faces pulls it together.
    assert!(n_liquid > 0.0, "no tension in the liquid at the floor");
    assert!(
        a_spray == a_liquid,
        "the spray pulls with {n_spray:e} m/s², the liquid at the floor with {n_liquid:e}"
    );
    assert_eq!(dt_spray, dt_liquid, "the spray's step");
}
