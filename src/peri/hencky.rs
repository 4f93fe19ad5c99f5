//! Hencky's clamped circular membrane under uniform pressure, relaxed quasi-statically on a
//! [`Membrane`], and a resolution study of it.
//!
//! Reference (no bending, Föppl–von Kármán membrane): w0 = C a (q a/(E h))^(1/3), C = 0.6448 at
//! ν = 1/3 (the bond-based plane-stress value). The PD membrane is geometrically exact, so the
//! load q a/(E h) is kept small (slopes ≲ 0.1) to stay where the moderate-rotation theory holds.

use std::time::Instant;

use super::body::Quadrature;
use super::material::Pmb;
use super::membrane::Membrane;

/// Hencky's C at ν = 1/3.
pub const HENCKY_C: f64 = 0.6448;
/// Hencky's centre-stress factor S at ν = 1/3: σ_centre = S (E q² a²/h²)^(1/3).
pub const HENCKY_S: f64 = 0.4351;

const E: f64 = 1e9;
const RHO: f64 = 1000.0;
const THICKNESS: f64 = 1e-3;
const RADIUS: f64 = 0.1;

/// One Hencky run.
#[derive(Debug, Clone, Copy)]
pub struct HenckySpec {
    /// a/dx (integer, so the clamp falls on lattice sites).
    pub radius_cells: usize,
    /// δ/dx.
    pub ratio: f64,
    /// q a/(E h).
    pub load: f64,
    pub quadrature: Quadrature,
}

impl HenckySpec {
    /// δ = 3 dx, q a/(E h) = 1e-3 (w0 ≈ 0.064 a, centre strain ≈ 0.4 %), full volumes.
    pub fn new(radius_cells: usize) -> Self {
        HenckySpec {
            radius_cells,
            ratio: 3.0,
            load: 1e-3,
            quadrature: Quadrature::Full,
        }
    }

    pub fn dx(&self) -> f64 {
        RADIUS / self.radius_cells as f64
    }

    pub fn horizon(&self) -> f64 {
        self.ratio * self.dx()
    }

    pub fn pressure(&self) -> f64 {
        self.load * E * THICKNESS / RADIUS
    }

    pub fn reference_w0(&self) -> f64 {
        HENCKY_C * RADIUS * self.load.cbrt()
    }

    pub fn build(&self) -> Membrane {
        let mat = Pmb::plane_stress(E, 1.0, THICKNESS, self.horizon(), RHO).unbreakable();
        Membrane::clamped_disc(
            RADIUS,
            self.dx(),
            THICKNESS,
            self.horizon(),
            mat,
            self.quadrature,
        )
    }

    /// Ramps the pressure over two periods of the loaded membrane's fundamental mode, damped at
    /// α = ω1 (half of critical for that mode), then holds it until the centre deflection changes
    /// by less than 1e-5 w0 over half a period.
    pub fn run(&self) -> HenckyRun {
        let start = Instant::now();
        let mut m = self.build();
        let half = m.nx / 2;
        let centre = m.at(half, half).expect("centre particle");
        // Fundamental mode of a disc under the final mean tension: ω1 = 2.405 c_T / a,
        // c_T = √(σ/ρ), σ ≈ the centre stress (an estimate: it only sets the schedule).
        let sigma = HENCKY_S * E * self.load.powf(2.0 / 3.0);
        let omega = 2.405 * (sigma / RHO).sqrt() / RADIUS;
        let period = 2.0 * std::f64::consts::PI / omega;
        m.damping = omega;
        let dt = 0.9 * m.body.stable_dt();
        let ramp = 2.0 * period;
        let q = self.pressure();
        let mut steps = 0usize;
        while m.body.time < ramp {
            m.pressure = q * (m.body.time / ramp).min(1.0);
            m.step(dt);
            steps += 1;
        }
        m.pressure = q;
        let chunk = (0.5 * period / dt).ceil() as usize;
        let tol = 1e-6 * self.reference_w0();
        let mut last = m.body.x[centre][2];
        let mut converged = false;
        while m.body.time < ramp + 40.0 * period {
            for _ in 0..chunk {
                m.step(dt);
            }
            steps += chunk;
            let w = m.body.x[centre][2];
            let change = (w - last).abs();
            last = w;
            if change < tol {
                converged = true;
                break;
            }
        }
        let reference = self.reference_w0();
        HenckyRun {
            spec: *self,
            particles: m.len(),
            w0: last,
            reference,
            error: last / reference - 1.0,
            steps,
            converged,
            seconds: start.elapsed().as_secs_f64(),
        }
    }
}

/// The outcome of [`HenckySpec::run`].
#[derive(Debug, Clone, Copy)]
pub struct HenckyRun {
    pub spec: HenckySpec,
    pub particles: usize,
    pub w0: f64,
    pub reference: f64,
    /// w0/reference − 1.
    pub error: f64,
    pub steps: usize,
    /// The hold reached the deflection tolerance (not the time cap).
    pub converged: bool,
    pub seconds: f64,
}

/// One level of a resolution study.
#[derive(Debug, Clone, Copy)]
pub struct ConvergenceRow {
    pub spacing: f64,
    pub horizon: f64,
    pub particles: usize,
    /// |w0/reference − 1|.
    pub error: f64,
    pub wall_seconds: f64,
}

/// Runs the Hencky case at each spec (e.g. a/dx = 10, 20, 40 at δ = 3 dx, or δ/dx = 3, 4, 6 at
/// fixed dx) and returns one row per level.
pub fn hencky_convergence(levels: &[HenckySpec]) -> Vec<ConvergenceRow> {
    levels
        .iter()
        .map(|s| {
            let r = s.run();
            ConvergenceRow {
                spacing: s.dx(),
                horizon: s.horizon(),
                particles: r.particles,
                error: r.error.abs(),
                wall_seconds: r.seconds,
            }
        })
        .collect()
}

/// Observed orders log(e_k/e_{k+1})/log(h_k/h_{k+1}) between consecutive rows, h the spacing
/// (or the horizon where the spacing is fixed).
pub fn observed_orders(rows: &[ConvergenceRow]) -> Vec<f64> {
    rows.windows(2)
        .map(|w| {
            let h = |r: &ConvergenceRow| {
                if w[0].spacing == w[1].spacing {
                    r.horizon
                } else {
                    r.spacing
                }
            };
            (w[0].error / w[1].error).ln() / (h(&w[0]) / h(&w[1])).ln()
        })
        .collect()
}
