//! The driver: one explicit clock for every part, the output schedule, probes, checkpoints.

pub mod columns;
pub mod part;
pub mod progress;
pub mod subcycle;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use crate::output::{CsvSeries, PvdCollection};
use crate::scene::schema::{Probe, Scene};
use part::{Failure, FailureKind, Globals, Interaction, Outflow, Part, Timers};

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
    #[error(
        "interrupted at t = {time:e} s (step {step}), but the checkpoint could not be written: {message}"
    )]
    CheckpointFailed {
        time: f64,
        step: u64,
        message: String,
    },
    /// The error names its path; it is not kept as a source so that it is printed once.
    #[error("output: {0}")]
    Io(std::io::Error),
    #[error("restart: {0}")]
    Restart(String),
    /// Found before the first step: the front end places it at `run.end_time`. `steps`
    /// counts the steps of the part that takes the most (`substeps` in each global step).
    #[error(
        "run.end_time = {end_time} s takes about {steps:.3e} steps of {:.3e} s{}, more than {STEPS_MAX:e}",
        .dt / *.substeps as f64,
        substep_note(*.substeps, *.dt)
    )]
    TooManySteps {
        end_time: f64,
        steps: f64,
        dt: f64,
        substeps: usize,
    },
}

/// How a subcycled part's steps come about, for [`RunError::TooManySteps`].
fn substep_note(k: usize, dt: f64) -> String {
    if k > 1 {
        format!(" (a subcycled part's {k} substeps in each global step of {dt:.3e} s)")
    } else {
        String::new()
    }
}

impl From<std::io::Error> for RunError {
    fn from(e: std::io::Error) -> Self {
        RunError::Io(e)
    }
}

/// Most steps a run may take: beyond, the end time is out of reach of the stable step (or a
/// typo), and a run that long is better split and restarted.
pub const STEPS_MAX: f64 = 1e9;

/// Moves a due time past `t` by whole intervals. Normally a step or two; a jump when the
/// schedule is far behind, so that a small interval never spins.
fn advance_due(next: &mut f64, t: f64, iv: f64) {
    let behind = (t - *next) / iv;
    if behind > 16.0 {
        *next += (behind.floor() - 1.0) * iv;
    }
    while *next <= t {
        let moved = *next + iv;
        if moved <= *next {
            // The interval is below the resolution of the time: validation keeps intervals
            // above end_time × 1e-8, so this only guards against a hang.
            *next = t + iv.max(t.abs() * f64::EPSILON);
            break;
        }
        *next = moved;
    }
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
    /// The parts' own stable steps when `dt` was chosen, which set their substeps.
    own_dt: Vec<f64>,
}

#[derive(Serialize, Deserialize)]
struct Checkpoint {
    format: u32,
    /// The physics keys of the scene that wrote it (see [`crate::scene::load::physics_keys`]).
    physics: Vec<(String, String)>,
    clock: Clock,
    probe_rows: Vec<Vec<f64>>,
    global_rows: Vec<Vec<f64>>,
    parts: Vec<(String, Vec<u8>)>,
}

const CHECKPOINT_FORMAT: u32 = 4;

/// A checkpoint file: this tag, the postcard encoding of [`Checkpoint`], then the FNV-1a
/// 64-bit hash of the encoding (little-endian). FNV-1a maps every one-byte change to another
/// hash (each step is a bijection of the state), so a flipped byte is always seen.
const CHECKPOINT_TAG: &[u8; 8] = b"RUPTCKPT";

fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// Differences between the physics of a checkpoint and of the scene, one line each.
fn physics_changes(was: &[(String, String)], now: &[(String, String)]) -> Vec<String> {
    let find = |list: &[(String, String)], k: &str| {
        list.iter()
            .find(|(key, _)| key == k)
            .map(|(_, v)| v.clone())
    };
    let mut keys: Vec<&String> = was.iter().chain(now).map(|(k, _)| k).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter_map(|k| match (find(was, k), find(now, k)) {
            (a, b) if a == b => None,
            (a, b) => Some(format!(
                "{k}: {} in the checkpoint, {} in the scene",
                a.unwrap_or_else(|| "absent".into()),
                b.unwrap_or_else(|| "absent".into())
            )),
        })
        .collect()
}

