//! Where the load by the forcing reaches the bed: the settled, damped Couette bed of
//! `ibm::verlet_bed_settles_as_the_rk3_bed_under_couette_flow` (8 × 8 × 5 particles of the
//! grid spacing, 3 fixed, under a lid at 1 m/s 16 cells above the ground), its load per
//! layer, and the same bed loaded statically.
//!
//! At rest the load on each free particle is minus its bond force (the damping reads the
//! velocity, which is gone), so the bond forces of the settled bed give the load's
//! distribution exactly. The markers' forcing spreads over the kernel's reach (±1.5 cells)
//! and part of it lands on the held points of the layer below, which the next pass sets back
//! to the particles' velocity: the marker's particle is credited with the whole of its
//! markers' force, the held particle below with minus the part that landed in its cell. The
//! totals are right; the distribution carries a couple.

use rupture::grid::bed_coupling::BedCoupling;
use rupture::grid::ibm::Ibm;
use rupture::grid::{Boundaries, Config, Fluid, Forcing, Wall, YBoundary};
use rupture::peri::bed::{Bed, BedSpec};
use rupture::peri::{Pmb, Quadrature};

const NZ: usize = 16;
const LAYER: usize = 64;
const YOUNG: f64 = 1e4;

fn fluid(lid: f64) -> Fluid {
    let mut f = Fluid::new(Config {
        cells: [8, 8, NZ],
        length: [0.5, 0.5, 1.0],
        stretching: 0.0,
        nu: 1.0,
        boundaries: Boundaries {
            y: YBoundary::Periodic,
            z: [Wall::NoSlip([0.0, 0.0]), Wall::NoSlip([lid, 0.0])],
        },
        forcing: Forcing::None,
        cfl: 0.9,
    });
    f.set_velocity(|_| [0.0; 3]);
    f
}

fn bed(damping: f64) -> Bed {
    let dz = 1.0 / NZ as f64;
    let mut b = Bed::new(BedSpec {
        cells: [8, 8, 5],
        spacing: dz,
        origin: [0.0; 3],
        horizon_ratio: 3.0,
        fixed_layers: 3,
        material: Pmb::solid_3d_from_youngs(YOUNG, 1.0, 3.0 * dz, 5.0).unbreakable(),
        periodic: [true; 2],
        quadrature: Quadrature::Full,
    })
    .unwrap();
    b.damping = damping;
    b
}

/// The settled coupled bed (RK3, damped as in the Verlet test) with markers retracted by
/// `retraction` cells.
fn settled(retraction: f64) -> (Fluid, Bed, BedCoupling) {
    let mut f = fluid(1.0);
    let mut b = bed(20.0);
    let mut c = BedCoupling::new(&f, &b, 3, 1.0).unwrap();
    c.retraction = retraction * f.mesh.dx;
    let dt = f.stable_dt().min(b.stable_dt());
    let gap = 1.0 - 5.0 / NZ as f64;
    let steps = (2.0 * gap * gap / dt).ceil() as usize;
    for _ in 0..steps {
        c.step(&mut f, &mut b, dt);
    }
    (f, b, c)
}

/// Per free layer (z index 3, 4): the x and z force on it [N], minus its bond forces.
fn load_by_layer(b: &mut Bed) -> [[f64; 2]; 2] {
    let q = b;
    q.damping = 0.0;
    q.body_force.iter_mut().for_each(|f| *f = [0.0; 3]);
    q.compute_forces();
    let m = q.spec.material.density * q.spec.spacing.powi(3);
    std::array::from_fn(|l| {
        let r = (3 + l) * LAYER..(4 + l) * LAYER;
        [0, 2].map(|c| -m * q.a[r.clone()].iter().map(|a| a[c]).sum::<f64>())
    })
}

/// Mean x displacement of a layer.
fn layer_u(b: &Bed, layer: usize) -> f64 {
    (layer * LAYER..(layer + 1) * LAYER)
        .map(|i| b.u[i][0])
        .sum::<f64>()
        / LAYER as f64
}

