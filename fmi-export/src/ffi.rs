//! The C-facing helpers that FMI 2.0 and FMI 3.0 share: pointer and array
//! conversion, panic containment, the FMU-state registry, Model Exchange
//! vectors. With `fmi2/abi.rs` and `fmi3/abi.rs` this is the only `unsafe`
//! code of the project; every function returns the version-independent
//! [`Status`], which each binding maps to its own codes.
//!
//! Out of scope, as for every FMU: an instance pointer that this library
//! did not return, or arrays shorter than the counts the master passes.

use crate::instance::{CallResult, Fail, Instance, Status};
use crate::snapshot::Snapshot;
use crate::FmuModel;
use libc::{c_char, c_void, size_t};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// A C string without interior NULs.
pub(crate) fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NULs replaced")
}

pub(crate) fn panic_text(payload: Box<dyn std::any::Any + Send>) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".to_string())
}

/// Read an optional C string.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string.
pub(crate) unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
    if p.is_null() {
        None
    } else {
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        Some(unsafe { CStr::from_ptr(p) }.to_str().unwrap_or("<invalid UTF-8>"))
    }
}

/// A C array as a slice; NULL is accepted only for an empty array.
///
/// # Safety
/// If `n > 0` and `p` is not NULL, `p` points to `n` valid elements.
pub(crate) unsafe fn slice_in<'a, T>(p: *const T, n: size_t, what: &str) -> CallResult<&'a [T]> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(Fail::error(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: non-NULL with `n` elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// A writable C array as a slice; NULL is accepted only for an empty array.
///
/// # Safety
/// If `n > 0` and `p` is not NULL, `p` points to `n` writable elements.
pub(crate) unsafe fn slice_out<'a, T>(p: *mut T, n: size_t, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Fail::error(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: non-NULL with `n` writable elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Write through an optional out-pointer of the master's.
///
/// # Safety
/// `p` is NULL or writable.
pub(crate) unsafe fn put<T>(p: *mut T, v: T, what: &str) -> CallResult {
    // SAFETY: NULL or writable by the caller's contract.
    match unsafe { p.as_mut() } {
        Some(o) => {
            *o = v;
            Ok(())
        }
        None => Err(Fail::error(format!("{what} pointer is NULL"))),
    }
}

/// Run `f` on the instance behind `c`, containing panics.
///
/// # Safety
/// `c` is NULL or an instance returned by this library's instantiate for
/// the same `M` and not yet freed, used by one thread at a time.
pub(crate) unsafe fn with_instance<M: FmuModel>(
    c: *mut c_void,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Status {
    // SAFETY: by this function's contract, `c` is NULL or a live Instance<M>.
    let Some(inst) = (unsafe { (c as *mut Instance<M>).as_mut() }) else {
        return Status::Error; // no instance, so no logger to say why
    };
    match catch_unwind(AssertUnwindSafe(|| {
        let r = f(inst);
        inst.finish(call, r)
    })) {
        Ok(status) => status,
        Err(payload) => {
            inst.poison(call, &panic_text(payload));
            Status::Error
        }
    }
}

/// Box an instance for the master.
pub(crate) fn into_handle<M: FmuModel>(inst: Instance<M>) -> *mut c_void {
    Box::into_raw(Box::new(inst)) as *mut c_void
}

/// # Safety
/// `c` is NULL or an instance from this library for `M`, not yet freed.
pub(crate) unsafe fn free_instance<M: FmuModel>(c: *mut c_void) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `into_handle` and is freed once.
    let inst = unsafe { Box::from_raw(c as *mut Instance<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || {
        for &addr in &inst.live_states {
            // SAFETY: every registered address came from Box::into_raw in
            // `store_state` and leaves the registry when it is freed.
            drop(unsafe { Box::from_raw(addr as *mut Snapshot<M>) });
        }
        drop(inst)
    }));
}

/// # Safety
/// `c` as in [`with_instance`].
pub(crate) unsafe fn simple_call<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| call.to_string());
        f(inst)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// A function the FMU declares it does not support: an error, logged.
///
/// # Safety
/// `c` as in [`with_instance`].
pub(crate) unsafe fn unsupported<M: FmuModel>(c: *mut c_void, call: &'static str, why: &'static str) -> Status {
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, |_| Err(Fail::error(format!("not supported: {why}")))) }
}

