//! The C side of FMI 2.0: argument conversion, panic containment and the
//! master's logger. This is the only module of the project with `unsafe`.
//!
//! Every function here is called from the `extern "C"` functions that
//! [`export_fmi2!`](crate::export_fmi2) generates. Each one runs the safe
//! [`Instance`] call inside `catch_unwind`, so a panic becomes `fmi2Error`
//! with a logged reason and never unwinds into the master.
//!
//! Out of scope, as for every FMU: a component pointer that this library
//! did not return, or arrays shorter than the counts the master passes.

use super::status_code;
use super::types::*;
use crate::instance::{CallResult, Fail, Instance, LogSink, Status};
use crate::snapshot::Snapshot;
use crate::FmuModel;
use libc::{c_char, size_t};
use std::ffi::{CStr, CString};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// Forwards log messages to the master's `fmi2CallbackLogger`.
struct CLogger {
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    instance_name: CString,
}

/// A C string without interior NULs; the message of a printf-style logger
/// additionally has every `%` doubled.
fn c_text(s: &str) -> CString {
    CString::new(s.replace('\0', " ")).expect("NULs replaced")
}

impl LogSink for CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let category = c_text(category);
        let message = c_text(&message.replace('%', "%%"));
        // SAFETY: `logger` and `env` are what the master passed to
        // fmi2Instantiate for this instance; the strings are valid C strings
        // that outlive the call; the message has no conversion specifiers
        // left, so no variadic argument is read.
        unsafe {
            logger(
                self.env,
                self.instance_name.as_ptr(),
                status_code(status),
                category.as_ptr(),
                message.as_ptr(),
            )
        }
    }
}

