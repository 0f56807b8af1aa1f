//! A state an instance saved (`GetFMUstate`, `DeSerializeFMUstate`): the
//! FMU's own copy, given back only to the instance that made it and freed
//! by `FreeFMUstate` on it. The state functions are optional in both
//! standards: an instance whose binary lacks one refuses the call by name,
//! before anything is called.

use super::{CallError, Status};
use std::ffi::c_void;

/// A state of one instance (a pointer the FMU owns; neither `Send` nor
/// `Sync`, as the instance).
#[derive(Debug)]
pub struct FmuState {
    pub(super) ptr: *mut c_void,
    /// The instance that made it.
    pub(super) owner: *mut c_void,
}

/// The error of a state function the binary does not export.
pub(super) fn not_exported(call: &'static str) -> CallError {
    CallError {
        call,
        status: Status::Error,
        reason: Some("the FMU's binary does not export it (the FMU state functions are optional)".to_string()),
    }
}

/// The error of a state given to an instance that did not make it.
pub(super) fn not_its_own(call: &'static str) -> CallError {
    CallError { call, status: Status::Error, reason: Some("the FMU state was made by another instance".to_string()) }
}
