//! `MracAutopilot` as an FMU model: its variable table and the hooks of the
//! FMI layer. No FFI here; `cdylib/` exports it.
//!
//! Outputs are computed from the inputs set at the current communication
//! point (direct feedthrough, declared in `ModelStructure`): a master that
//! sets η, ν and reads τ before `fmi2DoStep` gets τ_k. The step runs the
//! adaptation law (`adaptation_law`; the paper's integrates p̂ by explicit
//! Euler with s_k and Y_k).

use crate::estimation::{Law, UnknownLaw};
use crate::params::{AutopilotParams, ParamError};
use crate::waypoints::WaypointError;
use crate::{Autopilot, Command, Measurement};
use fmi_export::{Events, FmuModel, RealBlock};
use model_description::osp::{Axis::*, Group, GroupKind::*};
use model_description::{DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MracAutopilotFmu {
    pub autopilot: Autopilot,
    /// Inputs: the plant's η and ν.
    pub meas: Measurement,
    /// The command at the current communication point.
    pub cmd: Option<Command>,
    /// Set at `fmi2ExitInitializationMode`; until then parameter changes
    /// rebuild the autopilot.
    pub initialized: bool,
}

impl Default for MracAutopilotFmu {
    fn default() -> Self {
        MracAutopilotFmu {
            autopilot: Autopilot::new(AutopilotParams::default()),
            meas: Measurement::default(),
            cmd: None,
            initialized: false,
        }
    }
}

impl MracAutopilotFmu {
    fn cmd_or(&self, f: impl Fn(&Command) -> f64) -> f64 {
        self.cmd.as_ref().map_or(0.0, f)
    }
}

pub use crate::names::*;

type V = Variable<MracAutopilotFmu>;

/// The lower (`min`) or upper (`max`) bound of one estimate under
/// projection: a Real parameter `<estimate>_min` or `<estimate>_max`.
macro_rules! bound {
    ($est:literal, $vr:literal, $unit:literal, $dof:ident, $i:literal, min) => {
        bound!(@ $est, "_min", "Lower", lower, $vr, $unit, $dof, $i)
    };
    ($est:literal, $vr:literal, $unit:literal, $dof:ident, $i:literal, max) => {
        bound!(@ $est, "_max", "Upper", upper, $vr, $unit, $dof, $i)
    };
    (@ $est:literal, $suffix:literal, $which:literal, $side:ident, $vr:literal, $unit:literal, $dof:ident, $i:literal) => {
        V::real_parameter(
            concat!($est, $suffix),
            $vr,
            Some($unit),
            concat!($which, " bound of ", $est, " under projection"),
            |m| m.autopilot.params.$dof.$side[$i],
            |m, v| m.autopilot.params.$dof.$side[$i] = v,
        )
    };
}
const REF_DEPS: Deps = Deps::On(&["x", "y", "z", "psi"]);
const NO_INPUTS: Deps = Deps::On(&[]);

impl Interface for MracAutopilotFmu {
    type Error = AutopilotError;
    const INFO: ModelInfo = ModelInfo {
        model_name: "MracAutopilot",
        model_identifier: "MracAutopilot",
        description: "MRAC autopilot (Garus & Giergiel eq. 4-5) for surge, heave and yaw, with LSPB \
                      way-point guidance (eq. 6-7) and line of sight; NED",
        author: "gannet-mrac-fmu contributors",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1500.0, step_size: 0.01 },
    };

    #[rustfmt::skip] // one variable a line: the table reads as one
    const VARIABLES: &'static [V] = &[
        // --- inputs: the plant's outputs ---
        V::real_input("x", 1, Some("m"), "Measured north position (NED)", |m| m.meas.eta[0], |m, v| m.meas.eta[0] = v),
        V::real_input("y", 2, Some("m"), "Measured east position (NED)", |m| m.meas.eta[1], |m, v| m.meas.eta[1] = v),
        V::real_input("z", 3, Some("m"), "Measured depth, down positive (NED)", |m| m.meas.eta[2], |m, v| m.meas.eta[2] = v),
        V::real_input("phi", 4, Some("rad"), "Measured roll (the extended regressor's cos θ·cos φ)", |m| m.meas.eta[3], |m, v| m.meas.eta[3] = v),
        V::real_input("theta", 5, Some("rad"), "Measured pitch (the extended regressor's cos θ·cos φ)", |m| m.meas.eta[4], |m, v| m.meas.eta[4] = v),
        V::real_input("psi", 6, Some("rad"), "Measured heading", |m| m.meas.eta[5], |m, v| m.meas.eta[5] = v),
        V::real_input("u", 7, Some("m/s"), "Measured surge velocity", |m| m.meas.nu[0], |m, v| m.meas.nu[0] = v),
        V::real_input("v", 8, Some("m/s"), "Measured sway velocity (unused by the law)", |m| m.meas.nu[1], |m, v| m.meas.nu[1] = v),
        V::real_input("w", 9, Some("m/s"), "Measured heave velocity", |m| m.meas.nu[2], |m, v| m.meas.nu[2] = v),
        V::real_input("p", 10, Some("rad/s"), "Measured roll rate (unused by the law)", |m| m.meas.nu[3], |m, v| m.meas.nu[3] = v),
        V::real_input("q", 11, Some("rad/s"), "Measured pitch rate (unused by the law)", |m| m.meas.nu[4], |m, v| m.meas.nu[4] = v),
        V::real_input("r", 12, Some("rad/s"), "Measured yaw rate", |m| m.meas.nu[5], |m, v| m.meas.nu[5] = v),
        // --- outputs: commands, references, estimates, progress ---
        V::real_output(COMMANDS[0], 20, Some("N"), "Surge force command (eq. 4)", |m| m.cmd_or(|c| c.surge.tau))
            .output_deps(Deps::On(&["x", "y", "z", "psi", "u"])),
        V::real_output(COMMANDS[1], 21, Some("N"), "Heave force command (eq. 4)", |m| m.cmd_or(|c| c.heave.tau))
            .output_deps(Deps::On(&["x", "y", "z", "phi", "theta", "psi", "w"])),
        V::real_output(COMMANDS[2], 22, Some("N.m"), "Yaw moment command (eq. 4)", |m| m.cmd_or(|c| c.yaw.tau))
            .output_deps(Deps::On(&["x", "y", "z", "psi", "r"])),
        V::real_output(REFERENCE[0], 23, Some("m"), "Reference north position", |m| m.cmd_or(|c| c.reference.pos.x)).output_deps(REF_DEPS),
        V::real_output(REFERENCE[1], 24, Some("m"), "Reference east position", |m| m.cmd_or(|c| c.reference.pos.y)).output_deps(REF_DEPS),
        V::real_output(REFERENCE[2], 25, Some("m"), "Reference depth", |m| m.cmd_or(|c| c.reference.pos.z)).output_deps(REF_DEPS),
        V::real_output(REFERENCE[3], 26, Some("rad"), "Reference heading (course plus line of sight)", |m| m.cmd_or(|c| c.reference.psi)).output_deps(REF_DEPS),
        V::real_output(ESTIMATES[0], 30, Some("kg"), "Estimated surge mass", |m| m.autopilot.surge.est.p[0]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[1], 31, Some("kg/m"), "Estimated quadratic surge damping", |m| m.autopilot.surge.est.p[1]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[2], 32, Some("kg"), "Estimated heave mass", |m| m.autopilot.heave.est.p[0]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[3], 33, Some("kg/m"), "Estimated quadratic heave damping", |m| m.autopilot.heave.est.p[1]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[4], 34, Some("kg.m2"), "Estimated yaw inertia", |m| m.autopilot.yaw.est.p[0]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[5], 35, Some("kg.m2"), "Estimated quadratic yaw damping", |m| m.autopilot.yaw.est.p[1]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[6], 36, Some("kg/s"), "Estimated linear surge damping (extended regressor; 0 otherwise)", |m| m.autopilot.surge.est.p[2]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[7], 37, Some("kg/s"), "Estimated linear heave damping (extended regressor; 0 otherwise)", |m| m.autopilot.heave.est.p[2]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[8], 38, Some("kg.m2/s"), "Estimated linear yaw damping (extended regressor; 0 otherwise)", |m| m.autopilot.yaw.est.p[2]).output_deps(NO_INPUTS),
        V::real_output(ESTIMATES[9], 39, Some("N"), "Estimated weight minus buoyancy (extended regressor; 0 otherwise)", |m| m.autopilot.heave.est.p[3]).output_deps(NO_INPUTS),
        V::integer_output(WAYPOINT_INDEX, 40, "Index (0-based) of the way-point being approached", |m| m.autopilot.waypoint_index() as i32)
            .output_deps(REF_DEPS),
        V::boolean_output(MISSION_COMPLETE, 41, "The last way-point has been reached", |m| m.autopilot.mission_complete())
            .output_deps(REF_DEPS),
        // --- gains (Appendix A, entries X, Z, N) ---
        V::real_parameter("K_D_X", 100, Some("kg/s"), "Surge feedback gain K_D", |m| m.autopilot.params.surge.k_d, |m, v| m.autopilot.params.surge.k_d = v),
        V::real_parameter("K_D_Z", 101, Some("kg/s"), "Heave feedback gain K_D", |m| m.autopilot.params.heave.k_d, |m, v| m.autopilot.params.heave.k_d = v),
        V::real_parameter("K_D_N", 102, Some("kg.m2/s"), "Yaw feedback gain K_D", |m| m.autopilot.params.yaw.k_d, |m, v| m.autopilot.params.yaw.k_d = v),
        V::real_parameter("Lambda_X", 103, Some("1/s"), "Surge error weighting Λ", |m| m.autopilot.params.surge.lambda, |m, v| m.autopilot.params.surge.lambda = v),
        V::real_parameter("Lambda_Z", 104, Some("1/s"), "Heave error weighting Λ", |m| m.autopilot.params.heave.lambda, |m, v| m.autopilot.params.heave.lambda = v),
        V::real_parameter("Lambda_N", 105, Some("1/s"), "Yaw error weighting Λ", |m| m.autopilot.params.yaw.lambda, |m, v| m.autopilot.params.yaw.lambda = v),
        V::real_parameter("Gamma_X", 106, None, "Surge adaptation gain Γ (0: no adaptation)", |m| m.autopilot.params.surge.gamma, |m, v| m.autopilot.params.surge.gamma = v),
        V::real_parameter("Gamma_Z", 107, None, "Heave adaptation gain Γ (0: no adaptation)", |m| m.autopilot.params.heave.gamma, |m, v| m.autopilot.params.heave.gamma = v),
        V::real_parameter("Gamma_N", 108, None, "Yaw adaptation gain Γ (0: no adaptation)", |m| m.autopilot.params.yaw.gamma, |m, v| m.autopilot.params.yaw.gamma = v),
        // --- initial estimates: half the nominal values ---
        V::real_parameter("m_x_hat0", 110, Some("kg"), "Initial surge mass estimate", |m| m.autopilot.params.surge.m_hat0, |m, v| m.autopilot.params.surge.m_hat0 = v),
        V::real_parameter("d_x_hat0", 111, Some("kg/m"), "Initial quadratic surge damping estimate", |m| m.autopilot.params.surge.d_hat0, |m, v| m.autopilot.params.surge.d_hat0 = v),
        V::real_parameter("m_z_hat0", 112, Some("kg"), "Initial heave mass estimate", |m| m.autopilot.params.heave.m_hat0, |m, v| m.autopilot.params.heave.m_hat0 = v),
        V::real_parameter("d_z_hat0", 113, Some("kg/m"), "Initial quadratic heave damping estimate", |m| m.autopilot.params.heave.d_hat0, |m, v| m.autopilot.params.heave.d_hat0 = v),
        V::real_parameter("m_N_hat0", 114, Some("kg.m2"), "Initial yaw inertia estimate", |m| m.autopilot.params.yaw.m_hat0, |m, v| m.autopilot.params.yaw.m_hat0 = v),
        V::real_parameter("d_N_hat0", 115, Some("kg.m2"), "Initial quadratic yaw damping estimate", |m| m.autopilot.params.yaw.d_hat0, |m, v| m.autopilot.params.yaw.d_hat0 = v),
        V::real_parameter("d_lin_x_hat0", 116, Some("kg/s"), "Initial linear surge damping estimate (extended regressor)", |m| m.autopilot.params.surge.d_lin_hat0, |m, v| m.autopilot.params.surge.d_lin_hat0 = v),
        V::real_parameter("d_lin_z_hat0", 117, Some("kg/s"), "Initial linear heave damping estimate (extended regressor)", |m| m.autopilot.params.heave.d_lin_hat0, |m, v| m.autopilot.params.heave.d_lin_hat0 = v),
        V::real_parameter("d_lin_N_hat0", 118, Some("kg.m2/s"), "Initial linear yaw damping estimate (extended regressor)", |m| m.autopilot.params.yaw.d_lin_hat0, |m, v| m.autopilot.params.yaw.d_lin_hat0 = v),
        V::real_parameter("W_minus_B_hat0", 119, Some("N"), "Initial weight-minus-buoyancy estimate (extended regressor)", |m| m.autopilot.params.heave.w_minus_b_hat0, |m, v| m.autopilot.params.heave.w_minus_b_hat0 = v),
        // --- the estimation law (docs/model.md, "Estimation") ---
        V::string_parameter(ADAPTATION_LAW, 150, "Adaptation law: gradient (the paper's eq. 5), composite (Slotine-Li, least squares) or concurrent (Chowdhary-Johnson, history stack)", |m| m.autopilot.params.estimation.law.name().to_string(), |m, s| m.autopilot.params.set_law(s).map_err(AutopilotError::from)),
        V::boolean_parameter("extended_regressor", 151, "Estimate linear damping in each DOF and W-B in heave too (the plant's structure)", |m| m.autopilot.params.estimation.extended_regressor, |m, v| m.autopilot.params.estimation.extended_regressor = v),
        V::boolean_parameter("projection", 152, "Keep every estimate within its bounds *_hat_min, *_hat_max", |m| m.autopilot.params.estimation.projection, |m, v| m.autopilot.params.estimation.projection = v),
        V::real_parameter("filter_time_constant", 153, Some("s"), "Time constant of the regressor's low-pass filter (0: none)", |m| m.autopilot.params.estimation.filter_time_constant, |m, v| m.autopilot.params.estimation.filter_time_constant = v),
        V::real_parameter("forgetting_rate", 154, Some("1/s"), "Rate lambda_0 of the bounded-gain forgetting (composite)", |m| m.autopilot.params.estimation.forgetting_rate, |m, v| m.autopilot.params.estimation.forgetting_rate = v),
        V::integer_parameter("history_size", 155, "Points of the history stack (concurrent)", |m| m.autopilot.params.estimation.history_size.min(i32::MAX as usize) as i32, |m, v| m.autopilot.params.estimation.history_size = v.max(0) as usize),
        V::real_parameter("kappa_X", 156, Some("s/kg"), "Surge weight of the prediction error (composite, concurrent)", |m| m.autopilot.params.surge.kappa, |m, v| m.autopilot.params.surge.kappa = v),
        V::real_parameter("kappa_Z", 157, Some("s/kg"), "Heave weight of the prediction error (composite, concurrent)", |m| m.autopilot.params.heave.kappa, |m, v| m.autopilot.params.heave.kappa = v),
        V::real_parameter("kappa_N", 158, Some("s/(kg.m2)"), "Yaw weight of the prediction error (composite, concurrent)", |m| m.autopilot.params.yaw.kappa, |m, v| m.autopilot.params.yaw.kappa = v),
        // --- bounds of the projection ---
        bound!("m_x_hat", 160, "kg", surge, 0, min),
        bound!("m_x_hat", 161, "kg", surge, 0, max),
        bound!("d_x_hat", 162, "kg/m", surge, 1, min),
        bound!("d_x_hat", 163, "kg/m", surge, 1, max),
        bound!("m_z_hat", 164, "kg", heave, 0, min),
        bound!("m_z_hat", 165, "kg", heave, 0, max),
        bound!("d_z_hat", 166, "kg/m", heave, 1, min),
        bound!("d_z_hat", 167, "kg/m", heave, 1, max),
        bound!("m_N_hat", 168, "kg.m2", yaw, 0, min),
        bound!("m_N_hat", 169, "kg.m2", yaw, 0, max),
        bound!("d_N_hat", 170, "kg.m2", yaw, 1, min),
        bound!("d_N_hat", 171, "kg.m2", yaw, 1, max),
        bound!("d_lin_x_hat", 172, "kg/s", surge, 2, min),
        bound!("d_lin_x_hat", 173, "kg/s", surge, 2, max),
        bound!("d_lin_z_hat", 174, "kg/s", heave, 2, min),
        bound!("d_lin_z_hat", 175, "kg/s", heave, 2, max),
        bound!("d_lin_N_hat", 176, "kg.m2/s", yaw, 2, min),
        bound!("d_lin_N_hat", 177, "kg.m2/s", yaw, 2, max),
        bound!("W_minus_B_hat", 178, "N", heave, 3, min),
        bound!("W_minus_B_hat", 179, "N", heave, 3, max),
        // --- guidance ---
        V::real_parameter("speed", 120, Some("m/s"), "Cruise speed U of the translation LSPB", |m| m.autopilot.params.guidance.speed, |m, v| m.autopilot.params.guidance.speed = v),
        V::real_parameter("accel", 121, Some("m/s2"), "Acceleration A of the translation LSPB", |m| m.autopilot.params.guidance.accel, |m, v| m.autopilot.params.guidance.accel = v),
        V::real_parameter("turn_rate", 122, Some("rad/s"), "Cruise rate R of the turn LSPB", |m| m.autopilot.params.guidance.turn_rate, |m, v| m.autopilot.params.guidance.turn_rate = v),
        V::real_parameter("turn_accel", 123, Some("rad/s2"), "Acceleration α of the turn LSPB", |m| m.autopilot.params.guidance.turn_accel, |m, v| m.autopilot.params.guidance.turn_accel = v),
        V::real_parameter("acceptance_radius", 124, Some("m"), "Radius of the acceptance sphere around a way-point", |m| m.autopilot.params.guidance.acceptance_radius, |m, v| m.autopilot.params.guidance.acceptance_radius = v),
        V::real_parameter("lookahead", 125, Some("m"), "Line-of-sight look-ahead distance Δ", |m| m.autopilot.params.guidance.lookahead, |m, v| m.autopilot.params.guidance.lookahead = v),
        V::string_parameter("waypoints", 130, "Way-points \"x,y,z; x,y,z; ...\" in NED metres; the first is the start", |m| m.autopilot.params.waypoints_text.clone(), |m, s| m.autopilot.params.set_waypoints(s).map_err(AutopilotError::from)),
        // --- actuator limits (off by default) ---
        V::boolean_parameter("actuator_limits", 140, "Saturate |tau| at tau_max per DOF", |m| m.autopilot.params.actuator_limits, |m, v| m.autopilot.params.actuator_limits = v),
        V::real_parameter("tau_max_X", 141, Some("N"), "Surge force limit", |m| m.autopilot.params.surge.tau_max, |m, v| m.autopilot.params.surge.tau_max = v),
        V::real_parameter("tau_max_Z", 142, Some("N"), "Heave force limit", |m| m.autopilot.params.heave.tau_max, |m, v| m.autopilot.params.heave.tau_max = v),
        V::real_parameter("tau_max_N", 143, Some("N.m"), "Yaw moment limit", |m| m.autopilot.params.yaw.tau_max, |m, v| m.autopilot.params.yaw.tau_max = v),
    ];

    /// OSP-IS groups: the measured η and ν in, each as the plant writes
    /// them, so they connect group to group; the commands out. The
    /// autopilot commands three of the six degrees of freedom, so its Force
    /// (x, z) and Torque (z) are not the plant's three-axis halves: those
    /// stay variable connections (libcosim pairs groups of equal size only).
    const GROUPS: &'static [Group] = &[
        Group::leaf(Force, "force", &[(COMMANDS[0], X), (COMMANDS[1], Z)]),
        Group::leaf(Torque, "torque", &[(COMMANDS[2], Z)]),
        Group::leaf(LinearVelocity, "linear_velocity", &[("u", X), ("v", Y), ("w", Z)]),
        Group::leaf(AngularVelocity, "angular_velocity", &[("p", X), ("q", Y), ("r", Z)]),
        Group::leaf(LinearDisplacement, "position", &[("x", X), ("y", Y), ("z", Z)]),
        Group::leaf(AngularDisplacement, "attitude", &[("phi", X), ("theta", Y), ("psi", Z)]),
    ];
}

