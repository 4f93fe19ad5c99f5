//! Smoothing kernels: normalisation, derivative, support, and the discrete moments on a lattice.
//!
//! Lattice tolerances. On an infinite lattice Σ_j W_ij V_j − 1 is, by Poisson summation, the sum
//! of the kernel's Fourier transform over the non-zero reciprocal lattice vectors: a quadrature
//! error that depends on h/dx (not monotonically, the transform oscillates) but not on dx itself.
//! It is deterministic, so each (kernel, dimension, h/dx) gets its own bound, 2–4 times the
//! measured value and never under 5e-4 (the smallest entries sit near zero crossings of the
//! oscillation, which a nearby h/dx would not share); dx = 0.1, bounds in `LATTICE_*`:
//!
//! | Σ W V − 1      | h/dx = 1.0 | 1.3       | 2.0       |
//! |----------------|------------|-----------|-----------|
//! | cubic 2-D      | +8.6e-4    | −5.3e-5   | −4.2e-5   |
//! | cubic 3-D      | −2.8e-5    | −2.7e-3   | +7.9e-5   |
//! | Wendland 2-D   | +3.8e-2    | +1.05e-2  | +1.2e-3   |
//! | Wendland 3-D   | +3.4e-2    | +9.5e-3   | +5.5e-4   |
//!
//! The smallest plausible normalisation mistake (the other dimension's constant) moves the sum
//! by 25 % (Wendland) or 30 % (cubic); a factor π or h for 2h by far more. Each bound is asserted
//! to be under a tenth of the smallest such shift, except Wendland C2 at h/dx = 1, whose own
//! lattice error (3.8 %) is too large for that: there a wrong constant must still land 2.5
//! bounds away. The first moment has errors of the same origin, on the diagonal only:
//! 0.65–2.6 % at h/dx ≤ 1.3, ≤ 9e-4 at h/dx = 2.

use std::f64::consts::PI;

use rupture::geom::lattice;
use rupture::sph::kernel::{CubicSpline, Kernel, WendlandC2};

/// Sums at the centre particle of a lattice (spacing dx) that covers its whole support.
struct Moments<const D: usize> {
    /// Σ_j W_ij V_j.
    zeroth: f64,
    /// Σ_j ∇_i W_ij V_j.
    grad: [f64; D],
    /// Σ_j |∇_i W_ij| V_j, the scale of the cancellation in `grad`.
    grad_abs: f64,
    /// Σ_j (x_i − x_j) ⊗ ∇_i W_ij V_j, which tends to −I.
    first: [[f64; D]; D],
}

fn lattice_moments<K: Kernel, const D: usize>(ratio: f64, dx: f64) -> Moments<D> {
    let k = K::new(ratio * dx, D);
    // One spare layer beyond the support, so the sum is over the full support.
    let half = (k.radius() / dx).ceil() as usize + 1;
    let n = 2 * half + 1;
    let len = n as f64 * dx;
    let pts = lattice::fill_box([-0.5 * len; D], [0.5 * len; D], dx);
    assert_eq!(pts.len(), n.pow(D as u32));
    let ci: usize = (0..D).map(|a| half * n.pow(a as u32)).sum();
    let xi = pts[ci];
    for a in 0..D {
        assert!(xi[a].abs() < 1e-12 * dx, "centre particle at {xi:?}");
    }
    let vol = dx.powi(D as i32);
    let mut m = Moments {
        zeroth: 0.0,
        grad: [0.0; D],
        grad_abs: 0.0,
        first: [[0.0; D]; D],
    };
    let mut outside = 0.0;
    for (j, xj) in pts.iter().enumerate() {
        let mut d = [0.0; D];
        let mut r2 = 0.0;
        for a in 0..D {
            d[a] = xi[a] - xj[a];
            r2 += d[a] * d[a];
        }
        let r = r2.sqrt();
        let w = k.w(r);
        m.zeroth += w * vol;
        // The outermost layer must lie outside the support, or the lattice is too small.
        if (0..D).any(|a| d[a].abs() > (half as f64 - 0.5) * dx) {
            outside += w.abs();
        }
        if j == ci {
            continue;
        }
        let f = k.grad_factor(r);
        let mut g2 = 0.0;
        for a in 0..D {
            let g = d[a] * f;
            m.grad[a] += g * vol;
            g2 += g * g;
            for b in 0..D {
                m.first[a][b] += d[a] * (d[b] * f) * vol;
            }
        }
        m.grad_abs += g2.sqrt() * vol;
    }
    assert_eq!(outside, 0.0, "lattice smaller than the support");
    m
}

/// Relative factors by which plausible mistakes in the normalisation constant scale W.
fn wrong_factors<K: Kernel, const D: usize>() -> Vec<(&'static str, f64)> {
    let other = if D == 2 { 3 } else { 2 };
    let swap = K::new(1.0, other).w(0.0) / K::new(1.0, D).w(0.0);
    let two_d = 2f64.powi(D as i32);
    vec![
        ("the other dimension's constant", swap),
        ("a factor π too many", PI),
        ("a factor π too few", 1.0 / PI),
        ("h where 2h belongs", two_d),
        ("2h where h belongs", 1.0 / two_d),
    ]
}

