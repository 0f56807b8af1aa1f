//! The C side of FMI 2.0: argument conversion and the master's logger,
//! over the shared helpers of [`ffi`](crate::ffi).
//!
//! Every function here is called from the `extern "C"` functions that
//! [`export_fmi2!`](crate::export_fmi2) generates. Each one runs the safe
//! [`Instance`] call inside `catch_unwind`, so a panic becomes `fmi2Error`
//! with a logged reason and never unwinds into the master.

use super::status_code;
use super::types::*;
use crate::ffi::{self, c_text, opt_str};
use crate::instance::{CallResult, Fail, Instance, LogSink, Status};
use crate::FmuModel;
use libc::{c_char, size_t};
use std::ffi::CString;
use std::panic::catch_unwind;

/// Forwards log messages to the master's `fmi2CallbackLogger`.
struct CLogger {
    logger: Fmi2CallbackLogger,
    env: Fmi2ComponentEnvironment,
    instance_name: CString,
}

impl LogSink for CLogger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(logger) = self.logger else { return };
        let category = c_text(category);
        // the logger is printf-style: every `%` is doubled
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
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::with_instance::<M>(c, call, f) })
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
        let model_exchange = match fmu_type {
            FMI2_CO_SIMULATION => false,
            FMI2_MODEL_EXCHANGE if !M::STATES.is_empty() => true,
            _ => {
                return refuse(format!(
                    "fmuType {fmu_type} requested, but {} supports {}",
                    M::INFO.model_identifier,
                    if M::STATES.is_empty() { "Co-Simulation (1) only" } else { "Model Exchange (0) and Co-Simulation (1)" }
                ))
            }
        };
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
        let mut inst = Instance::<M>::new(name, expected, Box::new(logger), logging_on != FMI2_FALSE, resource_dir);
        if model_exchange {
            inst = inst.model_exchange();
        }
        if let Some(w) = warning {
            inst.log(Status::Warning, "logStatusWarning", &w);
        }
        ffi::into_handle(inst)
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` is NULL or a component from [`instantiate`] for `M`, not yet freed.
pub unsafe fn free_instance<M: FmuModel>(c: Fmi2Component) {
    // SAFETY: forwarded contract.
    unsafe { ffi::free_instance::<M>(c) }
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
        let names = unsafe { ffi::category_names(categories, n) }?;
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
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::simple_call::<M>(c, call, f) })
}

/// # Safety
/// As `fmi2GetReal`.
pub unsafe fn get_real<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_into::<M, f64>(c, "fmi2GetReal", vr, n, v, |i, vrs, out| i.get_real(vrs, out)) })
}

/// # Safety
/// As `fmi2GetInteger`.
pub unsafe fn get_integer<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Integer) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_into::<M, i32>(c, "fmi2GetInteger", vr, n, v, |i, vrs, out| i.get_integer(vrs, out)) })
}

/// # Safety
/// As `fmi2GetBoolean`.
pub unsafe fn get_boolean<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Boolean) -> Fmi2Status {
    // SAFETY: forwarded contract.
    let s = unsafe {
        ffi::get_into::<M, Fmi2Boolean>(c, "fmi2GetBoolean", vr, n, v, |i, vrs, out| {
            // one value at a time through a stack slot: no allocation
            for (vr, o) in vrs.iter().zip(out.iter_mut()) {
                let mut b = [false];
                i.get_boolean(std::slice::from_ref(vr), &mut b)?;
                *o = if b[0] { FMI2_TRUE } else { FMI2_FALSE };
            }
            Ok(())
        })
    };
    status_code(s)
}

/// # Safety
/// As `fmi2GetString`: the returned pointers stay valid until the next
/// `fmi2GetString` on this instance or its free.
pub unsafe fn get_string<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2String) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_strings::<M>(c, "fmi2GetString", vr, n, v) })
}

/// # Safety
/// As `fmi2SetReal`.
pub unsafe fn set_real<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Real) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_from::<M, f64>(c, "fmi2SetReal", vr, n, v, |i, vrs, v| i.set_real(vrs, v)) })
}

/// # Safety
/// As `fmi2SetInteger`.
pub unsafe fn set_integer<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Integer) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_from::<M, i32>(c, "fmi2SetInteger", vr, n, v, |i, vrs, v| i.set_integer(vrs, v)) })
}

/// # Safety
/// As `fmi2SetBoolean`.
pub unsafe fn set_boolean<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Boolean) -> Fmi2Status {
    // SAFETY: forwarded contract.
    let s = unsafe {
        ffi::set_from::<M, Fmi2Boolean>(c, "fmi2SetBoolean", vr, n, v, |i, vrs, v| {
            let b: Vec<bool> = v.iter().map(|&x| x != FMI2_FALSE).collect();
            i.set_boolean(vrs, &b)
        })
    };
    status_code(s)
}

/// # Safety
/// As `fmi2SetString`.
pub unsafe fn set_string<M: FmuModel>(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2String) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_strings::<M>(c, "fmi2SetString", vr, n, v) })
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

/// # Safety
/// As `fmi2GetFMUstate`.
pub unsafe fn get_fmu_state<M: FmuModel>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_fmu_state::<M>(c, "fmi2GetFMUstate", state) })
}

/// # Safety
/// As `fmi2SetFMUstate`.
pub unsafe fn set_fmu_state<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_fmu_state::<M>(c, "fmi2SetFMUstate", state) })
}

/// # Safety
/// As `fmi2FreeFMUstate`.
pub unsafe fn free_fmu_state<M: FmuModel>(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::free_fmu_state::<M>(c, "fmi2FreeFMUstate", state) })
}

/// # Safety
/// As `fmi2SerializedFMUstateSize`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState, size: *mut size_t) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::serialized_fmu_state_size::<M>(c, "fmi2SerializedFMUstateSize", state, size) })
}

/// # Safety
/// As `fmi2SerializeFMUstate`.
pub unsafe fn serialize_fmu_state<M: FmuModel>(c: Fmi2Component, state: Fmi2FmuState, bytes: *mut Fmi2Byte, size: size_t) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::serialize_fmu_state::<M>(c, "fmi2SerializeFMUstate", state, bytes as *mut u8, size) })
}

/// # Safety
/// As `fmi2DeSerializeFMUstate`.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(c: Fmi2Component, bytes: *const Fmi2Byte, size: size_t, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::deserialize_fmu_state::<M>(c, "fmi2DeSerializeFMUstate", bytes as *const u8, size, state) })
}

/// A function the FMU declares it does not support: `fmi2Error`, logged.
///
/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn unsupported<M: FmuModel>(c: Fmi2Component, call: &'static str, why: &'static str) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::unsupported::<M>(c, call, why) })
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
    let body = |inst: &mut Instance<M>| match answer(inst, kind) {
        // SAFETY: `value` is NULL or writable.
        Some(v) => unsafe { ffi::put(value, v, "value") },
        None => Err(Fail::discard(format!("status kind {kind} is not available: doStep is synchronous, never pending"))),
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

// ---- Model Exchange ------------------------------------------------------

/// # Safety
/// As `fmi2NewDiscreteStates`: `info` is NULL or writable.
pub unsafe fn new_discrete_states<M: FmuModel>(c: Fmi2Component, info: *mut Fmi2EventInfo) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| "fmi2NewDiscreteStates".into());
        let d = inst.update_discrete_states()?;
        let b = |x: bool| if x { FMI2_TRUE } else { FMI2_FALSE };
        let e = Fmi2EventInfo {
            new_discrete_states_needed: b(d.need_update),
            terminate_simulation: b(d.terminate),
            nominals_of_continuous_states_changed: b(d.nominals_changed),
            values_of_continuous_states_changed: b(d.values_changed),
            next_event_time_defined: b(d.next_event_time.is_some()),
            next_event_time: d.next_event_time.unwrap_or(0.0),
        };
        // SAFETY: `info` is NULL or writable.
        unsafe { ffi::put(info, e, "fmi2EventInfo") }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2NewDiscreteStates", body) }
}

/// # Safety
/// As `fmi2CompletedIntegratorStep`: the flags are NULL or writable.
pub unsafe fn completed_integrator_step<M: FmuModel>(
    c: Fmi2Component,
    _no_prior: Fmi2Boolean,
    enter_event_mode: *mut Fmi2Boolean,
    terminate: *mut Fmi2Boolean,
) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        let (event, stop) = inst.completed_integrator_step()?;
        // SAFETY: NULL or writable.
        unsafe {
            ffi::put(enter_event_mode, event as Fmi2Boolean, "enterEventMode")?;
            ffi::put(terminate, stop as Fmi2Boolean, "terminateSimulation")
        }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2CompletedIntegratorStep", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn set_time<M: FmuModel>(c: Fmi2Component, t: Fmi2Real) -> Fmi2Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi2SetTime({t})"));
        inst.set_time(t)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi2SetTime", body) }
}

/// # Safety
/// `x` has `n` doubles; `c` as in [`with_instance`].
pub unsafe fn vector_in<M: FmuModel>(c: Fmi2Component, call: &'static str, x: *const Fmi2Real, n: size_t, f: fn(&mut Instance<M>, &[f64]) -> CallResult) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::vector_in::<M>(c, call, x, n, f) })
}

/// # Safety
/// `x` has room for `n` doubles; `c` as in [`with_instance`].
pub unsafe fn vector_out<M: FmuModel>(c: Fmi2Component, call: &'static str, x: *mut Fmi2Real, n: size_t, f: fn(&mut Instance<M>, &mut [f64]) -> CallResult) -> Fmi2Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::vector_out::<M>(c, call, x, n, f) })
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn get_event_indicators<M: FmuModel>(c: Fmi2Component, n: size_t) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M>(c, "fmi2GetEventIndicators", |i| i.get_event_indicators(n)) }
}
