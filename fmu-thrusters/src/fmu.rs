//! `GannetThrusters` as an FMU model: its variable table and the hooks of
//! the FMI layer. No FFI here; `cdylib/` exports it.
//!
//! Inputs: the commanded τ_X, τ_Z, τ_M, τ_N (the autopilot's; τ_M = 0 when
//! unconnected) and each thruster's health. Outputs: the delivered τ, named
//! like the plant's inputs, and each thrust. The thrusts follow their
//! commands with a lag, so the outputs do not depend on the commands
//! directly; a health change acts at once (a failed thruster stops), so
//! they depend on the healths.

use crate::params::ParamError;
use crate::thrusters::HealthOutOfRange;
use crate::{Thrusters, Vector6, N};
use fmi_export::{Events, FmuModel, RealBlock};
use model_description::osp::{Axis::*, Group, GroupKind::*};
use model_description::{DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GannetThrustersFmu {
    pub thrusters: Thrusters,
    /// The commanded τ_X, τ_Z, τ_M, τ_N (N, N·m).
    pub tau_cmd: [f64; 4],
    /// Each thruster's health: 1 healthy, 0 failed, between: reduced limit.
    pub health: [f64; N],
    /// The delivered τ = B T (N, N·m).
    pub tau: Vector6,
}

impl Default for GannetThrustersFmu {
    fn default() -> Self {
        GannetThrustersFmu {
            thrusters: Thrusters::default(),
            tau_cmd: [0.0; 4],
            health: [1.0; N],
            tau: Vector6::zeros(),
        }
    }
}

impl GannetThrustersFmu {
    /// The commanded τ as a 6-vector: Y and K are commanded 0.
    pub fn commanded(&self) -> Vector6 {
        let [x, z, m, n] = self.tau_cmd;
        Vector6::new(x, 0.0, z, 0.0, m, n)
    }
}

pub use crate::names::*;

/// Why the thrusters refused a call: a parameter, or a health input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThrustersError {
    #[error(transparent)]
    Parameter(#[from] ParamError),
    #[error(transparent)]
    Health(#[from] HealthOutOfRange),
}

type V = Variable<GannetThrustersFmu>;
const NONE: Deps = Deps::On(&[]);
const HEALTHS: Deps = Deps::On(&HEALTH_INPUTS);

/// The table: `head`, then each thruster's eight parameters (position,
/// direction, limit, weight) at value references `vr`..`vr + 7`.
macro_rules! table {
    ([$($head:expr),* $(,)?], $(($k:literal, $i:literal, $vr:literal, $where:literal)),* $(,)?) => {
        &[
            $($head,)*
            $(
                V::real_parameter(concat!("r_x_", $k), $vr, Some("m"), concat!("Thruster ", $k, " (", $where, "): x of its position (body)"), |m| m.thrusters.params.position[$i][0], |m, v| m.thrusters.params.position[$i][0] = v),
                V::real_parameter(concat!("r_y_", $k), $vr + 1, Some("m"), concat!("Thruster ", $k, ": y of its position (body)"), |m| m.thrusters.params.position[$i][1], |m, v| m.thrusters.params.position[$i][1] = v),
                V::real_parameter(concat!("r_z_", $k), $vr + 2, Some("m"), concat!("Thruster ", $k, ": z of its position (body, down)"), |m| m.thrusters.params.position[$i][2], |m, v| m.thrusters.params.position[$i][2] = v),
                V::real_parameter(concat!("e_x_", $k), $vr + 3, None, concat!("Thruster ", $k, ": x of its thrust direction (normalized)"), |m| m.thrusters.params.direction[$i][0], |m, v| m.thrusters.params.direction[$i][0] = v),
                V::real_parameter(concat!("e_y_", $k), $vr + 4, None, concat!("Thruster ", $k, ": y of its thrust direction"), |m| m.thrusters.params.direction[$i][1], |m, v| m.thrusters.params.direction[$i][1] = v),
                V::real_parameter(concat!("e_z_", $k), $vr + 5, None, concat!("Thruster ", $k, ": z of its thrust direction"), |m| m.thrusters.params.direction[$i][2], |m, v| m.thrusters.params.direction[$i][2] = v),
                V::real_parameter(T_MAX[$i], $vr + 6, Some("N"), concat!("Thruster ", $k, ": largest thrust when healthy, either way"), |m| m.thrusters.params.t_max[$i], |m, v| m.thrusters.params.t_max[$i] = v),
                V::real_parameter(concat!("w_", $k), $vr + 7, None, concat!("Thruster ", $k, ": allocation weight (larger: used less)"), |m| m.thrusters.params.weight[$i], |m, v| m.thrusters.params.weight[$i] = v),
            )*
        ]
    };
}

impl Interface for GannetThrustersFmu {
    type Error = ThrustersError;
    const INFO: ModelInfo = ModelInfo {
        model_name: "GannetThrusters",
        model_identifier: "GannetThrusters",
        description: "Gannet AUV's five thrusters: weighted pseudo-inverse allocation over the healthy ones, \
                      box-constrained least squares when one saturates, first-order thrust response",
        author: "gannet-mrac-fmu contributors",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 100.0, step_size: 0.01 },
    };

    #[rustfmt::skip] // one variable a line: the table reads as one
    const VARIABLES: &'static [V] = table!(
        [
            // --- inputs: the commanded τ and the healths ---
            V::real_input("tau_X_cmd", 1, Some("N"), "Commanded surge force X", |m| m.tau_cmd[0], |m, v| m.tau_cmd[0] = v),
            V::real_input("tau_Z_cmd", 2, Some("N"), "Commanded heave force Z (down positive)", |m| m.tau_cmd[1], |m, v| m.tau_cmd[1] = v),
            V::real_input("tau_M_cmd", 3, Some("N.m"), "Commanded pitch moment M (0 when unconnected)", |m| m.tau_cmd[2], |m, v| m.tau_cmd[2] = v),
            V::real_input("tau_N_cmd", 4, Some("N.m"), "Commanded yaw moment N", |m| m.tau_cmd[3], |m, v| m.tau_cmd[3] = v),
            V::real_input(HEALTH_INPUTS[0], 5, None, "Thruster 1 health: 1 healthy, 0 failed, between: that fraction of T_max_1", |m| m.health[0], |m, v| m.health[0] = v).range(0.0, 1.0),
            V::real_input(HEALTH_INPUTS[1], 6, None, "Thruster 2 health (as health_1)", |m| m.health[1], |m, v| m.health[1] = v).range(0.0, 1.0),
            V::real_input(HEALTH_INPUTS[2], 7, None, "Thruster 3 health (as health_1)", |m| m.health[2], |m, v| m.health[2] = v).range(0.0, 1.0),
            V::real_input(HEALTH_INPUTS[3], 8, None, "Thruster 4 health (as health_1)", |m| m.health[3], |m, v| m.health[3] = v).range(0.0, 1.0),
            V::real_input(HEALTH_INPUTS[4], 9, None, "Thruster 5 health (as health_1)", |m| m.health[4], |m, v| m.health[4] = v).range(0.0, 1.0),
            // --- outputs: the delivered τ and the thrusts ---
            V::real_output("tau_X", 10, Some("N"), "Delivered surge force X (body)", |m| m.tau[0]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output("tau_Y", 11, Some("N"), "Delivered sway force Y (body)", |m| m.tau[1]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output("tau_Z", 12, Some("N"), "Delivered heave force Z (body, down positive)", |m| m.tau[2]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output("tau_K", 13, Some("N.m"), "Delivered roll moment K", |m| m.tau[3]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output("tau_M", 14, Some("N.m"), "Delivered pitch moment M", |m| m.tau[4]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output("tau_N", 15, Some("N.m"), "Delivered yaw moment N", |m| m.tau[5]).output_deps(HEALTHS).initial_deps(NONE),
            V::real_output(THRUSTS[0], 16, Some("N"), "Thrust of thruster 1", |m| m.thrusters.thrust[0]).output_deps(Deps::On(&[HEALTH_INPUTS[0]])).initial_deps(NONE),
            V::real_output(THRUSTS[1], 17, Some("N"), "Thrust of thruster 2", |m| m.thrusters.thrust[1]).output_deps(Deps::On(&[HEALTH_INPUTS[1]])).initial_deps(NONE),
            V::real_output(THRUSTS[2], 18, Some("N"), "Thrust of thruster 3", |m| m.thrusters.thrust[2]).output_deps(Deps::On(&[HEALTH_INPUTS[2]])).initial_deps(NONE),
            V::real_output(THRUSTS[3], 19, Some("N"), "Thrust of thruster 4", |m| m.thrusters.thrust[3]).output_deps(Deps::On(&[HEALTH_INPUTS[3]])).initial_deps(NONE),
            V::real_output(THRUSTS[4], 20, Some("N"), "Thrust of thruster 5", |m| m.thrusters.thrust[4]).output_deps(Deps::On(&[HEALTH_INPUTS[4]])).initial_deps(NONE),
            // --- the thrust response ---
            V::real_parameter("T_thrust", 160, Some("s"), "Time constant of every thruster's first-order thrust response", |m| m.thrusters.params.time_constant, |m, v| m.thrusters.params.time_constant = v),
        ],
        (1, 0, 100, "stern, top"),
        (2, 1, 110, "stern, bottom"),
        (3, 2, 120, "stern, port"),
        (4, 3, 130, "stern, starboard"),
        (5, 4, 140, "amidships, heave"),
    );

    /// OSP-IS groups: the commands in, the delivered generalized force out.
    const GROUPS: &'static [Group] = &[
        Group::leaf(Force, "force", &[("tau_X", X), ("tau_Y", Y), ("tau_Z", Z)]),
        Group::leaf(Torque, "torque", &[("tau_K", X), ("tau_M", Y), ("tau_N", Z)]),
        Group::leaf(Force, "force_command", &[("tau_X_cmd", X), ("tau_Z_cmd", Z)]),
        Group::leaf(Torque, "torque_command", &[("tau_M_cmd", Y), ("tau_N_cmd", Z)]),
    ];
}

impl FmuModel for GannetThrustersFmu {
    /// The delivered τ (10..=15) and the thrusts (16..=20): one copy each.
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[
        RealBlock { first_vr: 10, len: 6, get: |m| m.tau.as_slice(), get_mut: |m| m.tau.as_mut_slice() },
        RealBlock { first_vr: 16, len: 5, get: |m| &m.thrusters.thrust, get_mut: |m| &mut m.thrusters.thrust },
    ];

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), ThrustersError> {
        self.thrusters.params.validate()?;
        self.thrusters.reset();
        self.tau = self.thrusters.tau();
        Ok(())
    }

    /// A health set now acts now: a failed thruster stops at once.
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), ThrustersError> {
        crate::thrusters::check_health(&self.health)?;
        self.thrusters.apply_health(&self.health);
        self.tau = self.thrusters.tau();
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _events: &mut Events) -> Result<(), ThrustersError> {
        let cmd = self.commanded();
        self.thrusters.step(h, &cmd, &self.health)?;
        self.tau = self.thrusters.tau();
        Ok(())
    }
}
