//! The engine's errors, typed: what failed and where. The application
//! formats them (`Display` is the message a user reads) and may match on
//! the kind; every message names the file, line, instance or call at fault.

use crate::fmu::{IntegrationError, Value};
use std::path::PathBuf;
use system_format::Location;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The system file: unreadable, malformed, or a name that does not
    /// resolve (with its line and column).
    #[error(transparent)]
    System(#[from] system_format::Error),
    /// An instance of the system file whose FMU could not be loaded.
    #[error("{at}: instance `{instance}`: {error}")]
    Instance { at: Location, instance: String, error: Box<Error> },
    /// An FMU archive that cannot be used as it is.
    #[error("{}: {reason}", path.display())]
    Archive { path: PathBuf, reason: String },
    /// An FMI call that failed, with the FMU's own logged reason.
    #[error("{instance} ({}): {call} {what}failed: {reason}", path.display())]
    Call { instance: String, path: PathBuf, call: String, what: String, reason: String },
    /// A parameter the FMU refused, with where it was given (the system
    /// file's line and column, or the command-line argument).
    #[error("{origin}: {error}")]
    Given { origin: String, error: Box<Error> },
    /// A value that does not fit the variable it is set to.
    #[error("{instance}.{variable} {fault}")]
    Value { instance: String, variable: String, fault: ValueFault },
    /// The master's integrator for a Model Exchange FMU. (The stepping
    /// loop reports its failures as a `Call` of "the master's integrator",
    /// the form fmi-import's calls take; this is the error as such.)
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// An experiment (start, stop, step) that cannot be run.
    #[error("{}: {} = {fault}", path.display(), match fault.field {
        crate::system::Field::Start => "start_time",
        crate::system::Field::Stop => "stop_time",
        crate::system::Field::Step => "step",
    })]
    Experiment { path: PathBuf, fault: crate::system::ExperimentFault },
    /// Connections the engine cannot order or transfer.
    #[error("{0}")]
    Schedule(String),
    /// Writing the results. The I/O error is part of the message, not a
    /// source, so that a chain of causes prints it once.
    #[error("{}: {what}: {cause}", path.display())]
    Results { path: PathBuf, what: &'static str, cause: std::io::Error },
    /// Ctrl-C: the rows up to `t` are kept.
    #[error("interrupted (Ctrl-C) at t = {t} s")]
    Interrupted { t: f64 },
}

/// Why a value does not fit the variable it is set to.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ValueFault {
    /// A scalar (or an array's element) the variable's type cannot hold.
    #[error("the value {0} does not fit")]
    DoesNotFit(Value),
    /// Another number of values than the variable's elements.
    #[error("has {elements} elements; {given} values were given")]
    Elements { elements: usize, given: usize },
}

pub type Result<T, E = Error> = std::result::Result<T, E>;
