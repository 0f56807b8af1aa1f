//! FMI 3.0: the library and one instance of it, every call the engine
//! makes. The module's safety argument is in [`super`].

use super::calls_log::{CStrings, CallLogger, Sizes};
use super::log::{fmi3_message, LogSink};
use super::{
    c_string, check, copied, CallError, CallResult, EventInfo, FmuState, Gate, Health, Kind, LoadError, Status, Stepped,
};
use fmi_sys::fmi3 as b;
use std::ffi::CString;
use std::sync::Arc;

library!(
    "3.0",
    b::Fmi3Binding,
    common: [
        fmi3FreeInstance,
        fmi3EnterInitializationMode,
        fmi3ExitInitializationMode,
        fmi3EnterConfigurationMode,
        fmi3ExitConfigurationMode,
        fmi3Terminate,
        fmi3Reset,
        fmi3GetFloat32,
        fmi3GetFloat64,
        fmi3GetInt8,
        fmi3GetUInt8,
        fmi3GetInt16,
        fmi3GetUInt16,
        fmi3GetInt32,
        fmi3GetUInt32,
        fmi3GetInt64,
        fmi3GetUInt64,
        fmi3GetBoolean,
        fmi3GetString,
        fmi3GetBinary,
        fmi3SetFloat32,
        fmi3SetFloat64,
        fmi3SetInt8,
        fmi3SetUInt8,
        fmi3SetInt16,
        fmi3SetUInt16,
        fmi3SetInt32,
        fmi3SetUInt32,
        fmi3SetInt64,
        fmi3SetUInt64,
        fmi3SetBoolean,
        fmi3SetString,
        fmi3SetBinary,
    ],
    co_simulation: [
        fmi3InstantiateCoSimulation,
        fmi3DoStep,
    ],
    model_exchange: [
        fmi3InstantiateModelExchange,
        fmi3EnterEventMode,
        fmi3UpdateDiscreteStates,
        fmi3EnterContinuousTimeMode,
        fmi3CompletedIntegratorStep,
        fmi3SetTime,
        fmi3SetContinuousStates,
        fmi3GetContinuousStateDerivatives,
        fmi3GetEventIndicators,
        fmi3GetContinuousStates,
        fmi3GetNominalsOfContinuousStates,
    ],
    optional: [
        fmi3GetFMUState,
        fmi3SetFMUState,
        fmi3FreeFMUState,
        fmi3SerializedFMUStateSize,
        fmi3SerializeFMUState,
        fmi3DeserializeFMUState,
    ],
);

/// One FMI 3.0 instance.
pub struct Instance {
    // field order: the instance is freed (Drop) before the sink it points
    // to, and before the library is unloaded
    lib: Arc<Library>,
    c: b::fmi3Instance,
    sink: Box<LogSink>,
    /// What the instance may still be called for (no call after Fatal),
    /// and whether its calls are logged, in one byte.
    gate: Gate,
    /// Where the calls are logged, if they are (the gate says so).
    calls: Option<Box<CallLogger>>,
}

mod state;

/// Typed get and set of the numeric types and Boolean: every value of
/// every listed variable (arrays whole), `values.len()` of them.
macro_rules! typed {
    ($($get:ident $set:ident $fget:ident $fset:ident $t:ty;)*) => {$(
        #[inline(always)]
        pub fn $get(&mut self, vrs: &[u32], out: &mut [$t]) -> CallResult {
            call!(self, $fget(vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len());
                "valueReferences={:?}, values={:?}", vrs, &*out)
        }
        #[inline(always)]
        pub fn $set(&mut self, vrs: &[u32], values: &[$t]) -> CallResult {
            call!(self, $fset(vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len());
                "valueReferences={:?}, values={:?}", vrs, values)
        }
    )*};
}

impl Instance {
    /// `fmi3InstantiateCoSimulation` (no event mode, no early return, no
    /// intermediate update) or `fmi3InstantiateModelExchange`.
    pub fn new(
        lib: Arc<Library>,
        kind: Kind,
        name: &str,
        token: &str,
        resource_path: &str,
        sink: Box<LogSink>,
        logging: bool,
    ) -> Result<Instance, LoadError> {
        let name = c_string("the instance name", name)?;
        let token = c_string("the instantiation token", token)?;
        let resources = c_string("the resource path", resource_path)?;
        // SAFETY: the module's argument; the strings are copied by the FMU
        // during the call, as the standard requires; the environment is
        // the sink, which outlives the instance.
        let (c, call) = unsafe {
            match kind {
                Kind::CoSimulation => (
                    lib.binding.fmi3InstantiateCoSimulation(
                        name.as_ptr(),
                        token.as_ptr(),
                        resources.as_ptr(),
                        false,
                        logging,
                        false,
                        false,
                        std::ptr::null(),
                        0,
                        sink.environment(),
                        Some(fmi3_message),
                        None,
                    ),
                    "fmi3InstantiateCoSimulation",
                ),
                Kind::ModelExchange => (
                    lib.binding.fmi3InstantiateModelExchange(
                        name.as_ptr(),
                        token.as_ptr(),
                        resources.as_ptr(),
                        false,
                        logging,
                        sink.environment(),
                        Some(fmi3_message),
                    ),
                    "fmi3InstantiateModelExchange",
                ),
            }
        };
        let calls = sink.calls().cloned().map(Box::new);
        if let Some(calls) = &calls {
            let resource_path = resource_path.to_string();
            let co_simulation = if kind == Kind::CoSimulation {
                ", eventModeUsed=false, earlyReturnAllowed=false, requiredIntermediateVariables=[]"
            } else {
                ""
            };
            calls.returned(
                call,
                format_args!(
                    "instanceName={:?}, instantiationToken={:?}, resourcePath={resource_path:?}, visible=false, \
                     loggingOn={logging}{co_simulation}",
                    name.to_string_lossy(),
                    token.to_string_lossy()
                ),
                if c.is_null() { "NULL" } else { "OK" },
            );
        }
        if c.is_null() {
            return Err(LoadError::Instantiate { call, reason: sink.take_errors() });
        }
        Ok(Instance { lib, c, sink, gate: Gate::new(calls.is_some()), calls })
    }

