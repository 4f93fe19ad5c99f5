//! Constitutive models for plane-stress shell integration points.
//!
//! Conventions, shared by every model here:
//! - Voigt vectors `[xx, yy, xy]` in the point's (co-rotational) frame. Strains carry the
//!   engineering shear γ_xy = 2ε_xy, stresses the tensor shear σ_xy, so that σ·ε is the work.
//! - Plane stress: σ_zz = 0 holds by construction; each update returns the out-of-plane strain
//!   increment Δε_zz, which the shell needs for its thickness update.
//! - Damage follows strain equivalence: plasticity works on the effective stress σ̃, and the stress
//!   that acts on the shell is σ = (1 − D) σ̃ ([`damage::damaged_stress`]).
//!
//! The point updates are pure functions on `Copy` state: no allocation and no dynamic dispatch.
//! Models are chosen outside the hot loop, either as generics ([`HardeningLaw`], [`DamageLaw`])
//! or as enums ([`Hardening`]) whose match the branch predictor resolves.

pub mod damage;
pub mod elastic;
pub mod hardening;
pub mod library;
pub mod plasticity;

pub use damage::{DamageLaw, DamageState, Lemaitre, NoDamage};
pub use elastic::Elastic;
pub use hardening::{Hardening, HardeningLaw, Linear, Swift, Table};
pub use library::{Behaviour, ShellMaterial};
pub use plasticity::{PointState, VonMises};

/// The result of one integration-point update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Update {
    /// The new (effective, undamaged) stress [σ_xx, σ_yy, σ_xy].
    pub stress: [f64; 3],
    /// Increment of accumulated plastic strain p (0 on an elastic step).
    pub dp: f64,
    /// Increment of the out-of-plane strain ε_zz that keeps σ_zz = 0 (elastic + plastic parts).
    pub deps_zz: f64,
}

/// A material parameter outside its admissible range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MaterialError {
    #[error("material parameter `{name}` = {value}: expected {expected}")]
    Parameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error("hardening table, point {index}: {reason}")]
    Table { index: usize, reason: &'static str },
}

/// Checks `value` with `ok`, naming the parameter and the admissible range on failure.
pub(crate) fn check(
    name: &'static str,
    value: f64,
    ok: bool,
    expected: &'static str,
) -> Result<(), MaterialError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(MaterialError::Parameter {
            name,
            value,
            expected,
        })
    }
}
