//! The peridynamic bed on the driver: `[[part]] kind = "bed"` coupled to a grid fluid by
//! `[[interaction]] kind = "ibm"`, its erosion probe, checkpoints and scene errors.

use super::common;
use rupture::grid::bed_coupling::BedCoupling;
use rupture::grid::bed_part::BedPart;
use rupture::grid::part::GridPart;
use rupture::grid::{Boundaries, Config, Fluid, Forcing, Wall, YBoundary};
use rupture::peri::bed::{Bed, BedSpec};
use rupture::peri::{Pmb, Quadrature};
use rupture::sim::Simulation;

/// A bed of 8 × 8 × 5 particles of the grid spacing (3 fixed layers) under a lid moving at
/// 1 m/s 16 cells above the ground, ν = 1 m²/s, ρ_f = 1 kg/m³ (the library's coupled
/// Couette case, `bed_under_couette_flow_coupled`).
const COUETTE: &str = r#"[run]
dimension = 3
end_time = 0.05
output_interval = 0.05
probe_interval = 1e-6

[[material]]
name = "bed"
kind = "peri"
density = 5.0
young = 1e4
fracture_energy = 1.0

[[part]]
name = "fluid"
kind = "grid_fluid"
cells = [8, 8, 16]
size = [0.5, 0.5, 1.0]
viscosity = 1.0
cfl = 0.9
z_walls = [{ kind = "no_slip" }, { kind = "no_slip", velocity = [1.0, 0.0, 0.0] }]

[[part]]
name = "bed"
kind = "bed"
material = "bed"
cells = [8, 8, 5]
spacing = 0.0625

[[interaction]]
kind = "ibm"
between = ["fluid", "bed"]
iterations = 3
fluid_density = 1.0

[[probe]]
name = "erosion"
kind = "erosion"
part = "bed"
window = 0.01

[output]
vtk = false
"#;

fn parts(sim: &Simulation) -> (&GridPart, &BedPart) {
    let f = sim.parts.iter().find_map(|p| p.as_any().downcast_ref());
    let b = sim.parts.iter().find_map(|p| p.as_any().downcast_ref());
    (f.expect("a grid fluid"), b.expect("a bed"))
}

fn bits(v: &[[f64; 3]]) -> Vec<u64> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

/// The library coupling of the `COUETTE` scene: its fluid at rest, its bed and the coupling
/// with the scene's retraction.
fn library_couette() -> (Fluid, Bed, BedCoupling) {
    let dz = 1.0 / 16.0;
    let mut f = Fluid::new(Config {
        cells: [8, 8, 16],
        length: [0.5, 0.5, 1.0],
        stretching: 0.0,
        nu: 1.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [Wall::NoSlip([0.0, 0.0]), Wall::NoSlip([1.0, 0.0])],
        },
        forcing: Forcing::None,
        cfl: 0.9,
    });
    f.set_velocity(|_| [0.0; 3]);
    let bed = Bed::new(BedSpec {
        cells: [8, 8, 5],
        spacing: dz,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: 3,
        material: Pmb::solid_3d_from_youngs(1e4, 1.0, 3.0 * dz, 5.0),
        periodic: [true; 2],
        quadrature: Quadrature::Full,
    })
    .unwrap();
    let mut c = BedCoupling::new(&f, &bed, 3, 1.0).unwrap();
    c.retraction = 0.3 * dz;
    (f, bed, c)
}

/// The driver advances fluid and bed exactly as the library's coupled step does (the same
/// sub-stage order: predict, forcing, projection, probes, bed), step for step to the bit, with
/// the driver's step min(fluid step, 0.9 × the bed's RK3 bound).
#[test]
fn bed_on_the_driver_is_the_library_coupling() {
    let dir = common::tempdir();
    let mut sim = common::build(COUETTE, &[], dir.path());
    sim.initialise().expect("initialise");
    let (mut f, mut bed, mut c) = library_couette();
    assert_eq!(parts(&sim).1.coupling.as_ref().unwrap().markers, c.markers);
    for step in 0..40 {
        let dt = f.stable_dt().min(0.9 * bed.stable_dt());
        assert_eq!(sim.dt().to_bits(), dt.to_bits(), "step {step}");
        sim.step_once(dt).expect("step");
        c.step(&mut f, &mut bed, dt);
    }
    let (gp, bp) = parts(&sim);
    assert_eq!(bits(&bp.bed.u), bits(&bed.u), "bed displacements");
    assert_eq!(bits(&bp.bed.v), bits(&bed.v), "bed velocities");
    let flat = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(flat(&gp.fluid.u), flat(&f.u), "fluid u");
    assert_eq!(flat(&gp.fluid.p), flat(&f.p), "fluid p");
    // The bed moved: the comparison is not one of two beds at rest.
    assert!(bed.u[4 * 64][0] > 0.0);
}

