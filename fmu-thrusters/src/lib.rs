//! Gannet's propulsion: five thrusters, four in the stern for surge, pitch
//! and yaw and one amidships for heave (the seed paper, section 2), between
//! the autopilot's commanded τ and the plant's τ. `docs/thrusters.md` gives
//! the geometry (an assumption: the paper gives none) and the allocation.
//!
//! * [`names`]: the variable names the rest of the project reads;
//! * [`params`]: where each thruster sits and points, its limit and
//!   weight, the thrust's time constant, and their check ([`ParamError`]);
//! * [`geometry`]: the configuration matrix B (τ = B T);
//! * [`allocation`]: thrusts for a commanded τ over the healthy thrusters,
//!   within their limits (weighted pseudo-inverse, then a box-constrained
//!   least-squares search when one saturates);
//! * [`thrusters`]: the thrusters' state (first-order thrust) and its step;
//! * [`fmu`]: the FMU variable table and [`ThrustersError`] (no FFI: the
//!   `cdylib` crate exports it).
//!
//! Body frame: x forward, y starboard, z down.
#![forbid(unsafe_code)]

pub mod allocation;
pub mod fmu;
pub mod geometry;
pub mod names;
pub mod params;
pub mod thrusters;

/// How many thrusters Gannet has.
pub const N: usize = 5;

/// τ = [X Y Z K M N].
pub type Vector6 = nalgebra::Vector6<f64>;
/// The configuration matrix: column i is the τ of one newton of thruster i.
pub type Configuration = nalgebra::SMatrix<f64, 6, N>;

pub use fmu::ThrustersError;
pub use params::{ParamError, ThrustersParams};
pub use thrusters::{HealthOutOfRange, Thrusters};
