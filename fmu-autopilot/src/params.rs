//! Everything the user can set: gains and initial estimates (Appendix A,
//! section IV), the estimation law and its gains, guidance numbers, the
//! way-points, actuator limits; and their check before the run, each
//! error naming the FMU parameter at fault.

pub use crate::dof::DofGains;
use crate::dof::{LINEAR, MASS, RESTORING};
use crate::estimation::{EstimationConfig, Law, UnknownLaw};
use crate::names::{DOF_ESTIMATES, ESTIMATES};
use crate::waypoints::{self, WaypointError};
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Guidance numbers (docs/model.md, "Guidance").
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
pub struct AutopilotParams {
    pub surge: DofGains,
    pub heave: DofGains,
    pub yaw: DofGains,
    pub guidance: GuidanceParams,
    /// The way-point string as the user wrote it, and its parse.
    pub waypoints_text: String,
    pub waypoints: Vec<Vector3>,
    pub actuator_limits: bool,
    /// The adaptation law, the regressor, projection and their gains.
    pub estimation: EstimationConfig,
}

/// Nominal parameters of the paper's simplified model (eq. 7 plant):
/// m_x, d_x, m_z, d_z, m_N, d_N.
pub const NOMINAL: [f64; 6] = [49.5, 5.92, 104.0, 2.58, 18.9, 10.0];
/// Nominal parameters the extended regressor adds (Appendix A): the linear
/// damping d_lin_x, d_lin_z, d_lin_N and W − B.
pub const NOMINAL_EXTENDED: [f64; 4] = [0.09, 0.19, 0.7, -1.0];
/// κ by default (composite, concurrent), per DOF X, Z, N.
pub const KAPPA: [f64; 3] = [1.0e10, 1.0e10, 1.0e10];
/// |W − B| bound by default (N).
pub const W_MINUS_B_BOUND: f64 = 50.0;

impl Default for AutopilotParams {
    /// Appendix A gains (entries 1, 3, 6 of its 6-vectors), estimates at
    /// half the nominal values, the paper mission.
    fn default() -> Self {
        // estimates start at half the nominal values; bounds: masses within
        // [0.1, 10] times, damping within [0, 10] times the nominal value
        let dof = |k_d, lambda, gamma, m: f64, d: f64, d_lin: f64, w_minus_b: f64, kappa, tau_max| DofGains {
            k_d,
            lambda,
            gamma,
            m_hat0: 0.5 * m,
            d_hat0: 0.5 * d,
            tau_max,
            d_lin_hat0: 0.5 * d_lin,
            w_minus_b_hat0: 0.5 * w_minus_b,
            kappa,
            lower: [0.1 * m, 0.0, 0.0, -W_MINUS_B_BOUND],
            upper: [10.0 * m, 10.0 * d, 10.0 * d_lin, W_MINUS_B_BOUND],
        };
        let [dl_x, dl_z, dl_n, wb] = NOMINAL_EXTENDED;
        AutopilotParams {
            surge: dof(50.0, 2.0, 0.01, NOMINAL[0], NOMINAL[1], dl_x, 0.0, KAPPA[0], 100.0),
            heave: dof(40.0, 20.0, 0.005, NOMINAL[2], NOMINAL[3], dl_z, wb, KAPPA[1], 100.0),
            yaw: dof(20.0, 5.0, 0.005, NOMINAL[4], NOMINAL[5], dl_n, 0.0, KAPPA[2], 20.0),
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
            estimation: EstimationConfig::default(),
        }
    }
}

/// A parameter the autopilot cannot fly with: its name as the FMU names it
/// (`K_D_X`, `m_x_hat_min`, ...), its value, the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} {rule}")]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

/// `Err(parameter name = value rule)`.
fn bad(name: impl Into<String>, value: f64, rule: impl Into<String>) -> Result<(), ParamError> {
    Err(ParamError { name: name.into(), value, rule: rule.into() })
}

impl AutopilotParams {
    /// Set the way-points from their text; refused text leaves them as they were.
    pub fn set_waypoints(&mut self, text: &str) -> Result<(), WaypointError> {
        self.waypoints = waypoints::parse(text)?;
        self.waypoints_text = text.to_string();
        Ok(())
    }

