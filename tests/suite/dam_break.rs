//! 2-D dam break against Koshizuka & Oka (1996) (docs/validation.md).

use super::common;

/// Koshizuka & Oka's front positions (t [s], x [m]); column 1 m wide, 2 m high.
const KO: [(f64, f64); 15] = [
    (0.092, 1.128),
    (0.191, 1.244),
    (0.266, 1.464),
    (0.322, 1.695),
    (0.368, 1.903),
    (0.414, 2.123),
    (0.447, 2.365),
    (0.496, 2.584),
    (0.522, 2.804),
    (0.565, 3.034),
    (0.594, 3.219),
    (0.637, 3.462),
    (0.669, 3.704),
    (0.702, 3.900),
    (0.751, 4.132),
];

fn slope(points: &[(f64, f64)]) -> f64 {
    let n = points.len() as f64;
    let (mt, mx) = points
        .iter()
        .fold((0.0, 0.0), |a, p| (a.0 + p.0 / n, a.1 + p.1 / n));
    let num: f64 = points.iter().map(|p| (p.0 - mt) * (p.1 - mx)).sum();
    let den: f64 = points.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    num / den
}

/// At dx = H/100 (the scene's resolution), Wendland C2, α = 0.02, δ = 0.1, c0 = 20√(gH):
/// the front runs ahead of the experiment (no gate, no friction), so the bounds are
/// +15 %/−5 % on position over t ∈ [0.1, 0.65] s and ±5 % on the front speed over
/// t ∈ [0.4, 0.65] s, where a mature WCSPH code sits (docs/validation.md).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn front_follows_koshizuka_oka() {
    let out = common::tempdir();
    let mut sim = common::build_file(
        "inputs/dam_break_2d.toml",
        &["output.vtk=false", "run.end_time=0.66"],
        out.path(),
    );
    sim.run().expect("the dam break runs");
    let t = common::probe(&sim, "time");
    let x = common::probe(&sim, "front");
    let at = |tt: f64| rupture::convergence::interpolate(&t, &x, tt).expect("sampled");
    for &(tk, xk) in KO.iter().filter(|p| p.0 >= 0.1 && p.0 <= 0.65) {
        let rel = (at(tk) - xk) / xk;
        assert!(
            (-0.05..=0.15).contains(&rel),
            "t = {tk}: front {:.3} m, experiment {xk} m ({:+.1} %)",
            at(tk),
            100.0 * rel
        );
    }
    let window: Vec<(f64, f64)> = KO
        .iter()
        .copied()
        .filter(|p| p.0 >= 0.4 && p.0 <= 0.65)
        .collect();
    let sim_pts: Vec<(f64, f64)> = t
        .iter()
        .zip(&x)
        .filter(|(t, _)| **t >= 0.4 && **t <= 0.65)
        .map(|(t, x)| (*t, *x))
        .collect();
    let (u_ref, u_sim) = (slope(&window), slope(&sim_pts));
    assert!(
        (u_sim / u_ref - 1.0).abs() < 0.05,
        "front speed {u_sim:.3} m/s, experiment {u_ref:.3} m/s"
    );
    // The density stays within the weakly-compressible range.
    let pmax = common::global(&sim, "max_pressure");
    let c0: f64 = 88.6;
    let max_dev = pmax.iter().fold(0.0f64, |a, p| a.max(*p)) / (c0 * c0 * 1000.0);
    assert!(max_dev < 0.05, "max density deviation {max_dev:.3}");
}