/// (h/dx, bound on |Σ W V − 1|, bound on |first moment + I|, largest allowed bound as a
/// fraction of the smallest shift a wrong constant would cause).
type LatticeCase = (f64, f64, f64, f64);

const LATTICE_CUBIC_2D: [LatticeCase; 3] = [
    (1.0, 3e-3, 4e-2, 0.1),
    (1.3, 5e-4, 3e-2, 0.1),
    (2.0, 5e-4, 3e-3, 0.1),
];
const LATTICE_CUBIC_3D: [LatticeCase; 3] = [
    (1.0, 5e-4, 6e-2, 0.1),
    (1.3, 1e-2, 2e-2, 0.1),
    (2.0, 5e-4, 3e-4, 0.1),
];
const LATTICE_WENDLAND_2D: [LatticeCase; 3] = [
    (1.0, 8e-2, 7e-2, 0.4),
    (1.3, 2e-2, 7e-2, 0.1),
    (2.0, 5e-3, 3e-3, 0.1),
];
const LATTICE_WENDLAND_3D: [LatticeCase; 3] = [
    (1.0, 8e-2, 5e-2, 0.4),
    (1.3, 2e-2, 6e-2, 0.1),
    (2.0, 2e-3, 2e-3, 0.1),
];

fn check_lattice<K: Kernel, const D: usize>(name: &str, cases: &[LatticeCase]) {
    let wrong = wrong_factors::<K, D>();
    for &(ratio, tol0, tol1, discrimination) in cases {
        let label = format!("{name} {D}-D, h/dx = {ratio}");
        let m = lattice_moments::<K, D>(ratio, 0.1);

        let err0 = (m.zeroth - 1.0).abs();
        assert!(
            err0 < tol0,
            "{label}: Σ W V = {} (|error| {err0:e} ≥ {tol0:e})",
            m.zeroth
        );
        // The bound must still reject each wrong constant by a wide margin.
        for &(what, f) in &wrong {
            let shift = (f * m.zeroth - 1.0).abs();
            assert!(
                tol0 < discrimination * shift,
                "{label}: bound {tol0:e} too loose to catch {what} (Σ W V would be {})",
                f * m.zeroth
            );
        }

        // A centro-symmetric neighbourhood: the gradient sum cancels pair by pair.
        for a in 0..D {
            assert!(
                m.grad[a].abs() <= 1e-10 * m.grad_abs,
                "{label}: Σ ∇W V = {:?} (scale {})",
                m.grad,
                m.grad_abs
            );
        }

        // Σ (x_i − x_j) ⊗ ∇_i W_ij V_j = −I: a quadrature error on the diagonal, and by the
        // lattice's reflection and axis-exchange symmetries exact zeros off it and equal
        // diagonal entries.
        for a in 0..D {
            let e = (m.first[a][a] + 1.0).abs();
            assert!(
                e < tol1,
                "{label}: first moment {:?} (diagonal error {e:e} ≥ {tol1:e})",
                m.first
            );
            assert!(
                (m.first[a][a] - m.first[0][0]).abs() < 1e-12,
                "{label}: first moment not isotropic: {:?}",
                m.first
            );
            for b in 0..D {
                if a != b {
                    assert!(
                        m.first[a][b].abs() < 1e-12,
                        "{label}: first moment off-diagonal: {:?}",
                        m.first
                    );
                }
            }
        }

        // The lattice sums are scale free: a wrong power of h in the constant shows here.
        let big = lattice_moments::<K, D>(ratio, 3.0);
        assert!(
            (big.zeroth - m.zeroth).abs() < 1e-12,
            "{label}: Σ W V depends on dx: {} at dx = 0.1, {} at dx = 3",
            m.zeroth,
            big.zeroth
        );
        assert!(
            (big.first[0][0] - m.first[0][0]).abs() < 1e-12,
            "{label}: first moment depends on dx"
        );
    }
}

#[test]
fn cubic_spline_lattice_2d() {
    check_lattice::<CubicSpline, 2>("cubic spline", &LATTICE_CUBIC_2D);
}

#[test]
fn cubic_spline_lattice_3d() {
    check_lattice::<CubicSpline, 3>("cubic spline", &LATTICE_CUBIC_3D);
}

#[test]
fn wendland_c2_lattice_2d() {
    check_lattice::<WendlandC2, 2>("Wendland C2", &LATTICE_WENDLAND_2D);
}

#[test]
fn wendland_c2_lattice_3d() {
    check_lattice::<WendlandC2, 3>("Wendland C2", &LATTICE_WENDLAND_3D);
}