    /// Set the law from its name; a refused name keeps the law.
    pub fn set_law(&mut self, name: &str) -> Result<(), UnknownLaw> {
        self.estimation.law = Law::parse(name)?;
        Ok(())
    }

    /// Refuse what the law cannot use; errors name the FMU parameter.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = |name: &str, v: f64| if v > 0.0 && v.is_finite() { Ok(()) } else { bad(name, v, "must be > 0") };
        for (label, g) in [("X", &self.surge), ("Z", &self.heave), ("N", &self.yaw)] {
            positive(&format!("K_D_{label}"), g.k_d)?;
            positive(&format!("Lambda_{label}"), g.lambda)?;
            if !(g.gamma >= 0.0 && g.gamma.is_finite()) {
                return bad(format!("Gamma_{label}"), g.gamma, "must be >= 0");
            }
            let dof = match label {
                "X" => "x",
                "Z" => "z",
                _ => "N",
            };
            for (name, v) in [("m", g.m_hat0), ("d", g.d_hat0)] {
                if !v.is_finite() {
                    return bad(format!("{name}_{dof}_hat0"), v, "must be finite");
                }
            }
            if self.actuator_limits {
                positive(&format!("tau_max_{label}"), g.tau_max)?;
            }
            self.validate_estimation(label, g)?;
        }
        let e = &self.estimation;
        for (name, v) in [("filter_time_constant", e.filter_time_constant), ("forgetting_rate", e.forgetting_rate)] {
            if !(v >= 0.0 && v.is_finite()) {
                return bad(name, v, "must be >= 0");
            }
        }
        let n = e.estimated(true);
        if e.law == Law::Concurrent && !(n..=MAX_HISTORY).contains(&e.history_size) {
            let rule = format!(
                "must be within [{n}, {MAX_HISTORY}] for the concurrent law: at least the {n} estimates of a DOF, or \
                 the stack never has full rank"
            );
            return bad("history_size", e.history_size as f64, rule);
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
            let rule = format!(
                "does not fit the shortest leg (leg {leg}, from way-point {leg} to {}, is {shortest} m): the acceptance \
                 spheres of its ends would overlap",
                leg + 1
            );
            return bad("acceptance_radius", gp.acceptance_radius, rule);
        }
        Ok(())
    }

    /// The estimation numbers of one DOF: κ, the extended initial
    /// estimates, the bounds (and, under projection, p̂(0) within them).
    fn validate_estimation(&self, label: &str, g: &DofGains) -> Result<(), ParamError> {
        if !(g.kappa >= 0.0 && g.kappa.is_finite()) {
            return bad(format!("kappa_{label}"), g.kappa, "must be >= 0");
        }
        let heave = label == "Z";
        let names = estimate_names(["X", "Z", "N"].iter().position(|l| *l == label).expect("a DOF label"));
        let n = self.estimation.estimated(heave);
        let p0 = g.p_hat0();
        for i in [LINEAR, RESTORING] {
            if let Some(name) = names[i] {
                if !p0[i].is_finite() {
                    return bad(format!("{name}0"), p0[i], "must be finite");
                }
            }
        }
        if !self.estimation.projection {
            return Ok(());
        }
        for (i, name) in names.iter().enumerate() {
            let Some(name) = name else { continue };
            let (lo, hi) = (g.lower[i], g.upper[i]);
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return bad(format!("{name}_min"), lo, format!("must be finite and below {name}_max = {hi}"));
            }
            if i == MASS && lo <= 0.0 {
                return bad(format!("{name}_min"), lo, "must be > 0: projection keeps the inertia estimate positive");
            }
            if i < n && !(lo..=hi).contains(&p0[i]) {
                return bad(format!("{name}0"), p0[i], format!("is outside [{name}_min, {name}_max] = [{lo}, {hi}]"));
            }
        }
        Ok(())
    }
}

/// The most points `history_size` may ask for.
pub const MAX_HISTORY: usize = 1000;

/// The FMU names of a DOF's estimates (0 surge, 1 heave, 2 yaw), by entry
/// of p̂ (`MASS`, `QUADRATIC`, `LINEAR`, `RESTORING` of [`crate::estimation`]); `None` for
/// W − B outside heave.
pub fn estimate_names(dof: usize) -> [Option<&'static str>; 4] {
    DOF_ESTIMATES[dof].map(|i| i.map(|i| ESTIMATES[i]))
}