/// A grid fluid alone runs as before: a bed-free scene builds no interaction, and its run is
/// the library fluid's, bit for bit.
#[test]
fn grid_scene_without_a_bed_is_unchanged() {
    let text = COUETTE
        .split("[[part]]\nname = \"bed\"")
        .next()
        .unwrap()
        .to_string()
        + "[output]\nvtk = false\n";
    let dir = common::tempdir();
    let mut sim = common::build(&text, &["run.end_time=0.01"], dir.path());
    assert!(sim.interactions.is_empty());
    sim.run().expect("run");
    let mut f = Fluid::new(Config {
        cells: [8, 8, 16],
        length: [0.5, 0.5, 1.0],
        stretching: 0.0,
        nu: 1.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [Wall::NoSlip([0.0, 0.0]), Wall::NoSlip([1.0, 0.0])],
        },
        forcing: Forcing::None,
        cfl: 0.9,
    });
    f.set_velocity(|_| [0.0; 3]);
    let mut t = 0.0;
    while t < 0.01 * (1.0 - 1e-12) {
        let dt = f.stable_dt().min(0.01 - t);
        f.step(dt);
        t += dt;
    }
    let gp: &GridPart = sim.parts[0].as_any().downcast_ref().expect("grid");
    let flat = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(flat(&gp.fluid.u), flat(&f.u));
}

/// A weak bed (G0 = 1e-9 J/m², s0 = 6.7e-7) under a sheared, Taylor–Green-modulated flow:
/// erosion is forced. The accounting closes: the eroded count is the number of free particles
/// whose every bond is broken (counted here from the bond flags), the bed's volume lost is
/// that count times Δs³, V(t) + eroded volume = V(0), no eroded particle is a marker and each
/// is frozen (zero velocity); the broken fraction is that of the flags; e(t) is the gain of
/// E over the window (probes every step, so E(t − w) is a row of the series; 1e-9 is the
/// round-off of t − (t − w)).
fn weak_bed() -> String {
    COUETTE
        .replace("fracture_energy = 1.0", "fracture_energy = 1e-9")
        .replace(
            "cfl = 0.9\n",
            "cfl = 0.9\ninitial = { kind = \"taylor_green\", amplitude = 5.0 }\n",
        )
}

fn check_accounting(sim: &Simulation) -> usize {
    let (_, bp) = parts(sim);
    let bed = &bp.bed;
    let ds3 = bed.spec.spacing.powi(3);
    let free = bed.len() - bed.fixed();
    let loose = (bed.fixed()..bed.len())
        .filter(|&i| bed.range(i).all(|k| bed.is_broken(k)))
        .count();
    let col = |c: &str| common::probe(sim, &format!("erosion.{c}"));
    let (eroded, lost, volume) = (col("eroded"), col("eroded_volume"), col("bed_volume"));
    let (frac, rate, t) = (
        col("eroded_fraction"),
        col("erosion_rate"),
        common::probe(sim, "time"),
    );
    let last = eroded.len() - 1;
    assert_eq!(
        eroded[last] as usize, loose,
        "eroded count vs loose particles"
    );
    assert_eq!(bp.eroded(), loose);
    let v0 = free as f64 * ds3;
    for k in 0..=last {
        assert!((lost[k] - eroded[k] * ds3).abs() <= 1e-12 * v0, "row {k}");
        assert!((volume[k] + lost[k] - v0).abs() <= 1e-12 * v0, "row {k}");
        assert!((frac[k] - lost[k] / v0).abs() <= 1e-12, "row {k}");
        if k > 0 {
            assert!(eroded[k] >= eroded[k - 1], "erosion undone at row {k}");
        }
        let w = 0.01;
        if t[k] >= w {
            let j = t.partition_point(|&s| s <= t[k] - w) - 1;
            let expect = (frac[k] - frac[j]) / w;
            assert!(
                (rate[k] - expect).abs() <= 1e-9 * expect.abs().max(1.0 / w),
                "row {k}: e = {} vs {expect}",
                rate[k]
            );
        }
    }
    let c = bp.coupling.as_ref().unwrap();
    for i in bed.fixed()..bed.len() {
        if bed.detached[i] {
            assert!(!c.markers.contains(&i), "eroded particle {i} is a marker");
            assert_eq!(bed.v[i], [0.0; 3], "eroded particle {i} moves");
        }
    }
    let broken = col("broken_fraction");
    let flags = bed.broken_count() as f64 / bed.bond_count() as f64;
    assert!(
        (broken[last] - flags).abs() < 1e-15,
        "{} vs {flags}",
        broken[last]
    );
    loose
}

