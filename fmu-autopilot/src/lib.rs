//! The paper's autopilot: way-point guidance with LSPB references and three
//! independent Model Reference Adaptive Controllers (surge, heave, yaw),
//! made precise in `docs/model.md`.
//!
//! The modules form a tree; each uses only those listed above it:
//!
//! * [`dof`]: what one DOF's parts share: p̂'s layout, the gains, the
//!   controller's output at a sampling instant;
//! * [`names`]: the variable names the rest of the project reads;
//! * [`lspb`]: linear segment with parabolic blends (paper eq. 7);
//! * [`waypoints`]: the `"x,y,z; x,y,z; ..."` mission string;
//! * [`estimation`]: the adaptation laws (eq. 5, composite, concurrent
//!   learning), the regressor options and the projection;
//! * [`control`]: one adaptive controller per DOF (eq. 4, 5);
//! * [`params`]: gains, initial estimates, guidance numbers (Appendix A),
//!   and their check ([`ParamError`]);
//! * [`guidance`]: turn-then-translate segments, line of sight, switching;
//! * [`autopilot`]: guidance and control together, sampled at t_k;
//! * [`fmu`]: the FMU variable table and [`AutopilotError`] (no FFI:
//!   `cdylib/` exports it).
#![forbid(unsafe_code)]

pub mod autopilot;
pub mod control;
pub mod dof;
pub mod estimation;
pub mod fmu;
pub mod guidance;
pub mod lspb;
pub mod names;
pub mod params;
pub mod waypoints;

pub use autopilot::{Autopilot, Command, Measurement};
pub use fmu::AutopilotError;
pub use params::{AutopilotParams, ParamError};

pub type Vector3 = nalgebra::Vector3<f64>;
pub type Vector6 = nalgebra::Vector6<f64>;
