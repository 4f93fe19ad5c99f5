//! Stability of the explicit traction coupling of the peridynamic bed (`BedCoupling`): a thin,
//! unbreakable bed at the erosion case's density ratio under a quiescent fluid, its free
//! particles started with a small velocity, in a short periodic box. The bed's kinetic energy
//! either stays bounded (it rings, the fluid and the forcing damp it) or grows exponentially;
//! the growth rate against ρ_s/ρ_f, E, Δt, the forcing passes and the probe length tells the
//! candidate causes apart (docs/ibm.md, "Coupling stability").

use rupture::grid::bed_coupling::{BedCoupling, BedIntegrator, BedLoad};
use rupture::grid::{Boundaries, Config, Fluid, Forcing, Wall, YBoundary};
use rupture::peri::bed::{Bed, BedSpec};
use rupture::peri::{Pmb, Quadrature};

const NO_SLIP: Wall = Wall::NoSlip([0.0, 0.0]);

/// One reproducer run.
#[derive(Clone, Copy, Debug)]
struct Case {
    /// ρ_s/ρ_f (ρ_f = 1 kg/m³).
    ratio: f64,
    /// E/(ρ_f U_b²) with U_b = 1 m/s.
    young: f64,
    dt: f64,
    /// Simulated time [s].
    end: f64,
    iterations: usize,
    /// Probe length over Δx.
    probe: f64,
    hold: bool,
    /// The bed's mass-proportional damping [1/s] (the `ibm` key `bed_damping`).
    damping: f64,
    load: BedLoad,
    integrator: BedIntegrator,
    /// The Verlet bed's fluid steps per force pass.
    interval: usize,
}

/// The erosion case's coarse cell (Δ = H/24, H = 2 m) and its fluid (ν = U_b H/4500), a box of
/// 24 × 8 × 16 cells (2 × 0.67 × 1.33 m, no-slip top and bottom, periodic x and y) over a bed of
/// 24 × 8 × 5 particles of the grid spacing, 3 fixed (the coarse case's bed): the free two
/// layers are 0.083 H thick.
const DX: f64 = 1.0 / 12.0;
const CELLS: [usize; 3] = [24, 8, 16];

impl Case {
    fn seed() -> Self {
        Case {
            ratio: 5.0,
            young: 0.2,
            dt: 0.02,
            end: 6.0,
            iterations: 3,
            probe: 2.0,
            hold: true,
            damping: 0.0,
            load: BedLoad::Probe,
            integrator: BedIntegrator::Rk3,
            interval: 1,
        }
    }
}

/// What a run measured: the bed's kinetic energy, its largest value in each 0.25 s (the bed
/// rings: the envelope, not the phase), and the exponential growth rate of that envelope over
/// the second half of the run [1/s] (a least-squares slope of its logarithm).
struct Growth {
    energy: Vec<(f64, f64)>,
    rate: f64,
    bed_dt: f64,
}

impl Growth {
    /// The largest kinetic energy sampled after time `t`.
    fn largest_after(&self, t: f64) -> f64 {
        self.energy
            .iter()
            .filter(|e| e.0 > t)
            .map(|e| e.1)
            .fold(0.0, f64::max)
    }
}