/// The category names of `SetDebugLogging`.
///
/// # Safety
/// `categories` holds `n` entries, each NULL or a C string.
pub(crate) unsafe fn category_names(categories: *const *const c_char, n: size_t) -> CallResult<Vec<String>> {
    // SAFETY: `categories` holds `n` C strings.
    let list = unsafe { slice_in(categories, n, "categories") }?;
    let mut names = Vec::with_capacity(list.len());
    for &p in list {
        // SAFETY: each entry is NULL or a C string.
        match unsafe { opt_str(p) } {
            Some(s) => names.push(s.to_string()),
            None => return Err(Fail::error("a category is NULL")),
        }
    }
    Ok(names)
}

/// Numeric getters, reading straight into the master's array.
///
/// # Safety
/// `vr` holds `n` value references and `out` has room for `n` values.
pub(crate) unsafe fn get_into<M: FmuModel, C>(
    c: *mut c_void,
    call: &'static str,
    vr: *const u32,
    n: size_t,
    out: *mut C,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [C]) -> CallResult,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, out) = unsafe { (slice_in(vr, n, "valueReferences")?, slice_out(out, n, "values")?) };
        get(inst, vrs, out)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// Numeric setters, reading the master's array in place.
///
/// # Safety
/// `vr` and `values` hold `n` elements each.
pub(crate) unsafe fn set_from<M: FmuModel, C>(
    c: *mut c_void,
    call: &'static str,
    vr: *const u32,
    n: size_t,
    values: *const C,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[C]) -> CallResult,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, values) = unsafe { (slice_in(vr, n, "valueReferences")?, slice_in(values, n, "values")?) };
        set(inst, vrs, values)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// String getter: the returned pointers stay valid until the next string
/// get on this instance or its free.
///
/// # Safety
/// `vr` holds `n` value references and `out` has room for `n` pointers.
pub(crate) unsafe fn get_strings<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    vr: *const u32,
    n: size_t,
    out: *mut *const c_char,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, out) = unsafe { (slice_in(vr, n, "valueReferences")?, slice_out(out, n, "values")?) };
        let values = inst.get_string(vrs)?;
        inst.string_buffer = values.iter().map(|s| c_text(s)).collect();
        for (o, s) in out.iter_mut().zip(&inst.string_buffer) {
            *o = s.as_ptr();
        }
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// `vr` and `v` hold `n` elements; each string is NULL or a C string.
pub(crate) unsafe fn set_strings<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    vr: *const u32,
    n: size_t,
    v: *const *const c_char,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, ptrs) = unsafe { (slice_in(vr, n, "valueReferences")?, slice_in(v, n, "values")?) };
        let mut values = Vec::with_capacity(ptrs.len());
        for &p in ptrs {
            // SAFETY: each entry is NULL or a C string.
            values.push(unsafe { opt_str(p) }.ok_or_else(|| Fail::error("a string value is NULL"))?);
        }
        inst.set_string(vrs, &values)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

// ---- Model Exchange vectors ----------------------------------------------

/// A vector the FMU fills (states, derivatives, nominals).
///
/// # Safety
/// `p` has room for `n` doubles; `c` as in [`with_instance`].
pub(crate) unsafe fn vector_out<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    p: *mut f64,
    n: size_t,
    f: fn(&mut Instance<M>, &mut [f64]) -> CallResult,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| call.to_string());
        // SAFETY: `n` writable doubles by this function's contract.
        let out = unsafe { slice_out(p, n, "the vector")? };
        f(inst, out)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// A vector the FMU reads (the states).
///
/// # Safety
/// `p` holds `n` doubles; `c` as in [`with_instance`].
pub(crate) unsafe fn vector_in<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    p: *const f64,
    n: size_t,
    f: fn(&mut Instance<M>, &[f64]) -> CallResult,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| call.to_string());
        // SAFETY: `n` doubles by this function's contract.
        let x = unsafe { slice_in(p, n, "the vector")? };
        f(inst, x)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

// ---- FMU state: the same in FMI 2.0 and 3.0 ------------------------------

/// Store a snapshot where the master's state pointer points: overwrite the
/// state it names (one of this instance's), or allocate and register one.
///
/// # Safety
/// `state` is non-NULL and points to a writable state handle.
unsafe fn store_state<M: FmuModel>(inst: &mut Instance<M>, state: *mut *mut c_void, snap: Snapshot<M>) -> CallResult {
    // SAFETY: `state` is non-NULL and writable by this function's contract.
    let current = unsafe { *state };
    if current.is_null() {
        let addr = Box::into_raw(Box::new(snap));
        inst.live_states.push(addr as usize);
        // SAFETY: as above.
        unsafe { *state = addr as *mut c_void };
    } else {
        let existing = own_state::<M>(inst, current)?;
        // SAFETY: a registered state is a live Box<Snapshot<M>> of this instance.
        unsafe { *existing = snap };
    }
    Ok(())
}

