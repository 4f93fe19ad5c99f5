//! The grid fluid as a part of the driver: three RK3 sub-stages per step (predict, then the
//! couplings, then the projection), probes, frames, statistics and checkpoints.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::bc::{Boundaries, Wall, YBoundary};
use super::derived;
use super::fluid::{Config, Fluid, FluidState, Forcing};
use super::stats::Statistics;
use crate::output::plot::{PlotSpec, Series, SeriesStyle, plot_png};
use crate::output::vtk::{Field, FieldData, Rectilinear, write_rectilinear};
use crate::scene::Scene;
use crate::scene::schema::{
    GridFluidPart as Spec, GridInitialKind, GridStatistics, GridWall, GridWallKind,
    Part as ScenePart, Probe,
};
use crate::sim::part::{Description, Failure, FailureKind, Globals, Part, Timers};

/// Von Kármán constant and log-law intercept drawn beside U⁺(y⁺) (channel DNS values).
pub const KAPPA: f64 = 0.41;
pub const LOG_B: f64 = 5.2;

/// Cell-updates per second (cells × RK3 steps / s) for the cost estimate of `rupture check`:
/// `rupture bench --grid` on 288 × 144 × 108 cells, 2 threads, on the project's 2-core
/// machine shared with other jobs (load average 14: 3.4e6); an idle machine is faster.
pub const GRID_RATE: f64 = 3.4e6;

pub struct GridPart {
    name: String,
    pub fluid: Fluid,
    /// Simulated time and steps taken (kept by the part for its statistics window).
    time: f64,
    steps: u64,
    window: Option<GridStatistics>,
    pub stats: Statistics,
    /// Stop when max |∇·u| > this × U/Δ_min.
    divergence_floor: f64,
    /// A bed coupled to this fluid as its effective lower wall (set by the `ibm` interaction
    /// after every step): the channel probe reads it instead of the wall under the bed.
    pub lower_wall: Option<LowerWall>,
}

/// A lower wall other than the grid's: its height [m] and mean shear over density [m²/s²].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LowerWall {
    pub height: f64,
    pub shear: f64,
}

#[derive(Serialize, Deserialize)]
struct State {
    fluid: FluidState,
    time: f64,
    steps: u64,
    stats: Statistics,
}

/// One part per `[[part]] kind = "grid_fluid"` of a validated scene.
pub fn build(scene: &Scene) -> Vec<Box<dyn Part>> {
    scene
        .parts
        .iter()
        .filter_map(|p| match p {
            ScenePart::GridFluid(s) => Some(Box::new(GridPart::new(s)) as Box<dyn Part>),
            _ => None,
        })
        .collect()
}

fn wall(w: &GridWall, tangential: [usize; 2]) -> Wall {
    match w.kind {
        GridWallKind::FreeSlip => Wall::FreeSlip,
        GridWallKind::NoSlip => {
            let v = w.velocity.clone().unwrap_or_else(|| vec![0.0; 3]);
            Wall::NoSlip([v[tangential[0]], v[tangential[1]]])
        }
    }
}

/// The fluid's configuration from a validated scene entry.
pub fn config(s: &Spec) -> Config {
    let nu = match (s.viscosity, &s.reynolds) {
        (Some(nu), _) => nu,
        (None, Some(r)) => r.velocity * r.length / r.value,
        (None, None) => unreachable!("validated: viscosity or reynolds"),
    };
    let y = match &s.y_walls {
        None => YBoundary::Periodic,
        Some(w) => YBoundary::Walls([wall(&w[0], [0, 2]), wall(&w[1], [0, 2])]),
    };
    let forcing = match (s.flow_rate, s.pressure_gradient) {
        (Some(q), _) => Forcing::FlowRate(q),
        (None, Some(g)) => Forcing::PressureGradient(g),
        (None, None) => Forcing::None,
    };
    Config {
        cells: [s.cells[0], s.cells[1], s.cells[2]],
        length: [s.size[0], s.size[1], s.size[2]],
        stretching: s.stretching,
        nu,
        boundaries: Boundaries {
            y,
            z: [wall(&s.z_walls[0], [0, 1]), wall(&s.z_walls[1], [0, 1])],
        },
        forcing,
        cfl: s.cfl,
    }
}