/// The bed alone relaxed under x forces per free layer [N] (uniform over the layer) until
/// at rest; returns the mean x displacements of layer 3 and of the top layer.
fn relaxed(load: [f64; 2]) -> [f64; 2] {
    let mut b = bed(300.0);
    let vol = b.spec.spacing.powi(3);
    for (l, f) in load.iter().enumerate() {
        for i in (3 + l) * LAYER..(4 + l) * LAYER {
            b.body_force[i] = [f / (LAYER as f64 * vol), 0.0, 0.0];
        }
    }
    let dt = b.stable_dt();
    // The slowest mode decays at ζ/2 = 150/s: 18 e-foldings in 0.12 s.
    let steps = (0.12 / dt).ceil() as usize;
    for _ in 0..steps {
        b.step(dt);
    }
    let vmax = b.v.iter().map(|v| v[0].abs()).fold(0.0, f64::max);
    assert!(vmax < 1e-6 * layer_u(&b, 4) / dt, "not at rest: {vmax:e}");
    [layer_u(&b, 3), layer_u(&b, 4)]
}

/// Per free layer: the x momentum per time the markers' forcing (`Ibm::step_force`) puts on
/// the held points of that layer's particles, ρ_f Σ_n f_n ΔV_cell [N] (the fluid's share,
/// opposite to the bed's), and the share of the markers' whole force that it is.
fn spread_into_held(f: &Fluid, b: &Bed, c: &BedCoupling) -> ([f64; 2], f64) {
    let mut g = fluid(0.0);
    let mk = c.marker_set(b);
    Ibm::spread(&mut g, &mk, &c.ibm.step_force);
    let m = &f.mesh;
    let cell = m.dx * m.dy * m.dzf[1];
    let mut by_layer = [0.0; 2];
    for &(n, p) in c.interior.points(0) {
        let l = p / LAYER;
        if l >= 3 {
            by_layer[l - 3] += g.u[n] * cell;
        }
    }
    let total: f64 = c
        .ibm
        .step_force
        .iter()
        .zip(&mk.volume)
        .map(|(a, v)| a[0] * v)
        .sum();
    (by_layer, (by_layer[0] + by_layer[1]) / total)
}

/// The exploration (figures in docs/ibm.md, "Where the load by the forcing lands"):
/// `cargo test --release bed_forcing_load::load_distribution -- --ignored --nocapture`.
#[test]
#[ignore = "exploration: prints the coupled bed's load per layer and the static beds' deflections"]
fn load_distribution() {
    let dz = 1.0 / NZ as f64;
    for retraction in [0.0, 0.3] {
        let (f, mut b, c) = settled(retraction);
        let layers = load_by_layer(&mut b);
        let total = layers[0][0] + layers[1][0];
        let on_bed = c.ibm_force_on_bed();
        let held = c.held_force_on_bed();
        let (spread, share) = spread_into_held(&f, &b, &c);
        let coupled = layer_u(&b, 4);
        let [u3, uniform] = relaxed([0.0, total]);
        let [_, per_layer] = relaxed([layers[0][0], layers[1][0]]);
        // Layer 3's credit for the spread into its held points is −ρ_f × that momentum,
        // and its marker particles above were credited with it: moved back.
        let moved = [layers[0][0] - spread[0], layers[1][0] + spread[0]];
        let [_, corrected] = relaxed(moved);
        let tau = total / (f.mesh.length[0] * f.mesh.length[1]);
        let estimate = tau * 2.0 * dz / (0.4 * YOUNG);
        println!(
            "retraction {retraction} Δx: load per layer x [N]: layer 3 {:+.4}, top {:+.4} \
             (sum {total:.4}; the forcing's force on the bed {:.4}, of it the held interior \
             {:.4}); z: layer 3 {:+.3e}, top {:+.3e}",
            layers[0][0], layers[1][0], on_bed[0], held[0], layers[0][1], layers[1][1]
        );
        println!(
            "  the markers' forcing into held points of layer 3: {:+.4} N, of layer 4 {:+.4} \
             N: {:.3} of the markers' force",
            spread[0], spread[1], share
        );
        println!(
            "  top-layer displacement: coupled {coupled:.4e} (layer 3 {:.4e}); static, all \
             on the top layer {uniform:.4e} (ratio {:.3}); static, per layer as coupled \
             {per_layer:.4e} ({:.3}); static, the spread into held points moved back to the \
             top {corrected:.4e} ({:.3}); shear-layer estimate τ H_free/G {estimate:.4e}",
            layer_u(&b, 3),
            coupled / uniform,
            per_layer / uniform,
            corrected / uniform
        );
        // The x velocity of the rows of u points at z = 3.5, 4.5, 5.5 and 6.5 Δz (the held
        // row, the markers' row, the rows above), the plane's mean.
        let m = &f.mesh;
        let row = |k: usize| {
            let n = (m.n[0] * m.n[1]) as f64;
            (1..=m.n[1])
                .flat_map(|j| (1..=m.n[0]).map(move |i| (i, j)))
                .map(|(i, j)| f.u[m.idx(i, j, k)])
                .sum::<f64>()
                / n
        };
        println!(
            "  u rows at z = 3.5, 4.5, 5.5, 6.5 Δz: {:+.4e} {:+.4e} {:+.4e} {:+.4e} (the markers' \
             row over the row above {:+.3})",
            row(4),
            row(5),
            row(6),
            row(7),
            row(5) / row(6)
        );
        println!(
            "  top over layer 3 (the shear of the surface bonds): coupled {:.4e}, static {:.4e} \
             (ratio {:.3})",
            coupled - layer_u(&b, 3),
            uniform - u3,
            (coupled - layer_u(&b, 3)) / (uniform - u3)
        );
    }
}