#[test]
fn forced_erosion_accounting_closes() {
    let dir = common::tempdir();
    let mut sim = common::build(&weak_bed(), &[], dir.path());
    let summary = sim.run().expect("run");
    // The coupling's phases reach the run's phase table (run.log), within the wall time.
    let t = &summary.timers;
    for (name, d) in [
        ("IBM forcing", t.ibm_forcing),
        ("normal probes", t.normal_probes),
        ("bed sub-stages", t.bed),
        ("bed surface", t.bed_surface),
    ] {
        assert!(!d.is_zero(), "no {name} time");
    }
    let phases: f64 = t.rows().iter().map(|(_, d)| d.as_secs_f64()).sum();
    assert!(phases <= summary.wall.as_secs_f64(), "phases {phases} s");
    let loose = check_accounting(&sim);
    let col = |c: &str| common::probe(&sim, &format!("erosion.{c}"));
    println!(
        "forced erosion: {} steps, {loose} of {} free particles eroded, broken fraction {:.4}, \
         E = {:.4}, e = {:.4} 1/s, markers {}",
        sim.step_count(),
        5 * 64 - 3 * 64,
        col("broken_fraction").last().unwrap(),
        col("eroded_fraction").last().unwrap(),
        col("erosion_rate").last().unwrap(),
        col("markers").last().unwrap()
    );
    assert!(loose > 0, "nothing eroded: the case does not force erosion");
}

/// A run of the eroding bed stopped at a checkpoint and continued equals the uninterrupted
/// run bit for bit: fluid, bed (displacements, velocities, broken bonds, eroded particles),
/// the surface and markers, the erosion history and every probe row.
#[test]
fn bed_restart_continues_bit_for_bit() {
    let dir = common::tempdir();
    let a_dir = dir.path().join("a");
    let mut a = common::build(&weak_bed(), &["run.checkpoint_interval=0.03"], &a_dir);
    a.run().expect("uninterrupted run");
    let checkpoint = a_dir.join("checkpoint.bin");
    let mut b = common::build(&weak_bed(), &[], &dir.path().join("b"));
    b.restore(&checkpoint).expect("restore");
    assert!(
        b.time() > 0.02 && b.time() < 0.05,
        "restored at {}",
        b.time()
    );
    let eroded_then = parts(&b).1.eroded();
    b.run().expect("continued run");
    assert_eq!(a.step_count(), b.step_count());
    for (pa, pb) in a.parts.iter().zip(&b.parts) {
        assert!(pa.save() == pb.save(), "part {} differs", pa.name());
    }
    let rows = |s: &Simulation| s.probe_series.as_ref().unwrap().rows().to_vec();
    assert_eq!(rows(&a), rows(&b));
    let (ca, cb) = (
        parts(&a).1.coupling.as_ref().unwrap(),
        parts(&b).1.coupling.as_ref().unwrap(),
    );
    assert_eq!(ca.markers, cb.markers);
    println!(
        "restart at t = {:.4}: {eroded_then} eroded then, {} at the end",
        b.time(),
        parts(&b).1.eroded()
    );
}

