//! Shell materials: plane-stress plasticity against its hardening laws, damage against its
//! closed forms and ODE.
//!
//! Tolerances. The return mapping stops at |σ_eq − σ_y|/σ_y ≤ 1e-13 (`RETURN_TOLERANCE`) and
//! the test's σ_yy = 0 solve at |σ_yy| ≤ 1e-13 σ_y0, so stresses on a stress path match the
//! hardening law to ~1e-13 and the 1e-8 asked of them leaves five orders for rounding growth.
//! Strains summed over n increments carry ~n·1e-16 relative rounding (n ≤ 2000 here).

use rupture::material::damage::{DamageLaw, DamageState, Lemaitre, triaxiality_factor};
use rupture::material::hardening::{Hardening, HardeningLaw, Linear, Swift, Table};
use rupture::material::plasticity::{PointState, VonMises, von_mises};
use rupture::material::{Update, library};

const E: f64 = 200e9;
const NU: f64 = 0.33;

fn linear() -> VonMises {
    VonMises::new(E, NU, Linear::new(200e6, 2e9).unwrap().into()).unwrap()
}

fn swift() -> VonMises {
    VonMises::new(E, NU, Swift::new(166.5e6, 1186.4e6, 0.219).unwrap().into()).unwrap()
}

/// Kinks, a softening segment and the flat extrapolation past 0.2.
fn table() -> VonMises {
    let points = vec![
        (0.0, 200e6),
        (0.002, 230e6),
        (0.01, 280e6),
        (0.05, 320e6),
        (0.1, 330e6),
        (0.2, 325e6),
    ];
    VonMises::new(E, NU, Table::new(points).unwrap().into()).unwrap()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Root of an increasing `f` in [lo, hi] by Illinois regula falsi, to |f| ≤ tol or the
/// resolution of f64.
fn solve(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64, tol: f64) -> f64 {
    let (mut flo, mut fhi) = (f(lo), f(hi));
    assert!(
        flo < 0.0 && fhi > 0.0,
        "no bracket: f({lo}) = {flo}, f({hi}) = {fhi}"
    );
    let mut side = 0;
    for _ in 0..200 {
        let mut x = lo - flo * (hi - lo) / (fhi - flo);
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let fx = f(x);
        if fx.abs() <= tol || hi - lo <= 4.0 * f64::EPSILON * hi.abs().max(lo.abs()) {
            return x;
        }
        if fx < 0.0 {
            (lo, flo) = (x, fx);
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        } else {
            (hi, fhi) = (x, fx);
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        }
    }
    panic!("no convergence in [{lo}, {hi}]");
}

/// One uniaxial-stress increment: Δε_xx given, Δε_yy solved so that σ_yy = 0 (γ_xy = 0).
fn uniaxial_step(m: &VonMises, st: &mut PointState, dexx: f64) -> (Update, f64) {
    let tol = 1e-13 * m.hardening().yield_stress(0.0);
    let syy = |deyy: f64| {
        let mut trial = *st;
        m.update(&mut trial, [dexx, deyy, 0.0]).stress[1]
    };
    // σ_yy(Δε_yy) increases; Δε_yy = 0 (plane strain) gives tension, −Δε_xx compression.
    let deyy = solve(syy, -dexx, 0.0, tol);
    (m.update(st, [dexx, deyy, 0.0]), deyy)
}

/// Total strains along a path, for checks through the 3-D elastic law.
#[derive(Default, Clone, Copy)]
struct Strain {
    xx: f64,
    yy: f64,
    gxy: f64,
    zz: f64,
}

impl Strain {
    fn add(&mut self, de: [f64; 3], up: &Update) {
        self.xx += de[0];
        self.yy += de[1];
        self.gxy += de[2];
        self.zz += up.deps_zz;
    }
}

/// The 3-D stress [xx, yy, zz, xy] that Hooke's law gives for ε − ε^p, with ε^p_zz = −(ε^p_xx
/// + ε^p_yy): σ_zz = 0 and the in-plane stress back iff Δε_zz and the plastic strain are right.
fn stress_3d(eps: Strain, st: &PointState) -> [f64; 4] {
    let ep = st.plastic_strain;
    let e = [eps.xx - ep[0], eps.yy - ep[1], eps.zz + ep[0] + ep[1]];
    let mu = E / (2.0 * (1.0 + NU));
    let lambda = E * NU / ((1.0 + NU) * (1.0 - 2.0 * NU));
    let tr = e[0] + e[1] + e[2];
    [
        lambda * tr + 2.0 * mu * e[0],
        lambda * tr + 2.0 * mu * e[1],
        lambda * tr + 2.0 * mu * e[2],
        mu * (eps.gxy - ep[2]),
    ]
}

#[test]
fn uniaxial_stress_path_follows_the_hardening_law() {
    for (name, m) in [("linear", linear()), ("swift", swift()), ("table", table())] {
        let mut st = PointState::default();
        let mut eps = Strain::default();
        let (mut worst_law, mut worst_zz, mut plastic_steps) = (0.0_f64, 0.0_f64, 0);
        let dexx = 5e-4;
        for _ in 0..600 {
            let (up, deyy) = uniaxial_step(&m, &mut st, dexx);
            eps.add([dexx, deyy, 0.0], &up);
            let s = up.stress[0];
            if up.dp > 0.0 {
                plastic_steps += 1;
                worst_law = worst_law.max(rel(s, m.hardening().yield_stress(st.p)));
            } else {
                assert!(s <= m.hardening().yield_stress(st.p));
            }
            // Uniaxial stress: the two transverse strains are equal, ε_zz = ε_yy = −νσ/E − p/2
            // (ε^p = p [1, −½, −½]).
            let analytic = -NU * s / E - 0.5 * st.p;
            worst_zz = worst_zz
                .max(rel(eps.zz, analytic))
                .max(rel(eps.yy, analytic));
            // ε^p_xx = p in uniaxial stress, so p = ε_xx − σ/E (exact up to rounding).
            let p_from_strain = eps.xx - s / E;
            assert!((st.p - p_from_strain).abs() <= 1e-12 * eps.xx, "{name}");
        }
        eprintln!(
            "{name} uniaxial: {plastic_steps} plastic steps, max |σ/σ_y(p) − 1| = {worst_law:.1e}, \
             max rel. error of ε_yy, ε_zz = {worst_zz:.1e}"
        );
        assert!(plastic_steps > 590, "{name}");
        assert!(worst_law <= 1e-8, "{name}: {worst_law:e}");
        // 600 summed increments: ~1e-13; 1e-10 still catches any missing term in Δε_zz.
        assert!(worst_zz <= 1e-10, "{name}: {worst_zz:e}");
        if name == "linear" {
            // σ = σ_y0 + H p and ε = σ/E + p: p = (Eε − σ_y0)/(E + H).
            let p = (E * eps.xx - 200e6) / (E + 2e9);
            eprintln!("linear uniaxial: p vs closed form {:.1e}", rel(st.p, p));
            assert!(rel(st.p, p) <= 1e-10);
        }
    }
}

#[test]
fn equibiaxial_path_follows_the_hardening_law() {
    for (name, m) in [("linear", linear()), ("swift", swift()), ("table", table())] {
        let mut st = PointState::default();
        let mut eps = Strain::default();
        let (mut worst_law, mut worst_strain) = (0.0_f64, 0.0_f64);
        for _ in 0..400 {
            let de = [5e-4, 5e-4, 0.0];
            let up = m.update(&mut st, de);
            eps.add(de, &up);
            let [sxx, syy, sxy] = up.stress;
            assert_eq!(sxx, syy, "{name}: symmetric path, symmetric stress");
            assert_eq!(sxy, 0.0);
            if up.dp > 0.0 {
                worst_law = worst_law.max(rel(sxx, m.hardening().yield_stress(st.p)));
            }
            // ε^p = p [½, ½, −1]: ε_xx = (1 − ν)σ/E + p/2, ε_zz = −2νσ/E − p.
            let exx = (1.0 - NU) * sxx / E + 0.5 * st.p;
            let ezz = -2.0 * NU * sxx / E - st.p;
            worst_strain = worst_strain.max(rel(eps.xx, exx)).max(rel(eps.zz, ezz));
        }
        eprintln!(
            "{name} equibiaxial: max |σ/σ_y(p) − 1| = {worst_law:.1e}, \
             max rel. strain error = {worst_strain:.1e}"
        );
        assert!(worst_law <= 1e-8, "{name}: {worst_law:e}");
        assert!(worst_strain <= 1e-10, "{name}: {worst_strain:e}");
    }
}

#[test]
fn elastic_steps_are_exact() {
    let m = swift();
    let el = *m.elastic();
    let mut st = PointState::default();
    // Mixed increments that stay below yield (σ_eq ≤ 0.7 σ_y0 along the way).
    let incs = [
        [1e-4, -2e-5, 3e-5],
        [2e-4, 1e-4, -1e-4],
        [-5e-5, 1e-4, 2e-4],
        [-3e-4, -2e-4, -1e-4],
    ];
    for de in incs {
        let before = st.stress;
        let up = m.update(&mut st, de);
        let ds = el.stress(de);
        assert_eq!(
            up.stress,
            [before[0] + ds[0], before[1] + ds[1], before[2] + ds[2]]
        );
        assert_eq!(up.dp, 0.0);
        assert_eq!(up.deps_zz, el.out_of_plane_strain(de));
        assert!(von_mises(up.stress) < 0.7 * 166.5e6);
    }
    assert_eq!((st.p, st.plastic_strain), (0.0, [0.0; 3]));
    // Unloading from a plastic state is elastic, with the same exactness.
    m.update(&mut st, [5e-3, 0.0, 2e-3]);
    let (p, ep, before) = (st.p, st.plastic_strain, st.stress);
    assert!(p > 0.0);
    let de = [-1e-3, 0.0, -4e-4];
    let up = m.update(&mut st, de);
    let ds = el.stress(de);
    assert_eq!(
        up.stress,
        [before[0] + ds[0], before[1] + ds[1], before[2] + ds[2]]
    );
    assert_eq!((up.dp, st.p, st.plastic_strain), (0.0, p, ep));
    assert_eq!(up.deps_zz, el.out_of_plane_strain(de));
}

/// Backward Euler is exact on a radial stress path for any isotropic hardening: the final
/// state solves the same equations (σ = σ_y(p) in a fixed direction, ε = C⁻¹σ + p N) whatever
/// the increments.
#[test]
fn one_big_step_equals_many_small_ones_on_radial_paths() {
    for (name, m) in [("linear", linear()), ("swift", swift())] {
        let target = 0.05;
        // Uniaxial stress.
        let run = |n: usize| {
            let mut st = PointState::default();
            let mut eps = Strain::default();
            for _ in 0..n {
                let (up, deyy) = uniaxial_step(&m, &mut st, target / n as f64);
                eps.add([target / n as f64, deyy, 0.0], &up);
            }
            (st, eps)
        };
        let ((a, ea), (b, eb)) = (run(1), run(100));
        let diffs = [
            rel(a.stress[0], b.stress[0]),
            rel(a.p, b.p),
            rel(ea.yy, eb.yy),
            rel(ea.zz, eb.zz),
            rel(a.plastic_strain[0], b.plastic_strain[0]),
        ];
        let worst = diffs.iter().cloned().fold(0.0, f64::max);
        eprintln!("{name} uniaxial, 1 vs 100 steps: max rel. difference {worst:.1e}");
        assert!(worst <= 1e-8, "{name}: {diffs:?}");
        // Equibiaxial strain: no outer solve, the path is radial by symmetry.
        let run = |n: usize| {
            let mut st = PointState::default();
            let mut ezz = 0.0;
            for _ in 0..n {
                let de = target / n as f64;
                ezz += m.update(&mut st, [de, de, 0.0]).deps_zz;
            }
            (st, ezz)
        };
        let ((a, za), (b, zb)) = (run(1), run(100));
        let worst = rel(a.stress[0], b.stress[0])
            .max(rel(a.p, b.p))
            .max(rel(za, zb));
        eprintln!("{name} equibiaxial, 1 vs 100 steps: max rel. difference {worst:.1e}");
        assert!(worst <= 1e-8, "{name}");
    }
}

/// Tiny deterministic generator (no dependency; the sequence only has to be varied).
struct Lcg(u64);

impl Lcg {
    /// Uniform in [−1, 1).
    fn uniform(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// A non-proportional path with loading, unloading and shear: every plastic step is on the
/// yield surface, every elastic one inside it, and the 3-D elastic law applied to ε − ε^p
/// (with ε_zz = Σ Δε_zz) gives back σ_zz = 0 and the returned in-plane stress.
#[test]
fn general_paths_satisfy_consistency_and_plane_stress() {
    for (name, m) in [("linear", linear()), ("swift", swift()), ("table", table())] {
        let mut rng = Lcg(7);
        let mut st = PointState::default();
        let mut eps = Strain::default();
        let (mut worst_f, mut worst_3d, mut plastic, mut elastic) = (0.0_f64, 0.0_f64, 0, 0);
        for i in 0..2000 {
            // Steps up to ~4 yield strains, occasionally 40 (an impact-like increment).
            let scale = if i % 97 == 0 { 3e-2 } else { 3e-3 };
            let de = [
                scale * rng.uniform() + 2e-4,
                scale * rng.uniform(),
                2.0 * scale * rng.uniform(),
            ];
            let p_before = st.p;
            let up = m.update(&mut st, de);
            eps.add(de, &up);
            let sy = m.hardening().yield_stress(st.p);
            let f = (von_mises(up.stress) - sy) / sy;
            if up.dp > 0.0 {
                plastic += 1;
                worst_f = worst_f.max(f.abs());
                assert!((st.p - p_before - up.dp).abs() <= 1e-15 * st.p);
            } else {
                elastic += 1;
                assert!(
                    f <= 1e-15,
                    "{name}: elastic step outside the surface, f = {f:e}"
                );
            }
            let s3 = stress_3d(eps, &st);
            let err = [
                s3[0] - up.stress[0],
                s3[1] - up.stress[1],
                s3[2],
                s3[3] - up.stress[2],
            ];
            worst_3d = err.iter().fold(worst_3d, |w, e| w.max(e.abs() / sy));
        }
        eprintln!(
            "{name} general path: {plastic} plastic / {elastic} elastic steps, max |f|/σ_y = \
             {worst_f:.1e}, max 3-D stress mismatch (σ_zz included) / σ_y = {worst_3d:.1e}"
        );
        assert!(
            plastic > 100 && elastic > 100,
            "{name}: exercise both branches"
        );
        assert!(worst_f <= 1e-10, "{name}: {worst_f:e}");
        // Strains of O(0.1–1) summed over 2000 steps lose up to ~1e-13 absolute; times
        // λ + 2μ ≈ 4E over σ_y ≈ E/1000 that is ≲ 1e-9 (measured ~1e-12).
        assert!(worst_3d <= 1e-8, "{name}: {worst_3d:e}");
    }
}

#[test]
fn table_of_a_linear_law_reproduces_it() {
    let lin = linear();
    let tab = VonMises::new(
        E,
        NU,
        Table::new(vec![(0.0, 200e6), (10.0, 200e6 + 10.0 * 2e9)]).unwrap(),
    )
    .unwrap();
    let (mut a, mut b) = (PointState::default(), PointState::default());
    let mut rng = Lcg(3);
    for _ in 0..300 {
        let de = [
            3e-3 * rng.uniform() + 5e-4,
            3e-3 * rng.uniform(),
            3e-3 * rng.uniform(),
        ];
        let (ua, ub) = (lin.update(&mut a, de), tab.update(&mut b, de));
        for i in 0..3 {
            // Same equations, different roundings of σ_y: ~1e-15 per step, compounding slowly.
            assert!((ua.stress[i] - ub.stress[i]).abs() <= 1e-11 * 200e6);
        }
        assert!((a.p - b.p).abs() <= 1e-11 * a.p.max(1e-3));
    }
}

// ---- damage ----

/// τ_c far below Δt: the delay cap makes D = D_nc on every step.
fn instant(law: Lemaitre) -> Lemaitre {
    Lemaitre {
        tau_c: 1e-15,
        ..law
    }
}

const DT: f64 = 1e-7;

#[test]
fn triaxiality_factor_is_one_in_uniaxial_tension() {
    for nu in [0.0, 0.25, 0.3, 0.33, 0.49] {
        // ⅔(1 + ν) + ⅓(1 − 2ν) = 1: a few roundings.
        let r = triaxiality_factor(nu, 1.0 / 3.0);
        assert!((r - 1.0).abs() <= 4.0 * f64::EPSILON, "ν {nu}: {r}");
    }
}

/// Drives a stress path (`step` advances plasticity by a strain scale `de`) with damage until
/// the point fails, halving the last increment down to 1e-12 so the failure is located. Returns
/// (p at failure, D at failure, max |D − D_c p̂/ε_R| / D_c before).
fn fail_point(
    law: &Lemaitre,
    mut step: impl FnMut(&mut PointState, f64) -> Update,
    expected_r: f64,
) -> (f64, f64, f64) {
    let (mut st, mut ds) = (PointState::default(), DamageState::default());
    let mut de = 2e-3;
    let mut worst = 0.0_f64;
    loop {
        let (mut st2, mut ds2) = (st, ds);
        let up = step(&mut st2, de);
        law.update(&mut ds2, NU, up.stress, up.dp, DT);
        // p̂ = R_ν p on a proportional path, and D = D_nc with no delay.
        assert!(rel(ds2.p_hat, expected_r * st2.p) <= 1e-10 || st2.p == 0.0);
        if law.failed(&ds2) {
            if de < 1e-12 {
                return (st2.p, ds2.d, worst);
            }
            de *= 0.5;
            continue;
        }
        worst = worst.max((ds2.d - law.d_c * ds2.p_hat / law.eps_r).abs() / law.d_c);
        (st, ds) = (st2, ds2);
    }
}

#[test]
fn uniaxial_tension_fails_at_the_rupture_strain() {
    let m = swift();
    let law = instant(Lemaitre::XC38);
    // D_nc is exactly D_c at p̂ = ε_R.
    assert_eq!(law.undelayed(law.eps_r), law.d_c);
    let (p, d, worst) = fail_point(&law, |st, de| uniaxial_step(&m, st, de).0, 1.0);
    eprintln!(
        "uniaxial damage: fails at p = {p} (ε_R = 0.56, rel. {:.1e}), D = {d}, \
         max |D − D_c p/ε_R|/D_c = {worst:.1e}",
        rel(p, 0.56)
    );
    // Located to ~1e-12 in strain; 1e-6 as asked.
    assert!(rel(p, 0.56) <= 1e-6);
    assert!(rel(d, 0.22) <= 1e-6);
    assert!(worst <= 1e-12);
}

#[test]
fn equibiaxial_tension_fails_proportionally_earlier() {
    let m = swift();
    let law = instant(Lemaitre::XC38);
    let r = 2.0 / 3.0 * (1.0 + NU) + 3.0 * (1.0 - 2.0 * NU) * (2.0f64 / 3.0).powi(2);
    let (p, d, worst) = fail_point(&law, |st, de| m.update(st, [de, de, 0.0]), r);
    let expected = 0.56 / r;
    eprintln!(
        "equibiaxial damage: R_ν = {r}, fails at p = {p} (ε_R/R_ν = {expected}, rel. {:.1e}), \
         D = {d}",
        rel(p, expected)
    );
    assert!(rel(p, expected) <= 1e-6);
    assert!(rel(d, 0.22) <= 1e-6);
    assert!(worst <= 1e-12);
}

/// RK4 of Ḋ = (1/τ)(1 − e^{−a(D_nc − D)}) with a step h, sampled every `every` steps.
fn rk4(tau: f64, a: f64, d_nc: f64, h: f64, steps: usize, every: usize) -> Vec<f64> {
    let f = |d: f64| (1.0 - (-a * (d_nc - d)).exp()) / tau;
    let mut d = 0.0;
    let mut out = vec![d];
    for i in 1..=steps {
        let k1 = f(d);
        let k2 = f(d + 0.5 * h * k1);
        let k3 = f(d + 0.5 * h * k2);
        let k4 = f(d + h * k3);
        d += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        if i % every == 0 {
            out.push(d);
        }
    }
    out
}

/// Max |D_discrete − D_ode| over t ∈ [0, 10τ/a] after a step in D_nc from 0, with Δt = τ/n.
fn delay_error(a: f64, n: usize) -> f64 {
    let law = Lemaitre {
        a,
        ..Lemaitre::XC38
    };
    let tau = law.tau_c;
    let d_nc = 0.9 * law.d_c;
    // p̂ that gives this D_nc (ε_D = 0).
    let mut ds = DamageState {
        d: 0.0,
        p_hat: d_nc / law.d_c * law.eps_r,
    };
    assert!(rel(law.undelayed(ds.p_hat), d_nc) < 1e-15);
    let steps = 10 * n / a.max(1.0) as usize;
    // RK4 with 100 sub-steps per Euler step: its error, O((Δt/100τ)⁴ a⁴), is < 1e-16.
    let reference = rk4(tau, a, d_nc, tau / n as f64 / 100.0, steps * 100, 100);
    let mut worst = 0.0_f64;
    for &dr in &reference[1..] {
        law.update(&mut ds, NU, [0.0; 3], 0.0, tau / n as f64);
        assert!(ds.d <= d_nc);
        worst = worst.max((ds.d - dr).abs());
    }
    worst
}

/// The discrete update is forward Euler on the delay ODE (the cap never binds for Δt ≤ τ/a).
/// Euler's global error on this contracting ODE is ≤ t·(Δt/2)·max|D̈|, with
/// |D̈| = |f′ f| = (a/τ²) e^{−aδ}(1 − e^{−aδ}) ≤ a/(4τ²), δ = D_nc − D; over t = 10τ/a that is
/// ≤ 1.25 Δt/τ. First order is checked too: halving Δt halves the error.
#[test]
fn delayed_damage_follows_its_ode() {
    for a in [1.0, 20.0] {
        let (e1, e2) = (delay_error(a, 1000), delay_error(a, 2000));
        eprintln!(
            "delay a = {a}: max |D − D_ode| = {e1:.2e} (Δt = τ/1000), {e2:.2e} (τ/2000), \
             ratio {:.3}",
            e1 / e2
        );
        assert!(e1 <= 1.25e-3, "a {a}: {e1:e}");
        assert!((1.8..2.2).contains(&(e1 / e2)), "a {a}: order {}", e1 / e2);
    }
}

#[test]
fn delayed_damage_never_overshoots() {
    let mut rng = Lcg(11);
    for a in [0.5, 1.0, 50.0] {
        let law = Lemaitre {
            a,
            ..Lemaitre::XC38
        };
        let mut ds = DamageState::default();
        for _ in 0..5000 {
            // Steps from 1e-3 τ to 100 τ; p̂ runs far past the point where D_nc reaches 1.
            let dt = law.tau_c * 10f64.powf(1.0 + 2.5 * rng.uniform());
            let dp = 2e-3 * (rng.uniform() + 1.0);
            let d0 = ds.d;
            let d = law.update(&mut ds, NU, [3e8, 1e8, 5e7], dp, dt);
            let d_nc = law.undelayed(ds.p_hat);
            assert!(
                d >= d0 && d <= d0.max(d_nc) && d <= 1.0,
                "{d0} → {d}, D_nc {d_nc}"
            );
        }
        assert_eq!(ds.d, 1.0, "fully damaged at the end");
    }
}

/// With a delay, D reaches D_c a finite time after p̂ passes ε_R (D_nc grows past D_c).
#[test]
fn delayed_point_fails_in_finite_time() {
    let law = Lemaitre::XC38;
    let d_nc = 1.1 * law.d_c;
    let mut ds = DamageState {
        d: 0.0,
        p_hat: 1.1 * law.eps_r,
    };
    // t_fail = ∫₀^{D_c} τ dD / (1 − e^{−a(D_nc − D)}), by the midpoint rule on 1e5 cells
    // (the integrand is smooth: error ~1e-10 relative).
    let cells = 100_000;
    let h = law.d_c / cells as f64;
    let t_fail: f64 = (0..cells)
        .map(|i| {
            let d = (i as f64 + 0.5) * h;
            law.tau_c * h / (1.0 - (-law.a * (d_nc - d)).exp())
        })
        .sum();
    let dt = law.tau_c / 1000.0;
    let mut t = 0.0;
    while !law.failed(&ds) {
        law.update(&mut ds, NU, [0.0; 3], 0.0, dt);
        t += dt;
        assert!(t < 10.0 * t_fail, "no failure by {t} s");
    }
    eprintln!(
        "delayed failure: t = {t:.4e} s vs ODE {t_fail:.4e} s (rel. {:.1e})",
        rel(t, t_fail)
    );
    // Euler's D error ≤ t·(Δt/2)·a/(4τ²) ≈ 3e-4 at t ≈ 2.5τ (bound above), over
    // Ḋ = (1 − e^{−a(D_nc − D_c)})/τ ≈ 0.022/τ at failure, shifts t by ≲ 0.015τ, plus one step
    // of 0.001τ: under 1 % of t_fail.
    assert!(rel(t, t_fail) <= 1e-2);
}

#[test]
fn xc38_is_ready_to_use() {
    let m = library::xc38();
    let library::Behaviour::VonMises(vm) = &m.behaviour else {
        panic!("XC38 is elasto-plastic");
    };
    let Hardening::Swift(_) = vm.hardening() else {
        panic!("Swift hardening");
    };
    let mut st = PointState::default();
    let up = vm.update(&mut st, [2e-3, 0.0, 0.0]);
    assert!(up.dp > 0.0);
    assert!(rel(von_mises(up.stress), vm.hardening().yield_stress(st.p)) <= 1e-12);
    assert_eq!(m.damage, Some(Lemaitre::XC38));
}
