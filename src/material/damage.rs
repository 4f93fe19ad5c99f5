//! Lemaitre ductile damage with the Allix–Deü delay (docs/shell.md, the seed's Eq. 6–8 read
//! correctly).
//!
//! - Damage-equivalent strain p̂ = ∫R_ν dp, with the triaxiality function
//!   R_ν = ⅔(1 + ν) + 3(1 − 2ν)(σ_H/σ_eq)², σ_H = (σ_xx + σ_yy)/3, σ_eq von Mises, both of the
//!   effective stress σ̃ (their ratio is the same for σ = (1 − D)σ̃). R_ν = 1 in uniaxial stress.
//!   As in the seed, compression damages like tension (R_ν depends on (σ_H/σ_eq)² only).
//! - Non-delayed (local) damage D_nc = D_c⟨p̂ − ε_D⟩₊/(ε_R − ε_D), capped at 1.
//! - Delayed damage: Ḋ = (1/τ_c)(1 − exp(−a⟨D_nc − D⟩₊)), stepped as
//!   D ← min(D + Δt/τ_c (1 − e^{−a⟨D_nc − D⟩₊}), max(D, D_nc), 1): the rate is bounded by 1/τ_c
//!   and D never overshoots the local value. τ_c = 0 gives D = D_nc.
//! - A point is failed when D ≥ D_c. Without delay (τ_c ≪ Δt) that is exactly p̂ = ε_R: with
//!   XC38's D_c = 0.22 the point fails at D = 0.22, at p̂ = 0.56.
//!
//! D_nc is capped at 1, not at D_c: D approaches D_nc only asymptotically (the rate vanishes with
//! the gap), so a D_nc held at D_c would let a delayed D creep towards D_c for ever, and the point
//! would never fail. Letting D_nc grow past D_c (as p̂ passes ε_R) makes a delayed point fail a
//! finite time after p̂ = ε_R, and is what the cap at 1 in the discrete update is for. Before
//! failure both readings agree.

use serde::{Deserialize, Serialize};

use super::plasticity::von_mises;
use super::{MaterialError, check};

/// Damage history of one integration point.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DamageState {
    /// Damage D (delayed), 0 ≤ D ≤ 1.
    pub d: f64,
    /// Damage-equivalent plastic strain p̂ = ∫R_ν dp.
    pub p_hat: f64,
}

/// A damage law as the shell calls it, generic so that "no damage" is a zero-sized type with
/// zero-sized state: nothing is stored or computed for it.
pub trait DamageLaw {
    type State: Copy + Default;

    /// Advances `state` by one step: `nu` is Poisson's ratio, `effective_stress` the converged
    /// σ̃_{n+1}, `dp` the plastic strain increment, `dt` the time step. Returns D_{n+1}.
    fn update(
        &self,
        state: &mut Self::State,
        nu: f64,
        effective_stress: [f64; 3],
        dp: f64,
        dt: f64,
    ) -> f64;

    /// Current damage D.
    fn damage(&self, state: &Self::State) -> f64;

    /// Whether the point has failed.
    fn failed(&self, state: &Self::State) -> bool;
}

/// No damage: D ≡ 0, no state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoDamage;

impl DamageLaw for NoDamage {
    type State = ();

    #[inline]
    fn update(&self, _: &mut (), _: f64, _: [f64; 3], _: f64, _: f64) -> f64 {
        0.0
    }

    #[inline]
    fn damage(&self, _: &()) -> f64 {
        0.0
    }

    #[inline]
    fn failed(&self, _: &()) -> bool {
        false
    }
}

/// Lemaitre damage parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Lemaitre {
    /// Damage threshold ε_D (on p̂).
    pub eps_d: f64,
    /// Rupture strain ε_R: D_nc = D_c at p̂ = ε_R.
    pub eps_r: f64,
    /// Critical damage D_c, at which the point fails.
    pub d_c: f64,
    /// Delay time τ_c (s); 1/τ_c is the largest damage rate. 0: no delay.
    pub tau_c: f64,
    /// Delay shape coefficient a.
    pub a: f64,
}

impl Lemaitre {
    /// XC38 steel (docs/shell.md). The seed's Table 3 swaps ε_D and ε_R (its denominator would
    /// be negative); τ_c is 1 µs rather than the seed's 10 ns, which is below the shell step
    /// (≈ 0.28 µs) and so would not delay anything.
    pub const XC38: Lemaitre = Lemaitre {
        eps_d: 0.0,
        eps_r: 0.56,
        d_c: 0.22,
        tau_c: 1.0e-6,
        a: 1.0,
    };

    pub fn validate(&self) -> Result<(), MaterialError> {
        check(
            "eps_d",
            self.eps_d,
            self.eps_d >= 0.0,
            "a non-negative threshold strain",
        )?;
        check(
            "eps_r",
            self.eps_r,
            self.eps_r > self.eps_d,
            "a rupture strain above eps_d",
        )?;
        check(
            "d_c",
            self.d_c,
            self.d_c > 0.0 && self.d_c <= 1.0,
            "0 < D_c ≤ 1",
        )?;
        check(
            "tau_c",
            self.tau_c,
            self.tau_c >= 0.0,
            "a non-negative delay time (s)",
        )?;
        check("a", self.a, self.a > 0.0, "a positive delay coefficient")?;
        Ok(())
    }

