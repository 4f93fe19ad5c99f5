//! The driver: one explicit clock for every part, the output schedule, probes, checkpoints.

pub mod columns;
pub mod part;
pub mod progress;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::output::{CsvSeries, PvdCollection};
use crate::scene::schema::{Probe, Scene};
use part::{Failure, FailureKind, Globals, Interaction, Part, Timers};

/// Why a run ended early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("the run stopped at t = {time:e} s (step {step}): {message}\n  state written to: {}", files.join(", "))]
    Failed {
        time: f64,
        step: u64,
        message: String,
        files: Vec<String>,
    },
    #[error("interrupted at t = {time:e} s (step {step}); checkpoint written to {}", checkpoint.display())]
    Interrupted {
        time: f64,
        step: u64,
        checkpoint: PathBuf,
    },
    #[error("output: {0}")]
    Io(#[from] std::io::Error),
    #[error("restart: {0}")]
    Restart(String),
}

/// What a finished run reports.
#[derive(Debug, Clone)]
pub struct Summary {
    pub steps: u64,
    pub time: f64,
    pub wall: Duration,
    pub timers: Timers,
    /// Σ over steps of the items advanced (particle-steps).
    pub item_steps: u64,
    pub frames: usize,
}

/// The state of the clock and schedule, saved in checkpoints.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Clock {
    time: f64,
    step: u64,
    dt: f64,
    frame: usize,
    next_output: f64,
    next_probe: f64,
    next_checkpoint: f64,
    /// Steps below this stop the run (set from the first step unless the scene gives it).
    min_dt: f64,
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: u32,
    clock: Clock,
    probe_rows: Vec<Vec<f64>>,
    global_rows: Vec<Vec<f64>>,
    parts: Vec<(String, Vec<u8>)>,
}

const CHECKPOINT_FORMAT: u32 = 1;

pub struct Simulation {
    pub parts: Vec<Box<dyn Part>>,
    pub interactions: Vec<Box<dyn Interaction>>,
    pub probes: Vec<Probe>,
    pub end_time: f64,
    pub output_interval: f64,
    pub probe_interval: f64,
    pub checkpoint_interval: Option<f64>,
    min_dt_given: bool,
    pub write_vtk: bool,
    pub out_dir: PathBuf,
    /// Report progress on stderr.
    pub progress: bool,
    /// Set (e.g. by Ctrl-C) to stop after the current step with a checkpoint.
    pub interrupt: Arc<AtomicBool>,
    clock: Clock,
    initialised: bool,
    pub probe_series: Option<CsvSeries>,
    pub globals_series: CsvSeries,
    pvd: PvdCollection,
    pub timers: Timers,
    /// Sub-stages per step when a part has its own Runge–Kutta scheme; 0 otherwise (set from
    /// the parts given to [`Simulation::new`]).
    stages: usize,
    /// The scene's dimension, for the units of per-depth sums and 2-D forces.
    dimension: usize,
}

impl Simulation {
    pub fn new(scene: &Scene, parts: Vec<Box<dyn Part>>, out_dir: PathBuf) -> Self {
        let run = &scene.run;
        let pvd = PvdCollection::new(out_dir.join("frames.pvd"));
        let stages = parts.iter().map(|p| p.stages()).max().unwrap_or(0);
        Simulation {
            parts,
            interactions: Vec::new(),
            probes: scene.probes.clone(),
            end_time: run.end_time,
            output_interval: run.output_interval,
            probe_interval: run.probe_interval.unwrap_or(run.output_interval / 10.0),
            checkpoint_interval: run.checkpoint_interval,
            min_dt_given: run.min_dt.is_some(),
            write_vtk: scene.output.vtk,
            out_dir,
            progress: false,
            interrupt: Arc::new(AtomicBool::new(false)),
            clock: Clock {
                time: 0.0,
                step: 0,
                dt: 0.0,
                frame: 0,
                next_output: 0.0,
                next_probe: 0.0,
                next_checkpoint: run.checkpoint_interval.unwrap_or(f64::INFINITY),
                min_dt: run.min_dt.unwrap_or(0.0),
            },
            initialised: false,
            probe_series: None,
            globals_series: CsvSeries::with_units(columns::globals(run.dimension)),
            dimension: run.dimension,
            pvd,
            timers: Timers::default(),
            stages,
        }
    }

