//! The shell obstacle course of MacNeal & Harder (1985, "A proposed standard set of problems
//! to test finite element accuracy", Finite Elements in Analysis and Design 1) and Belytschko
//! et al. (1985, "Stress projection for membrane and shear locking in shell finite elements",
//! CMAME 51): Scordelis–Lo roof, pinched cylinder with end diaphragms, pinched hemisphere with
//! an 18° hole, twisted beam, straight and curved cantilevers, for both element formulations.
//!
//! Linear statics with the element's own tangent: the elements are rate forms, so one update
//! from zero stress with nodal velocities u over dt = 1 gives the forces K u exactly (stress,
//! hourglass and warping terms are linear in u dt). Probing every element with unit rates
//! assembles K in band form (structured grids, node (i, j) = i + j (nu + 1)), and a banded
//! elimination solves the benchmark in milliseconds where damped dynamics would need tens of
//! thousands of steps. One case per element is also relaxed by damped dynamics through
//! [`ShellPart`], to show the explicit solver lands on the same answer.
#![allow(clippy::needless_range_loop)]

use rupture::material::Elastic;
use rupture::scene::schema::ShellBoundary;
use rupture::shell::curved::{CylinderPanel, RIGHT, RingSector, SphereZone, TwistedStrip};
use rupture::shell::drill;
use rupture::shell::element::{self, ElementOut, Section, V3};
use rupture::shell::mesh::{Mesh, RectangleGrid};
use rupture::shell::quad4::{self, Formulation};
use rupture::shell::{ShellPart, ShellSpec};
use rupture::sim::part::{Part, Timers};
use std::f64::consts::PI;

const FORMS: [Formulation; 2] = [Formulation::BelytschkoTsay, Formulation::Quad4];

fn name(f: Formulation) -> &'static str {
    match f {
        Formulation::BelytschkoTsay => "BT",
        Formulation::Quad4 => "quad4",
    }
}

/// One element's forces for nodal rates (v, w) over dt = 1 from zero stress.
fn element_forces(
    f: Formulation,
    sec: &Section,
    x: &[V3; 4],
    v: &[V3; 4],
    w: &[V3; 4],
) -> ElementOut {
    match f {
        Formulation::BelytschkoTsay => {
            let mut s = vec![[0.0; 5]; sec.points.len()];
            element::update(sec, x, v, w, 1.0, &mut s, &mut [0.0; 5])
        }
        Formulation::Quad4 => {
            let mut s = vec![[0.0; 5]; quad4::IN_PLANE * sec.points.len()];
            quad4::update(sec, x, v, w, 1.0, &mut s)
        }
    }
}

/// A banded matrix: row r holds columns r − b ..= r + b at r (2b + 1) + (c − r + b).
struct Band {
    n: usize,
    b: usize,
    a: Vec<f64>,
}

impl Band {
    fn at(&mut self, r: usize, c: usize) -> &mut f64 {
        &mut self.a[r * (2 * self.b + 1) + c + self.b - r]
    }
}

/// The linear problem of a mesh: stiffness, loads, fixed degrees of freedom (6 per node).
struct Statics {
    k: Band,
    f: Vec<f64>,
    fixed: Vec<bool>,
    /// (normal, area) of every element's quads around each node.
    around: Vec<Vec<(V3, f64)>>,
    /// Whether the part's drilling rule ([`drill`]) holds (the elements as they run).
    drill: bool,
}

impl Statics {
    fn new(f: Formulation, sec: &Section, mesh: &Mesh) -> Statics {
        let n = 6 * mesh.nodes.len();
        let b = mesh
            .quads
            .iter()
            .map(|q| {
                let (lo, hi) = (q.iter().min().unwrap(), q.iter().max().unwrap());
                6 * (hi - lo) as usize + 5
            })
            .max()
            .unwrap();
        let mut k = Band {
            n,
            b,
            a: vec![0.0; n * (2 * b + 1)],
        };
        let mut around = vec![Vec::new(); mesh.nodes.len()];
        for q in &mesh.quads {
            let x = q.map(|i| mesh.nodes[i as usize]);
            let o = element_forces(f, sec, &x, &[[0.0; 3]; 4], &[[0.0; 3]; 4]);
            for &i in q {
                around[i as usize].push((o.normal, o.area));
            }
            for j in 0..24 {
                let (mut v, mut w) = ([[0.0; 3]; 4], [[0.0; 3]; 4]);
                if j % 6 < 3 {
                    v[j / 6][j % 6] = 1.0;
                } else {
                    w[j / 6][j % 6 - 3] = 1.0;
                }
                let out = element_forces(f, sec, &x, &v, &w);
                let col = 6 * q[j / 6] as usize + j % 6;
                for (a, fa) in out.force.iter().enumerate() {
                    for (d, fd) in fa.iter().enumerate() {
                        *k.at(6 * q[a] as usize + d, col) += fd;
                    }
                }
            }
        }
        Statics {
            k,
            f: vec![0.0; n],
            fixed: vec![false; n],
            around,
            drill: true,
        }
    }

