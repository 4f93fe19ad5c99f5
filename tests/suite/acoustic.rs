//! Acoustics: arrival time and Joukowsky jump of a piston-driven front (docs/validation.md), and
//! the sound speed of the equations of state.

use super::common;
use super::hydrostatic::window_mean;
use rupture::scene::schema::{EosKind, Liquid};
use rupture::sph::eos::Eos;

/// First time the series crosses `level`, interpolated between samples.
fn crossing(t: &[f64], y: &[f64], level: f64) -> f64 {
    for k in 1..t.len() {
        if y[k - 1] < level && y[k] >= level {
            return t[k - 1] + (level - y[k - 1]) / (y[k] - y[k - 1]) * (t[k] - t[k - 1]);
        }
    }
    panic!("the series never reaches {level}");
}

/// dx = 5 mm, c0 = 100 m/s, Δu = 1 m/s: the front must arrive at L/c0 within 2 dx/c0 (the
/// front is smeared over a few smoothing lengths) and the plateau (averaged over the time the
/// front has passed and the reflection has not returned) must be ρ0 c0 Δu within 3 %.
#[test]
fn piston_front_arrival_and_joukowsky_jump() {
    let out = common::tempdir();
    let mut sim = common::build_file(
        "inputs/acoustic_column.toml",
        &["output.vtk=false"],
        out.path(),
    );
    sim.run().expect("the column runs");
    let (rho0, c0, du, dx) = (1000.0, 100.0, 1.0, 0.005);
    let jump = rho0 * c0 * du;
    let t = common::probe(&sim, "time");
    let mid = common::probe(&sim, "p_mid");
    let end = common::probe(&sim, "p_end");
    let arrival = crossing(&t, &mid, 0.5 * jump);
    assert!(
        (arrival - 0.5 / c0).abs() < 2.0 * dx / c0,
        "front at x = 0.5 m at {arrival:.5} s, expected {:.5} s",
        0.5 / c0
    );
    // At the wall the front rises to 2 ρ0 c0 Δu: half of that marks its arrival.
    let arrival_end = crossing(&t, &end, jump);
    assert!(
        (arrival_end - 0.99 / c0).abs() < 2.0 * dx / c0,
        "front at the far wall at {arrival_end:.5} s"
    );
    let plateau = window_mean(&t, &mid, 0.007, 0.014);
    assert!(
        (plateau / jump - 1.0).abs() < 0.03,
        "plateau {plateau:.0} Pa, Joukowsky {jump:.0} Pa"
    );
    // Reflection from the rigid wall doubles the jump.
    let reflected = window_mean(&t, &end, 0.0115, 0.015);
    assert!(
        (reflected / (2.0 * jump) - 1.0).abs() < 0.03,
        "reflected {reflected:.0} Pa, expected {:.0} Pa",
        2.0 * jump
    );
}

fn liquid(eos: EosKind) -> Liquid {
    Liquid {
        name: "water".into(),
        density: 1000.0,
        sound_speed: 1450.0,
        eos,
        gamma: 7.0,
        background_pressure: 1.0e3,
        viscosity: None,
    }
}

/// c² = dp/dρ: the linear EOS keeps c0 at any compression (12 % and 190 % included), Tait gives
/// c0 (ρ/ρ0)^((γ−1)/2). Central differences with a relative step 1e-6 are accurate to ~1e-9.
#[test]
fn sound_speed_is_the_eos_slope() {
    for kind in [EosKind::Linear, EosKind::Tait] {
        let eos = Eos::from_liquid(&liquid(kind));
        for ratio in [0.95, 1.0, 1.12, 1.5, 2.9] {
            let rho = 1000.0 * ratio;
            let d = rho * 1e-6;
            let slope = (eos.pressure(rho + d) - eos.pressure(rho - d)) / (2.0 * d);
            let c = eos.sound_speed(rho);
            assert!(
                (c * c / slope - 1.0).abs() < 1e-6,
                "{kind:?} at ρ/ρ0 = {ratio}: c² = {}, dp/dρ = {slope}",
                c * c
            );
            if kind == EosKind::Linear {
                assert_eq!(c, 1450.0);
            } else {
                assert!((c / (1450.0 * ratio.powf(3.0)) - 1.0).abs() < 1e-12);
            }
            // density() inverts pressure().
            assert!((eos.density(eos.pressure(rho)) / rho - 1.0).abs() < 1e-12);
        }
        assert!((eos.pressure(1000.0) - 1.0e3).abs() < 1e-9, "p(ρ0) = p0");
    }
}
