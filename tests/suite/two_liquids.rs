//! Water under diesel at rest (docs/validation.md, several liquids): layers stay, pressure is
//! continuous across the interface.

use super::common;
use super::hydrostatic::window_mean;
use rupture::sph::kernel::WendlandC2;
use rupture::sph::system::System;

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn water_under_diesel_stays_layered() {
    let out = common::tempdir();
    let mut sim = common::build_file(
        "inputs/two_liquids_at_rest.toml",
        &["output.vtk=false", "run.end_time=0.6"],
        out.path(),
    );
    sim.run().expect("runs");
    let (g, rw, rd, hw, hd, dx) = (9.81, 1000.0, 900.0, 0.1, 0.1, 0.005);
    let exact = |y: f64| {
        if y > hw {
            rd * g * (hw + hd - y)
        } else {
            rd * g * hd + rw * g * (hw - y)
        }
    };
    let scale = exact(0.0);
    let t = common::probe(&sim, "time");
    let mean = |col: &str| window_mean(&t, &common::probe(&sim, col), 0.2, 0.6);
    // Time averages after the start-up transient (≫ the acoustic transit 0.2 m / 24 m/s).
    for (col, y) in [
        ("p_water", 0.05),
        ("p_below", 0.09),
        ("p_above", 0.11),
        ("p_diesel", 0.15),
    ] {
        let p = mean(col);
        assert!(
            (p - exact(y)).abs() / scale < 0.02,
            "{col}: {p:.1} Pa, exact {:.1} Pa",
            exact(y)
        );
    }
    // Continuity: the jump across 2 dx of interface is the hydrostatic one.
    let jump = mean("p_below") - mean("p_above");
    let exact_jump = exact(0.09) - exact(0.11);
    assert!(
        (jump - exact_jump).abs() / scale < 0.01,
        "pressure change across the interface {jump:.1} Pa, exact {exact_jump:.1} Pa"
    );
    // Layers: no particle crossed the interface by more than half a spacing.
    let sys = sim.parts[0]
        .as_any()
        .downcast_ref::<System<2, WendlandC2>>()
        .expect("2-D Wendland SPH");
    let l = &sys.liquid;
    for i in 0..l.len() {
        let y = l.x[i][1];
        match l.fluid[i] {
            0 => assert!(y < hw + 0.5 * dx, "water particle {} at y = {y}", l.id[i]),
            _ => assert!(y > hw - 0.5 * dx, "diesel particle {} at y = {y}", l.id[i]),
        }
    }
    let vmax = common::global(&sim, "max_speed");
    let late = vmax[vmax.len() / 2..].iter().fold(0.0f64, |a, b| a.max(*b));
    assert!(
        late < 0.01 * (g * (hw + hd)).sqrt(),
        "max |v| {late:.2e} m/s"
    );
}
