//! Where the load by the forcing reaches the bed: the settled, damped Couette bed of
//! `ibm::verlet_bed_settles_as_the_rk3_bed_under_couette_flow` (8 × 8 × 5 particles of the
//! grid spacing, 3 fixed, under a lid at 1 m/s 16 cells above the ground), its load per
//! layer, and the same bed loaded statically.
//!
//! At rest the load on each free particle is minus its bond force (the damping reads the
//! velocity, which is gone), so the bond forces of the settled bed give the load's
//! distribution exactly. The markers' forcing spreads over the kernel's reach (±1.5 cells)
//! and part of it lands on the held points of the layer below, which the next pass sets back
//! to the particles' velocity. That exchange is booked on the marker's particle (it gave the
//! fluid outside the bed only the rest of its force), not as a couple between the marker's
//! particle and the held one below; what the layer below still takes is the held row's
//! viscous pull by the backflow the forcing leaves in the markers' row.

use rupture::grid::bed_coupling::BedCoupling;
use rupture::grid::fluid::RK3;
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
/// `retraction` cells, and the last step's Δt.
fn settled(retraction: f64) -> (Fluid, Bed, BedCoupling, f64) {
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
    (f, b, c, dt)
}

/// The walls' shear balance, −(τ_lower + τ_upper) over ρ_f times the plan area [N]: at rest
/// the momentum the lid puts in leaves through the bed (and the ground under it).
fn wall_balance(f: &Fluid) -> f64 {
    let ws = f.wall_shear();
    -(ws[0] + ws[1]) * f.mesh.length[0] * f.mesh.length[1]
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
    for (n, p) in c.interior.points(0) {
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
        let (f, mut b, c, _) = settled(retraction);
        let layers = load_by_layer(&mut b);
        let total = layers[0][0] + layers[1][0];
        let on_bed = c.ibm_force_on_bed();
        let held = c.held_force_on_bed();
        let (spread, share) = spread_into_held(&f, &b, &c);
        let coupled = layer_u(&b, 4);
        let [u3, uniform] = relaxed([0.0, total]);
        let [_, per_layer] = relaxed([layers[0][0], layers[1][0]]);
        // Had layer 3 been credited with minus the spread into its held points, and its
        // marker particles above with it (the couple before the spill was booked on the
        // markers' particles): moved there.
        let moved = [layers[0][0] + spread[0], layers[1][0] - spread[0]];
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
             {per_layer:.4e} ({:.3}); static, the spread into held points booked as a couple \
             on layer 3 {corrected:.4e} ({:.3}); shear-layer estimate τ H_free/G \
             {estimate:.4e}; the walls' shear balance {:.4} N",
            layer_u(&b, 3),
            coupled / uniform,
            per_layer / uniform,
            corrected / uniform,
            wall_balance(&f)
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

/// The load by the forcing lands on the markers' particles (the settled Couette bed with the
/// markers retracted 0.3Δx, as the scenes' default; figures in docs/ibm.md, "Where the load by
/// the forcing lands"):
/// - the forcing's force on the bed is the walls' shear balance within 1 % (the bound of the
///   coupled Couette tests: at rest the momentum the lid puts in leaves through the bed), and
///   the free layers' loads, read from the bond forces at rest, sum to it within 0.5 %
///   (measured 0.1 %: the reading is the load);
/// - what the last sub-stage booked on the particles sums to what its forcing gave the fluid,
///   c_sΔt (Σ_l F_l ΔV_l + Σ_n F_n ΔV), to 1e-9 (round-off: a held point's reset and the
///   markers' spread onto it differ in the last bits of the sum v_p + spread);
/// - the markers' spreading onto the held row below is the Roma weight φ(1 − 0.3) = 0.3409
///   of their force, to 1e-3 (the geometry of what is booked on the markers' particles);
/// - the layer below takes only the held row's viscous pull by the backflow the forcing leaves
///   in the markers' row (measured −0.24 of the row above at r = 0, −0.05 at r = 0.3): a
///   share of the total in (−0.1, 0) (measured −0.051; with the spill booked on the held
///   particle it was −0.60), so the top layer's is in (1, 1.1);
/// - the top layer moves 1.00–1.06 × as far as under the same total force on its own (the
///   two-spring estimate (2 + a)/2 with a = 0.051 gives 1.026, the bound twice that excess;
///   measured 1.029, against 1.348 with the spill booked on the held particle).
#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn forcing_load_lands_on_the_markers_particles() {
    let (f, mut b, c, dt) = settled(0.3);
    // The last sub-stage's booking against the forcing's momentum, before the bed is relaxed.
    let cdt = (RK3[2].0 + RK3[2].1) * dt;
    let booked = c.stage_gain()[0];
    let mk = c.marker_set(&b);
    let markers: f64 = c
        .ibm
        .force
        .iter()
        .zip(&mk.volume)
        .map(|(a, v)| a[0] * v)
        .sum();
    let given = cdt * (markers + c.ibm.held_force[0]);
    let layers = load_by_layer(&mut b);
    let total = layers[0][0] + layers[1][0];
    let on_bed = c.ibm_force_on_bed()[0];
    let lid = wall_balance(&f);
    let (spread, share) = spread_into_held(&f, &b, &c);
    let coupled = layer_u(&b, 4);
    let [_, uniform] = relaxed([0.0, total]);
    let weight = rupture::grid::ibm::roma(0.7);
    let below = layers[0][0] / total;
    let ratio = coupled / uniform;
    println!(
        "load per layer: layer 3 {:+.4} N ({below:+.3} of the sum), top {:+.4} N (sum \
         {total:.4}, force on the bed {on_bed:.4}, the walls' balance {lid:.4}); booked \
         {booked:.6e}, given {given:.6e} m⁴/s; spill {share:.4} of the markers' force (kernel weight \
         {weight:.4}, {:+.4} N); top displacement over the static top-loaded bed's {ratio:.3}",
        layers[0][0], layers[1][0], spread[0]
    );
    assert!(
        (on_bed - lid).abs() < 1e-2 * lid,
        "force on the bed {on_bed} vs the walls' {lid}"
    );
    assert!(
        (total - on_bed).abs() < 5e-3 * on_bed,
        "layers {total} vs {on_bed}"
    );
    assert!(
        (booked - given).abs() < 1e-9 * given.abs(),
        "booked {booked:e} vs given {given:e}"
    );
    assert!(
        (share - weight).abs() < 1e-3,
        "spill {share} vs φ(0.7) = {weight}"
    );
    assert!((-0.1..0.0).contains(&below), "layer 3's share {below}");
    assert!((1.0..1.06).contains(&ratio), "deflection ratio {ratio}");
}
