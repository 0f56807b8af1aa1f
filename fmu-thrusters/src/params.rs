//! The thrusters' parameters, where the thrusters are and what each can
//! do, and their check before the run: each error names the FMU parameter
//! at fault. The seed paper says only that four stern thrusters give
//! surge, pitch and yaw and a fifth, in the middle of the body, heave. The
//! default geometry is an assumption (docs/thrusters.md), and every number
//! is a parameter:
//!
//! | thruster | position r (m)      | direction e | limit |
//! |----------|---------------------|-------------|-------|
//! | 1 (top)       | (−0.6, 0, −0.1) | +x | 20 N |
//! | 2 (bottom)    | (−0.6, 0, +0.1) | +x | 20 N |
//! | 3 (port)      | (−0.6, −0.1, 0) | +x | 20 N |
//! | 4 (starboard) | (−0.6, +0.1, 0) | +x | 20 N |
//! | 5 (heave)     | (0, 0, 0)       | +z | 30 N |

use crate::names::T_MAX;
use crate::N;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThrustersParams {
    /// Position of each thruster in the body frame (m).
    pub position: [[f64; 3]; N],
    /// Direction of each thruster's positive thrust (normalized at use).
    pub direction: [[f64; 3]; N],
    /// Largest thrust of a healthy thruster, either way (N).
    pub t_max: [f64; N],
    /// Weight of each thruster in the allocation (a larger weight, less use).
    pub weight: [f64; N],
    /// Time constant of the first-order thrust response (s).
    pub time_constant: f64,
}

impl Default for ThrustersParams {
    fn default() -> Self {
        ThrustersParams {
            position: [[-0.6, 0.0, -0.1], [-0.6, 0.0, 0.1], [-0.6, -0.1, 0.0], [-0.6, 0.1, 0.0], [0.0, 0.0, 0.0]],
            direction: [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]],
            t_max: [20.0, 20.0, 20.0, 20.0, 30.0],
            weight: [1.0; N],
            time_constant: 0.1,
        }
    }
}

/// A parameter the thrusters cannot use: its name as the FMU names it
/// (`r_x_1`, `T_max_3`, `T_thrust`, ...), its value, the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} {rule}")]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

impl ThrustersParams {
    /// Every number finite, every direction non-zero, limits, weights and
    /// the time constant positive; the error names the parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        const POSITIVE: &str = "must be a finite number > 0";
        let bad = |name: String, value: f64, rule: &str| Err(ParamError { name, value, rule: rule.into() });
        for (i, t_max) in T_MAX.iter().enumerate() {
            let k = i + 1;
            for (axis, v) in ["x", "y", "z"].iter().zip(self.position[i]) {
                if !v.is_finite() {
                    return bad(format!("r_{axis}_{k}"), v, "is not finite");
                }
            }
            for (axis, v) in ["x", "y", "z"].iter().zip(self.direction[i]) {
                if !v.is_finite() {
                    return bad(format!("e_{axis}_{k}"), v, "is not finite");
                }
            }
            if Vector3::from(self.direction[i]).norm() < 1e-9 {
                let [_, e_y, e_z] = self.direction[i];
                let rule =
                    format!("(with e_y_{k} = {e_y}, e_z_{k} = {e_z}): thruster {k}'s direction must be non-zero");
                return bad(format!("e_x_{k}"), self.direction[i][0], &rule);
            }
            if !(self.t_max[i] > 0.0 && self.t_max[i].is_finite()) {
                return bad(t_max.to_string(), self.t_max[i], POSITIVE);
            }
            if !(self.weight[i] > 0.0 && self.weight[i].is_finite()) {
                return bad(format!("w_{k}"), self.weight[i], POSITIVE);
            }
        }
        if !(self.time_constant > 0.0 && self.time_constant.is_finite()) {
            return bad("T_thrust".into(), self.time_constant, POSITIVE);
        }
        Ok(())
    }
}