    fn fix(&mut self, node: usize, dofs: &[usize]) {
        for &d in dofs {
            self.fixed[6 * node + d] = true;
        }
    }

    fn load(&mut self, node: usize, force: V3) {
        for a in 0..3 {
            self.f[6 * node + a] += force[a];
        }
    }

    /// Solves K u = f with the fixed degrees of freedom at zero, by banded elimination (K is
    /// positive definite once supported: no pivoting). A free degree of freedom that no
    /// element resists at all (the drilling rotation of a node whose elements are coplanar,
    /// which neither formulation stiffens) is held, as the automatic single-point constraints
    /// of implicit codes do; its diagonal is exactly zero.
    fn solve(mut self) -> Vec<f64> {
        let (n, b) = (self.k.n, self.k.b);
        if self.drill {
            // The part keeps the nodal rotation normal to the drilling axis; here a penalty
            // 1e6 times the node's largest rotational stiffness holds ω·a = 0 to 1e-6.
            for i in 0..self.around.len() {
                let r = 6 * i + 3;
                let fixed = [self.fixed[r], self.fixed[r + 1], self.fixed[r + 2]];
                let Some(a) = drill::axis(self.around[i].iter().copied(), fixed) else {
                    continue;
                };
                let kr = (0..3)
                    .map(|d| self.k.at(r + d, r + d).abs())
                    .fold(0.0, f64::max);
                for c in 0..3 {
                    for d in 0..3 {
                        *self.k.at(r + c, r + d) += 1e6 * kr * a[c] * a[d];
                    }
                }
            }
        }
        let scale = (0..n).map(|r| self.k.at(r, r).abs()).fold(0.0, f64::max);
        for r in 0..n {
            if self.k.at(r, r).abs() <= 1e-14 * scale {
                self.fixed[r] = true;
            }
        }
        for r in 0..n {
            if self.fixed[r] {
                for c in r.saturating_sub(b)..(r + b + 1).min(n) {
                    *self.k.at(r, c) = 0.0;
                    *self.k.at(c, r) = 0.0;
                }
                *self.k.at(r, r) = 1.0;
                self.f[r] = 0.0;
            }
        }
        let w = 2 * b + 1;
        let diag: Vec<f64> = (0..n).map(|r| self.k.a[r * w + b]).collect();
        let mut held = 0;
        for p in 0..n {
            let piv = self.k.a[p * w + b];
            if piv <= 1e-9 * diag[p] {
                held += 1;
                for c in p..(p + b + 1).min(n) {
                    self.k.a[p * w + c + b - p] = 0.0;
                }
                self.k.a[p * w + b] = 1.0;
                self.f[p] = 0.0;
            }
            let piv = self.k.a[p * w + b];
            for r in p + 1..(p + b + 1).min(n) {
                let s = self.k.a[r * w + p + b - r] / piv;
                if s == 0.0 {
                    continue;
                }
                for c in p..(p + b + 1).min(n) {
                    self.k.a[r * w + c + b - r] -= s * self.k.a[p * w + c + b - p];
                }
                self.f[r] -= s * self.f[p];
            }
        }
        let mut u = vec![0.0; n];
        for r in (0..n).rev() {
            let mut s = self.f[r];
            for c in r + 1..(r + b + 1).min(n) {
                s -= self.k.a[r * w + c + b - r] * u[c];
            }
            u[r] = s / self.k.a[r * w + b];
        }
        if held > 0 {
            eprintln!("held {held} singular dofs");
        }
        u
    }
}

fn section(h: f64, e: f64, nu: f64) -> Section {
    Section::new(h, 5, Elastic::new(e, nu).unwrap(), 0.1)
}

