//! Plane-stress von Mises plasticity with isotropic hardening.
//!
//! Algorithm: the plane-stress projected return mapping (Simo & Taylor 1986; Simo & Hughes,
//! *Computational Inelasticity*, Box 3.3), an exact backward-Euler update of the
//! plane-stress problem, so σ_zz = 0 holds by construction and there is no out-of-plane strain
//! iteration. With P the projector for which σᵀPσ = ⅔σ_eq² and Δε^p = Δγ P σ_{n+1}, the updated
//! stress is σ_{n+1} = (C⁻¹ + ΔγP)⁻¹ C⁻¹ σ_trial. C and P share the eigenvectors
//! (σ_xx + σ_yy, σ_yy − σ_xx, σ_xy), so in that basis the inverse is three scalar factors:
//!
//! - σ_xx + σ_yy scales by 1/(1 + Δγ E/(3(1 − ν))),
//! - σ_yy − σ_xx and σ_xy scale by 1/(1 + 2GΔγ).
//!
//! The one unknown Δγ solves the consistency condition g(Δγ) = σ_eq(Δγ) − σ_y(p_n + ⅔Δγσ_eq(Δγ))
//! = 0 (Simo's f = ⅓(σ_eq² − σ_y²) has the same root). Newton runs on (1 + 2GΔγ) g, which
//! undoes the hyperbolic decay of the deviatoric stress and is nearly linear in Δγ: 3–5
//! iterations from Δγ = 0 reach 1e-13 on steps of several yield strains, where Newton on g or f
//! needs up to twice as many. A bracket with bisection keeps non-smooth or softening tables safe.

use serde::{Deserialize, Serialize};

use super::elastic::Elastic;
use super::hardening::{Hardening, HardeningLaw};
use super::{MaterialError, Update};

/// Relative residual |σ_eq − σ_y| / σ_y at which the return mapping stops. Rounding in σ_eq and
/// σ_y is a few 1e-16, so this is reached in one Newton step after the quadratic phase.
pub const RETURN_TOLERANCE: f64 = 1e-13;

/// Newton with a bisection fallback: the bracket halves at least every other iteration, so
/// this many always reach [`RETURN_TOLERANCE`] or the resolution of f64.
const MAX_ITERATIONS: usize = 200;

/// History of one integration point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct PointState {
    /// Effective (undamaged) stress [σ_xx, σ_yy, σ_xy].
    pub stress: [f64; 3],
    /// In-plane plastic strain [ε^p_xx, ε^p_yy, γ^p_xy]; ε^p_zz = −(ε^p_xx + ε^p_yy).
    pub plastic_strain: [f64; 3],
    /// Accumulated plastic strain p = ∫√(⅔ ε̇^p:ε̇^p) dt.
    pub p: f64,
    /// σ_y(p) from the last update, so an elastic step costs no hardening-law evaluation. A
    /// fresh state holds 0, which only sends its first step through the exact check.
    yield_stress: f64,
}

impl PointState {
    /// A state with the given history (restarts, prestress). The cached σ_y starts at 0, so the
    /// first update re-evaluates the law; after changing `p` by hand, rebuild the state this way.
    pub fn new(stress: [f64; 3], plastic_strain: [f64; 3], p: f64) -> Self {
        Self {
            stress,
            plastic_strain,
            p,
            yield_stress: 0.0,
        }
    }

    /// σ_y(p) as of the last update (0 before the first).
    pub fn yield_stress(&self) -> f64 {
        self.yield_stress
    }
}

/// σ_eq² = σ_xx² + σ_yy² − σ_xx σ_yy + 3σ_xy².
#[inline]
pub fn von_mises_squared(s: [f64; 3]) -> f64 {
    s[0] * s[0] + s[1] * s[1] - s[0] * s[1] + 3.0 * s[2] * s[2]
}

/// The von Mises equivalent stress of a plane stress.
#[inline]
pub fn von_mises(s: [f64; 3]) -> f64 {
    von_mises_squared(s).sqrt()
}

/// Plane-stress von Mises plasticity with isotropic hardening `H`.
///
/// `H` is generic so that a shell part may monomorphise its law (`VonMises<Swift>`); the
/// default, the [`Hardening`] enum (pass `law.into()`), costs one predictable match per
/// evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct VonMises<H = Hardening> {
    elastic: Elastic,
    hardening: H,
}

