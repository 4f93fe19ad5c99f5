//! Progress of a long run: a bar with ETA on a terminal, plain lines otherwise.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressStyle};

pub struct Progress {
    bar: Option<ProgressBar>,
    plain: bool,
    start_time: f64,
    end_time: f64,
    started: Instant,
    last_line: Instant,
    next_fraction: f64,
}

/// Resolution of the bar: simulated time is shown in thousandths of the run.
const TICKS: u64 = 1000;

impl Progress {
    pub fn new(enabled: bool, start_time: f64, end_time: f64) -> Self {
        let terminal = enabled && std::io::stderr().is_terminal();
        let bar = terminal.then(|| {
            let b = ProgressBar::new(TICKS);
            b.set_style(
                ProgressStyle::with_template(
                    "{elapsed_precise} [{bar:40}] {percent:>3}% ETA {eta_precise} {msg}",
                )
                .expect("static template")
                .progress_chars("=> "),
            );
            b
        });
        Progress {
            bar,
            plain: enabled && !terminal,
            start_time,
            end_time,
            started: Instant::now(),
            last_line: Instant::now(),
            next_fraction: 0.1,
        }
    }

    pub fn update(&mut self, time: f64, step: u64, dt: f64) {
        let span = (self.end_time - self.start_time).max(f64::MIN_POSITIVE);
        let fraction = ((time - self.start_time) / span).clamp(0.0, 1.0);
        if let Some(b) = &self.bar {
            b.set_position((fraction * TICKS as f64) as u64);
            if step.is_multiple_of(16) {
                b.set_message(format!("t = {time:.4e} s, step {step}, dt = {dt:.3e} s"));
            }
        } else if self.plain
            && (fraction >= self.next_fraction
                || self.last_line.elapsed() > Duration::from_secs(60))
        {
            let elapsed = self.started.elapsed().as_secs_f64();
            let eta = if fraction > 0.0 {
                elapsed * (1.0 - fraction) / fraction
            } else {
                0.0
            };
            eprintln!(
                "  {:5.1}%  t = {time:.4e} s  step {step}  dt = {dt:.3e} s  elapsed {elapsed:.1} s  ETA {eta:.1} s",
                100.0 * fraction
            );
            while self.next_fraction <= fraction {
                self.next_fraction += 0.1;
            }
            self.last_line = Instant::now();
        }
    }

    pub fn finish(&mut self) {
        if let Some(b) = self.bar.take() {
            b.finish_and_clear();
        }
    }
}
