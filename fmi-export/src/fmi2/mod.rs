//! FMI 2.0 binding: Co-Simulation, and Model Exchange for a model with
//! continuous states.
//!
//! [`export_fmi2!`](crate::export_fmi2) defines every function of the FMI 2.0
//! API (common, Co-Simulation, Model Exchange) as `#[no_mangle] extern "C"`, each a single
//! call into [`abi`], which converts the C arguments, catches panics and
//! calls the safe [`Instance`](crate::instance::Instance).

pub mod abi;
mod export;
pub mod types;

use crate::instance::Status;
use types::*;

/// What this binding declares in the model description.
pub const CAPABILITIES: model_description::fmi2::Capabilities = model_description::fmi2::Capabilities {
    can_get_and_set_fmu_state: true,
    can_serialize_fmu_state: true,
};

pub(crate) fn status_code(s: Status) -> Fmi2Status {
    match s {
        Status::Ok => FMI2_OK,
        Status::Warning => FMI2_WARNING,
        Status::Discard => FMI2_DISCARD,
        Status::Error => FMI2_ERROR,
        Status::Fatal => FMI2_FATAL,
    }
}
