//! One FMU instance: the calling sequence, the table-driven get/set, FMU
//! state. Safe Rust, shared by every FMI version binding; a binding only
//! converts C arguments and maps [`Status`].
//!
//! Policy: a call that is refused (wrong phase, unknown value reference,
//! non-finite value, bad argument) returns an error status, logs why and
//! changes nothing, so the master may correct it and go on. A model failure
//! (a step that cannot be integrated, a panic) moves the instance to
//! [`Phase::Error`], from which only getters, FMU state restore, reset and
//! free are accepted.

//!
//! One file per job: [`calls`] holds the table of the calls allowed in each
//! phase (and of the variables settable in each), `lifecycle` the calls
//! that move between phases, `variables` the typed get/set, `model_exchange`
//! the continuous-state calls, `state` the FMU state, `slots` the typed
//! index of the variable table.

mod calls;
mod lifecycle;
mod model_exchange;
mod slots;
mod state;
mod variables;

pub use calls::Call;

use crate::model::FmuModel;
use model_description::LOG_CATEGORIES;
use serde::{Deserialize, Serialize};
use slots::Slots;
use std::path::PathBuf;

/// Where in the calling sequence an instance is: the FMI 2.0 and 3.0 state
/// machines of Co-Simulation (`StepMode`) and Model Exchange (`EventMode`,
/// `ContinuousTimeMode`), which share every other phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

/// What `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates` report. The
/// models have no discrete states and no events, so every flag is false.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DiscreteStates {
    pub need_update: bool,
    pub terminate: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

/// Outcome of a call, independent of the FMI version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Receives log messages; the binding forwards them to the master's logger.
pub trait LogSink {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// A refused or failed call: the status to return and why (the message
/// the instance logs).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct Fail {
    pub status: Status,
    pub message: String,
}

impl Fail {
    pub fn error(message: impl Into<String>) -> Self {
        Fail { status: Status::Error, message: message.into() }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Fail { status: Status::Discard, message: message.into() }
    }
}

/// The export layer's own error as a refused call: `Error`, its text the
/// reason.
impl From<crate::Error> for Fail {
    fn from(e: crate::Error) -> Self {
        Fail::error(e.to_string())
    }
}

pub type CallResult<T = ()> = Result<T, Fail>;

pub struct Instance<M: FmuModel> {
    name: String,
    kind: Kind,
    /// FMI 3.0 serves the independent variable `time` at this reference.
    time_vr: Option<u32>,
    guid: String,
    sink: Box<dyn LogSink>,
    logging_on: bool,
    categories: Vec<bool>,
    phase: Phase,
    start_time: f64,
    time: f64,
    model: M,
    outputs_stale: bool,
    slots: Slots<M>,
    resource_dir: Option<PathBuf>,
}

impl<M: FmuModel> Instance<M> {
    pub fn new(
        name: &str,
        guid: String,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_dir: Option<PathBuf>,
    ) -> Self {
        let slots = Slots::new(M::VARIABLES, M::REAL_BLOCKS);
        Instance {
            name: name.to_string(),
            kind: Kind::CoSimulation,
            time_vr: None,
            guid,
            sink,
            logging_on,
            categories: vec![true; LOG_CATEGORIES.len()],
            phase: Phase::Instantiated,
            start_time: 0.0,
            time: 0.0,
            model: M::default(),
            outputs_stale: true,
            slots,
            resource_dir,
        }
    }

    /// Make this a Model Exchange instance (the binding checked that the
    /// model has continuous states).
    pub fn model_exchange(mut self) -> Self {
        self.kind = Kind::ModelExchange;
        self
    }

    /// Serve the independent variable `time` at value reference `vr`
    /// (FMI 3.0 declares it).
    pub fn with_time_variable(mut self, vr: u32) -> Self {
        self.time_vr = Some(vr);
        self
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn kind(&self) -> Kind {
        self.kind
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn model(&self) -> &M {
        &self.model
    }
    pub fn resource_dir(&self) -> Option<&std::path::Path> {
        self.resource_dir.as_deref()
    }

    fn category_on(&self, category: &str) -> bool {
        LOG_CATEGORIES.iter().position(|(c, _)| *c == category).is_some_and(|i| self.categories[i])
    }

    /// Errors and warnings always reach the master's logger; debug
    /// categories only while logging is on and the category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let always = status >= Status::Warning;
        if always || (self.logging_on && self.category_on(category)) {
            self.sink.log(status, category, message);
        }
    }

    /// Log a call under `logCalls`; the text is built only when enabled.
    pub fn trace_call(&self, text: impl FnOnce() -> String) {
        if self.logging_on && self.category_on("logCalls") {
            self.sink.log(Status::Ok, "logCalls", &text());
        }
    }

    /// Turn a call's result into its status, logging the reason of a failure.
    #[inline]
    pub fn finish<T>(&self, call: &str, result: CallResult<T>) -> Status {
        match result {
            Ok(_) => Status::Ok,
            Err(f) => self.report(call, f),
        }
    }

    #[cold]
    fn report(&self, call: &str, f: Fail) -> Status {
        let category = if f.status >= Status::Error { "logStatusError" } else { "logStatusWarning" };
        self.log(f.status, category, &format!("{call}: {}", f.message));
        f.status
    }

    /// A panic was caught at the ABI boundary: the model may be corrupt.
    pub fn poison(&mut self, call: &str, what: &str) {
        self.phase = Phase::Error;
        self.log(Status::Error, "logStatusError", &format!("{call}: internal error (panic): {what}"));
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> CallResult {
        if categories.is_empty() {
            self.logging_on = on;
            self.categories.iter_mut().for_each(|c| *c = on);
            return Ok(());
        }
        let mut idx = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(Fail::error(format!("unknown log category `{c}` (known: {})", known.join(", "))));
                }
            }
        }
        for i in idx {
            self.categories[i] = on;
        }
        if on {
            self.logging_on = true;
        }
        Ok(())
    }
}
