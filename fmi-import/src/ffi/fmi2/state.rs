//! FMI 2.0's FMU state: get, set, free, and (de)serialize. Each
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

    /// `fmi2GetFMUstate`: a copy of the instance's state.
    pub fn get_fmu_state(&mut self) -> CallResult<FmuState> {
        self.has("fmi2GetFMUstate")?;
        let mut p: b::fmi2FMUstate = std::ptr::null_mut();
        call!(self, fmi2GetFMUstate(&mut p); "FMUstate={p:p}")?;
        Ok(FmuState { ptr: p, owner: self.c })
    }

    /// `fmi2SetFMUstate`: the instance back in `state`.
    pub fn set_fmu_state(&mut self, state: &FmuState) -> CallResult {
        self.has("fmi2SetFMUstate")?;
        self.own("fmi2SetFMUstate", state)?;
        call!(self, fmi2SetFMUstate(state.ptr); "FMUstate={:p}", state.ptr)
    }

    /// `fmi2FreeFMUstate`.
    pub fn free_fmu_state(&mut self, state: FmuState) -> CallResult {
        self.has("fmi2FreeFMUstate")?;
        self.own("fmi2FreeFMUstate", &state)?;
        let mut p = state.ptr;
        call!(self, fmi2FreeFMUstate(&mut p); "FMUstate={:p}", state.ptr)
    }

    /// `fmi2SerializedFMUstateSize` then `fmi2SerializeFMUstate`: the
    /// state's bytes, as the FMU writes them.
    pub fn serialize_fmu_state(&mut self, state: &FmuState) -> CallResult<Vec<u8>> {
        self.has("fmi2SerializedFMUstateSize")?;
        self.has("fmi2SerializeFMUstate")?;
        self.own("fmi2SerializeFMUstate", state)?;
        let mut size = 0usize;
        call!(self, fmi2SerializedFMUstateSize(state.ptr, &mut size); "FMUstate={:p}, size={size}", state.ptr)?;
        let mut bytes = vec![0u8; size];
        call!(
            self,
            fmi2SerializeFMUstate(state.ptr, bytes.as_mut_ptr().cast::<b::fmi2Byte>(), bytes.len());
            "FMUstate={:p}, size={size}",
            state.ptr
        )?;
        Ok(bytes)
    }

    /// `fmi2DeSerializeFMUstate`: a state of this instance from `bytes`.
    pub fn deserialize_fmu_state(&mut self, bytes: &[u8]) -> CallResult<FmuState> {
        self.has("fmi2DeSerializeFMUstate")?;
        let mut p: b::fmi2FMUstate = std::ptr::null_mut();
        call!(
            self,
            fmi2DeSerializeFMUstate(bytes.as_ptr().cast::<b::fmi2Byte>(), bytes.len(), &mut p);
            "size={}, FMUstate={p:p}",
            bytes.len()
        )?;
        Ok(FmuState { ptr: p, owner: self.c })
    }
}
