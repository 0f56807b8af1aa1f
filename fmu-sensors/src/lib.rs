//! What a Gannet-class AUV measures of its true state (docs/sensors.md):
//! a pressure depth sensor, an AHRS with its rate gyros, a DVL with bottom
//! lock, a USBL; each sampled at its own rate, delivered after its
//! latency, held between samples, with white noise, a bias that walks,
//! quantization and dropouts. The same seed gives the same numbers on
//! every platform.
//!
//! The modules form a tree, each using only those above it:
//!
//! * [`names`]: the variable names the rest of the project reads;
//! * [`noise`]: the random streams (ChaCha8) and one channel's error;
//! * [`sampler`]: one sensor's timing (rate, latency, hold, dropout);
//! * [`grade`]: the default figures, from datasheets;
//! * [`params`]: the parameters and their check ([`ParamError`]);
//! * [`sensors`]: the vehicle's sensors on the true state;
//! * [`fmu`]: the FMU variable table and [`SensorsError`] (no FFI: the
//!   `cdylib` crate exports it).
#![forbid(unsafe_code)]

pub mod fmu;
pub mod grade;
pub mod names;
pub mod noise;
pub mod params;
pub mod sampler;
pub mod sensors;

pub use fmu::SensorsError;
pub use grade::Grade;
pub use params::{ParamError, SensorsParams};
pub use sensors::{Sensors, TooManySamples, Truth};
