//! Isotropic linear elasticity in plane stress.

use super::{MaterialError, Update, check};

/// Isotropic linear elastic material under plane stress (σ_zz = σ_xz = σ_yz = 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Elastic {
    e: f64,
    nu: f64,
}

impl Elastic {
    /// Young's modulus `e` > 0 and Poisson's ratio −1 < `nu` ≤ ½ (the plane-stress moduli stay
    /// finite up to the incompressible limit).
    pub fn new(e: f64, nu: f64) -> Result<Self, MaterialError> {
        check("young", e, e > 0.0, "a positive modulus (Pa)")?;
        check("poisson", nu, nu > -1.0 && nu <= 0.5, "−1 < ν ≤ 0.5")?;
        Ok(Self { e, nu })
    }

    #[inline]
    pub fn young(&self) -> f64 {
        self.e
    }

    #[inline]
    pub fn poisson(&self) -> f64 {
        self.nu
    }

    /// G = E / (2(1 + ν)).
    #[inline]
    pub fn shear_modulus(&self) -> f64 {
        self.e / (2.0 * (1.0 + self.nu))
    }

    /// The plane-stress (plate) modulus E / (1 − ν²).
    #[inline]
    pub fn plate_modulus(&self) -> f64 {
        self.e / (1.0 - self.nu * self.nu)
    }

    /// σ = C ε, with the engineering shear γ_xy in `strain[2]`.
    #[inline]
    pub fn stress(&self, strain: [f64; 3]) -> [f64; 3] {
        let c = self.plate_modulus();
        [
            c * (strain[0] + self.nu * strain[1]),
            c * (self.nu * strain[0] + strain[1]),
            self.shear_modulus() * strain[2],
        ]
    }

    /// ε = C⁻¹ σ (engineering shear in the result).
    #[inline]
    pub fn strain(&self, stress: [f64; 3]) -> [f64; 3] {
        [
            (stress[0] - self.nu * stress[1]) / self.e,
            (stress[1] - self.nu * stress[0]) / self.e,
            stress[2] / self.shear_modulus(),
        ]
    }

    /// The out-of-plane strain that keeps σ_zz = 0: ε_zz = −ν/(1 − ν) (ε_xx + ε_yy).
    #[inline]
    pub fn out_of_plane_strain(&self, strain: [f64; 3]) -> f64 {
        -self.nu / (1.0 - self.nu) * (strain[0] + strain[1])
    }

    /// Plate wave speed c = √(E / (ρ(1 − ν²))), which sets the shell's stable step.
    #[inline]
    pub fn plate_wave_speed(&self, density: f64) -> f64 {
        (self.plate_modulus() / density).sqrt()
    }

    /// Incremental update of a purely elastic point: σ ← σ + C Δε.
    #[inline]
    pub fn update(&self, stress: &mut [f64; 3], strain_increment: [f64; 3]) -> Update {
        let ds = self.stress(strain_increment);
        for i in 0..3 {
            stress[i] += ds[i];
        }
        Update {
            stress: *stress,
            dp: 0.0,
            deps_zz: self.out_of_plane_strain(strain_increment),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn strain_inverts_stress() {
        let m = Elastic::new(200e9, 0.33).unwrap();
        let eps = [1.3e-3, -0.4e-3, 2.1e-3];
        let back = m.strain(m.stress(eps));
        for i in 0..3 {
            // A handful of roundings on each side.
            assert!(
                (back[i] - eps[i]).abs() <= 1e-15 * 3e-3,
                "{back:?} vs {eps:?}"
            );
        }
    }

    #[test]
    fn uniaxial_stress_and_plate_speed() {
        let m = Elastic::new(200e9, 0.33).unwrap();
        // Uniaxial stress: ε = [s/E, −ν s/E, 0] gives σ = [s, 0, 0] and ε_zz = −ν s/E.
        let s = 1e8;
        let sig = m.stress([s / 2e11, -0.33 * s / 2e11, 0.0]);
        assert!((sig[0] - s).abs() <= 1e-15 * s * 4.0);
        assert!(sig[1].abs() <= 1e-15 * s * 4.0);
        let ezz = m.out_of_plane_strain([s / 2e11, -0.33 * s / 2e11, 0.0]);
        assert!((ezz + 0.33 * s / 2e11).abs() <= 1e-15 * s / 2e11 * 4.0);
        // √(200e9 / (7860 · (1 − 0.33²))) = 5343.68 m/s.
        let c = m.plate_wave_speed(7860.0);
        let expected = (200e9_f64 / (7860.0 * (1.0 - 0.33 * 0.33))).sqrt();
        assert_eq!(c, expected);
        assert!((c - 5343.68).abs() < 0.01, "{c}");
    }

    #[test]
    fn rejects_bad_moduli() {
        assert!(Elastic::new(-1.0, 0.3).is_err());
        assert!(Elastic::new(1.0, 0.6).is_err());
        assert!(Elastic::new(f64::NAN, 0.3).is_err());
        assert!(Elastic::new(1.0, -1.0).is_err());
    }
}
