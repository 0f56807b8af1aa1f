//! FMI 3.0's FMU state: get, set, free, and (de)serialize. Each
//! function is optional: it is looked for before it is called. The
//! module's safety argument is in [`crate::ffi`]; a state handle is the
//! FMU's own pointer, given back only to the instance that made it.

use super::super::fmu_state::{not_exported, not_its_own};
use super::{b, check, CallResult, FmuState, Instance};

impl Instance {
    /// Refuse `call` unless the binary exports it.
    fn has(&self, call: &'static str) -> CallResult {
        if self.lib.exports(call) {
            Ok(())
        } else {
            Err(not_exported(call))
        }
    }

    /// Refuse a state this instance did not make.
    fn own(&self, call: &'static str, state: &FmuState) -> CallResult {
        if state.owner == self.c {
            Ok(())
        } else {
            Err(not_its_own(call))
        }
    }

    /// `fmi3GetFMUState`: a copy of the instance's state.
    pub fn get_fmu_state(&mut self) -> CallResult<FmuState> {
        self.has("fmi3GetFMUState")?;
        let mut p: b::fmi3FMUState = std::ptr::null_mut();
        call!(self, fmi3GetFMUState(&mut p); "FMUState={p:p}")?;
        Ok(FmuState { ptr: p, owner: self.c })
    }

    /// `fmi3SetFMUState`: the instance back in `state`.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> CallResult {
        self.has("fmi3SetFMUState")?;
        self.own("fmi3SetFMUState", state)?;
        call!(self, fmi3SetFMUState(state.ptr); "FMUState={:p}", state.ptr)
    }

    /// `fmi3FreeFMUState`.
    pub fn free_fmu_state(&mut self, state: FmuState) -> CallResult {
        self.has("fmi3FreeFMUState")?;
        self.own("fmi3FreeFMUState", &state)?;
        let mut p = state.ptr;
        call!(self, fmi3FreeFMUState(&mut p); "FMUState={:p}", state.ptr)
    }

    /// `fmi3SerializedFMUStateSize` then `fmi3SerializeFMUState`: the
    /// state's bytes, as the FMU writes them.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> CallResult<Vec<u8>> {
        self.has("fmi3SerializedFMUStateSize")?;
        self.has("fmi3SerializeFMUState")?;
        self.own("fmi3SerializeFMUState", state)?;
        let mut size = 0usize;
        call!(self, fmi3SerializedFMUStateSize(state.ptr, &mut size); "FMUState={:p}, size={size}", state.ptr)?;
        let mut bytes = vec![0u8; size];
        call!(
            self,
            fmi3SerializeFMUState(state.ptr, bytes.as_mut_ptr(), bytes.len());
            "FMUState={:p}, size={size}",
            state.ptr
        )?;
        Ok(bytes)
    }

    /// `fmi3DeserializeFMUState`: a state of this instance from `bytes`.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> CallResult<FmuState> {
        self.has("fmi3DeserializeFMUState")?;
        let mut p: b::fmi3FMUState = std::ptr::null_mut();
        call!(
            self,
            fmi3DeserializeFMUState(bytes.as_ptr(), bytes.len(), &mut p);
            "size={}, FMUState={p:p}",
            bytes.len()
        )?;
        Ok(FmuState { ptr: p, owner: self.c })
    }
}