    pub fn time(&self) -> f64 {
        self.clock.time
    }

    pub fn step_count(&self) -> u64 {
        self.clock.step
    }

    pub fn dt(&self) -> f64 {
        self.clock.dt
    }

    /// Items advanced per step, over all parts.
    pub fn item_count(&self) -> usize {
        self.parts.iter().map(|p| p.count()).sum()
    }

    pub fn memory_bytes(&self) -> usize {
        self.parts.iter().map(|p| p.memory_bytes()).sum()
    }

    /// Mean interaction partners of the first part that reports them.
    pub fn mean_neighbours(&self) -> Option<f64> {
        self.parts.iter().find_map(|p| p.mean_neighbours())
    }

    /// The global step: the smallest stable step over the parts.
    pub fn stable_dt(&self) -> f64 {
        self.parts
            .iter()
            .map(|p| p.stable_dt())
            .fold(f64::INFINITY, f64::min)
    }

    /// Computes the initial rates and the first step (no output).
    pub fn initialise(&mut self) -> Result<(), RunError> {
        if self.initialised {
            return Ok(());
        }
        for c in &mut self.interactions {
            c.before_forces(&mut self.parts);
        }
        for i in 0..self.parts.len() {
            if let Err(f) = self.parts[i].init(&mut self.timers) {
                return Err(self.fail(i, f));
            }
        }
        self.clock.dt = self.stable_dt();
        if !self.min_dt_given {
            self.clock.min_dt = 1e-6 * self.clock.dt;
        }
        self.initialised = true;
        Ok(())
    }

    /// One global step of size `dt`; returns the failure if a part cannot go on.
    pub fn step_once(&mut self, dt: f64) -> Result<(), RunError> {
        if self.stages > 0 {
            return self.step_stages(dt);
        }
        let t0 = Instant::now();
        for p in &mut self.parts {
            p.kick(dt);
        }
        for c in &mut self.interactions {
            c.apply(&mut self.parts, dt);
        }
        for p in &mut self.parts {
            p.drift(dt);
        }
        for c in &mut self.interactions {
            c.before_forces(&mut self.parts);
        }
        Timers::lap(&mut self.timers.update, t0);
        for i in 0..self.parts.len() {
            if let Err(f) = self.parts[i].forces(&mut self.timers) {
                return Err(self.fail(i, f));
            }
        }
        let t1 = Instant::now();
        for p in &mut self.parts {
            p.correct(dt);
        }
        self.end_step(dt, t1)
    }

    /// One step of a staged scene: every sub-stage predicts, lets the interactions act, then
    /// corrects, part by part.
    fn step_stages(&mut self, dt: f64) -> Result<(), RunError> {
        for s in 0..self.stages {
            for i in 0..self.parts.len() {
                if let Err(f) = self.parts[i].stage_predict(s, dt, &mut self.timers) {
                    return Err(self.fail(i, f));
                }
            }
            for c in &mut self.interactions {
                c.stage(&mut self.parts, s, dt);
            }
            for i in 0..self.parts.len() {
                if let Err(f) = self.parts[i].stage_correct(s, dt, &mut self.timers) {
                    return Err(self.fail(i, f));
                }
            }
        }
        self.end_step(dt, Instant::now())
    }

    /// The clock, the parts' checks and the next step, shared by both kinds of step.
    fn end_step(&mut self, dt: f64, t1: Instant) -> Result<(), RunError> {
        self.clock.time += dt;
        self.clock.step += 1;
        for i in 0..self.parts.len() {
            if let Err(f) = self.parts[i].check() {
                return Err(self.fail(i, f));
            }
        }
        let next = self.stable_dt();
        Timers::lap(&mut self.timers.update, t1);
        let floor = self.clock.min_dt;
        if next.is_nan() || next < floor {
            let f = Failure {
                kind: FailureKind::StepCollapse,
                message: format!(
                    "the stable step collapsed to {next:e} s (floor {floor:e} s, run.min_dt)"
                ),
                items: Vec::new(),
            };
            return Err(self.fail(0, f));
        }
        self.clock.dt = next;
        Ok(())
    }