fn panic_text(payload: Box<dyn std::any::Any + Send>) -> String {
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
unsafe fn opt_str<'a>(p: *const c_char) -> Option<&'a str> {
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
unsafe fn slice_in<'a, T>(p: *const T, n: size_t, what: &str) -> CallResult<&'a [T]> {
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
unsafe fn slice_out<'a, T>(p: *mut T, n: size_t, what: &str) -> CallResult<&'a mut [T]> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(Fail::error(format!("{what} is NULL but its length is {n}")))
    } else {
        // SAFETY: non-NULL with `n` writable elements by the caller's contract.
        Ok(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

/// Run `f` on the instance behind `c`, containing panics.
///
/// # Safety
/// `c` is NULL or a component returned by [`instantiate`] for the same `M`
/// and not yet freed, used by one thread at a time.
unsafe fn with_instance<M: FmuModel>(
    c: Fmi2Component,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Fmi2Status {
    // SAFETY: by this function's contract, `c` is NULL or a live Instance<M>.
    let Some(inst) = (unsafe { (c as *mut Instance<M>).as_mut() }) else {
        return FMI2_ERROR; // no instance, so no logger to say why
    };
    match catch_unwind(AssertUnwindSafe(|| {
        let r = f(inst);
        inst.finish(call, r)
    })) {
        Ok(status) => status_code(status),
        Err(payload) => {
            inst.poison(call, &panic_text(payload));
            FMI2_ERROR
        }
    }
}

pub fn get_types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn get_version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Arguments as `fmi2Instantiate` of the FMI 2.0 standard.
pub unsafe fn instantiate<M: FmuModel>(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    guid: Fmi2String,
    resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let result = catch_unwind(|| {
        // SAFETY: `functions` is NULL or points to the master's callbacks.
        let callbacks = unsafe { functions.as_ref() }.copied();
        // SAFETY: the string arguments are NULL or NUL-terminated.
        let (name, guid_in, location) =
            unsafe { (opt_str(instance_name), opt_str(guid), opt_str(resource_location)) };
        let logger = CLogger {
            logger: callbacks.and_then(|f| f.logger),
            env: callbacks.map_or(std::ptr::null_mut(), |f| f.component_environment),
            instance_name: c_text(name.unwrap_or("")),
        };
        let refuse = |why: String| {
            logger.log(Status::Error, "logStatusError", &format!("fmi2Instantiate: {why}"));
            std::ptr::null_mut()
        };
        let Some(name) = name else { return refuse("instanceName is NULL".into()) };
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse(format!(
                "fmuType {fmu_type} requested, but {} supports Co-Simulation (1) only",
                M::INFO.model_identifier
            ));
        }
        let expected = model_description::guid::<M>();
        if guid_in != Some(expected.as_str()) {
            return refuse(format!(
                "GUID {} does not match this FMU's {expected}: the model description and the binary disagree",
                guid_in.unwrap_or("NULL")
            ));
        }
        let mut warning = None;
        let resource_dir = match location {
            None => None,
            Some(uri) => match crate::resource_dir_from_uri(uri) {
                Ok(p) => Some(p),
                Err(e) => {
                    warning = Some(format!("fmi2Instantiate: {e}; continuing without resources"));
                    None
                }
            },
        };
        let inst = Instance::<M>::new(name, expected, Box::new(logger), logging_on != FMI2_FALSE, resource_dir);
        if let Some(w) = warning {
            inst.log(Status::Warning, "logStatusWarning", &w);
        }
        Box::into_raw(Box::new(inst)) as Fmi2Component
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or a component from [`instantiate`] for `M`, not yet freed.
pub unsafe fn free_instance<M: FmuModel>(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    // SAFETY: `c` came from Box::into_raw in `instantiate` and is freed once.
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
/// As `fmi2SetDebugLogging`; `c` as in [`with_instance`].
pub unsafe fn set_debug_logging<M: FmuModel>(
    c: Fmi2Component,
    on: Fmi2Boolean,
    n: size_t,
    categories: *const Fmi2String,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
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
        inst.set_debug_logging(on != FMI2_FALSE, &names)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SetDebugLogging", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn setup_experiment<M: FmuModel>(
    c: Fmi2Component,
    _tolerance_defined: Fmi2Boolean,
    _tolerance: Fmi2Real,
    start: Fmi2Real,
    stop_defined: Fmi2Boolean,
    stop: Fmi2Real,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi2SetupExperiment(start={start}, stop={stop})"));
        inst.setup_experiment(start, (stop_defined != FMI2_FALSE).then_some(stop))
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SetupExperiment", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn simple_call<M: FmuModel>(
    c: Fmi2Component,
    call: &'static str,
    f: fn(&mut Instance<M>) -> CallResult,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| call.to_string());
        f(inst)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// Getters for the three numeric types, reading straight into the master's
/// array (Real, Integer) or through a small conversion (Boolean).
///
/// # Safety
/// `vr` holds `n` value references and `out` has room for `n` values.
unsafe fn get_into<M: FmuModel, C>(
    c: Fmi2Component,
    call: &'static str,
    vr: *const Fmi2ValueReference,
    n: size_t,
    out: *mut C,
    get: impl FnOnce(&mut Instance<M>, &[u32], &mut [C]) -> CallResult,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, out) = unsafe { (slice_in(vr, n, "vr")?, slice_out(out, n, "value")?) };
        get(inst, vrs, out)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2GetReal`.
pub unsafe fn get_real<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_into::<M, f64>(c, "fmi2GetReal", vr, n, v, |i, vrs, out| i.get_real(vrs, out)) }
}

/// # Safety
/// As `fmi2GetInteger`.
pub unsafe fn get_integer<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Integer) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_into::<M, i32>(c, "fmi2GetInteger", vr, n, v, |i, vrs, out| i.get_integer(vrs, out)) }
}

/// # Safety
/// As `fmi2GetBoolean`.
pub unsafe fn get_boolean<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Boolean) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_into::<M, Fmi2Boolean>(c, "fmi2GetBoolean", vr, n, v, |i, vrs, out| {
            // one value at a time through a stack slot: no allocation
            for (vr, o) in vrs.iter().zip(out.iter_mut()) {
                let mut b = [false];
                i.get_boolean(std::slice::from_ref(vr), &mut b)?;
                *o = if b[0] { FMI2_TRUE } else { FMI2_FALSE };
            }
            Ok(())
        })
    }
}

/// # Safety
/// As `fmi2GetString`: the returned pointers stay valid until the next
/// `fmi2GetString` on this instance or its free.
pub unsafe fn get_string<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2String) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, out) = unsafe { (slice_in(vr, n, "vr")?, slice_out(v, n, "value")?) };
        let values = inst.get_string(vrs)?;
        inst.string_buffer = values.iter().map(|s| c_text(s)).collect();
        for (o, s) in out.iter_mut().zip(&inst.string_buffer) {
            *o = s.as_ptr();
        }
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2GetString", body) }
}

/// Setters for the three numeric types, reading the master's array in place.
///
/// # Safety
/// `vr` and `values` hold `n` elements each.
unsafe fn set_from<M: FmuModel, C>(
    c: Fmi2Component,
    call: &'static str,
    vr: *const Fmi2ValueReference,
    n: size_t,
    values: *const C,
    set: impl FnOnce(&mut Instance<M>, &[u32], &[C]) -> CallResult,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, values) = unsafe { (slice_in(vr, n, "vr")?, slice_in(values, n, "value")?) };
        set(inst, vrs, values)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi2SetReal`.
pub unsafe fn set_real<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_from::<M, f64>(c, "fmi2SetReal", vr, n, v, |i, vrs, v| i.set_real(vrs, v)) }
}

/// # Safety
/// As `fmi2SetInteger`.
pub unsafe fn set_integer<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Integer) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_from::<M, i32>(c, "fmi2SetInteger", vr, n, v, |i, vrs, v| i.set_integer(vrs, v)) }
}

/// # Safety
/// As `fmi2SetBoolean`.
pub unsafe fn set_boolean<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Boolean) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set_from::<M, Fmi2Boolean>(c, "fmi2SetBoolean", vr, n, v, |i, vrs, v| {
            let b: Vec<bool> = v.iter().map(|&x| x != FMI2_FALSE).collect();
            i.set_boolean(vrs, &b)
        })
    }
}