impl<H: HardeningLaw> VonMises<H> {
    pub fn new(e: f64, nu: f64, hardening: H) -> Result<Self, MaterialError> {
        Ok(Self {
            elastic: Elastic::new(e, nu)?,
            hardening,
        })
    }

    pub fn elastic(&self) -> &Elastic {
        &self.elastic
    }

    pub fn hardening(&self) -> &H {
        &self.hardening
    }

    /// Advances `state` by the strain increment [Δε_xx, Δε_yy, Δγ_xy].
    ///
    /// An elastic step (σ_eq(σ_trial) ≤ σ_y(p_n)) returns the trial stress σ_n + CΔε exactly.
    /// A plastic step returns the converged backward-Euler state: σ_zz = 0, σ_eq = σ_y(p_{n+1})
    /// to [`RETURN_TOLERANCE`], and Δε_zz = −ν/E Δ(σ_xx + σ_yy) − (Δε^p_xx + Δε^p_yy).
    #[inline]
    pub fn update(&self, state: &mut PointState, strain_increment: [f64; 3]) -> Update {
        let ds = self.elastic.stress(strain_increment);
        let s_n = state.stress;
        let trial = [s_n[0] + ds[0], s_n[1] + ds[1], s_n[2] + ds[2]];
        let seq2 = von_mises_squared(trial);
        // The cached σ_y(p_n) is exact after any update; a fresh state's 0 defers to the check
        // below. Points that stay elastic never evaluate the hardening law.
        if seq2 <= state.yield_stress * state.yield_stress {
            return self.elastic_step(state, trial, strain_increment);
        }
        let sy_n = self.hardening.yield_stress(state.p);
        state.yield_stress = sy_n;
        // A non-finite trial (NaN strain) goes through unchanged for the caller to report.
        if seq2 <= sy_n * sy_n || !seq2.is_finite() {
            return self.elastic_step(state, trial, strain_increment);
        }
        self.plastic_step(state, trial, seq2.sqrt() - sy_n, sy_n)
    }

    #[inline]
    fn elastic_step(&self, state: &mut PointState, trial: [f64; 3], de: [f64; 3]) -> Update {
        state.stress = trial;
        Update {
            stress: trial,
            dp: 0.0,
            deps_zz: self.elastic.out_of_plane_strain(de),
        }
    }