/// The eroding bed by velocity Verlet with a force pass every 2 fluid steps
/// (`bed_interval = 2`), damped (its accelerations read the velocity, so a restart that
/// re-evaluated them would differ), stopped at a checkpoint in the middle of a cycle and at
/// one at a cycle's end: each continued run equals the uninterrupted one bit for bit (the
/// checkpoint keeps the cycle's place, the opening kick's planned length and the last force
/// pass's accelerations).
#[test]
fn verlet_bed_restart_mid_cycle_continues_bit_for_bit() {
    let set = [
        "interaction[0].bed_integrator=\"verlet\"",
        "interaction[0].bed_interval=2",
        "interaction[0].bed_damping=5.0",
    ];
    let mut places = Vec::new();
    for every in ["0.03", "0.0305"] {
        let dir = common::tempdir();
        let a_dir = dir.path().join("a");
        let interval = format!("run.checkpoint_interval={every}");
        let with: Vec<&str> = set.iter().copied().chain([interval.as_str()]).collect();
        let mut a = common::build(&weak_bed(), &with, &a_dir);
        a.run().expect("uninterrupted run");
        let mut b = common::build(&weak_bed(), &set, &dir.path().join("b"));
        b.restore(&a_dir.join("checkpoint.bin")).expect("restore");
        let place = parts(&b).1.coupling.as_ref().unwrap().cycle.steps;
        places.push(place);
        let eroded_then = parts(&b).1.eroded();
        b.run().expect("continued run");
        assert_eq!(a.step_count(), b.step_count());
        for (pa, pb) in a.parts.iter().zip(&b.parts) {
            assert!(pa.save() == pb.save(), "part {} differs", pa.name());
        }
        let rows = |s: &Simulation| s.probe_series.as_ref().unwrap().rows().to_vec();
        assert_eq!(rows(&a), rows(&b));
        println!(
            "restart at step {} of its cycle: {eroded_then} eroded then, {} at the end",
            place,
            parts(&b).1.eroded()
        );
    }
    places.sort();
    assert_eq!(
        places,
        [0, 1],
        "one restart mid-cycle and one at a cycle's end"
    );
}

fn bed_error(text: &str, overrides: &[&str]) -> rupture::scene::SceneError {
    let set: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    match rupture::scene::parse("bed.toml", text, &set) {
        Err(e) => e,
        Ok(_) => panic!("{overrides:?} was accepted"),
    }
}

/// Bad bed, ibm and erosion keys are refused at the key with a fix, never a panic.
#[test]
fn bad_bed_keys_are_located_errors() {
    let cases: &[(&[&str], &str)] = &[
        (&["part[1].cells=[8, 8]"], "cells"),
        (&["part[1].cells=[8, 0, 5]"], "0 particles"),
        (&["part[1].fixed_layers=5"], "fixed_layers"),
        (&["part[1].horizon=4.5"], "horizon"),
        (&["part[1].cells=[7, 8, 5]"], "periodic bed spans"),
        (
            &[
                "part[1].cells=[4, 8, 5]",
                "part[0].size=[0.25, 0.5, 1.0]",
                "part[0].cells=[4, 8, 16]",
            ],
            "periodic axis",
        ),
        (
            &[
                "part[1].spacing=0.1",
                "part[1].cells=[5, 5, 5]",
                "part[1].periodic=[false, false]",
            ],
            "wider than the fluid",
        ),
        (&["part[1].origin=[0.0, 0.0, 0.7]"], "outside the fluid"),
        (&["part[1].material=\"steel\""], "no material"),
        (&["material[0].poisson=0.3333"], "poisson"),
        (&["interaction[0].iterations=0"], "forcing passes"),
        (&["interaction[0].probe_length=9.0"], "probe_length"),
        (&["interaction[0].fluid_density=-1.0"], "fluid_density"),
        (&["interaction[0].bed_damping=-1.0"], "bed_damping"),
        (&["interaction[0].bed_load=\"implicit\""], "bed_load"),
        (&["interaction[0].bed_interval=0"], "bed_interval = 0"),
        (&["interaction[0].bed_interval=2"], "RK3 bed"),
        (
            &[
                "interaction[0].bed_integrator=\"verlet\"",
                "interaction[0].bed_interval=3",
            ],
            "use bed_interval ≤ 2",
        ),
        (&["interaction[0].between=[\"bed\", \"fluid\"]"], "no fluid"),
        (&["interaction[0].kernel=\"peskin\""], "kernel"),
        (&["part[0].stretching=1.0"], "stretching"),
        (&["probe[0].window=0.0"], "window"),
        (&["probe[0].part=\"fluid\""], "no bed part"),
    ];
    for (set, word) in cases {
        let e = bed_error(COUETTE, set);
        let text = e.to_string();
        assert!(text.contains(word), "{set:?}: {text}");
        assert!(text.starts_with("bed.toml:"), "{set:?}: {text}");
        assert!(
            text.contains("fix:") || text.contains("expected"),
            "{set:?}: {text}"
        );
    }
    // A bed without an ibm interaction.
    let (head, tail) = COUETTE.split_once("[[interaction]]").unwrap();
    let alone = format!("{head}[[probe]]{}", tail.split_once("[[probe]]").unwrap().1);
    let e = rupture::scene::parse("bed.toml", &alone, &[]).expect_err("a bed alone");
    assert!(e.to_string().contains("in no fluid"), "{e}");
    // Located at the line of the offending value in the file.
    let text = COUETTE.replace("iterations = 3", "iterations = 50");
    let e = rupture::scene::parse("bed.toml", &text, &[]).expect_err("50 passes");
    let line = text
        .lines()
        .position(|l| l.starts_with("iterations"))
        .unwrap()
        + 1;
    assert_eq!(e.line, line, "{e}");
}