fn run(c: Case) -> Growth {
    let cells = CELLS;
    let lz = cells[2] as f64 * DX;
    let mut f = Fluid::new(Config {
        cells,
        length: [cells[0] as f64 * DX, cells[1] as f64 * DX, lz],
        stretching: 0.0,
        nu: 2.0 / 4500.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [NO_SLIP, NO_SLIP],
        },
        forcing: Forcing::None,
        cfl: 0.9,
    });
    f.set_velocity(|_| [0.0; 3]);
    let horizon = 3.0 * DX;
    let mut bed = Bed::new(BedSpec {
        cells: [cells[0], cells[1], 5],
        spacing: DX,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: 3,
        material: Pmb::solid_3d_from_youngs(c.young, 1.0, horizon, c.ratio).unbreakable(),
        periodic: [true; 2],
        quadrature: Quadrature::Full,
    })
    .unwrap();
    // A deterministic, broadband start: every free particle gets 1e-3 U_b in a hashed
    // direction, so every mode of the bed is seeded.
    let fixed = bed.fixed();
    for i in fixed..bed.len() {
        let h = |k: u64| {
            let x = (i as u64 * 3 + k).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
            x as f64 / (1u64 << 53) as f64 - 0.5
        };
        bed.v[i] = [h(0), h(1), h(2)].map(|q| 2e-3 * q);
    }
    let mut cp = BedCoupling::new(&f, &bed, c.iterations, 1.0).unwrap();
    cp.probe_length = c.probe * DX;
    // The scene's default retraction (0.3Δx).
    cp.retraction = 0.3 * DX;
    bed.damping = c.damping;
    cp.hold_interior = c.hold;
    cp.load = c.load;
    cp.integrator = c.integrator;
    cp.interval = c.interval;
    cp.set_interior(&bed);
    cp.measure_inside(&f, &bed);
    let steps = (c.end / c.dt).round() as usize;
    let every = (0.25 / c.dt).round().max(1.0) as usize;
    let mut energy = vec![(0.0, bed.kinetic_energy())];
    let mut peak: f64 = 0.0;
    for n in 1..=steps {
        cp.step(&mut f, &mut bed, c.dt);
        let e = bed.kinetic_energy();
        peak = if e.is_finite() { peak.max(e) } else { e };
        if n % every == 0 {
            energy.push((n as f64 * c.dt, peak));
            peak = 0.0;
            if !e.is_finite() || e > 1e6 {
                break;
            }
        }
    }
    let late: Vec<(f64, f64)> = energy[energy.len() / 2..]
        .iter()
        .map(|&(t, e)| (t, e.max(1e-300).ln()))
        .collect();
    let n = late.len() as f64;
    let (st, se) = late
        .iter()
        .fold((0.0, 0.0), |(a, b), &(t, e)| (a + t, b + e));
    let (mt, me) = (st / n, se / n);
    let (num, den) = late.iter().fold((0.0, 0.0), |(a, b), &(t, e)| {
        (a + (t - mt) * (e - me), b + (t - mt) * (t - mt))
    });
    Growth {
        energy,
        rate: num / den,
        bed_dt: bed.stable_dt(),
    }
}

fn report(label: &str, c: Case) -> f64 {
    let g = run(c);
    let (t, e) = *g.energy.last().unwrap();
    println!(
        "{label:>28}: growth {:+.3} 1/s, KE {:.2e} J at 0 -> {e:.2e} J at t = {t:.2} \
         (bed stable dt {:.3})",
        g.rate, g.energy[0].1, g.bed_dt
    );
    g.rate
}

/// The seed's ratio at Δt = 0.0025 s, where the undamped coupling's per-step amplification
/// beats the fluid's damping (the sweep: the envelope grows at +0.38 1/s, KE 2.3 × KE(0) by
/// t = 4 s): with a bed damping of ζ = 2/s (the erosion case sets 5/s), the envelope decays (the
/// sweep: −1.3 1/s) and its largest value over t in [1, 2] s stays below half the starting
/// energy (the undamped bed's stays near or above KE(0)).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn damped_bed_stays_bounded_at_the_seed_density_ratio() {
    let c = Case {
        dt: 0.0025,
        end: 2.0,
        damping: 2.0,
        ..Case::seed()
    };
    let g = run(c);
    let e0 = g.energy[0].1;
    let late = g.largest_after(1.0);
    println!(
        "damped bed: KE(0) = {e0:.2e} J, largest over [1, 2] s {:.3} KE(0), envelope rate {:+.2} 1/s",
        late / e0,
        g.rate
    );
    assert!(
        late <= 0.5 * e0,
        "the damped bed kept its energy: {late:.2e} J"
    );
    assert!(
        g.rate < 0.0,
        "the damped bed's envelope grows at {:+.2} 1/s",
        g.rate
    );
}

