//! Physical ↔ lattice units. A scene gives the kinematic viscosity ν, the spacing Δx and
//! either τ or Δt; the other follows from ν = c_s² (τ − ½) Δx²/Δt with c_s² = 1/3.

/// τ below this is close to the BGK stability limit ½ (relaxation nearly over-shooting).
pub const TAU_MIN_SAFE: f64 = 0.51;
/// τ above this makes BGK bounce-back walls slip visibly (TRT is unaffected) and slows
/// the diffusive time scale.
pub const TAU_MAX_SAFE: f64 = 2.0;
/// Lattice Mach number above which compressibility errors (∝ Ma²) exceed about 1 %.
pub const MACH_MAX_SAFE: f64 = 0.1;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatticeUnits {
    /// Spacing, m.
    pub dx: f64,
    /// Step, s.
    pub dt: f64,
    /// Kinematic viscosity, m²/s.
    pub nu: f64,
    /// Relaxation time (lattice units).
    pub tau: f64,
    /// Reference density, kg/m³.
    pub rho: f64,
}

impl LatticeUnits {
    pub fn from_tau(nu: f64, dx: f64, tau: f64, rho: f64) -> Self {
        let dt = (tau - 0.5) / 3.0 * dx * dx / nu;
        LatticeUnits {
            dx,
            dt,
            nu,
            tau,
            rho,
        }
    }

    pub fn from_dt(nu: f64, dx: f64, dt: f64, rho: f64) -> Self {
        let tau = 0.5 + 3.0 * nu * dt / (dx * dx);
        LatticeUnits {
            dx,
            dt,
            nu,
            tau,
            rho,
        }
    }

    /// Lattice viscosity (τ − ½)/3.
    pub fn nu_lattice(&self) -> f64 {
        (self.tau - 0.5) / 3.0
    }

    /// Velocity scale Δx/Δt, m/s.
    pub fn velocity(&self) -> f64 {
        self.dx / self.dt
    }

    /// Pressure scale ρ (Δx/Δt)², Pa: p = p_ref + scale · c_s² (ρ_lattice − 1).
    pub fn pressure(&self) -> f64 {
        self.rho * self.velocity().powi(2)
    }

    /// Force-density scale ρ Δx/Δt², N/m³.
    pub fn force_density(&self) -> f64 {
        self.rho * self.dx / (self.dt * self.dt)
    }

    /// Lattice Mach number u/c_s of a physical speed.
    pub fn mach(&self, speed: f64) -> f64 {
        speed / self.velocity() * 3f64.sqrt()
    }

    /// Warnings for τ or the Mach number of `speed` outside the safe range.
    pub fn warnings(&self, speed: f64) -> Vec<String> {
        let mut w = Vec::new();
        if self.tau < TAU_MIN_SAFE {
            w.push(format!(
                "τ = {:.4} is below {TAU_MIN_SAFE}: close to the stability limit ½; \
                 raise τ or lower the time step",
                self.tau
            ));
        }
        if self.tau > TAU_MAX_SAFE {
            w.push(format!(
                "τ = {:.4} is above {TAU_MAX_SAFE}: BGK walls slip and the step is long; \
                 lower τ (use TRT for the wall position)",
                self.tau
            ));
        }
        let ma = self.mach(speed);
        if ma > MACH_MAX_SAFE {
            w.push(format!(
                "lattice Mach number {ma:.3} at {speed:e} m/s is above {MACH_MAX_SAFE}: \
                 compressibility errors grow as Ma²; lower the time step (raise τ) or refine"
            ));
        }
        w
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tau_and_step_are_inverse_conversions() {
        let a = LatticeUnits::from_tau(1e-6, 1e-4, 0.8, 1000.0);
        let b = LatticeUnits::from_dt(1e-6, 1e-4, a.dt, 1000.0);
        assert!((b.tau - 0.8).abs() < 1e-12);
        assert!((a.nu_lattice() * a.dx * a.dx / a.dt - 1e-6).abs() < 1e-18);
        assert!(a.warnings(0.0).is_empty());
        assert_eq!(
            LatticeUnits::from_tau(1e-6, 1e-4, 0.505, 1e3)
                .warnings(0.0)
                .len(),
            1
        );
        assert_eq!(a.warnings(0.2 * a.velocity()).len(), 1);
    }
}