/// # Safety
/// As `fmi2SetString`.
pub unsafe fn set_string<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2String) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: arrays of length `n` by this function's contract.
        let (vrs, ptrs) = unsafe { (slice_in(vr, n, "vr")?, slice_in(v, n, "value")?) };
        let mut values = Vec::with_capacity(ptrs.len());
        for &p in ptrs {
            // SAFETY: each entry is NULL or a C string.
            values.push(unsafe { opt_str(p) }.ok_or_else(|| Fail::error("a string value is NULL"))?);
        }
        inst.set_string(vrs, &values)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SetString", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn do_step<M: FmuModel>(c: Fmi2Component, t: Fmi2Real, h: Fmi2Real, _no_prior: Fmi2Boolean) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi2DoStep(t={t}, h={h})"));
        inst.do_step(t, h)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2DoStep", body) }
}

/// Store a snapshot where the master's `fmi2FMUstate*` points: overwrite
/// the state it names (one of this instance's), or allocate and register one.
///
/// # Safety
/// `state` is non-NULL and points to a writable `fmi2FMUstate`.
unsafe fn store_state<M: FmuModel>(inst: &mut Instance<M>, state: *mut Fmi2FmuState, snap: Snapshot<M>) -> CallResult {
    // SAFETY: `state` is non-NULL and writable by this function's contract.
    let current = unsafe { *state };
    if current.is_null() {
        let addr = Box::into_raw(Box::new(snap));
        inst.live_states.push(addr as usize);
        // SAFETY: as above.
        unsafe { *state = addr as Fmi2FmuState };
    } else {
        let existing = own_state::<M>(inst, current)?;
        // SAFETY: a registered state is a live Box<Snapshot<M>> of this instance.
        unsafe { *existing = snap };
    }
    Ok(())
}

/// A state pointer of this instance, or an error: the pointer is checked
/// against the instance's registry before it is ever dereferenced.
fn own_state<M: FmuModel>(inst: &Instance<M>, state: Fmi2FmuState) -> CallResult<*mut Snapshot<M>> {
    if state.is_null() {
        return Err(Fail::error("FMUstate is NULL"));
    }
    if !inst.live_states.contains(&(state as usize)) {
        return Err(Fail::error("FMUstate was not made by this instance (or was already freed)"));
    }
    Ok(state as *mut Snapshot<M>)
}