    /// The messages this instance logged.
    pub fn sink(&self) -> &LogSink {
        &self.sink
    }

    pub fn enter_initialization_mode(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> CallResult {
        let (tolerance_defined, stop_defined) = (tolerance.is_some(), stop.is_some());
        let (tolerance, stop) = (tolerance.unwrap_or(0.0), stop.unwrap_or(0.0));
        call!(
            self,
            fmi3EnterInitializationMode(tolerance_defined, tolerance, start, stop_defined, stop);
            "toleranceDefined={tolerance_defined}, tolerance={tolerance:?}, startTime={start:?}, \
             stopTimeDefined={stop_defined}, stopTime={stop:?}"
        )
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        call!(self, fmi3ExitInitializationMode())
    }

    pub fn enter_configuration_mode(&mut self) -> CallResult {
        call!(self, fmi3EnterConfigurationMode())
    }

    pub fn exit_configuration_mode(&mut self) -> CallResult {
        call!(self, fmi3ExitConfigurationMode())
    }

    pub fn terminate(&mut self) -> CallResult {
        call!(self, fmi3Terminate())
    }

    /// `Reset`, allowed after Error too; a successful one makes the
    /// instance healthy again.
    pub fn reset(&mut self) -> CallResult {
        call!(self, fmi3Reset())?;
        self.gate.set(Health::Healthy);
        Ok(())
    }

    /// What the instance may still be called for.
    pub fn health(&self) -> Health {
        self.gate.health()
    }

    typed! {
        get_float32 set_float32 fmi3GetFloat32 fmi3SetFloat32 f32;
        get_float64 set_float64 fmi3GetFloat64 fmi3SetFloat64 f64;
        get_int8 set_int8 fmi3GetInt8 fmi3SetInt8 i8;
        get_uint8 set_uint8 fmi3GetUInt8 fmi3SetUInt8 u8;
        get_int16 set_int16 fmi3GetInt16 fmi3SetInt16 i16;
        get_uint16 set_uint16 fmi3GetUInt16 fmi3SetUInt16 u16;
        get_int32 set_int32 fmi3GetInt32 fmi3SetInt32 i32;
        get_uint32 set_uint32 fmi3GetUInt32 fmi3SetUInt32 u32;
        get_int64 set_int64 fmi3GetInt64 fmi3SetInt64 i64;
        get_uint64 set_uint64 fmi3GetUInt64 fmi3SetUInt64 u64;
        get_boolean set_boolean fmi3GetBoolean fmi3SetBoolean bool;
    }

    /// `n` strings, copied before any other call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32], n: usize) -> CallResult<Vec<String>> {
        let mut ptrs: Vec<b::fmi3String> = vec![std::ptr::null(); n];
        // SAFETY (the log's): the FMU's strings (or NULL), read before any other call on it.
        call!(self, fmi3GetString(vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr(), n);
            "valueReferences={vrs:?}, values={}", unsafe { CStrings::new(&ptrs) })?;
        // SAFETY: the FMU's strings, valid until the next call on it.
        Ok(ptrs.into_iter().map(|p| unsafe { copied(p) }).collect())
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[CString]) -> CallResult {
        let ptrs: Vec<b::fmi3String> = values.iter().map(|s| s.as_ptr()).collect();
        call!(self, fmi3SetString(vrs.as_ptr(), vrs.len(), ptrs.as_ptr(), ptrs.len());
            "valueReferences={:?}, values={:?}", vrs, values)
    }