/// Deterministic values in (−1, 1) from an integer (a hash, so the trip does not depend on
/// the thread count or a random generator's version).
pub fn hash_noise(n: u64) -> f64 {
    let mut x = n.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    (x >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl GridPart {
    pub fn new(s: &Spec) -> Self {
        let cfg = config(s);
        let [lx, ly, lz] = cfg.length;
        let [nx, ny, nz] = cfg.cells;
        let ub = s.initial.bulk_velocity.unwrap_or(match cfg.forcing {
            Forcing::FlowRate(q) => q,
            _ => 1.0,
        });
        let mut fluid = Fluid::new(cfg);
        let tau = 2.0 * std::f64::consts::PI;
        let parabola = move |z: f64| 6.0 * ub * z * (lz - z) / (lz * lz);
        let init = &s.initial;
        match init.kind {
            GridInitialKind::Rest => fluid.set_velocity(|_| [0.0; 3]),
            GridInitialKind::Uniform => {
                let v = init.velocity.clone().unwrap_or_else(|| vec![0.0; 3]);
                fluid.set_velocity(|_| [v[0], v[1], v[2]])
            }
            GridInitialKind::Poiseuille => fluid.set_velocity(|[_, _, z]| [parabola(z), 0.0, 0.0]),
            GridInitialKind::TaylorGreen => {
                let a = init.amplitude.unwrap_or(1.0);
                let (kx, ky) = (tau / lx, tau / ly);
                fluid.set_velocity(|[x, y, _]| {
                    [
                        a * (kx * x).sin() * (ky * y).cos(),
                        -a * kx / ky * (kx * x).cos() * (ky * y).sin(),
                        0.0,
                    ]
                })
            }
            GridInitialKind::ChannelTrip => {
                // Parabola plus large-scale streamwise vortices and cell-scale noise, both
                // vanishing at the walls; the projection removes their divergence.
                let a = init.amplitude.unwrap_or(0.3) * ub;
                let (dx, dy) = (lx / nx as f64, ly / ny as f64);
                fluid.set_velocity(|[x, y, z]| {
                    let e = 4.0 * z * (lz - z) / (lz * lz);
                    let (cx, cy) = ((x / dx) as u64, (y / dy) as u64);
                    let cz = (z / lz * nz as f64 * 4.0) as u64;
                    let cell = (cz * ny as u64 + cy) * nx as u64 + cx;
                    let n = |c: u64| hash_noise(3 * cell + c);
                    let (sx, sy) = ((tau * x / lx).sin(), (2.0 * tau * y / ly).sin());
                    let (qx, qy) = ((tau * x / lx).cos(), (2.0 * tau * y / ly).cos());
                    [
                        parabola(z) + a * e * (0.5 * n(0) + sy * qx),
                        a * e * (0.5 * n(1) + sx * (tau * z / lz).sin()),
                        a * e * (0.5 * n(2) + qy * sx),
                    ]
                })
            }
        }
        GridPart {
            name: s.name.clone(),
            fluid,
            time: 0.0,
            steps: 0,
            window: s.statistics.clone(),
            stats: Statistics::default(),
            divergence_floor: s.max_divergence,
            lower_wall: None,
        }
    }

    fn drain_times(&mut self, timers: &mut Timers) {
        let t = std::mem::take(&mut self.fluid.times);
        timers.forces += t.tendency;
        timers.poisson += t.poisson;
        timers.update += t.correction;
    }

    /// Whether the next step may sample the statistics (a sample reads the lower wall set at
    /// the end of the step before it): its count is a sampling one and the window has not
    /// ended (whether it has started is not known before its step size).
    pub fn may_sample_next(&self) -> bool {
        self.window.as_ref().is_some_and(|w| {
            (self.steps + 1).is_multiple_of(w.every) && w.end.is_none_or(|e| self.time <= e)
        })
    }

    /// Re_τ = u_τ h/ν (h half the height), C_f = 2τ_w/U_b², τ_w the mean over both walls.
    /// Over a bed ([`GridPart::lower_wall`]) the lower wall is the bed's, h half the height
    /// above it and U_b the bulk velocity above it (the box's over the share above the bed).
    pub fn wall_figures(&self) -> (f64, f64, [f64; 2]) {
        let mut tau = self.fluid.wall_shear();
        let mut ub = self.fluid.bulk_velocity();
        let lz = self.fluid.mesh.length[2];
        let mut half = 0.5 * lz;
        if let Some(w) = self.lower_wall {
            tau[0] = w.shear;
            half = 0.5 * (lz - w.height);
            ub *= lz / (lz - w.height);
        }
        let tw = 0.5 * (tau[0] + tau[1]);
        let re_tau = tw.abs().sqrt() * half / self.fluid.cfg.nu;
        (re_tau, 2.0 * tw / (ub * ub), tau)
    }

    fn write_grid(&self, path: &Path) -> std::io::Result<()> {
        let m = &self.fluid.mesh;
        let c = derived::centred(&self.fluid);
        let x: Vec<f64> = (0..=m.n[0]).map(|i| i as f64 * m.dx).collect();
        let y: Vec<f64> = (0..=m.n[1]).map(|j| j as f64 * m.dy).collect();
        let z = &m.zf[..=m.n[2]];
        write_rectilinear(
            path,
            &Rectilinear {
                x: &x,
                y: &y,
                z,
                cell_fields: vec![
                    Field::Vector {
                        name: "velocity",
                        data: &c.velocity,
                    },
                    Field::Scalar {
                        name: "pressure",
                        data: FieldData::F64(&c.pressure),
                    },
                    Field::Vector {
                        name: "vorticity",
                        data: &c.vorticity,
                    },
                    Field::Scalar {
                        name: "Q",
                        data: FieldData::F64(&c.q),
                    },
                ],
            },
        )
    }

    /// statistics.csv and the U⁺(y⁺) plot with the law of the wall, if any sample was taken.
    fn write_statistics(&self, dir: &Path) -> std::io::Result<()> {
        let Some(prof) = self.stats.profiles(&self.fluid) else {
            return Ok(());
        };
        let (nu, lz) = (self.fluid.cfg.nu, self.fluid.mesh.length[2]);
        let file = dir.join(format!("{}_statistics.csv", self.name));
        crate::output::write_atomic(&file, prof.csv(nu, lz).as_bytes())?;
        let pts = prof.wall_law_points(nu, lz);
        let top = pts.iter().map(|p| p.0).fold(1.0, f64::max);
        let bottom = pts.iter().map(|p| p.0).fold(1.0, f64::min);
        let viscous: Vec<(f64, f64)> = (0..=40)
            .map(|i| bottom * (15.0 / bottom).powf(i as f64 / 40.0))
            .map(|y| (y, y))
            .collect();
        let log: Vec<(f64, f64)> = (0..=40)
            .map(|i| 5.0 * (top / 5.0).powf(i as f64 / 40.0))
            .map(|y| (y, y.ln() / KAPPA + LOG_B))
            .collect();
        let spec = PlotSpec {
            title: format!(
                "{}: mean velocity in wall units ({} samples)",
                self.name, self.stats.samples
            ),
            x_label: "y+".into(),
            y_label: "U+".into(),
            log_x: true,
            log_y: false,
            series: vec![
                Series {
                    label: "computed".into(),
                    points: pts,
                    style: SeriesStyle::LineMarkers,
                },
                Series {
                    label: "U+ = y+".into(),
                    points: viscous,
                    style: SeriesStyle::Line,
                },
                Series {
                    label: format!("U+ = ln(y+)/{KAPPA} + {LOG_B}"),
                    points: log,
                    style: SeriesStyle::Line,
                },
            ],
        };
        plot_png(
            &dir.join(format!("{}_wall_law.png", self.name)),
            &spec,
            900,
            600,
        )
        .map_err(std::io::Error::other)
    }
}

impl Part for GridPart {
    fn name(&self) -> &str {
        &self.name
    }

    fn describe(&self) -> Vec<Description> {
        let f = &self.fluid;
        let m = &f.mesh;
        let dz = &m.dzf[1..=m.n[2]];
        let (dz_min, dz_max) = dz
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(a, b), &d| (a.min(d), b.max(d)));
        let forcing = match f.cfg.forcing {
            Forcing::None => "no forcing".to_string(),
            Forcing::FlowRate(q) => format!("bulk velocity held at {q} m/s"),
            Forcing::PressureGradient(g) => format!("−dp/dx/ρ = {g} m/s²"),
        };
        let y = if f.cfg.boundaries.y_periodic() {
            "periodic"
        } else {
            "walls"
        };
        vec![Description {
            name: self.name.clone(),
            kind: "grid".into(),
            count: m.cells(),
            detail: format!(
                "MAC grid {}×{}×{} of {:.4}×{:.4}×{:.4} m, Δx {:.3e}, Δy {:.3e}, Δz {:.3e}–{:.3e} m; \
                 ν = {:.4e} m²/s; x periodic, y {y}, z walls; {forcing}; \
                 RK3 + FFT/tridiagonal Poisson; per step 3 sub-stages and 3 solves, about \
                 {:.2} s at {GRID_RATE:.1e} cell-updates/s",
                m.n[0],
                m.n[1],
                m.n[2],
                m.length[0],
                m.length[1],
                m.length[2],
                m.dx,
                m.dy,
                dz_min,
                dz_max,
                f.cfg.nu,
                m.cells() as f64 / GRID_RATE
            ),
        }]
    }

    fn count(&self) -> usize {
        self.fluid.mesh.cells()
    }

    fn memory_bytes(&self) -> usize {
        self.fluid.memory_bytes()
    }

    fn init(&mut self, _timers: &mut Timers) -> Result<(), Failure> {
        self.check()
    }

    fn stable_dt(&self) -> f64 {
        self.fluid.stable_dt()
    }

    fn kick(&mut self, _dt: f64) {}

    fn drift(&mut self, _dt: f64) {}

    fn forces(&mut self, _timers: &mut Timers) -> Result<(), Failure> {
        Ok(())
    }

    fn correct(&mut self, _dt: f64) {}

    fn stages(&self) -> usize {
        3
    }

    fn stage_predict(&mut self, s: usize, dt: f64, timers: &mut Timers) -> Result<(), Failure> {
        self.fluid.predict_stage(s, dt);
        self.drain_times(timers);
        Ok(())
    }

    fn stage_correct(&mut self, s: usize, dt: f64, timers: &mut Timers) -> Result<(), Failure> {
        self.fluid.project_stage(s, dt);
        self.drain_times(timers);
        if s == 2 {
            self.time += dt;
            self.steps += 1;
            if let Some(w) = &self.window
                && self.time >= w.start
                && w.end.is_none_or(|e| self.time <= e)
                && self.steps.is_multiple_of(w.every)
            {
                let lower = self.lower_wall.map(|w| (w.height, w.shear));
                self.stats.sample(&self.fluid, lower);
            }
        }
        Ok(())
    }

    fn check(&self) -> Result<(), Failure> {
        let speed = self.fluid.max_speed();
        if !speed.is_finite() {
            return Err(Failure {
                kind: FailureKind::NotFinite,
                message: "a velocity is not finite (the step was too large or the flow unresolved)"
                    .into(),
                items: Vec::new(),
            });
        }
        let scale = speed.max(f64::MIN_POSITIVE) / self.fluid.mesh.min_spacing();
        let div = self
            .fluid
            .stage_divergence
            .iter()
            .copied()
            .fold(0.0, f64::max);
        if div > self.divergence_floor * scale {
            return Err(Failure {
                kind: FailureKind::Unphysical,
                message: format!(
                    "max |div u| = {div:.3e} 1/s exceeds {:.1e} U/Δ = {:.3e} 1/s (max_divergence)",
                    self.divergence_floor,
                    self.divergence_floor * scale
                ),
                items: Vec::new(),
            });
        }
        Ok(())
    }

    fn probe(&self, probe: &Probe) -> Option<Vec<(String, f64)>> {
        match probe {
            Probe::Channel(c) if c.part == self.name => {
                let (re_tau, cf, tau) = self.wall_figures();
                let f = &self.fluid;
                let cols = [
                    ("bulk_velocity", f.bulk_velocity()),
                    ("tau_lower", tau[0]),
                    ("tau_upper", tau[1]),
                    ("re_tau", re_tau),
                    ("cf", cf),
                    ("kinetic", f.kinetic_energy()),
                    ("max_divergence", f.max_divergence()),
                    ("dpdx", f.mean_gradient),
                ];
                Some(
                    cols.iter()
                        .map(|(n, v)| (format!("{}.{n}", c.name), *v))
                        .collect(),
                )
            }
            _ => None,
        }
    }

    /// Per unit density: ½∫|u|² dV [m⁵/s²], the volume as the mass [m³].
    fn globals(&self) -> Globals {
        let f = &self.fluid;
        let m = &f.mesh;
        let mut pmax = f64::NEG_INFINITY;
        for k in 1..=m.n[2] {
            for j in 1..=m.n[1] {
                for i in 1..=m.n[0] {
                    pmax = pmax.max(f.p[m.idx(i, j, k)]);
                }
            }
        }
        Globals {
            kinetic: f.kinetic_energy() * m.volume(),
            potential: 0.0,
            mass: m.volume(),
            max_pressure: pmax,
            max_speed: f.max_speed(),
        }
    }

    fn write_frame(&self, dir: &Path, frame: usize) -> std::io::Result<Vec<String>> {
        let file = format!("{}_{frame:06}.vtr", self.name);
        self.write_grid(&dir.join(&file))?;
        Ok(vec![file])
    }

    fn write_results(&self, dir: &Path) -> std::io::Result<()> {
        self.write_statistics(dir)
    }

    fn write_failure(&self, dir: &Path, _failure: &Failure) -> std::io::Result<Vec<String>> {
        let file = format!("failure_{}.vtr", self.name);
        self.write_grid(&dir.join(&file))?;
        Ok(vec![file])
    }

    fn as_any(&self) -> &dyn std::any::Any {
        self
    }

    fn as_any_mut(&mut self) -> Option<&mut dyn std::any::Any> {
        Some(self)
    }

    fn save(&self) -> Vec<u8> {
        let s = State {
            fluid: self.fluid.state(),
            time: self.time,
            steps: self.steps,
            stats: self.stats.clone(),
        };
        postcard::to_stdvec(&s).unwrap_or_default()
    }

    fn load(&mut self, bytes: &[u8]) -> Result<(), String> {
        let s: State =
            postcard::from_bytes(bytes).map_err(|e| format!("unreadable grid state: {e}"))?;
        self.fluid.set_state(s.fluid)?;
        self.time = s.time;
        self.steps = s.steps;
        self.stats = s.stats;
        Ok(())
    }
}
