//! Rigid axis-aligned platens: half-planes that push the elements along their inward normal,
//! moving at a prescribed speed or servo-controlled to hold a stress.

use serde::{Deserialize, Serialize};

/// How a platen moves along its inward normal.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum PlatenControl {
    /// Prescribed speed along the inward normal, m/s.
    Velocity(f64),
    /// Servo: speed = gain · (σ_target − σ), σ the force on the platen per unit length,
    /// capped at `max_speed`; gain in m/(s·Pa).
    Stress {
        target: f64,
        gain: f64,
        max_speed: f64,
    },
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Platen {
    /// Axis of the normal: 0 for x, 1 for y.
    pub axis: usize,
    /// +1 when the inward normal points along +axis (a platen below or left of the sample).
    pub side: f64,
    /// Position of the face along `axis`, m.
    pub position: f64,
    /// Length over which the platen carries its force (stress = force/length), m.
    pub length: f64,
    pub control: PlatenControl,
    /// Compressive force the elements exerted on the platen in the last step, N/m (2-D).
    pub force: f64,
}

impl Platen {
    /// Stress on the platen in the last step, Pa (force per length, unit depth).
    pub fn stress(&self) -> f64 {
        self.force / self.length
    }

    /// Moves the face by one step of its control law.
    pub fn advance(&mut self, dt: f64) {
        let speed = match self.control {
            PlatenControl::Velocity(v) => v,
            PlatenControl::Stress {
                target,
                gain,
                max_speed,
            } => (gain * (target - self.stress())).clamp(-max_speed, max_speed),
        };
        self.position += self.side * speed * dt;
    }

    /// Overlap of a disc of centre `x` and radius `r` with the platen (positive in contact).
    #[inline]
    pub fn overlap(&self, x: &[f64; 2], r: f64) -> f64 {
        r - self.side * (x[self.axis] - self.position)
    }
}
