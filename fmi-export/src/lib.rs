//! FMI export layer: turns a plain Rust model into an FMU's C entry points.
//!
//! * [`FmuModel`] is what a model implements: its variable table (from
//!   `model-description`), parameter checks, output update and `do_step`.
//!   It is safe Rust and knows nothing of C.
//! * [`instance::Instance`] holds one FMU instance and enforces the calling
//!   sequence; it is safe Rust, shared by every FMI version.
//! * [`fmi2`] is the FMI 2.0 Co-Simulation binding: the C types, the only
//!   `unsafe` code of the project, and the [`export_fmi2!`] macro that a
//!   model's `cdylib` crate invokes once.
//!
//! FMI 3.0 and Model Exchange bindings are meant to sit beside `fmi2` over
//! the same `Instance` and trait.

#![deny(unsafe_op_in_unsafe_fn)]

pub mod fmi2;
pub mod instance;
mod model;
mod snapshot;
pub use snapshot::Snapshot;
mod uri;

pub use model::{Events, FmuModel};
pub use uri::resource_dir_from_uri;

/// Re-exported so that the export macro can name it from the user's crate.
pub use model_description;
pub use libc;
