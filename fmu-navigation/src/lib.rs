//! Gannet's navigation (docs/sensors.md, "The navigation filter"): an
//! extended Kalman filter that fuses the AHRS's attitude, its gyros' rates,
//! the DVL's velocity, the depth and the USBL's fixes into the estimate the
//! autopilot reads, with its standard deviations. A separate FMU, so that
//! users can put their own filter in its place.
//!
//! The modules form a tree, each using only those above it:
//!
//! * [`names`]: the variable names the rest of the project reads;
//! * [`filter`]: the states, the kinematic process and the EKF's steps;
//! * [`params`]: the parameters and their check ([`ParamError`]);
//! * [`navigation`]: the sensors' samples into the filter, latency and all;
//! * [`fmu`]: the FMU variable table and [`NavigationError`] (no FFI: the
//!   `cdylib` crate exports it).
#![forbid(unsafe_code)]

pub mod filter;
pub mod fmu;
pub mod names;
pub mod navigation;
pub mod params;

pub use filter::PitchSingular;
pub use fmu::NavigationError;
pub use navigation::{Measured, Navigation};
pub use params::{NavigationParams, ParamError};