pub struct Simulation {
    pub parts: Vec<Box<dyn Part>>,
    pub interactions: Vec<Box<dyn Interaction>>,
    pub probes: Vec<Probe>,
    pub end_time: f64,
    pub output_interval: f64,
    pub probe_interval: f64,
    pub checkpoint_interval: Option<f64>,
    /// The scene's physics keys, written into checkpoints and compared on restart.
    pub physics: Vec<(String, String)>,
    /// Restart from a checkpoint whose physics differs (listed on stderr) instead of refusing.
    pub allow_physics_change: bool,
    min_dt_given: bool,
    pub write_vtk: bool,
    pub out_dir: PathBuf,
    /// Report progress on stderr.
    pub progress: bool,
    /// Set (e.g. by Ctrl-C) to stop after the current step with a checkpoint.
    pub interrupt: Arc<AtomicBool>,
    /// Whether a failure writes its state files (false for `rupture check`, which writes
    /// nothing).
    pub write_files: bool,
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
    /// The scene has outflow faces: `globals.csv` carries the outflow columns.
    outflow: bool,
    /// Most substeps of a subcycled part (`run.max_substeps`); 1 when subcycling is off.
    max_substeps: usize,
    /// Substeps each part took in the last step (all 1 without subcycling).
    last_substeps: Vec<usize>,
}