    /// `n` binary values, copied before any other call can invalidate them.
    pub fn get_binary(&mut self, vrs: &[u32], n: usize) -> CallResult<Vec<Vec<u8>>> {
        let mut sizes = vec![0usize; n];
        let mut ptrs: Vec<b::fmi3Binary> = vec![std::ptr::null(); n];
        call!(self, fmi3GetBinary(vrs.as_ptr(), vrs.len(), sizes.as_mut_ptr(), ptrs.as_mut_ptr(), n);
            "valueReferences={vrs:?}, values={}", Sizes(&sizes))?;
        Ok(ptrs
            .iter()
            .zip(&sizes)
            .map(|(&p, &size)| {
                if p.is_null() || size == 0 {
                    return Vec::new();
                }
                // SAFETY: the FMU's `size` bytes at `p`, valid until the
                // next call on it.
                unsafe { std::slice::from_raw_parts(p, size) }.to_vec()
            })
            .collect())
    }

    pub fn set_binary(&mut self, vrs: &[u32], values: &[Vec<u8>]) -> CallResult {
        let sizes: Vec<usize> = values.iter().map(Vec::len).collect();
        let ptrs: Vec<b::fmi3Binary> = values.iter().map(|v| v.as_ptr()).collect();
        call!(self, fmi3SetBinary(vrs.as_ptr(), vrs.len(), sizes.as_ptr(), ptrs.as_ptr(), ptrs.len());
            "valueReferences={vrs:?}, values={}", Sizes(&sizes))
    }

    /// `fmi3DoStep`, with where and why the FMU stopped. The instance was
    /// made with `earlyReturnAllowed = false`: an early return without
    /// `terminateSimulation` is an error (as fmusim has it), naming where
    /// the FMU stopped.
    #[inline(always)]
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult<Stepped> {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, t + h);
        call!(
            self,
            fmi3DoStep(t, h, true, &mut event, &mut terminate, &mut early, &mut last);
            "currentCommunicationPoint={t:?}, communicationStepSize={h:?}, noSetFMUStatePriorToCurrentPoint=true, \
             eventHandlingNeeded={event}, terminateSimulation={terminate}, earlyReturn={early}, \
             lastSuccessfulTime={last:?}"
        )?;
        if early && !terminate {
            return Err(early_return(last));
        }
        let short = terminate && last.is_finite();
        Ok(Stepped { terminated: terminate, last_time: short.then_some(last), event })
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        call!(self, fmi3EnterEventMode())
    }

    pub fn update_discrete_states(&mut self) -> CallResult<EventInfo> {
        let (mut update, mut terminate, mut nominals, mut values, mut defined, mut next) =
            (false, false, false, false, false, 0.0);
        call!(
            self,
            fmi3UpdateDiscreteStates(&mut update, &mut terminate, &mut nominals, &mut values, &mut defined, &mut next);
            "discreteStatesNeedUpdate={update}, terminateSimulation={terminate}, \
             nominalsOfContinuousStatesChanged={nominals}, valuesOfContinuousStatesChanged={values}, \
             nextEventTimeDefined={defined}, nextEventTime={next:?}"
        )?;
        Ok(EventInfo {
            discrete_states_need_update: update,
            terminate_simulation: terminate,
            nominals_changed: nominals,
            values_changed: values,
            next_event_time: defined.then_some(next),
        })
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        call!(self, fmi3EnterContinuousTimeMode())
    }

    /// `(enter event mode, terminate simulation)`.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        let (mut event, mut terminate) = (false, false);
        call!(
            self,
            fmi3CompletedIntegratorStep(true, &mut event, &mut terminate);
            "noSetFMUStatePriorToCurrentPoint=true, enterEventMode={event}, terminateSimulation={terminate}"
        )?;
        Ok((event, terminate))
    }

    pub fn set_time(&mut self, t: f64) -> CallResult {
        call!(self, fmi3SetTime(t); "time={:?}", t)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        call!(self, fmi3SetContinuousStates(x.as_ptr(), x.len()); "continuousStates={:?}", x)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        call!(self, fmi3GetContinuousStates(x.as_mut_ptr(), x.len()); "continuousStates={:?}", &*x)
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        call!(self, fmi3GetContinuousStateDerivatives(dx.as_mut_ptr(), dx.len()); "derivatives={:?}", &*dx)
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        call!(self, fmi3GetEventIndicators(z.as_mut_ptr(), z.len()); "eventIndicators={:?}", &*z)
    }

    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> CallResult {
        call!(self, fmi3GetNominalsOfContinuousStates(nominals.as_mut_ptr(), nominals.len()); "nominals={:?}", &*nominals)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // no call at all after Fatal, not even this one
        if self.gate.health().may_free() {
            // SAFETY: the module's argument; the instance is not used again.
            unsafe { self.lib.binding.fmi3FreeInstance(self.c) };
            if let Some(calls) = &self.calls {
                calls.returned("fmi3FreeInstance", format_args!(""), "");
            }
        }
    }
}

/// An early return the master did not allow.
#[cold]
#[inline(never)]
fn early_return(last: f64) -> CallError {
    let reason = format!(
        "returned early (earlyReturn = true, lastSuccessfulTime = {last} s), which the master does not allow \
         (it instantiates with earlyReturnAllowed = false)"
    );
    CallError { call: "fmi3DoStep", status: Status::Ok, reason: Some(reason) }
}

/// A string value as C needs it.
pub fn c_value(s: &str) -> Result<CString, LoadError> {
    c_string("a String value", s)
}
