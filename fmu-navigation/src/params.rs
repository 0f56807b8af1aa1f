//! The navigation's parameters (what the filter assumes of the sensors,
//! its initial spread and history) and their check before the run: each
//! error names the FMU parameter at fault and its value.

use fmu_sensors::Grade;
use serde::{Deserialize, Serialize};

/// The filter's standard deviations at the start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Initial {
    pub position: f64,
    pub velocity: f64,
    pub roll_pitch: f64,
    pub heading: f64,
}

/// What the filter assumes: the sensors' grade (by default theirs) scaled,
/// the transceiver's position, the velocity walk, the initial spread.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NavigationParams {
    pub grade: Grade,
    pub noise_scale: f64,
    pub transceiver: [f64; 3],
    /// The standard deviation of the velocity's change over 1 s that the
    /// filter allows (m/s): how fast it lets the vehicle accelerate.
    pub velocity_walk: f64,
    pub initial: Initial,
    /// The estimate at the start: x, y, z, ψ (where the vehicle was
    /// launched; the rest starts at 0).
    pub start: [f64; 4],
    /// How far back the filter keeps its estimates (s), for measurements
    /// that arrive late: at least the largest latency plus a step.
    pub history: f64,
}

impl Default for NavigationParams {
    fn default() -> Self {
        NavigationParams {
            grade: Grade::default(),
            noise_scale: 1.0,
            transceiver: [0.0; 3],
            velocity_walk: 0.1,
            initial: Initial { position: 2.5, velocity: 1.0, roll_pitch: 0.2, heading: std::f64::consts::PI },
            start: [0.0; 4],
            history: 2.0,
        }
    }
}

/// A parameter the filter cannot use: its name as the FMU names it
/// (`velocity_walk`, `history`, ...), its value, the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} {rule}")]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

impl NavigationParams {
    /// The scale, the walk and the initial spreads not negative, the
    /// history positive, every value finite.
    pub fn validate(&self) -> Result<(), ParamError> {
        let i = &self.initial;
        let checks: [(&'static str, f64, bool, &'static str); 14] = [
            ("noise_scale", self.noise_scale, self.noise_scale >= 0.0, "0 or more"),
            ("velocity_walk", self.velocity_walk, self.velocity_walk >= 0.0, "0 or more (m/s)"),
            ("initial_position_sigma", i.position, i.position > 0.0, "positive (m)"),
            ("initial_velocity_sigma", i.velocity, i.velocity > 0.0, "positive (m/s)"),
            ("initial_roll_pitch_sigma", i.roll_pitch, i.roll_pitch > 0.0, "positive (rad)"),
            ("initial_heading_sigma", i.heading, i.heading > 0.0, "positive (rad)"),
            ("history", self.history, self.history > 0.0 && self.history <= 60.0, "positive and at most 60 (s)"),
            ("transceiver_x", self.transceiver[0], true, "finite (m)"),
            ("transceiver_y", self.transceiver[1], true, "finite (m)"),
            ("transceiver_z", self.transceiver[2], true, "finite (m)"),
            ("x0", self.start[0], true, "finite (m)"),
            ("y0", self.start[1], true, "finite (m)"),
            ("z0", self.start[2], true, "finite (m)"),
            ("psi0", self.start[3], true, "finite (rad)"),
        ];
        for (name, value, ok, rule) in checks {
            if !(ok && value.is_finite()) {
                return Err(ParamError { name: name.into(), value, rule: format!("must be {rule}") });
            }
        }
        Ok(())
    }
}
