//! `GannetPlant` as an FMU model: its variable table and the hooks of the
//! FMI layer. No FFI here; `cdylib/` exports it.
//!
//! Inputs τ and the current are held over each communication step; outputs
//! are the state (η, ν) at the communication point, so they do not depend
//! on the inputs directly (`dependencies=""`).

use crate::params::ParamError;
use crate::plant::StepError;
use crate::{Plant, Vector3, Vector6};
use fmi_export::{Events, FmuModel, RealBlock};
use model_description::osp::{Axis::*, Group, GroupKind::*};
use model_description::{ContinuousState, DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};

/// The plant FMU's data: the plant and the inputs held over the step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct GannetPlantFmu {
    pub plant: Plant,
    /// τ = [X Y Z K M N] (N, N·m).
    pub tau: Vector6,
    /// Earth-fixed current (N, E, D) in m/s.
    pub current: Vector3,
    /// Set at `fmi2ExitInitializationMode`; until then the outputs follow
    /// the initial-state parameters.
    pub initialized: bool,
}

pub use crate::names::*;

/// Why the plant refused a call: a parameter, or a step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    /// A parameter or the initial state the equations cannot use.
    #[error(transparent)]
    Parameter(#[from] ParamError),
    /// A step or a derivative that could not be taken.
    #[error(transparent)]
    Step(#[from] StepError),
}

type V = Variable<GannetPlantFmu>;
const NO_INPUTS: Deps = Deps::On(&[]);

impl Interface for GannetPlantFmu {
    type Error = PlantError;
    const INFO: ModelInfo = ModelInfo {
        model_name: "GannetPlant",
        model_identifier: "GannetPlant",
        description: "Gannet AUV 6-DOF dynamics (Garus & Giergiel, Appendix A): \
                      M nu' + D(nu_r) nu_r + g(eta) = tau, eta' = J(eta) nu, NED, RK4",
        author: "gannet-mrac-fmu contributors",
        version: env!("CARGO_PKG_VERSION"),
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 100.0, step_size: 0.01 },
    };

    #[rustfmt::skip] // one variable a line: the table reads as one
    const VARIABLES: &'static [V] = &[
        // --- inputs: generalized forces and the ocean current ---
        V::real_input("tau_X", 1, Some("N"), "Surge force X (body)", |m| m.tau[0], |m, v| m.tau[0] = v),
        V::real_input("tau_Y", 2, Some("N"), "Sway force Y (body)", |m| m.tau[1], |m, v| m.tau[1] = v),
        V::real_input("tau_Z", 3, Some("N"), "Heave force Z (body, down positive)", |m| m.tau[2], |m, v| m.tau[2] = v),
        V::real_input("tau_K", 4, Some("N.m"), "Roll moment K", |m| m.tau[3], |m, v| m.tau[3] = v),
        V::real_input("tau_M", 5, Some("N.m"), "Pitch moment M", |m| m.tau[4], |m, v| m.tau[4] = v),
        V::real_input("tau_N", 6, Some("N.m"), "Yaw moment N", |m| m.tau[5], |m, v| m.tau[5] = v),
        V::real_input("current_N", 7, Some("m/s"), "Ocean current, north component (earth-fixed)", |m| m.current[0], |m, v| m.current[0] = v),
        V::real_input("current_E", 8, Some("m/s"), "Ocean current, east component (earth-fixed)", |m| m.current[1], |m, v| m.current[1] = v),
        V::real_input("current_D", 9, Some("m/s"), "Ocean current, down component (earth-fixed)", |m| m.current[2], |m, v| m.current[2] = v),
        // --- outputs: eta and nu ---
        V::real_output(ETA[0], 10, Some("m"), "North position (NED)", |m| m.plant.eta[0])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["x0"])),
        V::real_output(ETA[1], 11, Some("m"), "East position (NED)", |m| m.plant.eta[1])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["y0"])),
        V::real_output(ETA[2], 12, Some("m"), "Depth, down positive (NED)", |m| m.plant.eta[2])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["z0"])),
        V::real_output(ETA[3], 13, Some("rad"), "Roll angle", |m| m.plant.eta[3])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["phi0"])),
        V::real_output(ETA[4], 14, Some("rad"), "Pitch angle", |m| m.plant.eta[4])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["theta0"])),
        V::real_output(ETA[5], 15, Some("rad"), "Yaw angle (heading), not wrapped", |m| m.plant.eta[5])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["psi0"])),
        V::real_output(NU[0], 16, Some("m/s"), "Surge velocity (body)", |m| m.plant.nu[0])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["u0"])),
        V::real_output(NU[1], 17, Some("m/s"), "Sway velocity (body)", |m| m.plant.nu[1])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["v0"])),
        V::real_output(NU[2], 18, Some("m/s"), "Heave velocity (body)", |m| m.plant.nu[2])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["w0"])),
        V::real_output(NU[3], 19, Some("rad/s"), "Roll rate", |m| m.plant.nu[3])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["p0"])),
        V::real_output(NU[4], 20, Some("rad/s"), "Pitch rate", |m| m.plant.nu[4])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["q0"])),
        V::real_output(NU[5], 21, Some("rad/s"), "Yaw rate", |m| m.plant.nu[5])
            .output_deps(NO_INPUTS)
            .initial_deps(Deps::On(&["r0"])),
        // --- inertia M (rigid body + added mass), Appendix A ---
        V::real_parameter("m_x", 100, Some("kg"), "Surge mass M11", |m| m.plant.params.mass[0], |m, v| m.plant.params.mass[0] = v),
        V::real_parameter("m_y", 101, Some("kg"), "Sway mass M22", |m| m.plant.params.mass[1], |m, v| m.plant.params.mass[1] = v),
        V::real_parameter("m_z", 102, Some("kg"), "Heave mass M33", |m| m.plant.params.mass[2], |m, v| m.plant.params.mass[2] = v),
        V::real_parameter("m_K", 103, Some("kg.m2"), "Roll inertia M44", |m| m.plant.params.mass[3], |m, v| m.plant.params.mass[3] = v),
        V::real_parameter("m_M", 104, Some("kg.m2"), "Pitch inertia M55", |m| m.plant.params.mass[4], |m, v| m.plant.params.mass[4] = v),
        V::real_parameter("m_N", 105, Some("kg.m2"), "Yaw inertia M66", |m| m.plant.params.mass[5], |m, v| m.plant.params.mass[5] = v),
        // --- linear damping D ---
        V::real_parameter("d_lin_x", 110, Some("kg/s"), "Linear surge damping D11", |m| m.plant.params.d_lin[0], |m, v| m.plant.params.d_lin[0] = v),
        V::real_parameter("d_lin_y", 111, Some("kg/s"), "Linear sway damping D22", |m| m.plant.params.d_lin[1], |m, v| m.plant.params.d_lin[1] = v),
        V::real_parameter("d_lin_z", 112, Some("kg/s"), "Linear heave damping D33", |m| m.plant.params.d_lin[2], |m, v| m.plant.params.d_lin[2] = v),
        V::real_parameter("d_lin_K", 113, Some("kg.m2/s"), "Linear roll damping D44", |m| m.plant.params.d_lin[3], |m, v| m.plant.params.d_lin[3] = v),
        V::real_parameter("d_lin_M", 114, Some("kg.m2/s"), "Linear pitch damping D55", |m| m.plant.params.d_lin[4], |m, v| m.plant.params.d_lin[4] = v),
        V::real_parameter("d_lin_N", 115, Some("kg.m2/s"), "Linear yaw damping D66", |m| m.plant.params.d_lin[5], |m, v| m.plant.params.d_lin[5] = v),
        // --- quadratic damping D_d(nu) = diag(d_quad)|nu| ---
        V::real_parameter("d_quad_x", 120, Some("kg/m"), "Quadratic surge damping (times |u|)", |m| m.plant.params.d_quad[0], |m, v| m.plant.params.d_quad[0] = v),
        V::real_parameter("d_quad_y", 121, Some("kg/m"), "Quadratic sway damping (times |v|)", |m| m.plant.params.d_quad[1], |m, v| m.plant.params.d_quad[1] = v),
        V::real_parameter("d_quad_z", 122, Some("kg/m"), "Quadratic heave damping (times |w|)", |m| m.plant.params.d_quad[2], |m, v| m.plant.params.d_quad[2] = v),
        V::real_parameter("d_quad_K", 123, Some("kg.m2"), "Quadratic roll damping (times |p|)", |m| m.plant.params.d_quad[3], |m, v| m.plant.params.d_quad[3] = v),
        V::real_parameter("d_quad_M", 124, Some("kg.m2"), "Quadratic pitch damping (times |q|)", |m| m.plant.params.d_quad[4], |m, v| m.plant.params.d_quad[4] = v),
        V::real_parameter("d_quad_N", 125, Some("kg.m2"), "Quadratic yaw damping (times |r|)", |m| m.plant.params.d_quad[5], |m, v| m.plant.params.d_quad[5] = v),
        // --- restoring force ---
        V::real_parameter("W_minus_B", 130, Some("N"), "Weight minus buoyancy (negative: buoyant)", |m| m.plant.params.w_minus_b, |m, v| m.plant.params.w_minus_b = v),
        // --- initial state ---
        V::real_parameter("x0", 140, Some("m"), "Initial north position", |m| m.plant.params.eta0[0], |m, v| m.plant.params.eta0[0] = v),
        V::real_parameter("y0", 141, Some("m"), "Initial east position", |m| m.plant.params.eta0[1], |m, v| m.plant.params.eta0[1] = v),
        V::real_parameter("z0", 142, Some("m"), "Initial depth (down positive)", |m| m.plant.params.eta0[2], |m, v| m.plant.params.eta0[2] = v),
        V::real_parameter("phi0", 143, Some("rad"), "Initial roll", |m| m.plant.params.eta0[3], |m, v| m.plant.params.eta0[3] = v),
        V::real_parameter("theta0", 144, Some("rad"), "Initial pitch", |m| m.plant.params.eta0[4], |m, v| m.plant.params.eta0[4] = v),
        V::real_parameter("psi0", 145, Some("rad"), "Initial yaw", |m| m.plant.params.eta0[5], |m, v| m.plant.params.eta0[5] = v),
        V::real_parameter("u0", 146, Some("m/s"), "Initial surge velocity", |m| m.plant.params.nu0[0], |m, v| m.plant.params.nu0[0] = v),
        V::real_parameter("v0", 147, Some("m/s"), "Initial sway velocity", |m| m.plant.params.nu0[1], |m, v| m.plant.params.nu0[1] = v),
        V::real_parameter("w0", 148, Some("m/s"), "Initial heave velocity", |m| m.plant.params.nu0[2], |m, v| m.plant.params.nu0[2] = v),
        V::real_parameter("p0", 149, Some("rad/s"), "Initial roll rate", |m| m.plant.params.nu0[3], |m, v| m.plant.params.nu0[3] = v),
        V::real_parameter("q0", 150, Some("rad/s"), "Initial pitch rate", |m| m.plant.params.nu0[4], |m, v| m.plant.params.nu0[4] = v),
        V::real_parameter("r0", 151, Some("rad/s"), "Initial yaw rate", |m| m.plant.params.nu0[5], |m, v| m.plant.params.nu0[5] = v),
        // --- integration ---
        V::real_parameter("h_max", 160, Some("s"), "Largest internal RK4 step; h_int = H / ceil(H / h_max)", |m| m.plant.params.h_max, |m, v| m.plant.params.h_max = v),
    ];

    /// Model Exchange: the 12 states (eta, nu) in the order of
    /// `Plant::state_vector`, derivatives der(x)..der(r) at 200..211.
    /// Nominals: the mission's scale (tens of metres) for positions, 1 for
    /// angles and linear velocities, 0.1 rad/s for the rates.
    const STATES: &'static [ContinuousState] = &[
        ContinuousState::new(ETA[0], 200, 10.0),
        ContinuousState::new(ETA[1], 201, 10.0),
        ContinuousState::new(ETA[2], 202, 10.0),
        ContinuousState::new(ETA[3], 203, 1.0),
        ContinuousState::new(ETA[4], 204, 1.0),
        ContinuousState::new(ETA[5], 205, 1.0),
        ContinuousState::new(NU[0], 206, 1.0),
        ContinuousState::new(NU[1], 207, 1.0),
        ContinuousState::new(NU[2], 208, 1.0),
        ContinuousState::new(NU[3], 209, 0.1),
        ContinuousState::new(NU[4], 210, 0.1),
        ContinuousState::new(NU[5], 211, 0.1),
    ];

    /// OSP-IS groups: τ and ν as the two mechanical ports of the body (the
    /// force or moment in, the velocity that makes power with it out), η as
    /// displacements, the current as an earth-fixed velocity input. Axes
    /// are the body frame's for τ and ν, NED for η and the current.
    const GROUPS: &'static [Group] = &[
        Group::port(
            LinearMechanicalPort,
            "linear_port",
            &[
                Group::leaf(Force, "force", &[("tau_X", X), ("tau_Y", Y), ("tau_Z", Z)]),
                Group::leaf(LinearVelocity, "linear_velocity", &[(NU[0], X), (NU[1], Y), (NU[2], Z)]),
            ],
        ),
        Group::port(
            AngularMechanicalPort,
            "angular_port",
            &[
                Group::leaf(Torque, "torque", &[("tau_K", X), ("tau_M", Y), ("tau_N", Z)]),
                Group::leaf(AngularVelocity, "angular_velocity", &[(NU[3], X), (NU[4], Y), (NU[5], Z)]),
            ],
        ),
        Group::leaf(LinearDisplacement, "position", &[(ETA[0], X), (ETA[1], Y), (ETA[2], Z)]),
        Group::leaf(AngularDisplacement, "attitude", &[(ETA[3], X), (ETA[4], Y), (ETA[5], Z)]),
        Group::leaf(LinearVelocity, "current", &[("current_N", X), ("current_E", Y), ("current_D", Z)]),
    ];
}

