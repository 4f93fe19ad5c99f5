//! Equations of state of the weakly-compressible liquids.

use crate::scene::schema::{EosKind, Liquid};

#[derive(Debug, Clone, Copy)]
pub enum Eos {
    /// p = p0 + c0² (ρ − ρ0): the sound speed stays c0 at any compression.
    Linear { rho0: f64, c0: f64, p0: f64 },
    /// p = B ((ρ/ρ0)^γ − 1) + p0, B = ρ0 c0²/γ.
    Tait {
        rho0: f64,
        c0: f64,
        gamma: f64,
        b: f64,
        p0: f64,
    },
}

impl Eos {
    pub fn from_liquid(l: &Liquid) -> Self {
        match l.eos {
            EosKind::Linear => Eos::Linear {
                rho0: l.density,
                c0: l.sound_speed,
                p0: l.background_pressure,
            },
            EosKind::Tait => Eos::Tait {
                rho0: l.density,
                c0: l.sound_speed,
                gamma: l.gamma,
                b: l.density * l.sound_speed * l.sound_speed / l.gamma,
                p0: l.background_pressure,
            },
        }
    }

    pub fn rho0(&self) -> f64 {
        match *self {
            Eos::Linear { rho0, .. } | Eos::Tait { rho0, .. } => rho0,
        }
    }

    pub fn c0(&self) -> f64 {
        match *self {
            Eos::Linear { c0, .. } | Eos::Tait { c0, .. } => c0,
        }
    }

    #[inline]
    pub fn pressure(&self, rho: f64) -> f64 {
        match *self {
            Eos::Linear { rho0, c0, p0 } => p0 + c0 * c0 * (rho - rho0),
            Eos::Tait {
                rho0, gamma, b, p0, ..
            } => p0 + b * ((rho / rho0).powf(gamma) - 1.0),
        }
    }

    /// The density at which the EOS gives pressure `p` (initial states, wall particles).
    #[inline]
    pub fn density(&self, p: f64) -> f64 {
        match *self {
            Eos::Linear { rho0, c0, p0 } => rho0 + (p - p0) / (c0 * c0),
            Eos::Tait {
                rho0, gamma, b, p0, ..
            } => rho0 * (((p - p0) / b + 1.0).max(1e-12)).powf(1.0 / gamma),
        }
    }

    #[inline]
    pub fn sound_speed(&self, rho: f64) -> f64 {
        match *self {
            Eos::Linear { c0, .. } => c0,
            Eos::Tait {
                rho0, c0, gamma, ..
            } => c0 * (rho / rho0).max(0.0).powf(0.5 * (gamma - 1.0)),
        }
    }
}
