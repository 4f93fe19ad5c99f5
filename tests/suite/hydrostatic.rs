//! Water at rest in a tank (docs/validation.md, hydrostatic tank).

use super::common;

/// Mean of `y` over the samples with time in [t0, t1].
pub fn window_mean(t: &[f64], y: &[f64], t0: f64, t1: f64) -> f64 {
    let sel: Vec<f64> = t
        .iter()
        .zip(y)
        .filter(|(t, _)| **t >= t0 && **t <= t1)
        .map(|(_, y)| *y)
        .collect();
    assert!(!sel.is_empty(), "no samples in [{t0}, {t1}]");
    sel.iter().sum::<f64>() / sel.len() as f64
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn tank_stays_hydrostatic() {
    let out = common::tempdir();
    let mut sim = common::build_file(
        "inputs/hydrostatic_tank_2d.toml",
        &["output.vtk=false"],
        out.path(),
    );
    sim.run().expect("the tank runs to the end");
    let (rho0, g, h, w) = (1000.0, 9.81, 0.5, 0.5);
    let scale = rho0 * g * h;
    let t = common::probe(&sim, "time");
    // Averages over [1, 2] s: ≥ 1 s after the first ~10 acoustic transits (H/c0 = 11 ms).
    for (col, y) in [("p_0.1", 0.1), ("p_0.25", 0.25), ("p_0.4", 0.4)] {
        let p = window_mean(&t, &common::probe(&sim, col), 1.0, 2.0);
        let exact = rho0 * g * (h - y);
        let err = (p - exact).abs() / scale;
        assert!(
            err < 0.03,
            "{col}: mean p = {p:.1} Pa, hydrostatic {exact:.1} Pa, error {err:.4} of rho g H"
        );
    }
    // The tank carries the weight of the water, ρ0 g H W per unit width (downwards).
    let fy = window_mean(&t, &common::probe(&sim, "wall.y"), 1.0, 2.0);
    let weight = rho0 * g * h * w;
    assert!(
        (fy + weight).abs() / weight < 0.02,
        "wall force {fy:.2} N/m, weight {weight:.2} N/m"
    );
    let fx = window_mean(&t, &common::probe(&sim, "wall.x"), 1.0, 2.0);
    assert!(
        fx.abs() / weight < 0.005,
        "net horizontal wall force {fx:.3} N/m"
    );
    // Velocity at noise level and decaying.
    let tg = common::global(&sim, "time");
    let vmax = common::global(&sim, "max_speed");
    let bound = 0.01 * (g * h).sqrt();
    let late_peak = tg
        .iter()
        .zip(&vmax)
        .filter(|(t, _)| **t >= 1.0)
        .map(|(_, v)| *v)
        .fold(0.0, f64::max);
    assert!(
        late_peak < bound,
        "max |v| = {late_peak:.2e} m/s after 1 s, bound {bound:.2e}"
    );
    let early = window_mean(&tg, &vmax, 0.05, 0.5);
    let late = window_mean(&tg, &vmax, 1.5, 2.0);
    assert!(
        late < early,
        "max |v| does not decay: {early:.2e} early, {late:.2e} late"
    );
    // Mass is carried by the particles: exact.
    let mass = common::global(&sim, "mass");
    assert!(mass.iter().all(|m| (m - mass[0]).abs() <= 1e-12 * mass[0]));
}