/// A state pointer of this instance, or an error: the pointer is checked
/// against the instance's registry before it is ever dereferenced.
fn own_state<M: FmuModel>(inst: &Instance<M>, state: *mut c_void) -> CallResult<*mut Snapshot<M>> {
    if state.is_null() {
        return Err(Fail::error("FMU state is NULL"));
    }
    if !inst.live_states.contains(&(state as usize)) {
        return Err(Fail::error("FMU state was not made by this instance (or was already freed)"));
    }
    Ok(state as *mut Snapshot<M>)
}

/// A registered state of this instance, copied.
fn state_copy<M: FmuModel>(inst: &Instance<M>, state: *mut c_void) -> CallResult<Snapshot<M>> {
    let own = own_state(inst, state)?;
    // SAFETY: a registered state is a live Box<Snapshot<M>> of this instance.
    Ok(unsafe { (*own).clone() })
}

/// # Safety
/// As `fmi2GetFMUstate` / `fmi3GetFMUState`.
pub(crate) unsafe fn get_fmu_state<M: FmuModel>(c: *mut c_void, call: &'static str, state: *mut *mut c_void) -> Status {
    let body = |inst: &mut Instance<M>| {
        if state.is_null() {
            return Err(Fail::error("FMU state pointer is NULL"));
        }
        let snap = inst.snapshot();
        // SAFETY: `state` is non-NULL and writable.
        unsafe { store_state(inst, state, snap) }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2SetFMUstate` / `fmi3SetFMUState`.
pub(crate) unsafe fn set_fmu_state<M: FmuModel>(c: *mut c_void, call: &'static str, state: *mut c_void) -> Status {
    let body = |inst: &mut Instance<M>| {
        let snap = state_copy(inst, state)?;
        inst.restore(&snap)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2FreeFMUstate` / `fmi3FreeFMUState`.
pub(crate) unsafe fn free_fmu_state<M: FmuModel>(c: *mut c_void, call: &'static str, state: *mut *mut c_void) -> Status {
    let body = |inst: &mut Instance<M>| {
        if state.is_null() {
            return Ok(());
        }
        // SAFETY: `state` is non-NULL and points to the master's handle.
        let current = unsafe { *state };
        if current.is_null() {
            return Ok(());
        }
        let own = own_state(inst, current)?;
        inst.live_states.retain(|&a| a != own as usize);
        // SAFETY: the state was registered, so it came from Box::into_raw in
        // `store_state`; it has just left the registry, so it is freed once.
        unsafe {
            drop(Box::from_raw(own));
            *state = std::ptr::null_mut();
        }
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2SerializedFMUstateSize` / `fmi3SerializedFMUStateSize`.
pub(crate) unsafe fn serialized_fmu_state_size<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    state: *mut c_void,
    size: *mut size_t,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        let snap = state_copy::<M>(inst, state)?;
        let n = inst.serialize_state(&snap)?.len();
        // SAFETY: `size` is NULL or writable.
        unsafe { put(size, n, "size") }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2SerializeFMUstate` / `fmi3SerializeFMUState`.
pub(crate) unsafe fn serialize_fmu_state<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    state: *mut c_void,
    bytes: *mut u8,
    size: size_t,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        let snap = state_copy::<M>(inst, state)?;
        let data = inst.serialize_state(&snap)?;
        if data.len() > size {
            return Err(Fail::error(format!(
                "buffer of {size} bytes is smaller than the serialized state ({} bytes)",
                data.len()
            )));
        }
        // SAFETY: the master's buffer holds `size` >= data.len() bytes.
        let out = unsafe { slice_out(bytes, data.len(), "serializedState")? };
        out.copy_from_slice(&data);
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2DeSerializeFMUstate` / `fmi3DeserializeFMUState`.
pub(crate) unsafe fn deserialize_fmu_state<M: FmuModel>(
    c: *mut c_void,
    call: &'static str,
    bytes: *const u8,
    size: size_t,
    state: *mut *mut c_void,
) -> Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the master's buffer holds `size` bytes.
        let data = unsafe { slice_in(bytes, size, "serializedState")? };
        if state.is_null() {
            return Err(Fail::error("FMU state pointer is NULL"));
        }
        let snap = inst.deserialize_state(data)?;
        // SAFETY: `state` is non-NULL and writable.
        unsafe { store_state(inst, state, snap) }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}
