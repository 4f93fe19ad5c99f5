//! The δ-SPH density diffusion conserves the liquid's mass where the sound speeds differ (Tait:
//! c = c0 (ρ/ρ0)^((γ−1)/2)). Its sum Σ_j ψ_ij F_ij V_j is antisymmetric in i and j, so
//! Σ_i V_i Dρ_i/Dt vanishes only with a coefficient the same for both particles of a pair: the
//! liquid's reference sound speed c0 (docs/sph.md, "The density diffusion's sound speed").

use super::common;

/// The block at rest with densities `low` for x < 1 cm and `high` beyond (two states of one
/// liquid, two sound speeds), built and initialised (pressures, rates).
fn two_halves(low: f64, high: f64, overrides: &[&str]) -> rupture::sim::Simulation {
    let out = common::tempdir();
    // Tait water (γ = 7), δ = 0.1.
    let mut set = vec!["sph.density_diffusion=0.1", "material[0].eos=\"tait\""];
    set.extend_from_slice(overrides);
    let mut sim = common::build(common::WATER_BLOCK, &set, out.path());
    common::set_block_densities(&mut sim, |x| if x[0] < 0.01 { low } else { high });
    sim.initialise().unwrap();
    sim
}

/// Water at 1000 and 1100 kg/m³ (0 and 285 MPa; c = c0 and 1.33 c0) side by side, at rest: the
/// velocities are zero, so the density rates are the diffusion's alone, and their volume-
/// weighted sum Σ_i V_i Dρ_i/Dt (the rate of the liquid's mass Σ_i V_i ρ_i at fixed volumes)
/// is zero to round-off (measured 2e-16 of Σ_i V_i |Dρ_i/Dt|). With the particle's own c_i as
/// the coefficient (each rate scaled by c_i/c0) the same sum is −16.5 % of it.
#[test]
fn diffusion_conserves_mass_between_two_sound_speeds() {
    let mut sim = two_halves(1000.0, 1100.0, &[]);
    let l = &common::water_block(&mut sim).liquid;
    let c0 = 1450.0;
    let (mut net, mut flux, mut net_ci) = (0.0, 0.0, 0.0);
    for i in 0..l.len() {
        let v = l.mass[i] / l.rhop[i];
        assert!(l.v[i].iter().all(|&x| x == 0.0));
        net += v * l.drho[i];
        flux += v * l.drho[i].abs();
        net_ci += v * l.drho[i] * l.c[i] / c0;
    }
    let (cmin, cmax) =
        l.c.iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &c| (a.min(c), b.max(c)));
    eprintln!(
        "two sound speeds ({cmin:.1}, {cmax:.1} m/s): Σ V Dρ/Dt = {net:.3e} of Σ V |Dρ/Dt| = {flux:.3e} kg/s ({:.2e}); with c_i: {net_ci:.3e} ({:.2e})",
        net / flux,
        net_ci / flux
    );
    assert!(cmax > 1.3 * cmin, "the halves' sound speeds {cmin}, {cmax}");
    assert!(flux > 0.0, "no diffusion between the halves");
    // Round-off: ~1e-16 per term, a few hundred terms per particle, 1000 particles.
    assert!(
        net.abs() <= 1e-12 * flux,
        "the diffusion created mass: {net:e} of {flux:e}"
    );
    // The test can tell: the coefficient c_i leaves a net rate of the order of the contrast.
    assert!(
        net_ci.abs() > 1e-2 * flux,
        "c_i would conserve too: {net_ci:e}"
    );
}

/// The same liquid at 500 and 900 kg/m³ (c = 0.125 c0 and 0.73 c0), both below the cavitation
/// floor at 0 Pa: no pressure, so the block stays at rest, every volume is the floor's m/ρ0 and
/// the diffusion alone moves density from one half to the other (the low half's mean from 500
/// to 650 kg/m³). Over 200 steps the mean density stays 700 kg/m³ to round-off (1e-12
/// asserted; measured exactly).
#[test]
fn diffusion_keeps_the_mean_density_of_a_still_tait_liquid() {
    let mut sim = two_halves(500.0, 900.0, &["sph.cavitation_pressure=0.0"]);
    // The mean density, and that of the low half.
    let means = |sim: &mut rupture::sim::Simulation| {
        let l = &common::water_block(sim).liquid;
        let low: Vec<f64> = (0..l.len())
            .filter(|&i| l.x[i][0] < 0.01)
            .map(|i| l.rho[i])
            .collect();
        (
            l.rho.iter().sum::<f64>() / l.len() as f64,
            low.iter().sum::<f64>() / low.len() as f64,
        )
    };
    let (mean0, low0) = means(&mut sim);
    for step in 0..200 {
        let dt = sim.dt();
        sim.step_once(dt)
            .unwrap_or_else(|e| panic!("step {step}: {e}"));
    }
    let still = {
        let l = &common::water_block(&mut sim).liquid;
        l.v.iter().all(|v| v.iter().all(|&x| x == 0.0))
    };
    let (mean1, low1) = means(&mut sim);
    eprintln!(
        "still Tait liquid, 200 steps to t = {:.3e} s: mean density {mean0:.6} → {mean1:.12} kg/m³ ({:.2e}), the low half's {low0:.3} → {low1:.3}",
        sim.time(),
        mean1 / mean0 - 1.0
    );
    assert!(still, "the block moved");
    assert!(low1 > low0 + 1.0, "no diffusion: the low half at {low1}");
    assert!(
        (mean1 / mean0 - 1.0).abs() < 1e-12,
        "mean density {mean1} from {mean0}"
    );
}
