//! Everything the user can set: gains and initial estimates (Appendix A,
//! section IV), guidance numbers, the way-points, actuator limits.

use crate::waypoints;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Gains of one DOF's controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DofGains {
    /// K_D: feedback on the sliding variable s.
    pub k_d: f64,
    /// Λ: weighting of the position error in s and u_r.
    pub lambda: f64,
    /// Γ: adaptation gain, for both parameters of the DOF (0 = no adaptation).
    pub gamma: f64,
    /// Initial estimates (m̂, d̂).
    pub m_hat0: f64,
    pub d_hat0: f64,
    /// |τ| ≤ tau_max when actuator limits are on.
    pub tau_max: f64,
}

/// Guidance numbers (paper-model.md, "Guidance").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GuidanceParams {
    /// Cruise speed U (m/s) and acceleration A (m/s²) of the translation LSPB.
    pub speed: f64,
    pub accel: f64,
    /// Cruise rate R (rad/s) and acceleration α (rad/s²) of the turn LSPB.
    pub turn_rate: f64,
    pub turn_accel: f64,
    /// Radius of the acceptance sphere around the target way-point (m).
    pub acceptance_radius: f64,
    /// Line-of-sight look-ahead distance Δ (m).
    pub lookahead: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AutopilotConfig {
    pub surge: DofGains,
    pub heave: DofGains,
    pub yaw: DofGains,
    pub guidance: GuidanceParams,
    /// The way-point string as the user wrote it, and its parse.
    pub waypoints_text: String,
    pub waypoints: Vec<Vector3>,
    pub actuator_limits: bool,
}

/// Nominal parameters of the paper's simplified model (eq. 7 plant):
/// m_x, d_x, m_z, d_z, m_N, d_N.
pub const NOMINAL: [f64; 6] = [49.5, 5.92, 104.0, 2.58, 18.9, 10.0];

impl Default for AutopilotConfig {
    /// Appendix A gains (entries 1, 3, 6 of its 6-vectors), estimates at
    /// half the nominal values, the paper mission.
    fn default() -> Self {
        let dof = |k_d, lambda, gamma, m: f64, d: f64, tau_max| DofGains {
            k_d,
            lambda,
            gamma,
            m_hat0: 0.5 * m,
            d_hat0: 0.5 * d,
            tau_max,
        };
        AutopilotConfig {
            surge: dof(50.0, 2.0, 0.01, NOMINAL[0], NOMINAL[1], 100.0),
            heave: dof(40.0, 20.0, 0.005, NOMINAL[2], NOMINAL[3], 100.0),
            yaw: dof(20.0, 5.0, 0.005, NOMINAL[4], NOMINAL[5], 20.0),
            guidance: GuidanceParams {
                speed: 1.0,
                accel: 0.1,
                turn_rate: 0.1,
                turn_accel: 0.05,
                acceptance_radius: 1.0,
                lookahead: 5.0,
            },
            waypoints_text: waypoints::PAPER_MISSION.to_string(),
            waypoints: waypoints::parse(waypoints::PAPER_MISSION).expect("the paper mission parses"),
            actuator_limits: false,
        }
    }
}

impl AutopilotConfig {
    /// Set the way-points from their text; refused text leaves them as they were.
    pub fn set_waypoints(&mut self, text: &str) -> Result<(), String> {
        self.waypoints = waypoints::parse(text)?;
        self.waypoints_text = text.to_string();
        Ok(())
    }

    /// Refuse what the law cannot use; errors name the FMU parameter.
    pub fn validate(&self) -> Result<(), String> {
        let positive = |name: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                Err(format!("parameter {name} = {v} must be > 0"))
            }
        };
        for (label, g) in [("X", &self.surge), ("Z", &self.heave), ("N", &self.yaw)] {
            positive(&format!("K_D_{label}"), g.k_d)?;
            positive(&format!("Lambda_{label}"), g.lambda)?;
            if !(g.gamma >= 0.0 && g.gamma.is_finite()) {
                return Err(format!("parameter Gamma_{label} = {} must be >= 0", g.gamma));
            }
            let dof = match label {
                "X" => "x",
                "Z" => "z",
                _ => "N",
            };
            for (name, v) in [("m", g.m_hat0), ("d", g.d_hat0)] {
                if !v.is_finite() {
                    return Err(format!("parameter {name}_{dof}_hat0 = {v} must be finite"));
                }
            }
            if self.actuator_limits {
                positive(&format!("tau_max_{label}"), g.tau_max)?;
            }
        }
        let gp = &self.guidance;
        positive("speed", gp.speed)?;
        positive("accel", gp.accel)?;
        positive("turn_rate", gp.turn_rate)?;
        positive("turn_accel", gp.turn_accel)?;
        positive("lookahead", gp.lookahead)?;
        positive("acceptance_radius", gp.acceptance_radius)?;
        let (shortest, leg) = self
            .waypoints
            .windows(2)
            .enumerate()
            .map(|(i, w)| ((w[1] - w[0]).norm(), i + 1))
            .fold((f64::INFINITY, 0), |a, b| if b.0 < a.0 { b } else { a });
        if 2.0 * gp.acceptance_radius >= shortest {
            return Err(format!(
                "parameter acceptance_radius = {} does not fit the shortest leg (leg {leg}, from way-point {leg} \
                 to {}, is {shortest} m): the acceptance spheres of its ends would overlap",
                gp.acceptance_radius,
                leg + 1
            ));
        }
        Ok(())
    }
}