/// Nodes of `mesh` where `pred` holds.
fn nodes_where(mesh: &Mesh, pred: impl Fn(V3) -> bool) -> Vec<usize> {
    (0..mesh.nodes.len())
        .filter(|&i| pred(mesh.nodes[i]))
        .collect()
}

/// Consistent nodal loads of a uniform traction `t` per unit area: A/4 of every quad to each
/// corner.
fn traction(st: &mut Statics, mesh: &Mesh, t: V3) {
    for q in &mesh.quads {
        let p = q.map(|i| mesh.nodes[i as usize]);
        let n = element::cross(element::sub(p[2], p[0]), element::sub(p[3], p[1]));
        let area = 0.5 * element::dot(n, n).sqrt();
        for &i in q {
            st.load(i as usize, t.map(|a| a * area / 4.0));
        }
    }
}

const TOL: f64 = 1e-9;

// ---------------------------------------------------------------------------------------------
// Scordelis–Lo roof (MacNeal & Harder 1985, §2.5): R 25, L 50, 80° arc, t 0.25, E 4.32e8,
// ν 0, self weight 90 per unit area, rigid diaphragms at the curved ends, free straight edges.
// Quarter model x ∈ [0, 25] (diaphragm at x = 0, symmetry at x = 25), θ ∈ [0, 40°] (symmetry at
// the crown). Reference: 0.3024 vertical displacement at the middle of the free edge (the
// value MacNeal & Harder normalise by; deep-shell theory gives 0.3086).

fn scordelis_lo(f: Formulation, n: usize) -> f64 {
    scordelis_lo_with_rayleigh(f, n).0
}

/// The roof's deflection and the Rayleigh estimate ω_R of its lowest frequency for density
/// 360 (ρ h = 90: ω² = f·u / Σ m u², lumped masses ρ h A/4).
fn scordelis_lo_with_rayleigh(f: Formulation, n: usize) -> (f64, f64) {
    let mesh = CylinderPanel {
        radius: 25.0,
        length: 25.0,
        angle: 40f64.to_radians(),
        cells: [n, n],
    }
    .mesh();
    let mut st = Statics::new(f, &section(0.25, 4.32e8, 0.0), &mesh);
    traction(&mut st, &mesh, [0.0, 0.0, -90.0]);
    for i in 0..mesh.nodes.len() {
        let p = mesh.nodes[i];
        if p[0].abs() < TOL {
            st.fix(i, &[1, 2, 3]); // diaphragm: u_y = u_z = 0, θ_x = 0
        }
        if (p[0] - 25.0).abs() < TOL {
            st.fix(i, &[0, 4, 5]); // symmetry plane x = 25
        }
        if p[1].abs() < TOL {
            st.fix(i, &[1, 3, 5]); // crown, symmetry plane y = 0
        }
    }
    let edge = nodes_where(&mesh, |p| (p[0] - 25.0).abs() < TOL && p[1] > 16.0);
    assert_eq!(edge.len(), 1);
    let load = st.f.clone();
    let u = st.solve();
    let work: f64 = load.iter().zip(&u).map(|(f, u)| f * u).sum();
    let mut mu2 = 0.0;
    for q in &mesh.quads {
        let p = q.map(|i| mesh.nodes[i as usize]);
        let nrm = element::cross(element::sub(p[2], p[0]), element::sub(p[3], p[1]));
        let m = 90.0 * 0.5 * element::dot(nrm, nrm).sqrt() / 4.0;
        for &i in q {
            mu2 += m * (0..3).map(|a| u[6 * i as usize + a].powi(2)).sum::<f64>();
        }
    }
    (-u[6 * edge[0] + 2], (work / mu2).sqrt())
}

// ---------------------------------------------------------------------------------------------
// Pinched cylinder with rigid end diaphragms (MacNeal & Harder 1985, §2.7; Belytschko et al.
// 1985): R 300, L 600, t 3, E 3e6, ν 0.3, two opposite unit loads pinching the middle section.
// Octant model x ∈ [0, 300] (diaphragm at x = 0, symmetry at x = 300), θ ∈ [0, 90°] (symmetry
// at y = 0 and z = 0), load 1/4 at (300, 0, R) towards the axis. Reference: 1.8248e-5 under the
// load.