    /// Advances to `end_time`, writing frames, probes, globals and checkpoints on schedule.
    pub fn run(&mut self) -> Result<Summary, RunError> {
        std::fs::create_dir_all(&self.out_dir)?;
        let start = Instant::now();
        let start_step = self.clock.step;
        self.initialise()?;
        self.record()?;
        let mut bar = progress::Progress::new(self.progress, self.clock.time, self.end_time);
        let mut item_steps = 0u64;
        let n_items = self.item_count() as u64;
        while self.clock.time < self.end_time * (1.0 - 1e-12) {
            if self.interrupt.load(Ordering::Relaxed) {
                let checkpoint = self.out_dir.join("checkpoint.bin");
                self.write_checkpoint(&checkpoint)?;
                bar.finish();
                return Err(RunError::Interrupted {
                    time: self.clock.time,
                    step: self.clock.step,
                    checkpoint,
                });
            }
            let dt = self.clock.dt.min(self.end_time - self.clock.time);
            self.step_once(dt)?;
            item_steps += n_items;
            self.record()?;
            bar.update(self.clock.time, self.clock.step, self.clock.dt);
        }
        self.flush_series()?;
        bar.finish();
        Ok(Summary {
            steps: self.clock.step - start_step,
            time: self.clock.time,
            wall: start.elapsed(),
            timers: self.timers.clone(),
            item_steps,
            frames: self.clock.frame,
        })
    }

    /// Probes, globals, frames and checkpoints that are due at the current time.
    fn record(&mut self) -> Result<(), RunError> {
        let t = self.clock.time;
        let tol = 1e-9 * self.probe_interval.min(self.output_interval);
        let due = |next: f64| t >= next - tol;
        let t0 = Instant::now();
        if due(self.clock.next_probe) {
            self.sample();
            while self.clock.next_probe <= t + 1e-12 {
                self.clock.next_probe += self.probe_interval;
            }
        }
        let t1 = Timers::lap(&mut self.timers.probes, t0);
        if due(self.clock.next_output) {
            if self.write_vtk {
                for p in &self.parts {
                    for file in p.write_frame(&self.out_dir, self.clock.frame)? {
                        let part = self.pvd.entries().iter().filter(|e| e.time == t).count();
                        self.pvd.push(t, part, file);
                    }
                }
                self.pvd.write()?;
            }
            self.flush_series()?;
            self.clock.frame += 1;
            while self.clock.next_output <= t + 1e-12 {
                self.clock.next_output += self.output_interval;
            }
        }
        let t2 = Timers::lap(&mut self.timers.output, t1);
        if t >= self.clock.next_checkpoint {
            if let Some(iv) = self.checkpoint_interval {
                while self.clock.next_checkpoint <= t {
                    self.clock.next_checkpoint += iv;
                }
            }
            self.write_checkpoint(&self.out_dir.join("checkpoint.bin"))?;
            Timers::lap(&mut self.timers.checkpoint, t2);
        }
        Ok(())
    }

    /// Appends one row to the probe and globals series.
    pub fn sample(&mut self) {
        let mut row = vec![self.clock.time];
        let mut names = vec!["time".to_string()];
        for probe in &self.probes {
            for p in &self.parts {
                if let Some(cols) = p.probe(probe) {
                    for (n, v) in cols {
                        names.push(n);
                        row.push(v);
                    }
                    break;
                }
            }
        }
        let series = match &mut self.probe_series {
            Some(s) => s,
            None => self.probe_series.insert(self.probe_columns(names)),
        };
        // Same probes every row: the lengths match by construction.
        let _ = series.push(row);
        let g = self
            .parts
            .iter()
            .map(|p| p.globals())
            .fold(Globals::EMPTY, Globals::combine);
        let _ = self.globals_series.push(vec![
            self.clock.time,
            self.clock.step as f64,
            self.clock.dt,
            g.kinetic,
            g.potential,
            g.mass,
            // 0 in a scene without liquid.
            if g.max_pressure.is_finite() {
                g.max_pressure
            } else {
                0.0
            },
            g.max_speed,
        ]);
    }

    fn flush_series(&self) -> std::io::Result<()> {
        if let Some(s) = &self.probe_series
            && s.header().len() > 1
        {
            s.write(&self.out_dir.join("probes.csv"))?;
        }
        self.globals_series.write(&self.out_dir.join("globals.csv"))
    }

