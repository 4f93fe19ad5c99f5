//! Discs in a lattice Boltzmann fluid by partially saturated nodes: no spurious force at
//! rest, and the permeability of a periodic square array of fixed discs (convergence with
//! resolution, drag against the driving force).

use rupture::dem::{Assembly, ContactLaw, FluidCoupling};
use rupture::lbm::{CollisionModel, Faces, Lattice, LatticeUnits, Psm};

/// A disc at rest in water at rest, off the lattice nodes (fractional cells all round):
/// the partially saturated collision sees f = f^eq(ρ, 0) with u_s = 0, so its solid term
/// vanishes up to round-off. Asserted: the fluid force stays below 1e-12 of the pressure
/// force ρ c_s² (Δx/Δt)² · 2r on the disc and the disc does not move.
#[test]
fn lbm_dem_disc_at_rest_in_fluid_at_rest_stays_at_rest() {
    let units = LatticeUnits::from_tau(1e-6, 1e-4, 0.8, 1000.0);
    let mut lat = Lattice::new(40, 40, Faces::PERIODIC, CollisionModel::default_for(0.8)).unwrap();
    let r = 8.3e-4;
    let x0 = [2.03e-3, 1.97e-3];
    let law = ContactLaw {
        kn: 1e4,
        ks: 1e4,
        friction: 0.5,
        damping: 0.0,
    };
    let mut asm = Assembly::new(vec![x0], vec![r], 2650.0, law);
    let mut coupling = FluidCoupling::new(units, [0.0, 0.0], 1.0, 8);
    let pressure_force = units.pressure() / 3.0 * 2.0 * r;
    for _ in 0..200 {
        coupling.advance(&mut asm, &mut lat);
        let f = asm.external[0];
        assert!(
            f[0].hypot(f[1]) < 1e-12 * pressure_force,
            "spurious force {f:?} N/m against {pressure_force:e} N/m"
        );
    }
    assert!(
        lat.geo
            .psm
            .as_ref()
            .unwrap()
            .fraction
            .iter()
            .any(|&e| e > 0.0 && e < 1.0)
    );
    assert!((asm.x[0][0] - x0[0]).abs() < 1e-15 && (asm.x[0][1] - x0[1]).abs() < 1e-15);
}

/// Steady flow through a periodic N × N cell holding one fixed disc of radius 0.3 N (solid
/// fraction 0.283), driven by a body force F along x (TRT, τ = 1). Returns the permeability
/// k = ν ⟨u_x⟩ / F in units of N² (⟨u_x⟩ the superficial velocity, the mean over all nodes),
/// and the drag on the disc over the driving force on the fluid, F Σ (1 − B).
fn disc_array(n: usize) -> (f64, f64) {
    let tau = 1.0;
    let mut lat = Lattice::new(n, n, Faces::PERIODIC, CollisionModel::default_for(tau)).unwrap();
    let c = [n as f64 / 2.0 - 0.5, n as f64 / 2.0 - 0.5];
    let r = 0.3 * n as f64;
    let fraction: Vec<f64> = (0..n * n)
        .map(|k| FluidCoupling::fraction(c, r, k % n, k / n, 8))
        .collect();
    let driven: f64 = fraction.iter().map(|&e| 1.0 - Psm::weight(e, tau)).sum();
    lat.set_psm(Some(Psm {
        fraction,
        velocity: vec![[0.0; 2]; n * n],
    }))
    .unwrap();
    // F n / ν keeps the pore velocity, hence the Mach and Reynolds numbers, the same at every n.
    let nu = (tau - 0.5) / 3.0;
    let force = 1e-4 * nu / n as f64;
    lat.geo.force = [force, 0.0];
    let mean_u = |lat: &Lattice| {
        let (_, u) = lat.fields();
        u.iter().map(|v| v[0]).sum::<f64>() / (n * n) as f64
    };
    let mut last = 0.0;
    for _ in 0..300 {
        for _ in 0..200 {
            lat.step();
        }
        let m = mean_u(&lat);
        if (m - last).abs() < 1e-9 * m.abs() {
            break;
        }
        last = m;
    }
    let drag: f64 = lat.exchange.iter().map(|m| m[0]).sum();
    let k = nu * mean_u(&lat) / force / (n * n) as f64;
    (k, drag / (force * driven))
}

/// At steady state the drag the fluid gives the disc balances the driving force on the
/// fluid, F Σ (1 − B) over the cell (the pressure drop's force on the cell in a
/// body-force-driven periodic array), to 1e-6 (the steady-state tolerance); 16 nodes per cell.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn lbm_dem_disc_array_drag_balances_driving_force() {
    let (k, balance) = disc_array(16);
    assert!(k.is_finite() && k > 0.0);
    assert!(
        (balance - 1.0).abs() < 1e-6,
        "drag / driving force = {balance}"
    );
}

/// Permeability of the square array at n = 16, 32, 64 nodes per cell: the differences
/// between successive levels shrink with an observed order ≥ 1 (the sub-sampled solid
/// fraction and the partially saturated boundary are first-order in Δx; measured order in
/// the assertion message), and the finest level lies within 5 % of Drummond & Tahir's (1984)
/// expansion for square arrays, k/R² = (−ln φ − 1.476 + 2φ − 1.774φ² + 4.076φ³)/(8φ), whose
/// truncation at φ = 0.28 is itself a few per cent. Long (the 64-node level): run with
/// `cargo test --release lbm_dem_disc_array_permeability -- --ignored --nocapture`.
#[test]
#[ignore = "long validation: cargo test --release -- --ignored"]
fn lbm_dem_disc_array_permeability_converges() {
    let levels = [16, 32, 64];
    let runs: Vec<(f64, f64)> = levels.iter().map(|&n| disc_array(n)).collect();
    for (n, (k, balance)) in levels.iter().zip(&runs) {
        assert!(
            (balance - 1.0).abs() < 1e-6,
            "n = {n}: drag / driving force = {balance}"
        );
        assert!(k.is_finite() && *k > 0.0);
    }
    let k: Vec<f64> = runs.iter().map(|r| r.0).collect();
    let order = ((k[0] - k[1]) / (k[1] - k[2])).abs().ln() / 2f64.ln();
    let phi = std::f64::consts::PI * 0.09;
    let dt = 0.09 * (-phi.ln() - 1.476 + 2.0 * phi - 1.774 * phi * phi + 4.076 * phi.powi(3))
        / (8.0 * phi);
    eprintln!("disc array k/L² at n = {levels:?}: {k:?}, order {order:.2}, Drummond–Tahir {dt:.5}");
    assert!(order >= 1.0, "k/L² {k:?}: observed order {order:.2}");
    assert!((k[2] / dt - 1.0).abs() < 0.05, "k/L² {} vs {dt}", k[2]);
}
