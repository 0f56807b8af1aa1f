//! The handle behind every `fmi2Component` and `fmi3Instance`: the safe
//! [`Instance`] plus the bookkeeping only C needs — the strings handed out
//! by the last string get, and the FMU states handed out and not yet freed.

use super::{c_text, panic_text, CBool};
use crate::instance::{CallResult, Fail, Instance, Status};
use crate::snapshot::Snapshot;
use crate::FmuModel;
use libc::{c_char, c_void};
use std::ffi::CString;
use std::panic::{catch_unwind, AssertUnwindSafe};

pub struct Handle<M: FmuModel> {
    pub inst: Instance<M>,
    /// The strings returned by the last string get, alive until the next
    /// one or the instance's free, as FMI 2.0 (2.1.7) and 3.0 (2.2.6.2)
    /// require.
    strings: Vec<CString>,
    /// The FMU states handed out and not freed. The master's state handle
    /// is the address of a box's contents; a state argument is matched
    /// against these addresses, so a foreign or freed pointer is refused
    /// and never dereferenced. Freeing the handle frees them all.
    states: Vec<Box<Snapshot<M>>>,
}

impl<M: FmuModel> Handle<M> {
    /// Box an instance for the master.
    pub fn into_raw(inst: Instance<M>) -> *mut c_void {
        Box::into_raw(Box::new(Handle { inst, strings: Vec::new(), states: Vec::new() })).cast()
    }

    /// Run `f` on the handle behind `c` and return the call's status: a
    /// refusal is logged, a panic is contained, logged and moves the
    /// instance to the error phase. A NULL `c` is an error (with no logger
    /// to say why).
    ///
    /// # Safety
    /// `c` is NULL or a pointer from [`Handle::into_raw`] for the same `M`,
    /// not yet given to [`Handle::free`], used by one thread at a time (FMI
    /// 2.0 2.1.3 and FMI 3.0 2.2.2 leave an instance to one thread).
    #[inline]
    pub unsafe fn enter(c: *mut c_void, call: &str, f: impl FnOnce(&mut Self) -> CallResult) -> Status {
        // SAFETY: NULL or a live, unshared Handle<M> by this function's contract.
        let Some(h) = (unsafe { c.cast::<Self>().as_mut() }) else { return Status::Error };
        match catch_unwind(AssertUnwindSafe(|| {
            let r = f(h);
            h.inst.finish(call, r)
        })) {
            Ok(status) => status,
            Err(payload) => {
                h.inst.poison(call, &panic_text(payload));
                Status::Error
            }
        }
    }

    /// Free the handle, its instance and every FMU state it still holds.
    ///
    /// # Safety
    /// As [`Handle::enter`]; `c` is not used again.
    pub unsafe fn free(c: *mut c_void) {
        if c.is_null() {
            return;
        }
        // SAFETY: `c` came from Box::into_raw in `into_raw` and, by this
        // function's contract, is freed once.
        let handle = unsafe { Box::from_raw(c.cast::<Self>()) };
        let _ = catch_unwind(AssertUnwindSafe(move || drop(handle)));
    }

    /// String get: `out` receives pointers that stay valid until the next
    /// string get on this instance or its free.
    pub fn get_strings(&mut self, vrs: &[u32], out: &mut [*const c_char]) -> CallResult {
        let values = self.inst.get_string(vrs)?;
        self.strings = values.iter().map(|s| c_text(s)).collect();
        for (o, s) in out.iter_mut().zip(&self.strings) {
            *o = s.as_ptr();
        }
        Ok(())
    }

    /// Boolean get into the standard's C boolean, up to 64 values a time
    /// through a stack buffer (no allocation).
    pub fn get_booleans<B: CBool>(&mut self, vrs: &[u32], out: &mut [B]) -> CallResult {
        let mut b = [false; 64];
        for (vrs, out) in vrs.chunks(64).zip(out.chunks_mut(64)) {
            let b = &mut b[..vrs.len()];
            self.inst.get_boolean(vrs, b)?;
            for (o, &v) in out.iter_mut().zip(b.iter()) {
                *o = B::from_bool(v);
            }
        }
        Ok(())
    }

    pub fn set_booleans<B: CBool>(&mut self, vrs: &[u32], values: &[B]) -> CallResult {
        let b: Vec<bool> = values.iter().map(|x| x.is_true()).collect();
        self.inst.set_boolean(vrs, &b)
    }

    /// Where the state `p` is in the registry, or why it is refused.
    fn position(&self, p: *mut c_void) -> CallResult<usize> {
        if p.is_null() {
            return Err(Fail::error("FMU state is NULL"));
        }
        let p = p.cast::<Snapshot<M>>().cast_const();
        self.states
            .iter()
            .position(|b| std::ptr::eq(&**b, p))
            .ok_or_else(|| Fail::error("FMU state was not made by this instance (or was already freed)"))
    }

    /// `GetFMUState` / `DeserializeFMUState`: store `snap` in the state the
    /// master's handle names, or hand out a new one if it is NULL.
    fn store(&mut self, handle: &mut *mut c_void, snap: Snapshot<M>) -> CallResult {
        if handle.is_null() {
            let mut b = Box::new(snap);
            *handle = (&mut *b as *mut Snapshot<M>).cast();
            self.states.push(b);
        } else {
            let i = self.position(*handle)?;
            *self.states[i] = snap;
        }
        Ok(())
    }

    pub fn get_state(&mut self, handle: &mut *mut c_void) -> CallResult {
        let snap = self.inst.snapshot();
        self.store(handle, snap)
    }

    pub fn set_state(&mut self, p: *mut c_void) -> CallResult {
        let i = self.position(p)?;
        self.inst.restore(&self.states[i])
    }

    /// `FreeFMUState`: a NULL handle, or a handle to NULL, is a no-op.
    pub fn free_state(&mut self, handle: Option<&mut *mut c_void>) -> CallResult {
        let Some(handle) = handle.filter(|h| !h.is_null()) else { return Ok(()) };
        let i = self.position(*handle)?;
        self.states.swap_remove(i);
        *handle = std::ptr::null_mut();
        Ok(())
    }

    pub fn serialize_state(&self, p: *mut c_void) -> CallResult<Vec<u8>> {
        let i = self.position(p)?;
        self.inst.serialize_state(&self.states[i])
    }

    /// `SerializeFMUState` into the master's buffer of `out.len()` bytes.
    pub fn serialize_state_into(&self, p: *mut c_void, out: &mut [u8]) -> CallResult {
        let data = self.serialize_state(p)?;
        let Some(head) = out.get_mut(..data.len()) else {
            return Err(Fail::error(format!(
                "buffer of {} bytes is smaller than the serialized state ({} bytes)",
                out.len(),
                data.len()
            )));
        };
        head.copy_from_slice(&data);
        Ok(())
    }

    pub fn deserialize_state(&mut self, bytes: &[u8], handle: &mut *mut c_void) -> CallResult {
        let snap = self.inst.deserialize_state(bytes)?;
        self.store(handle, snap)
    }
}

/// FMI 3.0 get/set: every variable is a scalar, so `nValues` must equal
/// `nValueReferences`.
pub fn scalars(n_value_references: usize, n_values: usize) -> CallResult {
    if n_value_references == n_values {
        Ok(())
    } else {
        Err(Fail::error(format!(
            "nValues = {n_values} but nValueReferences = {n_value_references}: every variable is a scalar"
        )))
    }
}
