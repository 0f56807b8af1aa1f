//! `GannetNavigation` as an FMU model: its variable table and the hooks of
//! the FMI layer. No FFI here; `cdylib/` exports it.
//!
//! Inputs: the sensors' outputs, the measurements as `<name>_meas` and each
//! sensor's count, validity and time under the sensors' own names. Outputs:
//! the estimated η and ν under the names the autopilot reads (`x` … `r`),
//! their standard deviations (`sigma_*`), the estimated biases. A new
//! sample is used at the communication point it arrives (direct
//! feedthrough); the step predicts to the next.

use crate::filter::{PitchSingular, ATTITUDE, DEPTH_BIAS, GYRO_BIAS, POSITION, VELOCITY};
use crate::navigation::{Measured, Navigation, AHRS, DEPTH, DVL, USBL};
use crate::params::{NavigationParams, ParamError};
use fmi_export::{Events, FmuModel, RealBlock};
use model_description::osp::{Axis::*, Group, GroupKind::*};
use model_description::{DefaultExperiment, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct GannetNavigationFmu {
    pub params: NavigationParams,
    pub measured: Measured,
    pub nav: Navigation,
    /// The estimate at the current communication point, η then ν.
    pub estimate: [f64; 12],
}

impl GannetNavigationFmu {
    fn refresh(&mut self) {
        let (eta, nu) = self.nav.eta_nu();
        self.estimate[..6].copy_from_slice(&eta);
        self.estimate[6..].copy_from_slice(&nu);
    }
}

pub use crate::names::*;

/// The standard deviations, with the state each is of.
pub const SIGMAS: [(&str, usize); 9] = [
    ("sigma_x", POSITION),
    ("sigma_y", POSITION + 1),
    ("sigma_z", POSITION + 2),
    ("sigma_phi", ATTITUDE),
    ("sigma_theta", ATTITUDE + 1),
    ("sigma_psi", ATTITUDE + 2),
    ("sigma_u", VELOCITY),
    ("sigma_v", VELOCITY + 1),
    ("sigma_w", VELOCITY + 2),
];

type V = Variable<GannetNavigationFmu>;

impl Interface for GannetNavigationFmu {
    type Error = NavigationError;
    const INFO: ModelInfo = ModelInfo {
        model_name: "GannetNavigation",
        model_identifier: "GannetNavigation",
        description: "Extended Kalman filter of a Gannet-class AUV: position, body velocity, attitude, gyro, \
                      AHRS and depth biases from the AHRS, gyros, DVL, depth sensor and USBL fixes, with each \
                      measurement's latency; the estimate under the autopilot's input names, with its \
                      standard deviations (docs/sensors.md)",
        author: "gannet-mrac-fmu contributors",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1500.0, step_size: 0.01 },
    };

    #[rustfmt::skip] // one variable a line: the table reads as one
    const VARIABLES: &'static [V] = &[
        // --- inputs: the measurements ---
        V::real_input(MEASURED[0].0, 1, Some("m"), "Measured depth (the sensors' z)", |m| m.measured.z, |m, v| m.measured.z = v),
        V::real_input(MEASURED[1].0, 2, Some("rad"), "Measured roll (the sensors' phi)", |m| m.measured.attitude[0], |m, v| m.measured.attitude[0] = v),
        V::real_input(MEASURED[2].0, 3, Some("rad"), "Measured pitch (the sensors' theta)", |m| m.measured.attitude[1], |m, v| m.measured.attitude[1] = v),
        V::real_input(MEASURED[3].0, 4, Some("rad"), "Measured heading (the sensors' psi)", |m| m.measured.attitude[2], |m, v| m.measured.attitude[2] = v),
        V::real_input(MEASURED[4].0, 5, Some("rad/s"), "Measured roll rate (the sensors' p)", |m| m.measured.rates[0], |m, v| m.measured.rates[0] = v),
        V::real_input(MEASURED[5].0, 6, Some("rad/s"), "Measured pitch rate (the sensors' q)", |m| m.measured.rates[1], |m, v| m.measured.rates[1] = v),
        V::real_input(MEASURED[6].0, 7, Some("rad/s"), "Measured yaw rate (the sensors' r)", |m| m.measured.rates[2], |m, v| m.measured.rates[2] = v),
        V::real_input(MEASURED[7].0, 8, Some("m/s"), "Measured surge velocity over the ground (the sensors' u)", |m| m.measured.velocity[0], |m, v| m.measured.velocity[0] = v),
        V::real_input(MEASURED[8].0, 9, Some("m/s"), "Measured sway velocity over the ground (the sensors' v)", |m| m.measured.velocity[1], |m, v| m.measured.velocity[1] = v),
        V::real_input(MEASURED[9].0, 10, Some("m/s"), "Measured heave velocity over the ground (the sensors' w)", |m| m.measured.velocity[2], |m, v| m.measured.velocity[2] = v),
        V::real_input(MEASURED[10].0, 11, Some("m"), "Measured north position (the sensors' x)", |m| m.measured.position[0], |m, v| m.measured.position[0] = v),
        V::real_input(MEASURED[11].0, 12, Some("m"), "Measured east position (the sensors' y)", |m| m.measured.position[1], |m, v| m.measured.position[1] = v),
        // --- inputs: each sensor's samples ---
        V::integer_input("depth_count", 13, "Depth samples delivered so far", |m| m.measured.count[DEPTH], |m, v| m.measured.count[DEPTH] = v),
        V::boolean_input("depth_valid", 14, "The last depth sample was valid", |m| m.measured.valid[DEPTH], |m, v| m.measured.valid[DEPTH] = v),
        V::real_input("depth_time", 15, Some("s"), "When the depth was sampled", |m| m.measured.time[DEPTH], |m, v| m.measured.time[DEPTH] = v),
        V::integer_input("ahrs_count", 16, "AHRS samples delivered so far", |m| m.measured.count[AHRS], |m, v| m.measured.count[AHRS] = v),
        V::boolean_input("ahrs_valid", 17, "The last AHRS sample was valid", |m| m.measured.valid[AHRS], |m, v| m.measured.valid[AHRS] = v),
        V::real_input("ahrs_time", 18, Some("s"), "When the attitude and rates were sampled", |m| m.measured.time[AHRS], |m, v| m.measured.time[AHRS] = v),
        V::integer_input("dvl_count", 19, "DVL pings delivered so far", |m| m.measured.count[DVL], |m, v| m.measured.count[DVL] = v),
        V::boolean_input("dvl_valid", 20, "The last DVL ping was valid (bottom lock)", |m| m.measured.valid[DVL], |m, v| m.measured.valid[DVL] = v),
        V::real_input("dvl_time", 21, Some("s"), "When the velocity was sampled", |m| m.measured.time[DVL], |m, v| m.measured.time[DVL] = v),
        V::integer_input("usbl_count", 22, "USBL fixes delivered so far", |m| m.measured.count[USBL], |m, v| m.measured.count[USBL] = v),
        V::boolean_input("usbl_valid", 23, "The last USBL fix was valid", |m| m.measured.valid[USBL], |m, v| m.measured.valid[USBL] = v),
        V::real_input("usbl_time", 24, Some("s"), "When the fix was taken", |m| m.measured.time[USBL], |m, v| m.measured.time[USBL] = v),
        // --- outputs: the estimate, as the autopilot reads it ---
        V::real_output(ESTIMATE[0], 30, Some("m"), "Estimated north position (NED)", |m| m.estimate[0]),
        V::real_output(ESTIMATE[1], 31, Some("m"), "Estimated east position", |m| m.estimate[1]),
        V::real_output(ESTIMATE[2], 32, Some("m"), "Estimated depth, down positive", |m| m.estimate[2]),
        V::real_output(ESTIMATE[3], 33, Some("rad"), "Estimated roll", |m| m.estimate[3]),
        V::real_output(ESTIMATE[4], 34, Some("rad"), "Estimated pitch", |m| m.estimate[4]),
        V::real_output(ESTIMATE[5], 35, Some("rad"), "Estimated heading, not wrapped", |m| m.estimate[5]),
        V::real_output(ESTIMATE[6], 36, Some("m/s"), "Estimated surge velocity over the ground", |m| m.estimate[6]),
        V::real_output(ESTIMATE[7], 37, Some("m/s"), "Estimated sway velocity over the ground", |m| m.estimate[7]),
        V::real_output(ESTIMATE[8], 38, Some("m/s"), "Estimated heave velocity over the ground", |m| m.estimate[8]),
        V::real_output(ESTIMATE[9], 39, Some("rad/s"), "Roll rate: the gyro's less its estimated bias", |m| {
            m.estimate[9]
        }),
        V::real_output(ESTIMATE[10], 40, Some("rad/s"), "Pitch rate: the gyro's less its estimated bias", |m| {
            m.estimate[10]
        }),
        V::real_output(ESTIMATE[11], 41, Some("rad/s"), "Yaw rate: the gyro's less its estimated bias", |m| {
            m.estimate[11]
        }),
        // --- outputs: the uncertainty and the biases ---
        V::real_output(SIGMAS[0].0, 50, Some("m"), "Standard deviation of x", |m| m.nav.sigma(SIGMAS[0].1)),
        V::real_output(SIGMAS[1].0, 51, Some("m"), "Standard deviation of y", |m| m.nav.sigma(SIGMAS[1].1)),
        V::real_output(SIGMAS[2].0, 52, Some("m"), "Standard deviation of z", |m| m.nav.sigma(SIGMAS[2].1)),
        V::real_output(SIGMAS[3].0, 53, Some("rad"), "Standard deviation of phi", |m| m.nav.sigma(SIGMAS[3].1)),
        V::real_output(SIGMAS[4].0, 54, Some("rad"), "Standard deviation of theta", |m| m.nav.sigma(SIGMAS[4].1)),
        V::real_output(SIGMAS[5].0, 55, Some("rad"), "Standard deviation of psi", |m| m.nav.sigma(SIGMAS[5].1)),
        V::real_output(SIGMAS[6].0, 56, Some("m/s"), "Standard deviation of u", |m| m.nav.sigma(SIGMAS[6].1)),
        V::real_output(SIGMAS[7].0, 57, Some("m/s"), "Standard deviation of v", |m| m.nav.sigma(SIGMAS[7].1)),
        V::real_output(SIGMAS[8].0, 58, Some("m/s"), "Standard deviation of w", |m| m.nav.sigma(SIGMAS[8].1)),
        V::real_output(SIGMA_POSITION, 59, Some("m"), "The position's uncertainty: sqrt(sigma_x^2 + sigma_y^2 + sigma_z^2)", |m| m.nav.position_sigma()),
        V::real_output("gyro_bias_p", 60, Some("rad/s"), "Estimated bias of the roll-rate gyro", |m| {
            m.nav.ekf.x[GYRO_BIAS]
        }),
        V::real_output("gyro_bias_q", 61, Some("rad/s"), "Estimated bias of the pitch-rate gyro", |m| {
            m.nav.ekf.x[GYRO_BIAS + 1]
        }),
        V::real_output("gyro_bias_r", 62, Some("rad/s"), "Estimated bias of the yaw-rate gyro", |m| {
            m.nav.ekf.x[GYRO_BIAS + 2]
        }),
        V::real_output("depth_bias", 63, Some("m"), "Estimated bias of the depth sensor", |m| m.nav.ekf.x[DEPTH_BIAS]),
        // --- parameters: what the filter assumes ---
        V::real_parameter("noise_scale", 100, None, "The sensors' default grade, every standard deviation multiplied by this, as the filter assumes it", |m| m.params.noise_scale, |m, v| m.params.noise_scale = v),
        V::real_parameter("velocity_walk", 101, Some("m/s"), "Standard deviation of the velocity's change over 1 s that the filter allows", |m| m.params.velocity_walk, |m, v| m.params.velocity_walk = v),
        // x0 … psi0 (110..=113) stand before 102..=109: the archives list the
        // variables in the table's order, and their GUID hashes it, so this
        // order is the released FMU's and moving them would change it
        V::real_parameter("x0", 110, Some("m"), "Initial estimate of x (where the vehicle is launched)", |m| m.params.start[0], |m, v| m.params.start[0] = v),
        V::real_parameter("y0", 111, Some("m"), "Initial estimate of y", |m| m.params.start[1], |m, v| m.params.start[1] = v),
        V::real_parameter("z0", 112, Some("m"), "Initial estimate of z", |m| m.params.start[2], |m, v| m.params.start[2] = v),
        V::real_parameter("psi0", 113, Some("rad"), "Initial estimate of psi", |m| m.params.start[3], |m, v| m.params.start[3] = v),
        V::real_parameter("initial_position_sigma", 102, Some("m"), "Standard deviation of the initial position (x0, y0, z0)", |m| m.params.initial.position, |m, v| m.params.initial.position = v),
        V::real_parameter("initial_velocity_sigma", 103, Some("m/s"), "Standard deviation of the initial velocity (the estimate starts at rest)", |m| m.params.initial.velocity, |m, v| m.params.initial.velocity = v),
        V::real_parameter("initial_roll_pitch_sigma", 104, Some("rad"), "Standard deviation of the initial roll and pitch", |m| m.params.initial.roll_pitch, |m, v| m.params.initial.roll_pitch = v),
        V::real_parameter("initial_heading_sigma", 105, Some("rad"), "Standard deviation of the initial heading psi0", |m| m.params.initial.heading, |m, v| m.params.initial.heading = v),
        V::real_parameter("transceiver_x", 106, Some("m"), "North position of the USBL transceiver", |m| m.params.transceiver[0], |m, v| m.params.transceiver[0] = v),
        V::real_parameter("transceiver_y", 107, Some("m"), "East position of the USBL transceiver", |m| m.params.transceiver[1], |m, v| m.params.transceiver[1] = v),
        V::real_parameter("transceiver_z", 108, Some("m"), "Depth of the USBL transceiver", |m| m.params.transceiver[2], |m, v| m.params.transceiver[2] = v),
        V::real_parameter("history", 109, Some("s"), "How long the filter keeps its past estimates, for late measurements (more than the largest latency)", |m| m.params.history, |m, v| m.params.history = v),
    ];

    /// OSP-IS groups: the estimate out, as the autopilot takes it.
    const GROUPS: &'static [Group] = &[
        Group::leaf(LinearDisplacement, "position", &[("x", X), ("y", Y), ("z", Z)]),
        Group::leaf(AngularDisplacement, "attitude", &[("phi", X), ("theta", Y), ("psi", Z)]),
        Group::leaf(LinearVelocity, "linear_velocity", &[("u", X), ("v", Y), ("w", Z)]),
        Group::leaf(AngularVelocity, "angular_velocity", &[("p", X), ("q", Y), ("r", Z)]),
    ];
}

/// Why the navigation refused a call: a parameter, or a step (the
/// predicted pitch reached ±90°).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavigationError {
    #[error(transparent)]
    Parameter(#[from] ParamError),
    #[error(transparent)]
    Pitch(#[from] PitchSingular),
}

impl FmuModel for GannetNavigationFmu {
    /// The estimate (30..=41): one copy.
    const REAL_BLOCKS: &'static [RealBlock<Self>] =
        &[RealBlock { first_vr: 30, len: 12, get: |m| &m.estimate, get_mut: |m| &mut m.estimate }];

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), NavigationError> {
        self.params.validate()?;
        self.nav = Navigation::new(self.params);
        self.nav.update(&self.measured);
        self.refresh();
        Ok(())
    }

    /// The samples that arrived by now, into the filter.
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), NavigationError> {
        self.nav.update(&self.measured);
        self.refresh();
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _events: &mut Events) -> Result<(), NavigationError> {
        self.nav.predict(t, h)?;
        self.refresh();
        Ok(())
    }
}
