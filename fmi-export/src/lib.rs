//! FMI export layer: turns a plain Rust model into an FMU's C entry points.
//!
//! * [`FmuModel`] is what a model implements: its variable table (from
//!   `model-description`), parameter checks, output update and `do_step`.
//!   It is safe Rust and knows nothing of C.
//! * [`instance::Instance`] holds one FMU instance and enforces the calling
//!   sequence; it is safe Rust, shared by every FMI version.
//! * [`fmi2`] and [`fmi3`] are the FMI 2.0 and FMI 3.0 bindings
//!   (Co-Simulation, and Model Exchange for a model with continuous
//!   states): the C types and the [`export_fmi2!`] / [`export_fmi3!`]
//!   macros that a model's `cdylib` crate invokes once each. Every
//!   generated function converts its pointers with [`ffi`] and calls the
//!   instance through the FFI-side [`ffi::Handle`]; together they hold the
//!   only `unsafe` code of the project.

#![deny(unsafe_op_in_unsafe_fn)]

mod error;
#[doc(hidden)]
pub mod ffi;
pub mod fmi2;
pub mod fmi3;
pub mod instance;
mod model;
mod snapshot;
pub use snapshot::Snapshot;
mod uri;

pub use error::{BlockAt, Error};
pub use instance::{DiscreteStates, Kind};
pub use model::{check_real_blocks, Events, FmuModel, RealBlock};
pub use uri::resource_dir_from_uri;

pub use libc;
/// Re-exported so that the export macro can name it from the user's crate.
pub use model_description;
