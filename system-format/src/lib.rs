//! The system file: a TOML file naming FMU instances and their files,
//! parameter values, connections (explicit, and optionally every output to
//! the input of the same name), the experiment (start, stop, step, an
//! optional stop condition), what to record, and events (inputs that
//! change at given times).
//!
//! * [`file`]: the file as serde reads it, every value with its span, and
//!   the types of its own values (an instance's `Interface` and `Solver`,
//!   what makes a time: [`not_a_time`]);
//! * [`experiment`]: start, stop and step, and their one check;
//! * [`resolve`]: names checked against each instance's variables, the one
//!   `connect_by_name` rule, parameter values typed — the
//!   [`Resolved`](resolve::Resolved) system that the engine runs and that
//!   packaging writes as SSP and OSP files;
//! * [`source`]: where a span is (`file:line:column`) and the typed
//!   [`Error`].
//!
//! The crate knows no FMU loader and no model: a caller gives the variables
//! of each instance through [`resolve::Var`].

pub mod experiment;
pub mod file;
pub mod resolve;
pub mod source;
pub mod values;

pub use experiment::{Experiment, ExperimentFault, Field};
pub use file::{not_a_time, InstanceSpec, Interface, Solver, SystemFile};
pub use resolve::{
    did_you_mean, is_due, nearest, resolve, resolve_with, settable, Event, Model, Overrides, Port, Resolved, Var,
};
pub use source::{Error, Location, Source, Unresolved};
pub use values::{value_for, value_from_text, Causality, Value, VarType};
