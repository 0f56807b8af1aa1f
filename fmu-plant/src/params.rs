//! The plant's parameters with the defaults of Appendix A, and their
//! check before the run: each error names the FMU parameter at fault.

use crate::names::{ETA, NU};
use crate::Vector6;
use serde::{Deserialize, Serialize};

/// DOF labels in the order X, Y, Z, K, M, N (surge, sway, heave, roll,
/// pitch, yaw), used in parameter names such as `m_x` or `d_lin_N`.
pub const DOF: [&str; 6] = ["x", "y", "z", "K", "M", "N"];

/// Everything that defines the real vehicle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PlantParams {
    /// M = diag{49.5, 104.0, 104.0, 0.8, 18.9, 18.9} (kg, kg·m²), rigid body
    /// plus added mass.
    pub mass: Vector6,
    /// Linear damping D = diag{0.09, 0.19, 0.19, 0.0, 0.8, 0.7}.
    pub d_lin: Vector6,
    /// Quadratic damping D_d(ν) = diag{5.92, 2.58, 2.58, 0, 11.0, 10.0}·|ν|.
    pub d_quad: Vector6,
    /// Weight minus buoyancy W − B (N); −1 N: the vehicle is 1 N buoyant.
    pub w_minus_b: f64,
    /// Initial pose η₀ (NED m, rad): (0, 0, 5, 0, 0, 0).
    pub eta0: Vector6,
    /// Initial velocity ν₀ (m/s, rad/s): 0.
    pub nu0: Vector6,
    /// Largest RK4 internal step h_max (s).
    pub h_max: f64,
}

impl Default for PlantParams {
    fn default() -> Self {
        PlantParams {
            mass: Vector6::new(49.5, 104.0, 104.0, 0.8, 18.9, 18.9),
            d_lin: Vector6::new(0.09, 0.19, 0.19, 0.0, 0.8, 0.7),
            d_quad: Vector6::new(5.92, 2.58, 2.58, 0.0, 11.0, 10.0),
            w_minus_b: -1.0,
            eta0: Vector6::new(0.0, 0.0, 5.0, 0.0, 0.0, 0.0),
            nu0: Vector6::zeros(),
            h_max: 0.01,
        }
    }
}

/// A parameter the equations cannot use: its name as the FMU names it
/// (`m_x`, `d_lin_N`, `h_max`, `z0`, ...), its value, the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} {rule}")]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

/// `Err(parameter name = value rule)`.
fn bad(name: impl Into<String>, value: f64, rule: &str) -> Result<(), ParamError> {
    Err(ParamError { name: name.into(), value, rule: rule.into() })
}

impl PlantParams {
    /// Refuse parameters the equations cannot use; the error names the
    /// parameter as the FMU does (`m_x`, `d_lin_N`, `h_max`, ...).
    pub fn validate(&self) -> Result<(), ParamError> {
        for (i, dof) in DOF.iter().enumerate() {
            let checks = [
                ("m", self.mass[i], self.mass[i] > 0.0, "must be > 0"),
                ("d_lin", self.d_lin[i], self.d_lin[i] >= 0.0, "must be >= 0"),
                ("d_quad", self.d_quad[i], self.d_quad[i] >= 0.0, "must be >= 0"),
            ];
            for (prefix, value, ok, rule) in checks {
                if !(ok && value.is_finite()) {
                    return bad(format!("{prefix}_{dof}"), value, rule);
                }
            }
        }
        if !(self.h_max > 0.0 && self.h_max.is_finite()) {
            return bad("h_max", self.h_max, "must be > 0");
        }
        if !self.w_minus_b.is_finite() {
            return bad("W_minus_B", self.w_minus_b, "must be finite");
        }
        if !crate::kinematics::pitch_ok(self.eta0[4]) {
            return bad("theta0", self.eta0[4], "is not inside (−90°, 90°), where zyx Euler angles hold");
        }
        // the initial state: η₀ then ν₀, named as the outputs they start (`z0`, `q0`)
        let mut initial = ETA.iter().zip(self.eta0.iter()).chain(NU.iter().zip(self.nu0.iter()));
        if let Some((name, &value)) = initial.find(|(_, v)| !v.is_finite()) {
            return bad(format!("{name}0"), value, "must be finite");
        }
        Ok(())
    }
}
