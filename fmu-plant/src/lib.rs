//! The Gannet AUV: 6-DOF dynamics of the seed paper (eq. 2, Appendix A),
//! made precise in `docs/model.md`.
//!
//! * [`names`]: the variable names the rest of the project reads;
//! * [`params`]: every number of Appendix A, W−B, the initial state, h_max,
//!   and their check ([`ParamError`]);
//! * [`kinematics`]: J(η) = diag(R(Θ), T(Θ)), zyx Euler angles;
//! * [`dynamics`]: M ν̇ + D(ν_r) ν_r + g(η) = τ (C(ν) = 0);
//! * [`plant`]: the state (η, ν) and the RK4 step over a communication step;
//! * [`fmu`]: the FMU variable table and [`PlantError`] (no FFI: the
//!   `cdylib` crate exports it).
//!
//! Frames: NED earth frame, body x forward, y starboard, z down.
#![forbid(unsafe_code)]

pub mod dynamics;
pub mod fmu;
pub mod kinematics;
pub mod names;
pub mod params;
pub mod plant;

pub use fmu::PlantError;
pub use params::{ParamError, PlantParams};
pub use plant::{Plant, StepError};

/// 6-vectors of the paper: η = [x y z φ θ ψ], ν = [u v w p q r], τ = [X Y Z K M N].
pub type Vector6 = nalgebra::Vector6<f64>;
pub type Vector3 = nalgebra::Vector3<f64>;