/// The damping leaves the static answer alone: a periodic bed of 8 × 8 × 7 particles (3 fixed,
/// the seed's E and ρ_s, Δs = H/24) under a steady shear traction on its top layer settles to the
/// same displacements with ζ = 0.6 and 1.5/s (to 1e-9 of the top's, after 150 s, many decay
/// times of its slowest mode, ω ≈ 0.6 rad/s), and to the simple-shear estimate τ h/μ (h the
/// free height) within the lattice's surface effects (a factor 2).
#[test]
fn damping_leaves_the_static_answer_alone() {
    let settle = |zeta: f64| {
        let mut bed = Bed::new(BedSpec {
            cells: [8, 8, 7],
            spacing: DX,
            origin: [0.0; 3],
            horizon_ratio: 3.0,
            fixed_layers: 3,
            material: Pmb::solid_3d_from_youngs(0.2, 1.0, 3.0 * DX, 5.0).unbreakable(),
            periodic: [true; 2],
            quadrature: Quadrature::Full,
        })
        .unwrap();
        bed.damping = zeta;
        let tau = 1e-4;
        for i in 6 * 64..7 * 64 {
            bed.body_force[i] = [tau / DX, 0.0, 0.0];
        }
        let dt = 0.9 * bed.stable_dt();
        for _ in 0..(150.0 / dt).ceil() as usize {
            bed.step(dt);
        }
        let top = (6 * 64..7 * 64).map(|i| bed.u[i][0]).sum::<f64>() / 64.0;
        (bed.u, top, tau * 4.0 * DX / (0.4 * 0.2))
    };
    let (a, top, estimate) = settle(0.6);
    let (b, _, _) = settle(1.5);
    let diff = a
        .iter()
        .zip(&b)
        .flat_map(|(p, q)| (0..3).map(move |r| (p[r] - q[r]).abs()))
        .fold(0.0, f64::max);
    println!(
        "damped static shear: top x displacement {top:.4e} (estimate {estimate:.4e}), largest \
         difference between ζ = 0.6 and 1.5/s {:.2e} of it",
        diff / top
    );
    assert!(diff <= 1e-9 * top, "the damping changed the static answer");
    assert!(top > 0.5 * estimate && top < 2.0 * estimate);
}

/// The load by the forcing (the default), undamped, at the seed's ratio and the step where
/// the probed traction's coupling grows (Δt = 0.0025 s): the envelope's largest value over
/// t in [1, 2] s stays below half the starting energy (measured 0.24 KE(0)); the probed
/// traction's, the same box and step, stays near KE(0) (0.87) and grows (the sweep: +0.38 1/s
/// to t = 4 s), so the bound tells the two apart. The coarse erosion case's unbreakable bed
/// stays bounded undamped to t = 40 with this load (docs/ibm.md, "The load by the forcing").
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn forcing_load_stays_bounded_undamped() {
    let g = run(Case {
        dt: 0.0025,
        end: 2.0,
        load: BedLoad::Forcing,
        ..Case::seed()
    });
    let e0 = g.energy[0].1;
    let late = g.largest_after(1.0);
    println!(
        "forcing load, undamped: KE(0) = {e0:.2e} J, largest over [1, 2] s {:.3} KE(0), \
         envelope rate {:+.2} 1/s",
        late / e0,
        g.rate
    );
    assert!(
        late <= 0.5 * e0,
        "the undamped bed kept its energy: {late:.2e} J"
    );
}

/// The same box, step and load with the bed advanced by velocity Verlet over the fluid's step
/// (one bond-force pass per step, the load's kicks and the drift in each sub-stage): no energy
/// is created either, the envelope over t in [1, 2] s stays below half the starting energy
/// (the bound of the RK3 bed, which measures 0.24 KE(0)).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn verlet_bed_loses_energy_undamped() {
    let g = run(Case {
        dt: 0.0025,
        end: 2.0,
        load: BedLoad::Forcing,
        integrator: BedIntegrator::Verlet,
        ..Case::seed()
    });
    let e0 = g.energy[0].1;
    let late = g.largest_after(1.0);
    println!(
        "forcing load, Verlet bed, undamped: KE(0) = {e0:.2e} J, largest over [1, 2] s {:.3} \
         KE(0), envelope rate {:+.2} 1/s",
        late / e0,
        g.rate
    );
    assert!(
        late <= 0.5 * e0,
        "the undamped Verlet bed kept its energy: {late:.2e} J"
    );
}

