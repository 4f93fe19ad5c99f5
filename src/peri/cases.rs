//! Reference problems built from a [`Body`]: the crack-branching plate and the benchmark plate.

use std::time::Instant;

use super::body::{Body, Quadrature};
use super::material::Pmb;

/// Soda-lime glass (Ha & Bobaru 2010).
pub const GLASS_E: f64 = 72e9;
pub const GLASS_RHO: f64 = 2440.0;
pub const GLASS_G0: f64 = 3.8;
/// Rayleigh speed of the bond-based plane-stress glass (ν = 1/3), ≈ 3058 m/s.
pub const GLASS_RAYLEIGH: f64 = 3058.0;

/// The crack-branching plate: 0.1 × 0.04 m (x ∈ [0, 0.1], y ∈ [−0.02, 0.02], so that it is an
/// exact mirror image about the mid-line y = 0), pre-notch from the left edge to the centre on
/// the mid-line, step traction on the top and bottom edges.
#[derive(Debug, Clone)]
pub struct BranchingSpec {
    pub nx: usize,
    pub ny: usize,
    /// δ/dx.
    pub ratio: f64,
    pub traction: f64,
    pub dt: f64,
    pub end_time: f64,
    /// Steps between crack-tip samples.
    pub sample_every: usize,
    /// Damage above which a particle counts as cracked.
    pub threshold: f64,
}

impl BranchingSpec {
    /// The published case: δ = 1 mm, 300 × 120 (δ = 3 dx), 2 MPa, Δt = 67 ns, 43 µs.
    pub fn full() -> Self {
        BranchingSpec {
            nx: 300,
            ny: 120,
            ratio: 3.0,
            traction: 2e6,
            dt: 67e-9,
            end_time: 43e-6,
            sample_every: 5,
            threshold: 0.35,
        }
    }

    /// Half the resolution at the same δ/dx (δ = 2 mm, 150 × 60); the step scales with dx.
    pub fn coarse() -> Self {
        BranchingSpec {
            nx: 150,
            ny: 60,
            dt: 134e-9,
            sample_every: 3,
            ..Self::full()
        }
    }

    pub fn dx(&self) -> f64 {
        0.1 / self.nx as f64
    }

    pub fn horizon(&self) -> f64 {
        self.ratio * self.dx()
    }

    /// The plate, notched and loaded, at rest.
    pub fn build(&self) -> Body {
        let dx = self.dx();
        let t = 1e-3; // cancels: c ∝ 1/t and V ∝ t
        let mat = Pmb::plane_stress(GLASS_E, GLASS_G0, t, self.horizon(), GLASS_RHO);
        let mut body = Body::plate(
            self.nx,
            self.ny,
            dx,
            t,
            [0.0, -0.5 * self.ny as f64 * dx],
            self.horizon(),
            mat,
            Quadrature::Full,
        );
        body.notch([-dx, 0.0], [0.05, 0.0]);
        let top: Vec<usize> = (0..self.nx)
            .map(|ix| ix + self.nx * (self.ny - 1))
            .collect();
        let bottom: Vec<usize> = (0..self.nx).collect();
        body.add_traction(&top, [0.0, self.traction, 0.0], dx);
        body.add_traction(&bottom, [0.0, -self.traction, 0.0], dx);
        body
    }

    /// Runs to `end_time`, sampling the crack tip (rightmost cracked particle).
    pub fn run(&self) -> Branching {
        let mut body = self.build();
        assert!(
            self.dt <= body.stable_dt(),
            "Δt {} above the stable step {}",
            self.dt,
            body.stable_dt()
        );
        let steps = (self.end_time / self.dt).round() as usize;
        let mut tip = vec![(0.0, self.tip_of(&body.damage()))];
        let start = Instant::now();
        for n in 1..=steps {
            body.step(self.dt);
            if n % self.sample_every == 0 || n == steps {
                tip.push((body.time, self.tip_of(&body.damage())));
            }
        }
        Branching {
            spec: self.clone(),
            damage: body.damage(),
            tip,
            steps,
            bonds: body.families.bond_count(),
            seconds: start.elapsed().as_secs_f64(),
        }
    }

    fn tip_of(&self, phi: &[f64]) -> f64 {
        let dx = self.dx();
        phi.iter()
            .enumerate()
            .filter(|(_, p)| **p > self.threshold)
            .map(|(i, _)| ((i % self.nx) as f64 + 0.5) * dx)
            .fold(0.0, f64::max)
    }
}

/// The outcome of [`BranchingSpec::run`].
#[derive(Debug, Clone)]
pub struct Branching {
    pub spec: BranchingSpec,
    /// Final damage, lattice order (ix + nx·iy).
    pub damage: Vec<f64>,
    /// (time, x of the rightmost cracked particle).
    pub tip: Vec<(f64, f64)>,
    pub steps: usize,
    pub bonds: usize,
    pub seconds: f64,
}

