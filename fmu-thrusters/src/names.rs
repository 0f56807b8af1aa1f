//! The names of the thrusters' variables that the rest of the project
//! reads (the master's summary and thrust figure): each is spelled here
//! once; `fmu.rs` builds its table from these constants (and re-exports
//! them).

use crate::N;

/// The thrust outputs, by thruster.
pub const THRUSTS: [&str; N] = ["thrust_1", "thrust_2", "thrust_3", "thrust_4", "thrust_5"];
/// The health inputs, by thruster.
pub const HEALTH_INPUTS: [&str; N] = ["health_1", "health_2", "health_3", "health_4", "health_5"];
/// The limits (parameters), by thruster: the thrust figure draws ±T_max_i.
pub const T_MAX: [&str; N] = ["T_max_1", "T_max_2", "T_max_3", "T_max_4", "T_max_5"];