/// The couple of the load by the forcing, bounded (the settled Couette bed with the markers
/// retracted 0.3Δx, as the scenes' default; figures in docs/ibm.md, "Where the load by the
/// forcing lands"):
/// - the free layers' loads, read from the bond forces at rest, sum to the forcing's force on
///   the bed within 0.5 % (measured 0.09 %: the reading is the load);
/// - the markers' forcing that lands on the held points of the layer below is the Roma
///   kernel's weight on that row of points, φ(1 − 0.3) = 0.3409, of their force, to 1e-3
///   (the points sit one cell below the particles' centres, the markers 0.3 cells below them);
/// - the layer below gets minus that share and a little more (the held row's viscous pull
///   by the reversed velocity inside the markers' cells): its load is negative, between 1 and
///   1.2 × the spill (measured 1.10);
/// - the top layer moves 1.30–1.40 × as far as under the same total force on the top layer
///   alone (measured 1.348), and the static bed with the spill moved back to the top layer
///   within 5 % of the latter (measured 1.032; the rest is the viscous part).
///
/// A remedy that books the spill (and the held row's pull) on the marker's particle changes
/// these bounds: the test says what the load does now.
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn forcing_load_couple_is_the_kernels_spill_below_the_markers() {
    let (f, mut b, c) = settled(0.3);
    let layers = load_by_layer(&mut b);
    let total = layers[0][0] + layers[1][0];
    let on_bed = c.ibm_force_on_bed()[0];
    let (spread, share) = spread_into_held(&f, &b, &c);
    let coupled = layer_u(&b, 4);
    let [_, uniform] = relaxed([0.0, total]);
    let [_, moved] = relaxed([layers[0][0] - spread[0], layers[1][0] + spread[0]]);
    let weight = rupture::grid::ibm::roma(0.7);
    println!(
        "load per layer: layer 3 {:+.4} N, top {:+.4} N (sum {total:.4}, force on the bed \
         {on_bed:.4}); spill {:.4} of the markers' force (kernel weight {weight:.4}); layer 3 \
         over the spill {:.3}; top displacement over the static top-loaded bed's {:.3}, with \
         the spill moved back {:.3}",
        layers[0][0],
        layers[1][0],
        share,
        layers[0][0] / spread[0],
        coupled / uniform,
        moved / uniform
    );
    assert!(
        (total - on_bed).abs() < 5e-3 * on_bed,
        "layers {total} vs {on_bed}"
    );
    assert!(
        (share - weight).abs() < 1e-3,
        "spill {share} vs φ(0.7) = {weight}"
    );
    let over = layers[0][0] / spread[0];
    assert!((1.0..1.2).contains(&over), "layer 3 over the spill {over}");
    let ratio = coupled / uniform;
    assert!((1.30..1.40).contains(&ratio), "deflection ratio {ratio}");
    assert!(
        (moved / uniform - 1.0).abs() < 0.05,
        "spill moved back {}",
        moved / uniform
    );
}
