//! One source of truth for an FMU's interface.
//!
//! A model declares its variables once, as a `const` table of [`Variable`]s
//! that carry both what the XML says (name, value reference, causality,
//! variability, initial, unit, description, dependencies) and how the code
//! reaches the value (a getter and an optional setter on the model struct).
//! The FMI layer serves `fmi2Get*`/`fmi2Set*` from that table, and
//! [`fmi2::model_description_xml`] writes `modelDescription.xml` from it, so
//! the two can never disagree. Start values are read from the model's
//! `Default`, through the same getters.
//!
//! [`fmi3::model_description_xml`] writes the FMI 3.0 one from the same
//! table, with the same names and value references.
//!
//! [`read`] is the other direction, for any FMU: a model description
//! parsed, checked against the official schemas and read, FMI 2.0 or 3.0.
//!
//! This crate knows nothing of C, pointers or AUVs.

mod error;
pub mod fmi2;
pub mod fmi3;
mod guid;
pub mod osp;
pub mod read;
mod shared;
mod state;
mod table;
pub mod units;
mod variable;
mod xml;

pub use error::Error;
pub use guid::{guid, interface_text};
pub use state::{state_of_row, ContinuousState};
pub use table::{check_table, StateFault, TableError, VariableFault};
pub use variable::{Access, Causality, Deps, Initial, Variability, Variable, VariableType};
pub use xml::xml_document;

/// What the FMI layer can do, in either standard: the XML declares it
/// (FMI 2.0's and 3.0's attributes of the same names) and the layer keeps
/// it.
#[derive(Debug, Clone, Copy)]
pub struct Capabilities {
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
}

/// What an FMU says about itself besides its variables.
#[derive(Debug, Clone, Copy)]
pub struct ModelInfo {
    /// `modelName`, e.g. "GannetPlant".
    pub model_name: &'static str,
    /// `modelIdentifier`: the shared library's file name without extension.
    pub model_identifier: &'static str,
    pub description: &'static str,
    pub author: &'static str,
    /// Version of the model (usually the crate version).
    pub version: &'static str,
    pub default_experiment: DefaultExperiment,
}

impl ModelInfo {
    /// A model named `name` (also its identifier) with no description,
    /// version "0", and a default experiment of 1 s in steps of 0.1 s: for
    /// test models.
    pub const fn named(name: &'static str) -> ModelInfo {
        ModelInfo {
            model_name: name,
            model_identifier: name,
            description: "",
            author: "",
            version: "0",
            default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
        }
    }
}

/// `DefaultExperiment` of the model description.
#[derive(Debug, Clone, Copy)]
pub struct DefaultExperiment {
    pub start_time: f64,
    pub stop_time: f64,
    pub step_size: f64,
}

/// Log categories that the FMI layer understands (`fmi2SetDebugLogging`).
/// They live here because both the XML and the layer need them.
pub const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusError", "Errors: a call was refused or the model failed"),
    ("logStatusWarning", "Warnings: a call succeeded but something is off"),
    ("logEvents", "Model events such as a way-point switch"),
    ("logCalls", "Every FMI call the instance receives (verbose)"),
];

/// Implemented by every model that is exported as an FMU: its identity and
/// its variable table. `Default` gives the start values.
pub trait Interface: Default + Sized + 'static {
    /// Why the model refuses a value or a call: its own typed error, whose
    /// `Display` is the reason the FMI layer logs. A String variable's
    /// setter returns it; the FMI layer's calls too (`FmuModel`).
    type Error: std::fmt::Display;
    const INFO: ModelInfo;
    const VARIABLES: &'static [Variable<Self>];
    /// Continuous-time states, for Model Exchange; none by default (the
    /// model is then Co-Simulation only).
    const STATES: &'static [ContinuousState] = &[];
    /// Typed variable groups of the OSP Interface Specification, written
    /// as `<modelName>_OspModelDescription.xml`; none by default.
    const GROUPS: &'static [osp::Group] = &[];
}

/// The value reference of the independent variable `time` in FMI 3.0; no
/// table variable may use it.
pub const TIME_VALUE_REFERENCE: u32 = 0;