/// The probed shear on a retracted bed: the coupled Couette bed run to steady state (twice
/// the diffusion time of the gap, 1 s). With the fluid under the markers free
/// (`hold_interior = false`), markers at the particles leave the direct-forcing wall about
/// 0.3Δz above them, so the probe from the particles reads the lid's shear times
/// (l_p − 0.3Δz)/l_p (measured 0.853 without retraction); retracting the markers by
/// Breugem's 0.3Δz puts the wall at the particles and the probe within 2 % of the lid's shear
/// (the issue's tolerance for a probed wall shear). With the interior held (the default) the
/// wall of retracted markers sits about 0.11Δz above the particles (0.105Δz in
/// `held_bed_interior_stops_the_flow_through_the_bed`), so the probe reads
/// (l_p − 0.11Δz)/l_p ≈ 0.945 of the lid's shear: within 8 %, and below the unheld figure.
/// Mean over the 64 markers of the top layer.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn retracted_markers_probe_the_couette_shear() {
    let ratio = |retraction: &str, hold: &str| {
        let dir = common::tempdir();
        let set = [
            "run.end_time=1.0",
            "run.probe_interval=0.1",
            "run.output_interval=1.0",
            retraction,
            hold,
        ];
        let mut sim = common::build(COUETTE, &set, dir.path());
        sim.run().expect("run");
        let (gp, bp) = parts(&sim);
        let c = bp.coupling.as_ref().unwrap();
        let lid = -gp.fluid.wall_shear()[1];
        let probed = c.traction.iter().map(|t| t[0]).sum::<f64>() / c.traction.len() as f64;
        (probed / lid, c.markers.len())
    };
    let free = "interaction[0].hold_interior=false";
    let (bare, n) = ratio("interaction[0].retraction=0.0", free);
    let (retracted, _) = ratio("interaction[0].retraction=0.3", free);
    let (held, _) = ratio(
        "interaction[0].retraction=0.3",
        "interaction[0].hold_interior=true",
    );
    println!(
        "probed shear / lid shear: {bare:.4} at the particles, {retracted:.4} retracted 0.3Δz, \
         {held:.4} retracted with the interior held"
    );
    assert_eq!(n, 64);
    assert!((retracted - 1.0).abs() < 0.02, "retracted {retracted}");
    assert!(
        bare < 0.9,
        "without retraction {bare}: the test would not see the shift"
    );
    assert!((held - 1.0).abs() < 0.08 && held < retracted, "held {held}");
}