fn pinched_cylinder(f: Formulation, n: usize) -> f64 {
    let (r, half) = (300.0, 300.0);
    let mesh = CylinderPanel {
        radius: r,
        length: half,
        angle: RIGHT,
        cells: [n, n],
    }
    .mesh();
    let mut st = Statics::new(f, &section(3.0, 3e6, 0.3), &mesh);
    for i in 0..mesh.nodes.len() {
        let p = mesh.nodes[i];
        if p[0].abs() < TOL {
            st.fix(i, &[1, 2, 3]);
        }
        if (p[0] - half).abs() < TOL {
            st.fix(i, &[0, 4, 5]);
        }
        if p[1].abs() < TOL {
            st.fix(i, &[1, 3, 5]);
        }
        if p[2].abs() < 1e-6 {
            st.fix(i, &[2, 3, 4]);
        }
    }
    let top = nodes_where(&mesh, |p| (p[0] - half).abs() < TOL && p[1].abs() < TOL)[0];
    st.load(top, [0.0, 0.0, -0.25]);
    -st.solve()[6 * top + 2]
}

// ---------------------------------------------------------------------------------------------
// Pinched hemisphere with an 18° hole (MacNeal & Harder 1985, §2.6): R 10, t 0.04, E 6.825e7,
// ν 0.3, four radial point loads of 2 on the equator, alternately outward and inward, the
// polar hole's edge free. Quarter model (symmetry at x = 0 and y = 0), loads 1 at (R, 0, 0)
// along +x and at (0, R, 0) along −y; the pole axis motion is held at one node (u_z at the
// hole's edge on y = 0). Reference 0.094 (MacNeal & Harder's value, from the Morley–Morris
// solution; 0.0924 is the lower value of later studies) along the load.

fn pinched_hemisphere(f: Formulation, n: usize) -> f64 {
    let mesh = SphereZone {
        radius: 10.0,
        top: 72f64.to_radians(),
        longitude: RIGHT,
        cells: [n, n],
    }
    .mesh();
    let mut st = Statics::new(f, &section(0.04, 6.825e7, 0.3), &mesh);
    for i in 0..mesh.nodes.len() {
        let p = mesh.nodes[i];
        if p[0].abs() < 1e-9 {
            st.fix(i, &[0, 4, 5]);
        }
        if p[1].abs() < 1e-9 {
            st.fix(i, &[1, 3, 5]);
        }
    }
    let hole = nodes_where(&mesh, |p| p[1].abs() < 1e-9 && p[2] > 9.5)[0];
    st.fix(hole, &[2]);
    let a = nodes_where(&mesh, |p| (p[0] - 10.0).abs() < 1e-9)[0];
    let b = nodes_where(&mesh, |p| (p[1] - 10.0).abs() < 1e-9)[0];
    st.load(a, [1.0, 0.0, 0.0]);
    st.load(b, [0.0, -1.0, 0.0]);
    st.solve()[6 * a]
}

// ---------------------------------------------------------------------------------------------
// Twisted beam (MacNeal & Harder 1985, §2.4): L 12, width 1.1, t 0.32, E 29e6, ν 0.22, twisted
// by 90° from the clamped root to the tip, a unit tip load (spread equally over the tip
// nodes) along the tip's width (global z, "in-plane": 5.424e-3) or along its normal (global
// y, "out-of-plane": 1.754e-3), the tip displacement along the load.

fn twisted_beam(f: Formulation, n: [usize; 2], load: usize) -> f64 {
    let mesh = TwistedStrip {
        length: 12.0,
        width: 1.1,
        twist: RIGHT,
        cells: n,
    }
    .mesh();
    let mut st = Statics::new(f, &section(0.32, 29e6, 0.22), &mesh);
    let tip = nodes_where(&mesh, |p| (p[0] - 12.0).abs() < TOL);
    for i in nodes_where(&mesh, |p| p[0].abs() < TOL) {
        st.fix(i, &[0, 1, 2, 3, 4, 5]);
    }
    for &i in &tip {
        let mut p = [0.0; 3];
        p[load] = 1.0 / tip.len() as f64;
        st.load(i, p);
    }
    let u = st.solve();
    tip.iter().map(|&i| u[6 * i + load]).sum::<f64>() / tip.len() as f64
}

// ---------------------------------------------------------------------------------------------
// Straight cantilever (MacNeal & Harder 1985, §2.2): L 6, width 0.2, t 0.1, E 1e7, ν 0.3, clamped
// root, unit tip load in plane (0.1081) or out of plane (0.4321).
// Curved cantilever (§2.3): quarter ring, inner radius 4.12, outer 4.32, t 0.1, E 1e7,
// ν 0.25, clamped at θ = 0, unit load at the free end in plane (0.08734) or out of plane
// (0.5022).