/// ∫ W dV over the support by composite Simpson in r, with q = 1 on a node (the cubic spline's
/// pieces join there), so each panel integrates a polynomial: the error is far below 1e-6.
fn integral<K: Kernel>(k: &K, dim: usize) -> f64 {
    let n = 4000; // a multiple of 4: r = h is a panel boundary
    let b = k.radius();
    let dr = b / n as f64;
    let shell = match dim {
        1 => 2.0,
        2 => 2.0 * PI,
        3 => 4.0 * PI,
        _ => unreachable!(),
    };
    let f = |r: f64| k.w(r) * r.powi(dim as i32 - 1);
    let mut s = f(0.0) + f(b);
    for i in 1..n {
        let wgt = if i % 2 == 1 { 4.0 } else { 2.0 };
        s += wgt * f(i as f64 * dr);
    }
    shell * s * dr / 3.0
}

fn check_normalisation<K: Kernel>(name: &str, dims: &[usize]) {
    for &dim in dims {
        for h in [0.37, 1.0, 2.5] {
            let k = K::new(h, dim);
            let v = integral(&k, dim);
            assert!(
                (v - 1.0).abs() < 1e-6,
                "{name} {dim}-D, h = {h}: ∫ W dV = {v}"
            );
        }
    }
}

#[test]
fn normalisation_by_quadrature() {
    check_normalisation::<CubicSpline>("cubic spline", &[1, 2, 3]);
    check_normalisation::<WendlandC2>("Wendland C2", &[2, 3]);
}

fn check_grad_factor<K: Kernel>(name: &str) {
    for dim in [2, 3] {
        let h = 0.7;
        let k = K::new(h, dim);
        let dr = 1e-5 * h;
        // Away from r = 0 (where dW/dr → 0) and q = 1 (where the cubic's W'' jumps).
        for q in [0.05, 0.3, 0.5, 0.7, 0.95, 1.05, 1.3, 1.5, 1.7, 1.9] {
            let r = q * h;
            let fd = (k.w(r + dr) - k.w(r - dr)) / (2.0 * dr);
            let an = k.grad_factor(r) * r;
            assert!(
                (an - fd).abs() <= 1e-6 * fd.abs(),
                "{name} {dim}-D, q = {q}: r·grad_factor = {an}, finite difference {fd}"
            );
            assert!(an < 0.0, "{name}: W must decrease inside the support");
        }
    }
}

#[test]
fn grad_factor_matches_finite_difference() {
    check_grad_factor::<CubicSpline>("cubic spline");
    check_grad_factor::<WendlandC2>("Wendland C2");
}

fn check_support<K: Kernel>(name: &str) {
    for dim in [2, 3] {
        let h = 0.45;
        let k = K::new(h, dim);
        assert_eq!(k.h(), h);
        assert_eq!(k.radius(), 2.0 * h);
        for r in [2.0 * h, 2.0 * h * (1.0 + 1e-15), 2.5 * h, 10.0 * h, 1e9 * h] {
            assert_eq!(
                k.w(r),
                0.0,
                "{name} {dim}-D: W({r}) ≠ 0 outside the support"
            );
            assert_eq!(
                k.grad_factor(r),
                0.0,
                "{name} {dim}-D: grad_factor({r}) ≠ 0 outside the support"
            );
        }
        // Continuous at the edge of the support, positive and decreasing inside.
        let w0 = k.w(0.0);
        let edge = k.w(2.0 * h * (1.0 - 1e-6));
        assert!(
            edge > 0.0 && edge < 1e-12 * w0,
            "{name}: W near 2h = {edge}"
        );
        let mut prev = w0;
        for i in 1..200 {
            let w = k.w(i as f64 * 0.01 * h);
            assert!(
                w > 0.0 && w < prev,
                "{name}: W not decreasing at q = {}",
                i as f64 * 0.01
            );
            prev = w;
        }
    }
}

#[test]
fn kernels_vanish_outside_support() {
    check_support::<CubicSpline>("cubic spline");
    check_support::<WendlandC2>("Wendland C2");
}

#[test]
fn cubic_spline_continuous_at_q_one() {
    for dim in [2, 3] {
        let h = 1.3;
        let k = CubicSpline::new(h, dim);
        let (below, above) = (h * (1.0 - 1e-12), h * (1.0 + 1e-12));
        let w1 = k.w(h);
        // Both pieces give σ/4 at q = 1.
        assert!((w1 - 0.25 * k.w(0.0)).abs() < 1e-14 * w1);
        assert!(
            (k.w(below) - k.w(above)).abs() < 1e-10 * w1,
            "W jumps at q = 1: {} vs {}",
            k.w(below),
            k.w(above)
        );
        // The first derivative is continuous too (M4 is C²).
        let (gb, ga) = (k.grad_factor(below), k.grad_factor(above));
        assert!(
            (gb - ga).abs() < 1e-10 * gb.abs(),
            "dW/dr jumps at q = 1: {gb} vs {ga}"
        );
    }
}