impl Branching {
    pub fn phi(&self, ix: usize, iy: usize) -> f64 {
        self.damage[ix + self.spec.nx * iy]
    }

    /// Separate runs of cracked particles along the lattice column nearest `x`.
    pub fn runs_at(&self, x: f64) -> usize {
        let ix = ((x / self.spec.dx()) as usize).min(self.spec.nx - 1);
        let mut runs = 0;
        let mut inside = false;
        for iy in 0..self.spec.ny {
            let c = self.phi(ix, iy) > self.spec.threshold;
            if c && !inside {
                runs += 1;
            }
            inside = c;
        }
        runs
    }

    /// Fraction of cracked particles whose mirror image about the mid-line is not cracked.
    pub fn asymmetry(&self) -> f64 {
        let (nx, ny, thr) = (self.spec.nx, self.spec.ny, self.spec.threshold);
        let (mut cracked, mut unmatched) = (0, 0);
        for iy in 0..ny {
            for ix in 0..nx {
                if self.phi(ix, iy) > thr {
                    cracked += 1;
                    if self.phi(ix, ny - 1 - iy) <= thr {
                        unmatched += 1;
                    }
                }
            }
        }
        unmatched as f64 / cracked.max(1) as f64
    }

    /// Time the tip first moves a lattice spacing past the notch (crack initiation).
    pub fn initiation(&self) -> Option<f64> {
        let x0 = self.tip[0].1;
        self.tip
            .iter()
            .find(|(_, x)| *x > x0 + 1.5 * self.spec.dx())
            .map(|p| p.0)
    }

    /// Largest tip speed over windows of `window` seconds.
    pub fn max_tip_speed(&self, window: f64) -> f64 {
        let mut best = 0.0f64;
        for (a, &(ta, xa)) in self.tip.iter().enumerate() {
            if let Some(&(tb, xb)) = self.tip[a..].iter().find(|(t, _)| *t >= ta + window) {
                best = best.max((xb - xa) / (tb - ta));
            }
        }
        best
    }

    /// Mean tip speed from initiation until the tip first reaches `x_end` (or the end).
    pub fn mean_tip_speed(&self, x_end: f64) -> Option<f64> {
        let t0 = self.initiation()?;
        let &(_, x_start) = self.tip.iter().find(|(t, _)| *t >= t0)?;
        let &(t1, x1) = self
            .tip
            .iter()
            .find(|(_, x)| *x >= x_end)
            .unwrap_or(self.tip.last()?);
        (t1 > t0).then(|| (x1 - x_start) / (t1 - t0))
    }
}

/// The benchmark load: a square glass plate of about `particles` particles, δ = 3 dx (28
/// bonds per interior particle), stretched by a tenth of s0 so every bond carries force and none
/// breaks. Returns the body and a stable step.
pub fn bench_plate(particles: usize) -> (Body, f64) {
    let n = (particles as f64).sqrt().round().max(8.0) as usize;
    let dx = 1e-3;
    let horizon = 3.0 * dx;
    let mat = Pmb::plane_stress(GLASS_E, GLASS_G0, 1e-3, horizon, GLASS_RHO);
    let mut body = Body::plate(n, n, dx, 1e-3, [0.0, 0.0], horizon, mat, Quadrature::Full);
    let eps = 0.1 * mat.s0;
    for i in 0..body.len() {
        for k in 0..2 {
            body.x[i][k] *= 1.0 + eps;
        }
    }
    let dt = 0.8 * body.stable_dt();
    (body, dt)
}

/// One PD step of the benchmark load (what `rupture bench` and the criterion bench time).
pub fn bench_step(body: &mut Body, dt: f64) {
    body.step(dt);
}

/// Timing of `steps` steps on [`bench_plate`].
#[derive(Debug, Clone)]
pub struct PeriReport {
    pub particles: usize,
    pub bonds: usize,
    pub steps: usize,
    pub seconds: f64,
    pub threads: usize,
}

impl PeriReport {
    /// Bond evaluations per second (each bond is evaluated from both ends and counted twice).
    pub fn bond_updates_per_s(&self) -> f64 {
        (self.bonds * self.steps) as f64 / self.seconds
    }
}

impl std::fmt::Display for PeriReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "PD plate: {} particles, {} bonds ({:.1}/particle), {} steps in {:.3} s on {} threads: \
             {:.3e} bond-updates/s",
            self.particles,
            self.bonds,
            self.bonds as f64 / self.particles as f64,
            self.steps,
            self.seconds,
            self.threads,
            self.bond_updates_per_s()
        )
    }
}

pub fn bench_run(particles: usize, steps: usize) -> PeriReport {
    let (mut body, dt) = bench_plate(particles);
    bench_step(&mut body, dt); // first step computes the initial forces too
    let start = Instant::now();
    for _ in 0..steps {
        bench_step(&mut body, dt);
    }
    PeriReport {
        particles: body.len(),
        bonds: body.families.bond_count(),
        steps,
        seconds: start.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
    }
}