impl FmuModel for GannetPlantFmu {
    /// τ (1..=6), η (10..=15) and ν (16..=21) are vectors: one copy each.
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[
        RealBlock { first_vr: 1, len: 6, get: |m| m.tau.as_slice(), get_mut: |m| m.tau.as_mut_slice() },
        RealBlock { first_vr: 10, len: 6, get: |m| m.plant.eta.as_slice(), get_mut: |m| m.plant.eta.as_mut_slice() },
        RealBlock { first_vr: 16, len: 6, get: |m| m.plant.nu.as_slice(), get_mut: |m| m.plant.nu.as_mut_slice() },
    ];

    fn exit_initialization(&mut self, _start_time: f64) -> Result<(), PlantError> {
        self.plant.params.validate()?;
        self.plant.reset_state();
        self.initialized = true;
        Ok(())
    }

    /// Before initialization ends, the outputs show the initial state that
    /// the parameters set.
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), PlantError> {
        if !self.initialized {
            self.plant.reset_state();
        }
        Ok(())
    }

    fn do_step(&mut self, _t: f64, h: f64, _events: &mut Events) -> Result<(), PlantError> {
        Ok(self.plant.step(h, &self.tau, &self.current)?)
    }

    /// Model Exchange: the states in the order of `STATES` (η, then ν).
    fn continuous_states(&self, x: &mut [f64]) {
        x.copy_from_slice(&self.plant.state_vector());
    }

    fn set_continuous_states(&mut self, x: &[f64]) {
        self.plant.set_state_vector(x);
    }

    fn derivatives(&self, _t: f64, dx: &mut [f64]) -> Result<(), PlantError> {
        let d = self.plant.state_derivative(&self.tau, &self.current)?;
        dx.copy_from_slice(&d);
        Ok(())
    }
}