    fn fail(&mut self, part: usize, f: Failure) -> RunError {
        let _ = std::fs::create_dir_all(&self.out_dir);
        let mut files: Vec<String> = Vec::new();
        if let Some(p) = self.parts.get(part)
            && let Ok(written) = p.write_failure(&self.out_dir, &f)
        {
            files.extend(
                written
                    .into_iter()
                    .map(|w| self.out_dir.join(w).display().to_string()),
            );
        }
        let _ = self.flush_series();
        RunError::Failed {
            time: self.clock.time,
            step: self.clock.step,
            message: format!(
                "{}: {}",
                self.parts.get(part).map_or("driver", |p| p.name()),
                f.message
            ),
            files,
        }
    }

    /// Writes the whole state atomically.
    pub fn write_checkpoint(&self, path: &Path) -> std::io::Result<()> {
        let ck = Checkpoint {
            format: CHECKPOINT_FORMAT,
            clock: self.clock.clone(),
            probe_rows: self
                .probe_series
                .as_ref()
                .map_or_else(Vec::new, |s| s.rows().to_vec()),
            global_rows: self.globals_series.rows().to_vec(),
            parts: self
                .parts
                .iter()
                .map(|p| (p.name().to_string(), p.save()))
                .collect(),
        };
        let bytes = postcard::to_stdvec(&ck).map_err(std::io::Error::other)?;
        crate::output::write_atomic(path, &bytes)
    }

    /// Continues from a checkpoint written by a run of the same scene.
    pub fn restore(&mut self, path: &Path) -> Result<(), RunError> {
        let bytes = std::fs::read(path)
            .map_err(|e| RunError::Restart(format!("{}: {e}", path.display())))?;
        let ck: Checkpoint = postcard::from_bytes(&bytes).map_err(|e| {
            RunError::Restart(format!(
                "{}: not a checkpoint of this version ({e})",
                path.display()
            ))
        })?;
        if ck.format != CHECKPOINT_FORMAT || ck.parts.len() != self.parts.len() {
            return Err(RunError::Restart(format!(
                "{}: written for another scene or version",
                path.display()
            )));
        }
        for (p, (name, state)) in self.parts.iter_mut().zip(&ck.parts) {
            if p.name() != name {
                return Err(RunError::Restart(format!(
                    "the checkpoint has part `{name}` where the scene has `{}`",
                    p.name()
                )));
            }
            p.load(state).map_err(RunError::Restart)?;
        }
        self.clock = ck.clock;
        // Keep the probe set of this scene: the header is rebuilt by the next sample.
        if !ck.probe_rows.is_empty() {
            let mut probe = self.probe_columns(self.probe_header());
            for r in ck.probe_rows {
                probe.push(r).map_err(|_| {
                    RunError::Restart("the scene's probes differ from the checkpoint's".into())
                })?;
            }
            self.probe_series = Some(probe);
        }
        for r in ck.global_rows {
            let _ = self.globals_series.push(r);
        }
        let pvd_path = self.out_dir.join("frames.pvd");
        if let Ok(mut pvd) = PvdCollection::load(&pvd_path) {
            pvd.truncate_after(self.clock.time);
            self.pvd = pvd;
        }
        self.initialised = true;
        Ok(())
    }

    /// An empty `probes.csv` series of these columns (`time` first), with their units.
    fn probe_columns(&self, names: Vec<String>) -> CsvSeries {
        let unit = |name: &str| {
            if name == "time" {
                return ("s", false);
            }
            let exact = self.probes.iter().find(|p| name == p.name());
            exact
                .or_else(|| {
                    self.probes
                        .iter()
                        .find(|p| name.starts_with(&format!("{}.", p.name())))
                })
                .map_or(("", false), |p| columns::probe(p, name, self.dimension))
        };
        CsvSeries::with_units(names.into_iter().map(|n| {
            let (u, int) = unit(&n);
            (n, u, int)
        }))
    }

    fn probe_header(&self) -> Vec<String> {
        let mut names = vec!["time".to_string()];
        for probe in &self.probes {
            for p in &self.parts {
                if let Some(cols) = p.probe(probe) {
                    names.extend(cols.into_iter().map(|c| c.0));
                    break;
                }
            }
        }
        names
    }
}