impl Simulation {
    pub fn new(scene: &Scene, parts: Vec<Box<dyn Part>>, out_dir: PathBuf) -> Self {
        let run = &scene.run;
        let pvd = PvdCollection::new(out_dir.join("frames.pvd"));
        let stages = parts.iter().map(|p| p.stages()).max().unwrap_or(0);
        let globals_series =
            CsvSeries::with_units(
                columns::globals(run.dimension)
                    .into_iter()
                    .map(|(n, u, i)| (n.to_string(), u, i))
                    .chain(
                        if run.outflow.is_empty() {
                            Vec::new()
                        } else {
                            columns::outflow(run.dimension)
                        }
                        .into_iter()
                        .map(|(n, u, i)| (n.to_string(), u, i)),
                    )
                    .chain(parts.iter().flat_map(|p| p.liquid_volumes()).map(|(n, _)| {
                        (format!("volume.{n}"), columns::volume(run.dimension), false)
                    })),
            );
        Simulation {
            parts,
            interactions: Vec::new(),
            probes: scene.probes.clone(),
            end_time: run.end_time,
            output_interval: run.output_interval,
            probe_interval: run.probe_interval.unwrap_or(run.output_interval / 10.0),
            checkpoint_interval: run.checkpoint_interval,
            physics: scene.physics.clone(),
            allow_physics_change: false,
            min_dt_given: run.min_dt.is_some(),
            write_vtk: scene.output.vtk,
            out_dir,
            progress: false,
            interrupt: Arc::new(AtomicBool::new(false)),
            write_files: true,
            clock: Clock {
                time: 0.0,
                step: 0,
                dt: 0.0,
                frame: 0,
                next_output: 0.0,
                next_probe: 0.0,
                next_checkpoint: run.checkpoint_interval.unwrap_or(f64::INFINITY),
                min_dt: run.min_dt.unwrap_or(0.0),
                own_dt: Vec::new(),
            },
            initialised: false,
            probe_series: None,
            globals_series,
            outflow: !run.outflow.is_empty(),
            dimension: run.dimension,
            pvd,
            timers: Timers::default(),
            stages,
            max_substeps: if run.subcycle { run.max_substeps } else { 1 },
            last_substeps: Vec::new(),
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

    /// Items advanced in the last step, a subcycled part counted once per substep.
    fn item_steps_of_last_step(&self) -> usize {
        self.parts
            .iter()
            .enumerate()
            .map(|(i, p)| p.count() * self.last_substeps.get(i).copied().unwrap_or(1))
            .sum()
    }

    /// Substeps each part takes in a global step `dt` (1 for a part that is not subcycled),
    /// from the parts' stable steps at the last choice of the step.
    pub fn substeps(&self, dt: f64) -> Vec<usize> {
        if self.stages > 0 || self.clock.own_dt.len() != self.parts.len() {
            return vec![1; self.parts.len()];
        }
        subcycle::substeps(
            &self.parts,
            &self.clock.own_dt,
            dt,
            self.max_substeps,
            &self.joined(),
        )
    }

    /// The pairs of parts joined node to node (ties): they take the same substeps.
    pub fn joined(&self) -> Vec<[usize; 2]> {
        self.interactions.iter().filter_map(|c| c.joins()).collect()
    }

    pub fn memory_bytes(&self) -> usize {
        self.parts.iter().map(|p| p.memory_bytes()).sum()
    }

    /// Mean interaction partners of the first part that reports them.
    pub fn mean_neighbours(&self) -> Option<f64> {
        self.parts.iter().find_map(|p| p.mean_neighbours())
    }

    /// The global step: the smallest stable step over the parts, or with subcycling the step
    /// of the parts that are not subcycled (see [`subcycle::global_dt`]).
    pub fn stable_dt(&self) -> f64 {
        self.choose_dt().0
    }

    /// The global step and, with subcycling, the parts' own stable steps that it came from.
    fn choose_dt(&self) -> (f64, Vec<f64>) {
        if self.max_substeps <= 1 || self.stages > 0 {
            let dt = self
                .parts
                .iter()
                .map(|p| p.stable_dt())
                .fold(f64::INFINITY, f64::min);
            return (dt, Vec::new());
        }
        let own: Vec<f64> = self.parts.iter().map(|p| p.stable_dt()).collect();
        (
            subcycle::global_dt(&self.parts, &own, self.max_substeps),
            own,
        )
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
        (self.clock.dt, self.clock.own_dt) = self.choose_dt();
        let dt = self.clock.dt;
        if !(dt.is_finite() && dt > 0.0) {
            let f = Failure {
                kind: FailureKind::StepCollapse,
                message: format!(
                    "the stable step is {dt:e} s: no part limits the step (nothing to advance?)"
                ),
                items: Vec::new(),
            };
            return Err(self.fail(0, f));
        }
        // A subcycled part takes its substeps in every global step: they are its steps.
        let substeps = self.substeps(dt).into_iter().max().unwrap_or(1);
        let steps = self.end_time / dt * substeps as f64;
        if steps > STEPS_MAX {
            return Err(RunError::TooManySteps {
                end_time: self.end_time,
                steps,
                dt,
                substeps,
            });
        }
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
        if self.max_substeps > 1 {
            let n = self.substeps(dt);
            let subcycled = n.iter().any(|&k| k > 1);
            self.last_substeps = n;
            if subcycled {
                return self.step_subcycled(dt);
            }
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

    /// One global step in which some parts take `last_substeps` substeps of dt/k: the
    /// interactions act once, with dt, and a subcycled part takes its share of their velocity
    /// change at every substep; tied parts advance their substeps together, the tie acting at
    /// each; the last substep's forces and second half kick are those of the global step.
    fn step_subcycled(&mut self, dt: f64) -> Result<(), RunError> {
        // The substeps' force evaluations time themselves: the update's clock stops for them.
        let mut t0 = Instant::now();
        let n = std::mem::take(&mut self.last_substeps);
        let sub = |i: usize| dt / n[i] as f64;
        for (i, p) in self.parts.iter_mut().enumerate() {
            p.kick(sub(i));
        }
        let mut held = subcycle::Held::before(&mut self.parts, &n);
        for c in &mut self.interactions {
            c.apply(&mut self.parts, dt);
        }
        held.after(&mut self.parts, &n);
        let ties: Vec<usize> = (0..self.interactions.len())
            .filter(|&c| {
                self.interactions[c]
                    .joins()
                    .is_some_and(|[a, b]| n[a] > 1 && n[a] == n[b])
            })
            .collect();
        let most = n.iter().copied().max().unwrap_or(1);
        for s in 0..most {
            let fast: Vec<usize> = (0..self.parts.len())
                .filter(|&i| n[i] > 1 && s < n[i])
                .collect();
            for &i in &fast {
                held.give(&mut self.parts, i);
            }
            for &c in &ties {
                if let Some([a, _]) = self.interactions[c].joins()
                    && s < n[a]
                {
                    self.interactions[c].apply(&mut self.parts, sub(a));
                }
            }
            for &i in &fast {
                self.parts[i].drift(sub(i));
            }
            Timers::lap(&mut self.timers.update, t0);
            for &i in fast.iter().filter(|&&i| s + 1 < n[i]) {
                if let Err(f) = self.parts[i].forces(&mut self.timers) {
                    self.last_substeps = n;
                    return Err(self.fail(i, f));
                }
            }
            t0 = Instant::now();
            for &i in fast.iter().filter(|&&i| s + 1 < n[i]) {
                self.parts[i].correct(sub(i));
                self.parts[i].kick(sub(i));
            }
        }
        for (i, p) in self.parts.iter_mut().enumerate() {
            if n[i] == 1 {
                p.drift(dt);
            }
        }
        for c in &mut self.interactions {
            c.before_forces(&mut self.parts);
        }
        Timers::lap(&mut self.timers.update, t0);
        for i in 0..self.parts.len() {
            if let Err(f) = self.parts[i].forces(&mut self.timers) {
                self.last_substeps = n;
                return Err(self.fail(i, f));
            }
        }
        let t1 = Instant::now();
        for (i, p) in self.parts.iter_mut().enumerate() {
            p.correct(sub(i));
        }
        self.last_substeps = n;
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
            for c in &mut self.interactions {
                c.after_stage(&mut self.parts, s, dt);
            }
        }
        self.end_step(dt, Instant::now())
    }

    /// The clock, the parts' checks and the next step, shared by both kinds of step.
    fn end_step(&mut self, dt: f64, t1: Instant) -> Result<(), RunError> {
        if self.clock.time + dt <= self.clock.time {
            let f = Failure {
                kind: FailureKind::StepCollapse,
                message: format!(
                    "the step {dt:e} s no longer advances the time t = {:e} s",
                    self.clock.time
                ),
                items: Vec::new(),
            };
            return Err(self.fail(0, f));
        }
        self.clock.time += dt;
        self.clock.step += 1;
        for i in 0..self.parts.len() {
            if let Err(f) = self.parts[i].check() {
                return Err(self.fail(i, f));
            }
        }
        let (next, own) = self.choose_dt();
        self.clock.own_dt = own;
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
        std::fs::create_dir_all(&self.out_dir).map_err(|e| {
            std::io::Error::new(e.kind(), format!("{}: {e}", self.out_dir.display()))
        })?;
        let start = Instant::now();
        let start_step = self.clock.step;
        self.initialise()?;
        self.record()?;
        let mut bar = progress::Progress::new(self.progress, self.clock.time, self.end_time);
        let mut item_steps = 0u64;
        while self.clock.time < self.end_time * (1.0 - 1e-12) {
            if self.interrupt.load(Ordering::Relaxed) {
                let checkpoint = self.out_dir.join("checkpoint.bin");
                let written = self.write_checkpoint(&checkpoint);
                bar.finish();
                if let Err(e) = written {
                    return Err(RunError::CheckpointFailed {
                        time: self.clock.time,
                        step: self.clock.step,
                        message: e.to_string(),
                    });
                }
                return Err(RunError::Interrupted {
                    time: self.clock.time,
                    step: self.clock.step,
                    checkpoint,
                });
            }
            let dt = self.clock.dt.min(self.end_time - self.clock.time);
            let recorded = self.records_at(self.clock.time + dt);
            for p in &mut self.parts {
                p.before_step(recorded);
            }
            self.step_once(dt)?;
            // Counted after the step: outflow faces remove particles as the run goes.
            item_steps += self.item_steps_of_last_step() as u64;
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

    /// Whether [`Simulation::record`] at time t writes probes or an output (what parts read).
    fn records_at(&self, t: f64) -> bool {
        self.is_due(t, self.clock.next_probe) || self.is_due(t, self.clock.next_output)
    }

    /// Whether a record due at `next` is due at time t.
    fn is_due(&self, t: f64, next: f64) -> bool {
        t >= next - 1e-9 * self.probe_interval.min(self.output_interval)
    }

    /// Probes, globals, frames and checkpoints that are due at the current time.
    fn record(&mut self) -> Result<(), RunError> {
        let t = self.clock.time;
        let t0 = Instant::now();
        if self.is_due(t, self.clock.next_probe) {
            self.sample();
            advance_due(&mut self.clock.next_probe, t + 1e-12, self.probe_interval);
        }
        let t1 = Timers::lap(&mut self.timers.probes, t0);
        if self.is_due(t, self.clock.next_output) {
            if self.write_vtk {
                for p in &self.parts {
                    for file in p.write_frame(&self.out_dir, self.clock.frame)? {
                        let part = self.pvd.entries().iter().filter(|e| e.time == t).count();
                        self.pvd.push(t, part, file);
                    }
                }
                self.pvd.write()?;
            }
            for p in &self.parts {
                p.write_results(&self.out_dir)?;
            }
            self.flush_series()?;
            self.clock.frame += 1;
            advance_due(&mut self.clock.next_output, t + 1e-12, self.output_interval);
        }
        let t2 = Timers::lap(&mut self.timers.output, t1);
        if t >= self.clock.next_checkpoint {
            if let Some(iv) = self.checkpoint_interval {
                advance_due(&mut self.clock.next_checkpoint, t, iv);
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
        let mut row = vec![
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
        ];
        if self.outflow {
            let o =
                self.parts
                    .iter()
                    .filter_map(|p| p.outflow())
                    .fold(Outflow::default(), |a, b| Outflow {
                        count: a.count + b.count,
                        mass: a.mass + b.mass,
                        momentum: std::array::from_fn(|k| a.momentum[k] + b.momentum[k]),
                        energy: a.energy + b.energy,
                    });
            row.extend([o.count as f64, o.mass]);
            row.extend(&o.momentum[..self.dimension]);
            row.push(o.energy);
        }
        row.extend(
            self.parts
                .iter()
                .flat_map(|p| p.liquid_volumes())
                .map(|(_, v)| v),
        );
        let _ = self.globals_series.push(row);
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
        let mut files: Vec<String> = Vec::new();
        if self.write_files {
            let _ = std::fs::create_dir_all(&self.out_dir);
            for c in &mut self.interactions {
                c.before_failure(&mut self.parts);
            }
        }
        if let Some(p) = self.parts.get(part).filter(|_| self.write_files)
            && let Ok(written) = p.write_failure(&self.out_dir, &f)
        {
            files.extend(
                written
                    .into_iter()
                    .map(|w| self.out_dir.join(w).display().to_string()),
            );
        }
        if self.write_files {
            let _ = self.flush_series();
        }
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
            physics: self.physics.clone(),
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
        let mut bytes = CHECKPOINT_TAG.to_vec();
        postcard::to_io(&ck, &mut bytes).map_err(std::io::Error::other)?;
        let sum = fnv1a(&bytes[CHECKPOINT_TAG.len()..]);
        bytes.extend_from_slice(&sum.to_le_bytes());
        crate::output::write_atomic(path, &bytes)
    }

    /// Continues from a checkpoint written by a run of the same scene.
    pub fn restore(&mut self, path: &Path) -> Result<(), RunError> {
        let bytes = std::fs::read(path)
            .map_err(|e| RunError::Restart(format!("{}: {e}", path.display())))?;
        let Some(payload) = bytes
            .strip_prefix(CHECKPOINT_TAG)
            .and_then(|b| b.len().checked_sub(8).map(|n| &b[..n]))
        else {
            return Err(RunError::Restart(format!(
                "{}: not a checkpoint of this version of rupture",
                path.display()
            )));
        };
        let stored = u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().unwrap_or([0; 8]));
        if fnv1a(payload) != stored {
            return Err(RunError::Restart(format!(
                "{}: the checksum does not match: the file is damaged (truncated or altered); \
                 restart from an intact checkpoint or run from the start",
                path.display()
            )));
        }
        let ck: Checkpoint = postcard::from_bytes(payload).map_err(|e| {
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
        if let Ok(n) = crate::output::remove_stale_temp_files(&self.out_dir)
            && n > 0
        {
            eprintln!(
                "removed {n} temporary file(s) left in {} by a killed run",
                self.out_dir.display()
            );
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
        // After the parts: a checkpoint of another scene is named by what its parts lack.
        let changes = physics_changes(&ck.physics, &self.physics);
        if !changes.is_empty() {
            let list = changes.join("\n  ");
            if !self.allow_physics_change {
                return Err(RunError::Restart(format!(
                    "{}: the scene's physics differs from the run that wrote the checkpoint:\n  \
                     {list}\n  restore those keys, or restart with --allow-physics-change to \
                     continue with the new values (end time, intervals, output and probes may \
                     change freely)",
                    path.display()
                )));
            }
            eprintln!("restart with changed physics (--allow-physics-change):\n  {list}");
        }
        self.clock = ck.clock;
        // An interval shortened at the restart acts from the restart, not from the old
        // interval's next record. An unchanged one leaves its next record within one interval
        // (the margin covers the due test's tolerance), so the schedule stays the same.
        for (next, iv) in [
            (&mut self.clock.next_probe, self.probe_interval),
            (&mut self.clock.next_output, self.output_interval),
        ] {
            if *next > self.clock.time + iv * (1.0 + 1e-6) {
                *next = self.clock.time + iv;
            }
        }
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
        // A checkpoint written before the `volume.<liquid>` columns (the last ones) has rows
        // without them: those rows are kept, the volumes NaN (not recorded then).
        let width = self.globals_series.header().len();
        let volumes: usize = self.parts.iter().map(|p| p.liquid_volumes().len()).sum();
        for mut r in ck.global_rows {
            if r.len() + volumes == width {
                r.resize(width, f64::NAN);
            }
            self.globals_series.push(r).map_err(|e| {
                RunError::Restart(format!(
                    "{}: its globals.csv rows have {} values where this version writes {} \
                     columns (written by another version): run the scene from the start",
                    path.display(),
                    e.got,
                    e.expected
                ))
            })?;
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