/// The box with the Verlet bed's force pass every 4 fluid steps (`bed_interval = 4`), undamped:
/// no energy is created between force passes either. At the step of the test above (the
/// cycle K = 0.01 s, ω_max K = 0.055) and at the erosion case's ratio of steps (the fluid's
/// step 1/5.4 of the bed's bound 2/ω_max there; Δt = 0.066 s, K = 0.27 s, ω_max K = 1.46,
/// 0.74 of the bound), the envelope over t in [1, 2] s stays below half the starting energy
/// (the bound of the tests above). At the larger step the fluid's viscous and forcing damping
/// act over longer steps, so it is a check of stability, not of the same decay.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn verlet_bed_every_4_steps_loses_energy_undamped() {
    for dt in [0.0025, 0.066] {
        let g = run(Case {
            dt,
            end: 2.0,
            load: BedLoad::Forcing,
            integrator: BedIntegrator::Verlet,
            interval: 4,
            ..Case::seed()
        });
        let e0 = g.energy[0].1;
        let late = g.largest_after(1.0);
        println!(
            "forcing load, Verlet bed every 4 steps, dt {dt}: KE(0) = {e0:.2e} J, largest over \
             [1, 2] s {:.3} KE(0), envelope rate {:+.2} 1/s, 4 dt / Verlet bound {:.3}",
            late / e0,
            g.rate,
            4.0 * dt / (g.bed_dt * 2.0 / 3f64.sqrt())
        );
        assert!(
            late <= 0.5 * e0,
            "the undamped Verlet bed kept its energy at dt {dt}: {late:.2e} J"
        );
    }
}

/// The sweep that separates the causes (minutes in release):
/// `cargo test --release bed_stability::coupling_growth_sweep -- --ignored --nocapture`.
#[test]
#[ignore = "sweep, minutes: cargo test --release bed_stability::coupling_growth_sweep -- --ignored --nocapture"]
fn coupling_growth_sweep() {
    let s = Case {
        dt: 0.005,
        end: 4.0,
        ..Case::seed()
    };
    report("seed, dt 0.005", s);
    for dt in [0.02, 0.005, 0.0025, 0.00125] {
        report(
            &format!("forcing load, dt {dt}"),
            Case {
                dt,
                load: BedLoad::Forcing,
                ..s
            },
        );
    }
    for ratio in [1.0, 2.0] {
        report(
            &format!("forcing load, rho_s/rho_f {ratio}"),
            Case {
                ratio,
                load: BedLoad::Forcing,
                ..s
            },
        );
    }
    for dt in [0.02, 0.01, 0.0025] {
        report(&format!("dt {dt}"), Case { dt, ..s });
    }
    for ratio in [2.0, 10.0, 20.0, 50.0] {
        report(&format!("rho_s/rho_f {ratio}"), Case { ratio, ..s });
    }
    for young in [0.05, 0.8] {
        report(&format!("E {young}"), Case { young, ..s });
    }
    for iterations in [1, 6] {
        report(
            &format!("iterations {iterations}"),
            Case { iterations, ..s },
        );
    }
    for probe in [1.0, 3.0] {
        report(&format!("probe {probe} dx"), Case { probe, ..s });
    }
    report("interior free", Case { hold: false, ..s });
    for damping in [0.5, 2.0] {
        report(&format!("damping {damping}"), Case { damping, ..s });
        report(
            &format!("dt 0.0025, damping {damping}"),
            Case {
                damping,
                dt: 0.0025,
                ..s
            },
        );
    }
}
