//! The C side of FMI 3.0: argument conversion and the master's logger, over
//! the shared helpers of [`ffi`](crate::ffi). Called from the functions that
//! [`export_fmi3!`](crate::export_fmi3) generates; panics are contained.

use super::status_code;
use super::types::*;
use crate::ffi::{self, c_text, opt_str};
use crate::instance::{CallResult, Fail, Instance, Kind, LogSink, Status};
use crate::FmuModel;
use libc::size_t;
use std::panic::catch_unwind;
use std::path::PathBuf;

/// Forwards log messages to the master's `fmi3LogMessageCallback`.
struct C3Logger {
    callback: Fmi3LogMessageCallback,
    env: Fmi3InstanceEnvironment,
}

impl LogSink for C3Logger {
    fn log(&self, status: Status, category: &str, message: &str) {
        let Some(callback) = self.callback else { return };
        let (category, message) = (c_text(category), c_text(message));
        // SAFETY: `callback` and `env` are what the master passed at
        // instantiation; the strings are valid C strings that outlive the call.
        unsafe { callback(self.env, status_code(status), category.as_ptr(), message.as_ptr()) }
    }
}

/// # Safety
/// `c` is NULL or an instance returned by [`instantiate`] for the same `M`
/// and not yet freed, used by one thread at a time.
unsafe fn with_instance<M: FmuModel>(
    c: Fmi3Instance,
    call: &str,
    f: impl FnOnce(&mut Instance<M>) -> CallResult,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::with_instance::<M>(c, call, f) })
}