/// # Safety
/// As `fmi2GetFMUstate`.
pub unsafe fn get_fmu_state<M: FmuModel>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        if state.is_null() {
            return Err(Fail::error("FMUstate pointer is NULL"));
        }
        let snap = inst.snapshot();
        // SAFETY: `state` is non-NULL and writable.
        unsafe { store_state(inst, state, snap) }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2GetFMUstate", body) }
}

/// # Safety
/// As `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let own = own_state(inst, state)?;
        // SAFETY: a registered state is a live Box<Snapshot<M>> of this instance.
        let snap = unsafe { (*own).clone() };
        inst.restore(&snap)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SetFMUstate", body) }
}

/// # Safety
/// As `fmi2FreeFMUstate`.
pub unsafe fn free_fmu_state<M: FmuModel>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        if state.is_null() {
            return Ok(());
        }
        // SAFETY: `state` is non-NULL and points to the master's fmi2FMUstate.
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
    unsafe { with_instance::<M>(c, "fmi2FreeFMUstate", body) }
}

/// A registered state of this instance, by reference.
fn state_ref<M: FmuModel>(inst: &Instance<M>, state: Fmi2FmuState) -> CallResult<Snapshot<M>> {
    let own = own_state(inst, state)?;
    // SAFETY: a registered state is a live Box<Snapshot<M>> of this instance.
    Ok(unsafe { (*own).clone() })
}

/// # Safety
/// As `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState, size: *mut size_t) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let snap = state_ref::<M>(inst, state)?;
        // SAFETY: `size` is NULL or writable.
        let size = unsafe { size.as_mut() }.ok_or_else(|| Fail::error("size pointer is NULL"))?;
        *size = inst.serialize_state(&snap)?.len();
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SerializedFMUstateSize", body) }
}

/// # Safety
/// As `fmi2SerializeFMUstate`.
pub unsafe fn serialize_fmu_state<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState, bytes: *mut Fmi2Byte, size: size_t) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let snap = state_ref::<M>(inst, state)?;
        let data = inst.serialize_state(&snap)?;
        if data.len() > size {
            return Err(Fail::error(format!(
                "buffer of {size} bytes is smaller than the serialized state ({} bytes)",
                data.len()
            )));
        }
        // SAFETY: the master's buffer holds `size` >= data.len() bytes.
        let out = unsafe { slice_out(bytes as *mut u8, data.len(), "serializedState")? };
        out.copy_from_slice(&data);
        Ok(())
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SerializeFMUstate", body) }
}

/// # Safety
/// As `fmi2DeSerializeFMUstate`.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(c: Fmi2Component, bytes: *const Fmi2Byte, size: size_t, state: *mut Fmi2FmuState) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: the master's buffer holds `size` bytes.
        let data = unsafe { slice_in(bytes as *const u8, size, "serializedState")? };
        if state.is_null() {
            return Err(Fail::error("FMUstate pointer is NULL"));
        }
        let snap = inst.deserialize_state(data)?;
        // SAFETY: `state` is non-NULL and writable.
        unsafe { store_state(inst, state, snap) }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2DeSerializeFMUstate", body) }
}

/// A function the FMU declares it does not support: `fmi2Error`, logged.
///
/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn unsupported<M: FmuModel>(c: Fmi2Component, call: &'static str, why: &'static str) -> Fmi2Status {
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, |_| Err(Fail::error(format!("not supported: {why}")))) }
}

/// `fmi2Get*Status`: `fmi2LastSuccessfulTime` and `fmi2Terminated` are
/// answered; every other kind is `fmi2Discard` (no asynchronous steps).
///
/// # Safety
/// `value` is NULL or writable.
pub unsafe fn get_status_value<M: FmuModel, T>(
    c: Fmi2Component,
    call: &'static str,
    kind: Fmi2StatusKind,
    value: *mut T,
    answer: fn(&Instance<M>, Fmi2StatusKind) -> Option<T>,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `value` is NULL or writable.
        let out = unsafe { value.as_mut() }.ok_or_else(|| Fail::error("value pointer is NULL"))?;
        match answer(inst, kind) {
            Some(v) => {
                *out = v;
                Ok(())
            }
            None => Err(Fail::discard(format!(
                "status kind {kind} is not available: doStep is synchronous, never pending"
            ))),
        }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}