    /// The return mapping, given g(0) = σ_eq(trial) − σ_y(p_n) > 0.
    fn plastic_step(&self, state: &mut PointState, trial: [f64; 3], g0: f64, sy_n: f64) -> Update {
        let e = self.elastic.young();
        let nu = self.elastic.poisson();
        let alpha = e / (3.0 * (1.0 - nu));
        let beta = 2.0 * self.elastic.shear_modulus();
        // Trial stress in the eigenbasis of C and P.
        let a = trial[0] + trial[1];
        let b = trial[1] - trial[0];
        let s = trial[2];
        let p_n = state.p;

        // Everything the iteration needs at a given Δγ.
        let eval = |x: f64| {
            let fa = 1.0 / (1.0 + alpha * x);
            let fb = 1.0 / (1.0 + beta * x);
            let (a1, b1, s1) = (a * fa, b * fb, s * fb);
            let seq = (0.25 * a1 * a1 + 0.75 * b1 * b1 + 3.0 * s1 * s1).sqrt();
            let dseq2 = -(0.5 * alpha * fa * a1 * a1 + beta * fb * (1.5 * b1 * b1 + 6.0 * s1 * s1));
            let dseq = dseq2 / (2.0 * seq);
            let p = p_n + 2.0 / 3.0 * x * seq;
            let (sy, h) = self.hardening.eval(p);
            let g = seq - sy;
            let dg = dseq - h * 2.0 / 3.0 * (seq + x * dseq);
            (g, dg, [a1, b1, s1], seq, sy)
        };

        // Scale of Δγ from the 3-D radial return, Δp ≈ (σ_eq − σ_y)/3G, Δγ = 3Δp/(2σ_y): the
        // first expansion step when no upper bracket is known yet.
        let scale = g0 / (sy_n * beta);
        let (mut lo, mut hi) = (0.0_f64, f64::INFINITY);
        let mut x = 0.0;
        let (mut g, mut dg, mut modes, mut seq, mut sy) = eval(0.0);
        for _ in 0..MAX_ITERATIONS {
            if g.abs() <= RETURN_TOLERANCE * sy {
                break;
            }
            if g > 0.0 {
                lo = x;
            } else {
                hi = x;
            }
            // Newton on h = (1 + βΔγ) g; h and g share their sign, so the bracket holds for both.
            let w = 1.0 + beta * x;
            let dh = beta * g + w * dg;
            let newton = x - w * g / dh;
            let next = if dh < 0.0 && newton > lo && newton < hi {
                newton
            } else if hi.is_finite() {
                0.5 * (lo + hi)
            } else {
                (2.0 * x).max(scale)
            };
            if next == x || (hi.is_finite() && hi - lo <= f64::EPSILON * hi) {
                break;
            }
            x = next;
            (g, dg, modes, seq, sy) = eval(x);
        }

        let [a1, b1, s1] = modes;
        let stress = [0.5 * (a1 - b1), 0.5 * (a1 + b1), s1];
        let dp = 2.0 / 3.0 * x * seq;
        // Flow rule Δε^p = Δγ P σ_{n+1}, in its cancellation-free form.
        let dep = [
            x * (2.0 * stress[0] - stress[1]) / 3.0,
            x * (2.0 * stress[1] - stress[0]) / 3.0,
            2.0 * x * stress[2],
        ];
        let d_sum_stress = a1 - (state.stress[0] + state.stress[1]);
        let deps_zz = -nu / e * d_sum_stress - x * a1 / 3.0;
        state.stress = stress;
        for i in 0..3 {
            state.plastic_strain[i] += dep[i];
        }
        state.p = p_n + dp;
        state.yield_stress = sy;
        Update {
            stress,
            dp,
            deps_zz,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::hardening::{Linear, Table};

    fn model() -> VonMises {
        VonMises::new(200e9, 0.3, Linear::new(200e6, 2e9).unwrap().into()).unwrap()
    }

    #[test]
    fn von_mises_of_simple_states() {
        assert_eq!(von_mises([3.0, 0.0, 0.0]), 3.0);
        assert_eq!(von_mises([3.0, 3.0, 0.0]), 3.0);
        // Pure shear τ: σ_eq = √3 τ.
        assert!((von_mises([0.0, 0.0, 1.0]) - 3f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn fresh_state_first_step_is_checked_exactly() {
        let m = model();
        let mut st = PointState::default();
        let up = m.update(&mut st, [1e-4, 0.0, 0.0]);
        assert_eq!(up.dp, 0.0);
        assert_eq!(st.yield_stress(), 200e6);
        assert_eq!(up.stress, m.elastic().stress([1e-4, 0.0, 0.0]));
    }

    #[test]
    fn huge_shear_step_converges() {
        // 100 yield strains of shear in one step: far outside the quadratic basin of a naive
        // start, still converged to the tolerance.
        let m = model();
        let mut st = PointState::default();
        let up = m.update(&mut st, [0.02, -0.05, 0.2]);
        let sy = m.hardening().yield_stress(st.p);
        assert!(up.dp > 0.0);
        assert!((von_mises(up.stress) - sy).abs() <= 1e-12 * sy);
    }

    #[test]
    fn robust_on_awkward_laws() {
        // Perfect plasticity at ν = ½, and a table that loses two thirds of its strength over
        // 0.1 % strain (g' > 0 there, so Newton hands over to the bracket).
        let laws: [(f64, Hardening); 2] = [
            (0.5, Linear::new(200e6, 0.0).unwrap().into()),
            (
                0.3,
                Table::new(vec![(0.0, 300e6), (1e-3, 100e6)])
                    .unwrap()
                    .into(),
            ),
        ];
        for (nu, law) in laws {
            let m = VonMises::new(200e9, nu, law).unwrap();
            let mut st = PointState::default();
            let mut plastic = 0;
            for de in [
                [2e-3, 0.0, 0.0],
                [-1e-2, 3e-3, 5e-2],
                [0.0, -0.3, 0.0],
                [1e-4, 1e-4, 0.0],
            ] {
                let up = m.update(&mut st, de);
                let sy = m.hardening().yield_stress(st.p);
                let f = (von_mises(up.stress) - sy) / sy;
                if up.dp > 0.0 {
                    plastic += 1;
                    assert!(f.abs() <= 1e-12, "ν {nu}, {de:?}: f = {f:e}");
                } else {
                    assert!(f <= 1e-15, "ν {nu}, {de:?}: f = {f:e}");
                }
            }
            assert!(plastic >= 3, "ν {nu}");
        }
    }
}