pub fn get_version() -> *const libc::c_char {
    c"3.0".as_ptr()
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateCoSimulation`; the
/// token must be this FMU's, `resourcePath` is a plain path (FMI 3.0).
///
/// # Safety
/// The string arguments are NULL or C strings; `log` and `env` are the
/// master's.
pub unsafe fn instantiate<M: FmuModel>(
    kind: Kind,
    call: &'static str,
    instance_name: Fmi3String,
    token: Fmi3String,
    resource_path: Fmi3String,
    logging_on: Fmi3Boolean,
    refusal: Option<String>,
    env: Fmi3InstanceEnvironment,
    log: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let result = catch_unwind(|| {
        let logger = C3Logger { callback: log, env };
        let refuse = |why: String| {
            logger.log(Status::Error, "logStatusError", &format!("{call}: {why}"));
            std::ptr::null_mut()
        };
        if let Some(why) = refusal {
            return refuse(why);
        }
        // SAFETY: the string arguments are NULL or NUL-terminated.
        let (name, token_in, resources) = unsafe { (opt_str(instance_name), opt_str(token), opt_str(resource_path)) };
        let Some(name) = name else { return refuse("instanceName is NULL".into()) };
        if kind == Kind::ModelExchange && M::STATES.is_empty() {
            return refuse(format!(
                "{} has no continuous states, so no Model Exchange interface; instantiate it for Co-Simulation",
                M::INFO.model_identifier
            ));
        }
        let expected = model_description::guid::<M>();
        if token_in != Some(expected.as_str()) {
            return refuse(format!(
                "instantiationToken {} does not match this FMU's {expected}: the model description and the binary disagree",
                token_in.unwrap_or("NULL")
            ));
        }
        let resource_dir = resources.filter(|p| !p.is_empty()).map(PathBuf::from);
        let mut inst = Instance::<M>::new(name, expected, Box::new(logger), logging_on != FMI3_FALSE, resource_dir)
            .with_time_variable(model_description::TIME_VALUE_REFERENCE);
        if kind == Kind::ModelExchange {
            inst = inst.model_exchange();
        }
        ffi::into_handle(inst)
    });
    result.unwrap_or(std::ptr::null_mut())
}

/// Why `fmi3InstantiateCoSimulation` is refused, if it is: our FMUs declare
/// `hasEventMode="false"`, so a master may not ask for event mode.
pub fn co_simulation_refusal(event_mode_used: Fmi3Boolean) -> Option<String> {
    (event_mode_used != FMI3_FALSE)
        .then(|| "eventModeUsed is true, but the FMU declares hasEventMode=\"false\"".to_string())
}

/// `fmi3InstantiateScheduledExecution`: not provided; the reason goes to the
/// master's logger.
///
/// # Safety
/// `log` and `env` are the master's.
pub unsafe fn refuse_scheduled_execution(env: Fmi3InstanceEnvironment, log: Fmi3LogMessageCallback) -> Fmi3Instance {
    let logger = C3Logger { callback: log, env };
    let _ = catch_unwind(std::panic::AssertUnwindSafe(|| {
        logger.log(
            Status::Error,
            "logStatusError",
            "fmi3InstantiateScheduledExecution: not supported: the FMU has no Scheduled Execution interface",
        )
    }));
    std::ptr::null_mut()
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn free_instance<M: FmuModel>(c: Fmi3Instance) {
    // SAFETY: forwarded contract.
    unsafe { ffi::free_instance::<M>(c) }
}

/// # Safety
/// As `fmi3SetDebugLogging`.
pub unsafe fn set_debug_logging<M: FmuModel>(c: Fmi3Instance, on: Fmi3Boolean, n: size_t, categories: *const Fmi3String) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        // SAFETY: `categories` holds `n` C strings.
        let names = unsafe { ffi::category_names(categories, n) }?;
        inst.set_debug_logging(on != FMI3_FALSE, &names)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3SetDebugLogging", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn enter_initialization_mode<M: FmuModel>(
    c: Fmi3Instance,
    start: Fmi3Float64,
    stop_defined: Fmi3Boolean,
    stop: Fmi3Float64,
) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi3EnterInitializationMode(start={start}, stop={stop})"));
        inst.setup_experiment(start, (stop_defined != FMI3_FALSE).then_some(stop))?;
        inst.enter_initialization_mode()
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3EnterInitializationMode", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn simple_call<M: FmuModel>(c: Fmi3Instance, call: &'static str, f: fn(&mut Instance<M>) -> CallResult) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::simple_call::<M>(c, call, f) })
}

/// Scalars only: `nValues` must equal `nValueReferences`; otherwise the
/// call is refused (and logged) with this status.
///
/// # Safety
/// `c` as in [`with_instance`].
unsafe fn refuse_arrays<M: FmuModel>(c: Fmi3Instance, call: &'static str, nvr: size_t, n_values: size_t) -> Option<Fmi3Status> {
    (nvr != n_values).then(|| {
        let why = format!("nValues = {n_values} but nValueReferences = {nvr}: every variable is a scalar");
        // SAFETY: forwarded contract.
        unsafe { with_instance::<M>(c, call, |_| Err(Fail::error(why))) }
    })
}

/// # Safety
/// As `fmi3GetFloat64`.
pub unsafe fn get_float64<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Float64, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3GetFloat64", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_into::<M, f64>(c, "fmi3GetFloat64", vr, nvr, v, |i, vrs, out| i.get_real(vrs, out)) })
}

/// # Safety
/// As `fmi3GetInt32`.
pub unsafe fn get_int32<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Int32, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3GetInt32", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_into::<M, i32>(c, "fmi3GetInt32", vr, nvr, v, |i, vrs, out| i.get_integer(vrs, out)) })
}

/// # Safety
/// As `fmi3GetBoolean`.
pub unsafe fn get_boolean<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Boolean, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3GetBoolean", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    let s = unsafe {
        ffi::get_into::<M, Fmi3Boolean>(c, "fmi3GetBoolean", vr, nvr, v, |i, vrs, out| {
            for (vr, o) in vrs.iter().zip(out.iter_mut()) {
                let mut b = [false];
                i.get_boolean(std::slice::from_ref(vr), &mut b)?;
                *o = b[0] as Fmi3Boolean;
            }
            Ok(())
        })
    };
    status_code(s)
}

/// # Safety
/// As `fmi3GetString`.
pub unsafe fn get_string<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3String, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3GetString", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_strings::<M>(c, "fmi3GetString", vr, nvr, v) })
}

/// # Safety
/// As `fmi3SetFloat64`.
pub unsafe fn set_float64<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Float64, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3SetFloat64", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_from::<M, f64>(c, "fmi3SetFloat64", vr, nvr, v, |i, vrs, v| i.set_real(vrs, v)) })
}

/// # Safety
/// As `fmi3SetInt32`.
pub unsafe fn set_int32<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Int32, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3SetInt32", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_from::<M, i32>(c, "fmi3SetInt32", vr, nvr, v, |i, vrs, v| i.set_integer(vrs, v)) })
}

/// # Safety
/// As `fmi3SetBoolean`.
pub unsafe fn set_boolean<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Boolean, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3SetBoolean", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    let s = unsafe {
        ffi::set_from::<M, Fmi3Boolean>(c, "fmi3SetBoolean", vr, nvr, v, |i, vrs, v| {
            let b: Vec<bool> = v.iter().map(|&x| x != FMI3_FALSE).collect();
            i.set_boolean(vrs, &b)
        })
    };
    status_code(s)
}

/// # Safety
/// As `fmi3SetString`.
pub unsafe fn set_string<M: FmuModel>(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3String, nv: size_t) -> Fmi3Status {
    if let Some(refused) = unsafe { refuse_arrays::<M>(c, "fmi3SetString", nvr, nv) } {
        return refused;
    }
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_strings::<M>(c, "fmi3SetString", vr, nvr, v) })
}

/// Get or set of a type the model has no variable of: nothing to do for
/// an empty list, otherwise an error naming the first reference.
///
/// # Safety
/// `vr` holds `nvr` value references; `c` as in [`with_instance`].
pub unsafe fn no_such_type<M: FmuModel>(c: Fmi3Instance, call: &'static str, type_name: &'static str, vr: *const Fmi3ValueReference, nvr: size_t) -> Fmi3Status {
    let body = |_: &mut Instance<M>| {
        // SAFETY: `nvr` value references by this function's contract.
        let vrs = unsafe { ffi::slice_in(vr, nvr, "valueReferences")? };
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(Fail::error(format!("no {type_name} variable has value reference {vr}: the FMU has none"))),
        }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// As `fmi3DoStep`: the out-pointers are NULL or writable.
#[allow(clippy::too_many_arguments)]
pub unsafe fn do_step<M: FmuModel>(
    c: Fmi3Instance,
    t: Fmi3Float64,
    h: Fmi3Float64,
    event_handling_needed: *mut Fmi3Boolean,
    terminate: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi3DoStep(t={t}, h={h})"));
        // the out-arguments are checked before the step, so that a refused
        // call has not stepped
        if event_handling_needed.is_null() || terminate.is_null() || early_return.is_null() || last_successful_time.is_null() {
            return Err(Fail::error("an out-argument (eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime) is NULL"));
        }
        let r = inst.do_step(t, h);
        // SAFETY: non-NULL (checked above) and writable by this function's contract.
        unsafe {
            ffi::put(event_handling_needed, FMI3_FALSE, "eventHandlingNeeded")?;
            ffi::put(terminate, FMI3_FALSE, "terminateSimulation")?;
            ffi::put(early_return, FMI3_FALSE, "earlyReturn")?;
            ffi::put(last_successful_time, inst.time(), "lastSuccessfulTime")?;
        }
        r
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3DoStep", body) }
}

/// # Safety
/// As `fmi3UpdateDiscreteStates`: the out-pointers are NULL or writable.
pub unsafe fn update_discrete_states<M: FmuModel>(
    c: Fmi3Instance,
    need_update: *mut Fmi3Boolean,
    terminate: *mut Fmi3Boolean,
    nominals_changed: *mut Fmi3Boolean,
    values_changed: *mut Fmi3Boolean,
    next_time_defined: *mut Fmi3Boolean,
    next_time: *mut Fmi3Float64,
) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| "fmi3UpdateDiscreteStates".into());
        let d = inst.update_discrete_states()?;
        // SAFETY: NULL (refused) or writable.
        unsafe {
            ffi::put(need_update, d.need_update as Fmi3Boolean, "discreteStatesNeedUpdate")?;
            ffi::put(terminate, d.terminate as Fmi3Boolean, "terminateSimulation")?;
            ffi::put(nominals_changed, d.nominals_changed as Fmi3Boolean, "nominalsOfContinuousStatesChanged")?;
            ffi::put(values_changed, d.values_changed as Fmi3Boolean, "valuesOfContinuousStatesChanged")?;
            ffi::put(next_time_defined, d.next_event_time.is_some() as Fmi3Boolean, "nextEventTimeDefined")?;
            ffi::put(next_time, d.next_event_time.unwrap_or(0.0), "nextEventTime")
        }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3UpdateDiscreteStates", body) }
}

/// # Safety
/// As `fmi3CompletedIntegratorStep`.
pub unsafe fn completed_integrator_step<M: FmuModel>(c: Fmi3Instance, enter_event_mode: *mut Fmi3Boolean, terminate: *mut Fmi3Boolean) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        let (event, stop) = inst.completed_integrator_step()?;
        // SAFETY: NULL (refused) or writable.
        unsafe {
            ffi::put(enter_event_mode, event as Fmi3Boolean, "enterEventMode")?;
            ffi::put(terminate, stop as Fmi3Boolean, "terminateSimulation")
        }
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3CompletedIntegratorStep", body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn set_time<M: FmuModel>(c: Fmi3Instance, t: Fmi3Float64) -> Fmi3Status {
    let body = |inst: &mut Instance<M>| {
        inst.trace_call(|| format!("fmi3SetTime({t})"));
        inst.set_time(t)
    };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, "fmi3SetTime", body) }
}

/// # Safety
/// `x` holds `n` doubles; `c` as in [`with_instance`].
pub unsafe fn vector_in<M: FmuModel>(c: Fmi3Instance, call: &'static str, x: *const Fmi3Float64, n: size_t, f: fn(&mut Instance<M>, &[f64]) -> CallResult) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::vector_in::<M>(c, call, x, n, f) })
}

/// # Safety
/// `x` has room for `n` doubles; `c` as in [`with_instance`].
pub unsafe fn vector_out<M: FmuModel>(c: Fmi3Instance, call: &'static str, x: *mut Fmi3Float64, n: size_t, f: fn(&mut Instance<M>, &mut [f64]) -> CallResult) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::vector_out::<M>(c, call, x, n, f) })
}

/// `fmi3GetNumberOfContinuousStates` / `fmi3GetNumberOfEventIndicators`.
///
/// # Safety
/// `n` is NULL or writable; `c` as in [`with_instance`].
pub unsafe fn get_count<M: FmuModel>(c: Fmi3Instance, call: &'static str, n: *mut size_t, count: fn(&Instance<M>) -> usize) -> Fmi3Status {
    // SAFETY: NULL or writable by this function's contract.
    let body = |inst: &mut Instance<M>| unsafe { ffi::put(n, count(inst), "count") };
    // SAFETY: contract of this function.
    unsafe { with_instance::<M>(c, call, body) }
}

/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn get_event_indicators<M: FmuModel>(c: Fmi3Instance, n: size_t) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { with_instance::<M>(c, "fmi3GetEventIndicators", |i| i.get_event_indicators(n)) }
}

/// # Safety
/// As `fmi3GetFMUState`.
pub unsafe fn get_fmu_state<M: FmuModel>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::get_fmu_state::<M>(c, "fmi3GetFMUState", state) })
}

/// # Safety
/// As `fmi3SetFMUState`.
pub unsafe fn set_fmu_state<M: FmuModel>(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::set_fmu_state::<M>(c, "fmi3SetFMUState", state) })
}

/// # Safety
/// As `fmi3FreeFMUState`.
pub unsafe fn free_fmu_state<M: FmuModel>(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::free_fmu_state::<M>(c, "fmi3FreeFMUState", state) })
}

/// # Safety
/// As `fmi3SerializedFMUStateSize`.
pub unsafe fn serialized_fmu_state_size<M: FmuModel>(c: Fmi3Instance, state: Fmi3FmuState, size: *mut size_t) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::serialized_fmu_state_size::<M>(c, "fmi3SerializedFMUStateSize", state, size) })
}

/// # Safety
/// As `fmi3SerializeFMUState`.
pub unsafe fn serialize_fmu_state<M: FmuModel>(c: Fmi3Instance, state: Fmi3FmuState, bytes: *mut Fmi3Byte, size: size_t) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::serialize_fmu_state::<M>(c, "fmi3SerializeFMUState", state, bytes, size) })
}

/// # Safety
/// As `fmi3DeserializeFMUState`.
pub unsafe fn deserialize_fmu_state<M: FmuModel>(c: Fmi3Instance, bytes: *const Fmi3Byte, size: size_t, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::deserialize_fmu_state::<M>(c, "fmi3DeserializeFMUState", bytes, size, state) })
}

/// A function the FMU does not support: `fmi3Error`, logged.
///
/// # Safety
/// `c` as in [`with_instance`].
pub unsafe fn unsupported<M: FmuModel>(c: Fmi3Instance, call: &'static str, why: &'static str) -> Fmi3Status {
    // SAFETY: forwarded contract.
    status_code(unsafe { ffi::unsupported::<M>(c, call, why) })
}