fn straight_cantilever(f: Formulation, n: [usize; 2], load: usize) -> f64 {
    let mesh = RectangleGrid {
        origin: [0.0; 3],
        size: [6.0, 0.2],
        cells: n,
    }
    .mesh();
    cantilever(
        f,
        &mesh,
        &section(0.1, 1e7, 0.3),
        |p| p[0].abs() < TOL,
        |p| (p[0] - 6.0).abs() < TOL,
        load,
    )
}

fn curved_cantilever(f: Formulation, n: [usize; 2], load: usize) -> f64 {
    let mesh = RingSector {
        inner: 4.12,
        outer: 4.32,
        angle: RIGHT,
        cells: n,
    }
    .mesh();
    cantilever(
        f,
        &mesh,
        &section(0.1, 1e7, 0.25),
        |p| p[1].abs() < TOL,
        |p| p[0].abs() < 1e-9,
        load,
    )
}

fn cantilever(
    f: Formulation,
    mesh: &Mesh,
    sec: &Section,
    root: impl Fn(V3) -> bool,
    tip: impl Fn(V3) -> bool,
    load: usize,
) -> f64 {
    let mut st = Statics::new(f, sec, mesh);
    let tip = nodes_where(mesh, tip);
    for i in nodes_where(mesh, root) {
        st.fix(i, &[0, 1, 2, 3, 4, 5]);
    }
    for &i in &tip {
        let mut p = [0.0; 3];
        p[load] = 1.0 / tip.len() as f64;
        st.load(i, p);
    }
    let u = st.solve();
    tip.iter().map(|&i| u[6 * i + load]).sum::<f64>() / tip.len() as f64
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn obstacle_survey() {
    for f in FORMS {
        for n in [4, 8, 16, 32] {
            eprintln!(
                "{} scordelis {n}: {:.4}",
                name(f),
                scordelis_lo(f, n) / 0.3024
            );
        }
        for n in [4, 8, 16, 32] {
            eprintln!(
                "{} pinched cyl {n}: {:.4}",
                name(f),
                pinched_cylinder(f, n) / 1.8248e-5
            );
        }
        for n in [4, 8, 16, 32] {
            eprintln!(
                "{} hemisphere {n}: {:.4}",
                name(f),
                pinched_hemisphere(f, n) / 0.094
            );
        }
        for n in [[12, 2], [24, 4], [48, 8]] {
            eprintln!(
                "{} twisted {n:?}: y {:.4} z {:.4}",
                name(f),
                twisted_beam(f, n, 1) / 1.754e-3,
                twisted_beam(f, n, 2) / 5.424e-3
            );
        }
        for n in [[6, 1], [24, 4]] {
            eprintln!(
                "{} straight {n:?}: in {:.4} out {:.4}",
                name(f),
                straight_cantilever(f, n, 1) / 0.1081,
                straight_cantilever(f, n, 2) / 0.4321
            );
            eprintln!(
                "{} curved {n:?}: in {:.4} out {:.4}",
                name(f),
                curved_cantilever(f, n, 1) / 0.08734,
                curved_cantilever(f, n, 2) / 0.5022
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The explicit part on the same problems.

fn part(f: Formulation, mesh: Mesh, sec: &Section, rho: f64, boundary: ShellBoundary) -> ShellPart {
    ShellPart::new(ShellSpec {
        name: "shell",
        elastic: sec.elastic,
        density: rho,
        thickness: sec.thickness,
        layers: sec.points.len(),
        hourglass: sec.hourglass,
        mesh,
        boundary,
        pressure: None,
        damping: 0.0,
        gravity: [0.0; 3],
    })
    .with_formulation(f)
}

/// One kick–drift–kick step of the part alone.
fn step(part: &mut ShellPart, dt: f64, timers: &mut Timers) {
    part.kick(dt);
    part.drift(dt);
    part.forces(timers).unwrap();
    part.correct(dt);
}

/// The Scordelis–Lo roof (8 × 8 quarter) relaxed by damped dynamics: density 360 so that the
/// self weight is gravity 1 (ρ h g = 90), mass damping 2 ω_R with ω_R the Rayleigh estimate
/// of the lowest mode from the linear solution (ω² = f·u / Σ m u²), run for 12 of its periods
/// ((1 + ωt) e^(−ωt) < 1e-30 of the step load). Returns the mid free edge deflection.
fn scordelis_lo_relaxed(f: Formulation, n: usize, omega: f64) -> f64 {
    let mesh = CylinderPanel {
        radius: 25.0,
        length: 25.0,
        angle: 40f64.to_radians(),
        cells: [n, n],
    }
    .mesh();
    let sec = section(0.25, 4.32e8, 0.0);
    let mut p = ShellPart::new(ShellSpec {
        name: "roof",
        elastic: sec.elastic,
        density: 360.0,
        thickness: 0.25,
        layers: 5,
        hourglass: 0.1,
        mesh,
        boundary: ShellBoundary::Free,
        pressure: None,
        damping: 2.0 * omega,
        gravity: [0.0, 0.0, -1.0],
    })
    .with_formulation(f);
    for i in 0..p.node_count() {
        let x = p.x0[i];
        let mut d = [false; 6];
        if x[0].abs() < TOL {
            for k in [1, 2, 3] {
                d[k] = true;
            }
        }
        if (x[0] - 25.0).abs() < TOL {
            for k in [0, 4, 5] {
                d[k] = true;
            }
        }
        if x[1].abs() < TOL {
            for k in [1, 3, 5] {
                d[k] = true;
            }
        }
        p.fix(i, d);
    }
    let edge = p.nearest_node([
        25.0,
        25.0 * 40f64.to_radians().sin(),
        25.0 * 40f64.to_radians().cos(),
    ]);
    let mut timers = Timers::default();
    p.init(&mut timers).unwrap();
    let dt = p.stable_dt();
    let steps = (12.0 * 2.0 * PI / omega / dt) as usize;
    for _ in 0..steps {
        step(&mut p, dt, &mut timers);
    }
    -p.displacement(edge)[2]
}

/// The first frequency of a clamped square plate (a 1, h 0.01, steel), n × n, from the period
/// of its free vibration started by a velocity in the shape sin²(πx) sin²(πy) (the symmetric
/// higher modes it excites carry < 1 % of the energy), undamped, over three periods; the
/// period is the mean spacing of the centre's upward zero crossings.
fn clamped_plate_frequency(f: Formulation, n: usize) -> f64 {
    let (a, h, e, nu, rho) = (1.0, 0.01, 200e9, 0.3, 7850.0);
    let mesh = RectangleGrid {
        origin: [0.0; 3],
        size: [a, a],
        cells: [n, n],
    }
    .mesh();
    let mut p = part(f, mesh, &section(h, e, nu), rho, ShellBoundary::Clamped);
    for i in 0..p.node_count() {
        let x = p.x0[i];
        p.v[i][2] = 1e-3 * ((PI * x[0] / a).sin() * (PI * x[1] / a).sin()).powi(2);
    }
    let centre = p.nearest_node([0.5 * a, 0.5 * a, 0.0]);
    let d = e * h.powi(3) / (12.0 * (1.0 - nu * nu));
    let leissa = 35.99 / (a * a) * (d / (rho * h)).sqrt();
    let mut timers = Timers::default();
    p.init(&mut timers).unwrap();
    let dt = p.stable_dt();
    let steps = (3.3 * 2.0 * PI / leissa / dt) as usize;
    let (mut last, mut ups) = (0.0, Vec::new());
    for k in 0..steps {
        step(&mut p, dt, &mut timers);
        let z = p.displacement(centre)[2];
        if last < 0.0 && z >= 0.0 {
            ups.push((k as f64 + last / (last - z)) * dt);
        }
        last = z;
    }
    assert!(ups.len() >= 2, "{ups:?}");
    let period = (ups[ups.len() - 1] - ups[0]) / (ups.len() - 1) as f64;
    2.0 * PI / period / leissa
}

#[test]
#[cfg_attr(debug_assertions, ignore = "release only: cargo test --release")]
fn dynamic_survey() {
    for f in FORMS {
        let (w, omega) = scordelis_lo_with_rayleigh(f, 8);
        let relaxed = scordelis_lo_relaxed(f, 8, omega);
        eprintln!(
            "{} roof 8: linear {w:.5} relaxed {relaxed:.5} omega {omega:.4}",
            name(f)
        );
        for n in [8, 16] {
            eprintln!(
                "{} clamped plate {n}: {:.4}",
                name(f),
                clamped_plate_frequency(f, n)
            );
        }
    }
}