/// The wall-stress statistics on a laminar bed (`rupture::grid::wall_stress`): the coupled
/// Couette bed run to steady state (1 s, twice the gap's diffusion time). Every marker of the
/// flat top layer is equivalent by the periodic lattice's symmetry, so the local shear equals
/// its mean: the written PDF of τ_s/⟨τ_s⟩ and of τ_zx/⟨τ_s⟩ is one bin centred on 1 holding
/// every event, τ_zy and τ_zz − ⟨τ_zz⟩ one bin on 0; the probe's largest shear over the
/// mean is 1 within the bin's half width, no event lies above the strength, and the strength
/// column is 2Gs₀ = E s₀/(1 + ν) of the scene's constants.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn couette_bed_wall_stress_pdf_is_a_spike_at_one() {
    use rupture::grid::wall_stress::BIN;
    let dir = common::tempdir();
    let set = [
        "run.end_time=1.0",
        "run.probe_interval=0.1",
        "run.output_interval=0.5",
    ];
    let mut sim = common::build(COUETTE, &set, dir.path());
    sim.run().expect("run");
    let text = std::fs::read_to_string(dir.path().join("bed_wall_stress_000002.csv"))
        .expect("the wall-stress PDF at t = 1");
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "ratio [1],pdf_shear [1],pdf_zx [1],pdf_zy [1],pdf_zz [1]"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let spike = 1.0 / BIN;
    for r in &rows {
        let at = |x: f64| if (r[0] - x).abs() < 1e-9 { spike } else { 0.0 };
        assert_eq!(r[1], at(1.0), "τ_s at {}", r[0]);
        assert_eq!(r[2], at(1.0), "τ_zx at {}", r[0]);
        assert_eq!(r[3], at(0.0), "τ_zy at {}", r[0]);
        assert_eq!(r[4], at(0.0), "τ_zz at {}", r[0]);
    }
    let ratio = common::probe(&sim, "erosion.shear_max_over_mean");
    let last = *ratio.last().unwrap();
    assert!((last - 1.0).abs() < 0.5 * BIN, "max/mean {last}");
    assert_eq!(
        *common::probe(&sim, "erosion.above_strength")
            .last()
            .unwrap(),
        0.0
    );
    // E = 1e4 Pa, G0 = 1 J/m², δ = 3Δs: K = E/1.5, s0 = √(5G0/(9Kδ)).
    let (e, delta) = (1e4_f64, 3.0 / 16.0);
    let s0 = (5.0 / (9.0 * e / 1.5 * delta)).sqrt();
    let strength = *common::probe(&sim, "erosion.strength").last().unwrap();
    assert!(
        (strength / (0.8 * e * s0) - 1.0).abs() < 1e-12,
        "{strength}"
    );
    let mean = *common::probe(&sim, "erosion.shear_mean").last().unwrap();
    assert!(mean > 0.5 && mean < strength, "mean shear {mean}");
}

/// The probes only where read (the load by the forcing: they load nothing, and the frames, the
/// probes, the wall-stress files and the channel statistics are their only readers). A run
/// that records every 0.01 s (one step in five or so) and samples the statistics every 4th
/// step writes the same frames, wall-stress files and statistics as a run that records every
/// step, byte for byte, and the same probe rows at its times, bit for bit (the step sizes do
/// not depend on what is recorded). The statistics read the lower wall of the step before
/// their sample, which the interaction probes on its own.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn lazy_probes_write_what_probing_every_step_writes() {
    let dir = common::tempdir();
    let channel = "\n[[probe]]\nname = \"ch\"\nkind = \"channel\"\npart = \"fluid\"\n";
    let text = format!("{COUETTE}{channel}");
    let run = |probe: &str, name: &str| {
        let out = dir.path().join(name);
        let set = [
            probe,
            "run.output_interval=0.01",
            "output.vtk=true",
            "part[0].statistics={ start = 0.0, every = 4 }",
        ];
        let mut sim = common::build(&text, &set, &out);
        sim.run().expect("run");
        (sim, out)
    };
    let (every, every_dir) = run("run.probe_interval=1e-6", "every");
    let (lazy, lazy_dir) = run("run.probe_interval=0.01", "lazy");
    assert_eq!(every.step_count(), lazy.step_count());
    let rows = |s: &Simulation| s.probe_series.as_ref().unwrap().rows().to_vec();
    let (all, some) = (rows(&every), rows(&lazy));
    assert!(
        some.len() >= 5 && all.len() > 3 * some.len(),
        "{} {}",
        all.len(),
        some.len()
    );
    for r in &some {
        let twin = all.iter().find(|a| a[0] == r[0]);
        assert_eq!(twin, Some(r), "probe row at t = {}", r[0]);
    }
    let shear = common::probe(&lazy, "erosion.shear_mean");
    assert!(
        shear[1..].iter().all(|&s| s > 0.0),
        "unprobed rows: {shear:?}"
    );
    let mut files: Vec<_> = std::fs::read_dir(&every_dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| {
            [".vtp", ".vtr", "wall_stress", "statistics"]
                .iter()
                .any(|k| n.contains(k))
        })
        .collect();
    files.sort();
    assert!(files.len() >= 18, "{files:?}");
    for f in &files {
        let read = |d: &std::path::Path| std::fs::read(d.join(f)).expect(f);
        assert!(read(&every_dir) == read(&lazy_dir), "{f} differs");
    }
}