    /// D_nc(p̂) = D_c⟨p̂ − ε_D⟩₊/(ε_R − ε_D), capped at 1; exactly D_c at p̂ = ε_R.
    #[inline]
    pub fn undelayed(&self, p_hat: f64) -> f64 {
        let r = (p_hat - self.eps_d).max(0.0) / (self.eps_r - self.eps_d);
        (self.d_c * r).min(1.0)
    }

    /// One delayed step from D towards D_nc over `dt`.
    #[inline]
    pub fn delayed(&self, d: f64, d_nc: f64, dt: f64) -> f64 {
        let gap = d_nc - d;
        if gap <= 0.0 {
            // ⟨·⟩₊: damage never heals.
            return d;
        }
        // gap > 0, so max(D, D_nc) = D_nc.
        let target = d_nc.min(1.0);
        if self.tau_c == 0.0 {
            return target;
        }
        // 1 − e^{−x} via exp_m1, accurate for the small gaps of a slowly catching-up D.
        let rate = -(-self.a * gap).exp_m1() / self.tau_c;
        (d + dt * rate).min(target)
    }

    /// Whether damage D means failure (D ≥ D_c).
    #[inline]
    pub fn is_failed(&self, d: f64) -> bool {
        d >= self.d_c
    }
}

impl DamageLaw for Lemaitre {
    type State = DamageState;

    #[inline]
    fn update(
        &self,
        state: &mut DamageState,
        nu: f64,
        effective_stress: [f64; 3],
        dp: f64,
        dt: f64,
    ) -> f64 {
        if dp > 0.0 {
            let r = triaxiality_factor(nu, triaxiality(effective_stress));
            state.p_hat += r * dp;
        }
        state.d = self.delayed(state.d, self.undelayed(state.p_hat), dt);
        state.d
    }

    #[inline]
    fn damage(&self, state: &DamageState) -> f64 {
        state.d
    }

    #[inline]
    fn failed(&self, state: &DamageState) -> bool {
        self.is_failed(state.d)
    }
}

/// Stress triaxiality σ_H/σ_eq of a plane stress (0 for a zero stress).
#[inline]
pub fn triaxiality(stress: [f64; 3]) -> f64 {
    let seq = von_mises(stress);
    if seq > 0.0 {
        (stress[0] + stress[1]) / (3.0 * seq)
    } else {
        0.0
    }
}

/// R_ν = ⅔(1 + ν) + 3(1 − 2ν) η², η = σ_H/σ_eq.
#[inline]
pub fn triaxiality_factor(nu: f64, eta: f64) -> f64 {
    2.0 / 3.0 * (1.0 + nu) + 3.0 * (1.0 - 2.0 * nu) * eta * eta
}

/// The stress that acts on the shell: σ = (1 − D) σ̃.
#[inline]
pub fn damaged_stress(d: f64, effective_stress: [f64; 3]) -> [f64; 3] {
    let f = 1.0 - d;
    [
        f * effective_stress[0],
        f * effective_stress[1],
        f * effective_stress[2],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn triaxiality_of_simple_states() {
        assert!((triaxiality([5.0, 0.0, 0.0]) - 1.0 / 3.0).abs() < 1e-16);
        assert!((triaxiality([5.0, 5.0, 0.0]) - 2.0 / 3.0).abs() < 1e-16);
        assert_eq!(triaxiality([0.0, 0.0, 4.0]), 0.0);
        assert_eq!(triaxiality([0.0; 3]), 0.0);
        // Pure shear: R_ν = ⅔(1 + ν).
        assert_eq!(triaxiality_factor(0.3, 0.0), 2.0 / 3.0 * 1.3);
    }

    #[test]
    fn undelayed_law() {
        let m = Lemaitre {
            eps_d: 0.1,
            ..Lemaitre::XC38
        };
        assert_eq!(m.undelayed(0.05), 0.0);
        assert_eq!(m.undelayed(0.1), 0.0);
        assert_eq!(m.undelayed(0.56), 0.22);
        assert!((m.undelayed(0.33) - 0.11).abs() < 1e-16);
        assert_eq!(m.undelayed(100.0), 1.0);
    }

    #[test]
    fn delayed_limits() {
        let m = Lemaitre::XC38;
        // No healing.
        assert_eq!(m.delayed(0.1, 0.05, 1.0), 0.1);
        // A step far longer than τ_c lands on D_nc; τ_c = 0 as well.
        assert_eq!(m.delayed(0.0, 0.2, 1.0), 0.2);
        let instant = Lemaitre { tau_c: 0.0, ..m };
        assert_eq!(instant.delayed(0.0, 0.2, 1e-9), 0.2);
        // A short step is rate-limited: ΔD = Δt/τ_c (1 − e^{−a gap}).
        let d = m.delayed(0.0, 0.2, 1e-8);
        assert!((d - 1e-2 * (1.0 - (-0.2f64).exp())).abs() < 1e-17);
    }

    #[test]
    fn validation() {
        assert!(Lemaitre::XC38.validate().is_ok());
        let bad = [
            Lemaitre {
                eps_r: 0.0,
                ..Lemaitre::XC38
            },
            Lemaitre {
                d_c: 1.5,
                ..Lemaitre::XC38
            },
            Lemaitre {
                tau_c: -1.0,
                ..Lemaitre::XC38
            },
            Lemaitre {
                a: 0.0,
                ..Lemaitre::XC38
            },
            Lemaitre {
                eps_d: f64::NAN,
                ..Lemaitre::XC38
            },
        ];
        for b in bad {
            assert!(b.validate().is_err(), "{b:?}");
        }
    }
}
