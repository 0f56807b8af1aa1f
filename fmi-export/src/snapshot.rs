//! FMU state: everything that evolves, captured and (de)serialized.

use crate::instance::Phase;
use serde::{Deserialize, Serialize};

/// A saved FMU state. The GUID guards against restoring a state into
/// another FMU.
#[derive(Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub guid: String,
    pub phase: Phase,
    pub time: f64,
    pub start_time: f64,
    pub outputs_stale: bool,
    pub model: M,
}

impl<M: Serialize + serde::de::DeserializeOwned> Snapshot<M> {
    /// JSON, with floats written and read back exactly (serde_json's
    /// `float_roundtrip`), so a restored state reproduces a run bit for bit.
    pub fn to_bytes(&self) -> Result<Vec<u8>, String> {
        serde_json::to_vec(self).map_err(|e| format!("cannot serialize the FMU state: {e}"))
    }

    pub fn from_bytes(bytes: &[u8], guid: &str) -> Result<Self, String> {
        let s: Self = serde_json::from_slice(bytes)
            .map_err(|e| format!("serialized FMU state is not valid: {e}"))?;
        if s.guid != guid {
            return Err(format!(
                "serialized FMU state belongs to another FMU (GUID {}, expected {guid})",
                s.guid
            ));
        }
        Ok(s)
    }
}