/// The coupling told that a step's tractions are not read skips its probes and keeps none:
/// fluid and bed advance to the same bits as a coupling that reads every step, the tractions
/// of the steps read are the same bits, and after a step not read there are none (a reader
/// that was missed sees no traction rather than a stale one).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn unread_steps_probe_nothing_and_change_nothing() {
    let make = library_couette;
    let (mut fa, mut ba, mut ca) = make();
    let (mut fb, mut bb, mut cb) = make();
    let dt = fa.stable_dt().min(0.9 * ba.stable_dt());
    for step in 0..20 {
        let read = step % 3 == 2;
        cb.tractions_read = read;
        ca.step(&mut fa, &mut ba, dt);
        cb.step(&mut fb, &mut bb, dt);
        assert!(
            cb.tractions_read,
            "step {step}: back to read after the step"
        );
        if read {
            assert_eq!(bits(&ca.traction), bits(&cb.traction), "step {step}");
            assert_eq!(cb.traction.len(), 64);
        } else {
            assert!(cb.traction.is_empty(), "step {step}");
        }
    }
    assert_eq!(bits(&ba.u), bits(&bb.u), "bed displacements");
    assert_eq!(bits(&ba.v), bits(&bb.v), "bed velocities");
    let flat = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(flat(&fa.u), flat(&fb.u), "fluid u");
    assert_eq!(flat(&fa.p), flat(&fb.p), "fluid p");
    assert!(ca.traction.iter().any(|t| t[0] > 0.0), "the lid's shear");
}

/// A failure frame shows the tractions even after a step that did not read them: the
/// driver's `before_failure` lets the ibm interaction probe them at the current state
/// (otherwise the frame's `traction` would be zeros). Against the library coupling reading
/// every step: the probes then move with the markers' velocities at the last sub-stage's
/// start, the failure's with the particles' at its end; the bed's velocity is a small part
/// of the lid's 1 m/s at the tip, so the mean shear agrees within 2 %.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn failure_frame_after_an_unread_step_shows_the_tractions() {
    let dir = common::tempdir();
    let mut sim = common::build(COUETTE, &[], dir.path());
    sim.initialise().expect("initialise");
    let (mut f, mut bed, mut c) = library_couette();
    for _ in 0..10 {
        let dt = f.stable_dt().min(0.9 * bed.stable_dt());
        for p in &mut sim.parts {
            p.before_step(false);
        }
        sim.step_once(dt).expect("step");
        c.step(&mut f, &mut bed, dt);
    }
    let unread = |sim: &Simulation| parts(sim).1.coupling.as_ref().unwrap().traction.clone();
    assert!(unread(&sim).is_empty(), "an unread step probes nothing");
    for i in &mut sim.interactions {
        i.before_failure(&mut sim.parts);
    }
    let probed = unread(&sim);
    assert_eq!(probed.len(), c.traction.len());
    let mean = |t: &[[f64; 3]]| t.iter().map(|t| t[0]).sum::<f64>() / t.len() as f64;
    let (a, b) = (mean(&probed), mean(&c.traction));
    println!("mean shear: failure probe {a:.6e} Pa, read step {b:.6e} Pa");
    assert!(b > 0.0 && (a - b).abs() <= 0.02 * b, "{a} against {b}");
    // A second call keeps what was probed.
    for i in &mut sim.interactions {
        i.before_failure(&mut sim.parts);
    }
    assert_eq!(bits(&unread(&sim)), bits(&probed));
}
