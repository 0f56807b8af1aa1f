//! `GannetSensors` as an FMU model: its variable table and the hooks of
//! the FMI layer. No FFI here; `cdylib/` exports it.
//!
//! Inputs: the plant's true η and ν (`x_true` … `r_true`). Outputs: what
//! the sensors measure, named like the plant outputs they measure (`z`,
//! `phi`, …, `u`, …, `x`, `y`), and per sensor the count of samples
//! delivered, whether the last was valid and when it was taken. A sample
//! taken in a step is delivered at the end of that step at the earliest,
//! so no output depends on an input directly.

use crate::params::ParamError;
use crate::params::SensorsParams;
use crate::sensors::{Sensors, Truth};
use fmi_export::{Events, FmuModel, RealBlock};
use model_description::osp::{Axis::*, Group, GroupKind::*};
use model_description::{DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct GannetSensorsFmu {
    /// Set before initialization; the sensors are built from them then.
    pub params: SensorsParams,
    /// Inputs: the true state.
    pub truth: Truth,
    pub sensors: Sensors,
}

pub use crate::names::*;

type V = Variable<GannetSensorsFmu>;
const NONE: Deps = Deps::On(&[]);

/// The table: `head`, each sensor's timing (rate, latency, dropout at
/// `vr`..`vr + 2`) and each channel's error (noise, bias0, bias_walk,
/// resolution at `vr`..`vr + 3`), with the unit of the quantity.
macro_rules! table {
    (
        [$($head:expr),* $(,)?],
        [$(($s:literal, $tvr:literal, $sensor:literal, |$tm:ident| $timing:expr)),* $(,)?],
        [$(($c:literal, $cvr:literal, $unit:literal, $what:literal, |$cm:ident| $spec:expr)),* $(,)?] $(,)?
    ) => {
        &[
            $($head,)*
            $(
                V::real_parameter(
                    concat!($s, "_rate"), $tvr, Some("1/s"), concat!($sensor, ": samples per second"),
                    |$tm| $timing.rate, |$tm, v| $timing.rate = v,
                ),
                V::real_parameter(
                    concat!($s, "_latency"), $tvr + 1, Some("s"), concat!($sensor, ": from taking a sample to delivering it"),
                    |$tm| $timing.latency, |$tm, v| $timing.latency = v,
                ),
                V::real_parameter(
                    concat!($s, "_dropout"), $tvr + 2, None,
                    concat!($sensor, ": probability that a sample is lost (delivered invalid)"),
                    |$tm| $timing.dropout, |$tm, v| $timing.dropout = v,
                )
                .range(0.0, 1.0),
            )*
            $(
                V::real_parameter(
                    concat!($c, "_noise"), $cvr, Some($unit),
                    concat!($what, ": standard deviation of the white noise of one sample"),
                    |$cm| $spec.white, |$cm, v| $spec.white = v,
                ),
                V::real_parameter(
                    concat!($c, "_bias0"), $cvr + 1, Some($unit),
                    concat!($what, ": standard deviation of the bias at switch-on"),
                    |$cm| $spec.bias0, |$cm, v| $spec.bias0 = v,
                ),
                V::real_parameter(
                    concat!($c, "_bias_walk"), $cvr + 2, Some($unit),
                    concat!($what, ": bias random walk, standard deviation of its change over 1 s"),
                    |$cm| $spec.bias_walk, |$cm, v| $spec.bias_walk = v,
                ),
                V::real_parameter(
                    concat!($c, "_resolution"), $cvr + 3, Some($unit),
                    concat!($what, ": resolution, values rounded to a multiple of it (0: none)"),
                    |$cm| $spec.resolution, |$cm, v| $spec.resolution = v,
                ),
            )*
        ]
    };
}

impl Interface for GannetSensorsFmu {
    type Error = SensorsError;
    const INFO: ModelInfo = ModelInfo {
        model_name: "GannetSensors",
        model_identifier: "GannetSensors",
        description: "What a Gannet-class AUV measures of its true state: pressure depth, AHRS attitude and rates, \
                      DVL velocity over the ground with bottom lock, USBL position fixes; each with its rate, latency, \
                      white noise, bias random walk, quantization and dropouts (docs/sensors.md)",
        author: "gannet-mrac-fmu contributors",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1500.0, step_size: 0.01 },
    };

    #[rustfmt::skip] // one variable a line: the table reads as one
    const VARIABLES: &'static [V] = table!(
        [
            // --- inputs: the plant's true state ---
            V::real_input(TRUE_STATE[0], 1, Some("m"), "True north position (NED), the plant's x", |m| m.truth.eta[0], |m, v| m.truth.eta[0] = v),
            V::real_input(TRUE_STATE[1], 2, Some("m"), "True east position, the plant's y", |m| m.truth.eta[1], |m, v| m.truth.eta[1] = v),
            V::real_input(TRUE_STATE[2], 3, Some("m"), "True depth, down positive, the plant's z", |m| m.truth.eta[2], |m, v| m.truth.eta[2] = v),
            V::real_input(TRUE_STATE[3], 4, Some("rad"), "True roll, the plant's phi", |m| m.truth.eta[3], |m, v| m.truth.eta[3] = v),
            V::real_input(TRUE_STATE[4], 5, Some("rad"), "True pitch, the plant's theta", |m| m.truth.eta[4], |m, v| m.truth.eta[4] = v),
            V::real_input(TRUE_STATE[5], 6, Some("rad"), "True heading, the plant's psi", |m| m.truth.eta[5], |m, v| m.truth.eta[5] = v),
            V::real_input(TRUE_STATE[6], 7, Some("m/s"), "True surge velocity over the ground, the plant's u", |m| m.truth.nu[0], |m, v| m.truth.nu[0] = v),
            V::real_input(TRUE_STATE[7], 8, Some("m/s"), "True sway velocity over the ground, the plant's v", |m| m.truth.nu[1], |m, v| m.truth.nu[1] = v),
            V::real_input(TRUE_STATE[8], 9, Some("m/s"), "True heave velocity over the ground, the plant's w", |m| m.truth.nu[2], |m, v| m.truth.nu[2] = v),
            V::real_input(TRUE_STATE[9], 10, Some("rad/s"), "True roll rate, the plant's p", |m| m.truth.nu[3], |m, v| m.truth.nu[3] = v),
            V::real_input(TRUE_STATE[10], 11, Some("rad/s"), "True pitch rate, the plant's q", |m| m.truth.nu[4], |m, v| m.truth.nu[4] = v),
            V::real_input(TRUE_STATE[11], 12, Some("rad/s"), "True yaw rate, the plant's r", |m| m.truth.nu[5], |m, v| m.truth.nu[5] = v),
            // --- outputs: the measurements, held between samples ---
            V::real_output("z", 20, Some("m"), "Depth from the pressure sensor", |m| m.sensors.depth.out.held[0]).output_deps(NONE).initial_deps(NONE),
            V::real_output("phi", 21, Some("rad"), "Roll from the AHRS", |m| m.sensors.ahrs.out.held[0]).output_deps(NONE).initial_deps(NONE),
            V::real_output("theta", 22, Some("rad"), "Pitch from the AHRS", |m| m.sensors.ahrs.out.held[1]).output_deps(NONE).initial_deps(NONE),
            V::real_output("psi", 23, Some("rad"), "Heading from the AHRS, in (-pi, pi]", |m| m.sensors.ahrs.out.held[2]).output_deps(NONE).initial_deps(NONE),
            V::real_output("p", 24, Some("rad/s"), "Roll rate from the AHRS's gyros", |m| m.sensors.ahrs.out.held[3]).output_deps(NONE).initial_deps(NONE),
            V::real_output("q", 25, Some("rad/s"), "Pitch rate from the AHRS's gyros", |m| m.sensors.ahrs.out.held[4]).output_deps(NONE).initial_deps(NONE),
            V::real_output("r", 26, Some("rad/s"), "Yaw rate from the AHRS's gyros", |m| m.sensors.ahrs.out.held[5]).output_deps(NONE).initial_deps(NONE),
            V::real_output("u", 27, Some("m/s"), "Surge velocity over the ground from the DVL (last valid)", |m| m.sensors.dvl.out.held[0]).output_deps(NONE).initial_deps(NONE),
            V::real_output("v", 28, Some("m/s"), "Sway velocity over the ground from the DVL (last valid)", |m| m.sensors.dvl.out.held[1]).output_deps(NONE).initial_deps(NONE),
            V::real_output("w", 29, Some("m/s"), "Heave velocity over the ground from the DVL (last valid)", |m| m.sensors.dvl.out.held[2]).output_deps(NONE).initial_deps(NONE),
            V::real_output("x", 30, Some("m"), "North position from the USBL (last valid fix)", |m| m.sensors.usbl.out.held[0]).output_deps(NONE).initial_deps(NONE),
            V::real_output("y", 31, Some("m"), "East position from the USBL (last valid fix)", |m| m.sensors.usbl.out.held[1]).output_deps(NONE).initial_deps(NONE),
            // --- outputs: each sensor's samples ---
            V::integer_output("depth_count", 40, "Depth samples delivered so far, valid or not", |m| m.sensors.depth.out.count).output_deps(NONE).initial_deps(NONE),
            V::boolean_output("depth_valid", 41, "The last depth sample delivered was valid", |m| m.sensors.depth.out.valid).output_deps(NONE).initial_deps(NONE),
            V::real_output("depth_time", 42, Some("s"), "When the held depth was sampled", |m| m.sensors.depth.out.taken).output_deps(NONE).initial_deps(NONE),
            V::integer_output("ahrs_count", 43, "AHRS samples delivered so far, valid or not", |m| m.sensors.ahrs.out.count).output_deps(NONE).initial_deps(NONE),
            V::boolean_output("ahrs_valid", 44, "The last AHRS sample delivered was valid", |m| m.sensors.ahrs.out.valid).output_deps(NONE).initial_deps(NONE),
            V::real_output("ahrs_time", 45, Some("s"), "When the held attitude and rates were sampled", |m| m.sensors.ahrs.out.taken).output_deps(NONE).initial_deps(NONE),
            V::integer_output("dvl_count", 46, "DVL pings delivered so far, valid or not", |m| m.sensors.dvl.out.count).output_deps(NONE).initial_deps(NONE),
            V::boolean_output("dvl_valid", 47, "The last DVL ping had bottom lock and was not lost", |m| m.sensors.dvl.out.valid).output_deps(NONE).initial_deps(NONE),
            V::real_output("dvl_time", 48, Some("s"), "When the held velocity was sampled", |m| m.sensors.dvl.out.taken).output_deps(NONE).initial_deps(NONE),
            V::integer_output(USBL_COUNT, 49, "USBL fixes delivered so far, valid or not", |m| m.sensors.usbl.out.count).output_deps(NONE).initial_deps(NONE),
            V::boolean_output("usbl_valid", 50, "The last USBL fix delivered was valid", |m| m.sensors.usbl.out.valid).output_deps(NONE).initial_deps(NONE),
            V::real_output("usbl_time", 51, Some("s"), "When the held fix was taken (its time of validity)", |m| m.sensors.usbl.out.taken).output_deps(NONE).initial_deps(NONE),
            // --- the whole grade ---
            V::boolean_parameter("noise", 100, "false: every output is the true value at its sample time (no noise, bias, quantization or random dropout)", |m| m.params.noise, |m, v| m.params.noise = v),
            V::integer_parameter("seed", 101, "Seed of the noise: the same seed, the same numbers on every platform", |m| m.params.seed, |m, v| m.params.seed = v),
            V::real_parameter("noise_scale", 102, None, "Every standard deviation of the grade multiplied by this", |m| m.params.noise_scale, |m, v| m.params.noise_scale = v),
            V::real_parameter("seabed_depth", 103, Some("m"), "Depth of the seabed: the DVL's altitude is seabed_depth - z", |m| m.params.seabed_depth, |m, v| m.params.seabed_depth = v),
            V::real_parameter("transceiver_x", 104, Some("m"), "North position of the USBL transceiver", |m| m.params.transceiver[0], |m, v| m.params.transceiver[0] = v),
            V::real_parameter("transceiver_y", 105, Some("m"), "East position of the USBL transceiver", |m| m.params.transceiver[1], |m, v| m.params.transceiver[1] = v),
            V::real_parameter("transceiver_z", 106, Some("m"), "Depth of the USBL transceiver", |m| m.params.transceiver[2], |m, v| m.params.transceiver[2] = v),
            V::real_parameter("dvl_noise_fraction", 107, None, "DVL: white noise of each axis as a fraction of |velocity|, added to dvl_noise", |m| m.params.grade.dvl_fraction, |m, v| m.params.grade.dvl_fraction = v),
            V::real_parameter("dvl_altitude_min", 108, Some("m"), "DVL: lowest altitude of bottom lock", |m| m.params.grade.dvl_altitude.0, |m, v| m.params.grade.dvl_altitude.0 = v),
            V::real_parameter("dvl_altitude_max", 109, Some("m"), "DVL: highest altitude of bottom lock", |m| m.params.grade.dvl_altitude.1, |m, v| m.params.grade.dvl_altitude.1 = v),
            V::real_parameter("usbl_noise_fraction", 110, None, "USBL: white noise of each axis as a fraction of the slant range, added to usbl_noise", |m| m.params.grade.usbl_fraction, |m, v| m.params.grade.usbl_fraction = v),
        ],
        [
            ("depth", 120, "Depth sensor", |m| m.params.grade.depth.0),
            ("ahrs", 123, "AHRS", |m| m.params.grade.ahrs),
            ("dvl", 126, "DVL", |m| m.params.grade.dvl.0),
            ("usbl", 129, "USBL", |m| m.params.grade.usbl.0),
        ],
        [
            ("depth", 140, "m", "Depth sensor", |m| m.params.grade.depth.1),
            ("roll_pitch", 144, "rad", "AHRS roll and pitch", |m| m.params.grade.roll_pitch),
            ("heading", 148, "rad", "AHRS heading", |m| m.params.grade.heading),
            ("gyro", 152, "rad/s", "Rate gyros (p, q, r)", |m| m.params.grade.gyro),
            ("dvl", 156, "m/s", "DVL (each axis)", |m| m.params.grade.dvl.1),
            ("usbl", 160, "m", "USBL (x and y)", |m| m.params.grade.usbl.1),
        ],
    );

    /// OSP-IS groups: the true state in, the measurements out.
    const GROUPS: &'static [Group] = &[
        Group::leaf(LinearDisplacement, "position", &[("x", X), ("y", Y), ("z", Z)]),
        Group::leaf(AngularDisplacement, "attitude", &[("phi", X), ("theta", Y), ("psi", Z)]),
        Group::leaf(LinearVelocity, "linear_velocity", &[("u", X), ("v", Y), ("w", Z)]),
        Group::leaf(AngularVelocity, "angular_velocity", &[("p", X), ("q", Y), ("r", Z)]),
        Group::leaf(LinearDisplacement, "true_position", &[("x_true", X), ("y_true", Y), ("z_true", Z)]),
        Group::leaf(AngularDisplacement, "true_attitude", &[("phi_true", X), ("theta_true", Y), ("psi_true", Z)]),
        Group::leaf(LinearVelocity, "true_linear_velocity", &[("u_true", X), ("v_true", Y), ("w_true", Z)]),
        Group::leaf(AngularVelocity, "true_angular_velocity", &[("p_true", X), ("q_true", Y), ("r_true", Z)]),
    ];
}

/// Why the sensors refused a call: a parameter, or a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SensorsError {
    #[error(transparent)]
    Parameter(#[from] ParamError),
    #[error(transparent)]
    Step(#[from] crate::sensors::TooManySamples),
}

impl FmuModel for GannetSensorsFmu {
    /// The true η (1..=6) and ν (7..=12): one copy each.
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[
        RealBlock { first_vr: 1, len: 6, get: |m| &m.truth.eta, get_mut: |m| &mut m.truth.eta },
        RealBlock { first_vr: 7, len: 6, get: |m| &m.truth.nu, get_mut: |m| &mut m.truth.nu },
    ];

    /// The sensors switched on at the start time, each channel's turn-on
    /// bias drawn from the seed.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), SensorsError> {
        self.params.validate()?;
        self.sensors = Sensors::new(self.params, start_time);
        Ok(())
    }

    fn do_step(&mut self, t: f64, h: f64, _events: &mut Events) -> Result<(), SensorsError> {
        Ok(self.sensors.step(&self.truth, t, h)?)
    }
}
