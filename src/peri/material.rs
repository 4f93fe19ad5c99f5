//! Prototype microelastic brittle (PMB) bond constants.
//!
//! Both constants are calibrated on a full horizon: c so that an isotropic stretch stores the
//! classical strain energy density, s0 so that breaking every bond across a plane costs G0.
//! Bond-based PD fixes Poisson's ratio: 1/3 in 2-D plane stress, 1/4 in 3-D.

use std::f64::consts::PI;

/// Bond constants of one material at one horizon.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pmb {
    /// Micromodulus c [N/m⁶]: bond force density per unit stretch per volume².
    pub c: f64,
    /// Critical stretch s0: a bond breaks (for good) once its stretch exceeds it.
    pub s0: f64,
    /// Mass density ρ [kg/m³].
    pub density: f64,
}

/// Poisson's ratio that bond-based PD imposes in 2-D plane stress.
pub const POISSON_PLANE_STRESS: f64 = 1.0 / 3.0;
/// Poisson's ratio that bond-based PD imposes in 3-D.
pub const POISSON_3D: f64 = 0.25;

impl Pmb {
    /// 2-D plane stress, thickness `t`: c = 9E/(π t δ³), s0 = √(4π G0/(9 E δ)).
    pub fn plane_stress(youngs: f64, g0: f64, thickness: f64, horizon: f64, density: f64) -> Self {
        Pmb {
            c: 9.0 * youngs / (PI * thickness * horizon.powi(3)),
            s0: (4.0 * PI * g0 / (9.0 * youngs * horizon)).sqrt(),
            density,
        }
    }

    /// 3-D from the bulk modulus: c = 18K/(π δ⁴), s0 = √(5 G0/(9 K δ)).
    pub fn solid_3d(bulk: f64, g0: f64, horizon: f64, density: f64) -> Self {
        Pmb {
            c: 18.0 * bulk / (PI * horizon.powi(4)),
            s0: (5.0 * g0 / (9.0 * bulk * horizon)).sqrt(),
            density,
        }
    }

    /// 3-D from Young's modulus: K = E/(3(1 − 2ν)) = 2E/3 at ν = 1/4.
    pub fn solid_3d_from_youngs(youngs: f64, g0: f64, horizon: f64, density: f64) -> Self {
        Self::solid_3d(
            youngs / (3.0 * (1.0 - 2.0 * POISSON_3D)),
            g0,
            horizon,
            density,
        )
    }

    /// The same material with bonds that never break (elastic checks).
    pub fn unbreakable(self) -> Self {
        Pmb {
            s0: f64::INFINITY,
            ..self
        }
    }
}
