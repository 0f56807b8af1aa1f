//! The co-simulation engine: loads `.fmu` files with the `fmi` crate,
//! connects them as a system file says and steps them at a fixed
//! communication step. It knows no model and names no variable of one;
//! the application (`master/`, binary `gannet-master`) adds the mission
//! summary, the plots and the campaigns.
//!
//! * [`system`]: a system file (read and resolved by the `system_format`
//!   crate, as packaging reads it) with its FMUs loaded;
//! * [`fmu`]: one FMU instance, variables by name (Co-Simulation, or Model
//!   Exchange integrated here);
//! * [`schedule`]: the order of the transfers (feedthrough, algebraic loops);
//! * [`stepping`]: the one stepping loop, for a system and for one FMU
//!   alone ([`run_with`], and [`run`] keeping the rows in memory), with its
//!   one way out;
//! * [`Experiment`]: start, stop and step, and their one check;
//! * [`record`]: where the rows go ([`record::Recorder`]): `results.csv` as
//!   the run goes, the trace in memory, or nothing;
//! * [`capture`]: the FMUs' log messages, per thread;
//! * [`Error`]: what failed and where, typed.

pub mod capture;
mod error;
pub mod exchange;
pub mod fmu;
pub mod record;
pub mod schedule;
pub use system_format::source;
pub mod stepping;
pub mod system;

pub use error::{Error, Result, ValueFault};
pub use stepping::{columns, run, run_with, start, Clock, Ended, EndedBy, Outcome, Started, Stimulus, INTERRUPTED};
pub use system::{Experiment, ExperimentFault, Field, Restore, States};