/// Why the autopilot refused a call: a parameter (the way-point string
/// and the law's name are parameters too), or a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AutopilotError {
    #[error(transparent)]
    Parameter(#[from] ParamError),
    #[error(transparent)]
    Waypoints(#[from] WaypointError),
    #[error(transparent)]
    Law(#[from] UnknownLaw),
    /// A step without the command of its communication point (the layer
    /// computes it before every step; this is a guard).
    #[error("no command computed at t = {t} s")]
    NoCommand { t: f64 },
    /// An estimate would leave the finite numbers; the step is refused
    /// and the state kept.
    #[error("the adaptation diverged: {estimate} would not be finite after a step of {h} s")]
    Diverged { estimate: &'static str, h: f64 },
}

impl FmuModel for MracAutopilotFmu {
    /// The measured η (1..=6) and ν (7..=12) are vectors: one copy each.
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[
        RealBlock { first_vr: 1, len: 6, get: |m| m.meas.eta.as_slice(), get_mut: |m| m.meas.eta.as_mut_slice() },
        RealBlock { first_vr: 7, len: 6, get: |m| m.meas.nu.as_slice(), get_mut: |m| m.meas.nu.as_mut_slice() },
    ];

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), AutopilotError> {
        self.autopilot.params.validate()?;
        self.autopilot = Autopilot::new(self.autopilot.params.clone());
        self.initialized = true;
        Ok(())
    }

    fn update_outputs(&mut self, t: f64, events: &mut Events) -> Result<(), AutopilotError> {
        if !self.initialized {
            // parameters may still change; outputs are shown only for a
            // valid set of parameters (exit initialization names a bad one)
            if self.autopilot.params.validate().is_err() {
                return Ok(());
            }
            self.autopilot = Autopilot::new(self.autopilot.params.clone());
        }
        let mut switched = Vec::new();
        self.cmd = Some(self.autopilot.command(t, &self.meas, &mut switched));
        switched.into_iter().for_each(|e| events.event(e));
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _events: &mut Events) -> Result<(), AutopilotError> {
        let cmd = self.cmd.ok_or(AutopilotError::NoCommand { t })?;
        let ap = &mut self.autopilot;
        // all a step changes: the paper's law changes the estimates alone,
        // the others the state they carry too
        let (started, estimates) = (ap.started, [ap.surge.est.p, ap.heave.est.p, ap.yaw.est.p]);
        let carried =
            (ap.params.estimation.law != Law::Gradient).then(|| (ap.surge.clone(), ap.heave.clone(), ap.yaw.clone()));
        ap.step(&cmd, h);
        if let Some(i) = ap.estimates().iter().position(|p| !p.is_finite()) {
            // keep the last consistent estimates
            ap.started = started;
            match carried {
                Some(before) => (ap.surge, ap.heave, ap.yaw) = before,
                None => [ap.surge.est.p, ap.heave.est.p, ap.yaw.est.p] = estimates,
            }
            return Err(AutopilotError::Diverged { estimate: ESTIMATES[i], h });
        }
        Ok(())
    }
}
