//! FMI 2.0: the library and one instance of it, every call the engine
//! makes. The module's safety argument is in [`super`].

use super::calls_log::{CStrings, CallLogger};
use super::log::{gannet_fmi2_logger, LogSink};
use super::{
    c_string, check, copied, CallError, CallResult, EventInfo, FmuState, Gate, Health, Kind, LoadError, Status, Stepped,
};
use fmi_sys::fmi2 as b;
use std::ffi::CString;
use std::sync::Arc;

library!(
    "2.0",
    b::Fmi2Binding,
    common: [
        fmi2Instantiate,
        fmi2FreeInstance,
        fmi2SetupExperiment,
        fmi2EnterInitializationMode,
        fmi2ExitInitializationMode,
        fmi2Terminate,
        fmi2Reset,
        fmi2GetReal,
        fmi2GetInteger,
        fmi2GetBoolean,
        fmi2GetString,
        fmi2SetReal,
        fmi2SetInteger,
        fmi2SetBoolean,
        fmi2SetString,
    ],
    co_simulation: [
        fmi2DoStep,
        fmi2GetBooleanStatus,
        fmi2GetRealStatus,
    ],
    model_exchange: [
        fmi2EnterEventMode,
        fmi2NewDiscreteStates,
        fmi2EnterContinuousTimeMode,
        fmi2CompletedIntegratorStep,
        fmi2SetTime,
        fmi2SetContinuousStates,
        fmi2GetDerivatives,
        fmi2GetEventIndicators,
        fmi2GetContinuousStates,
        fmi2GetNominalsOfContinuousStates,
    ],
    optional: [
        fmi2GetFMUstate,
        fmi2SetFMUstate,
        fmi2FreeFMUstate,
        fmi2SerializedFMUstateSize,
        fmi2SerializeFMUstate,
        fmi2DeSerializeFMUstate,
    ],
);

/// One FMI 2.0 instance.
pub struct Instance {
    // field order: the instance is freed (Drop) before the sink and the
    // callbacks it points to, and before the library is unloaded
    lib: Arc<Library>,
    c: b::fmi2Component,
    sink: Box<LogSink>,
    /// What the instance may still be called for (no call after Fatal),
    /// and whether its calls are logged, in one byte.
    gate: Gate,
    _callbacks: Box<b::fmi2CallbackFunctions>,
    _strings: [CString; 3],
    /// fmi2Boolean scratch for Boolean get/set.
    booleans: Vec<b::fmi2Boolean>,
    /// Where the calls are logged, if they are (the gate says so).
    calls: Option<Box<CallLogger>>,
}

mod state;

impl Instance {
    /// `fmi2Instantiate` for `kind`, the messages going to `sink`.
    pub fn new(
        lib: Arc<Library>,
        kind: Kind,
        name: &str,
        guid: &str,
        resource_uri: &str,
        sink: Box<LogSink>,
        logging: bool,
    ) -> Result<Instance, LoadError> {
        let strings =
            [c_string("the instance name", name)?, c_string("the GUID", guid)?, c_string("the URI", resource_uri)?];
        let callbacks = Box::new(b::fmi2CallbackFunctions {
            logger: Some(gannet_fmi2_logger),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: sink.environment(),
        });
        let fmu_type = match kind {
            Kind::CoSimulation => b::fmi2Type_fmi2CoSimulation,
            Kind::ModelExchange => b::fmi2Type_fmi2ModelExchange,
        };
        // SAFETY: the module's argument; the strings and the callbacks live
        // as long as the instance (they are its fields).
        let c = unsafe {
            lib.binding.fmi2Instantiate(
                strings[0].as_ptr(),
                fmu_type,
                strings[1].as_ptr(),
                strings[2].as_ptr(),
                &*callbacks,
                0,
                logging as b::fmi2Boolean,
            )
        };
        let calls = sink.calls().cloned().map(Box::new);
        if let Some(calls) = &calls {
            calls.returned(
                "fmi2Instantiate",
                format_args!(
                    "instanceName={name:?}, fmuType={}, fmuGUID={guid:?}, fmuResourceLocation={resource_uri:?}, \
                     visible=false, loggingOn={logging}",
                    if kind == Kind::CoSimulation { "fmi2CoSimulation" } else { "fmi2ModelExchange" }
                ),
                if c.is_null() { "NULL" } else { "OK" },
            );
        }
        if c.is_null() {
            return Err(LoadError::Instantiate { call: "fmi2Instantiate", reason: sink.take_errors() });
        }
        Ok(Instance {
            lib,
            c,
            sink,
            gate: Gate::new(calls.is_some()),
            _callbacks: callbacks,
            _strings: strings,
            booleans: Vec::new(),
            calls,
        })
    }

    /// The messages this instance logged.
    pub fn sink(&self) -> &LogSink {
        &self.sink
    }

    /// `fmi2SetupExperiment` then `fmi2EnterInitializationMode`.
    pub fn enter_initialization_mode(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> CallResult {
        let (tolerance_defined, stop_defined) = (tolerance.is_some(), stop.is_some());
        let (tolerance, stop) = (tolerance.unwrap_or(0.0), stop.unwrap_or(0.0));
        call!(
            self,
            fmi2SetupExperiment(tolerance_defined as b::fmi2Boolean, tolerance, start, stop_defined as b::fmi2Boolean, stop);
            "toleranceDefined={tolerance_defined}, tolerance={tolerance:?}, startTime={start:?}, \
             stopTimeDefined={stop_defined}, stopTime={stop:?}"
        )?;
        call!(self, fmi2EnterInitializationMode())
    }

    pub fn exit_initialization_mode(&mut self) -> CallResult {
        call!(self, fmi2ExitInitializationMode())
    }

    pub fn terminate(&mut self) -> CallResult {
        call!(self, fmi2Terminate())
    }

    /// `Reset`, allowed after Error too; a successful one makes the
    /// instance healthy again.
    pub fn reset(&mut self) -> CallResult {
        call!(self, fmi2Reset())?;
        self.gate.set(Health::Healthy);
        Ok(())
    }

    /// What the instance may still be called for.
    pub fn health(&self) -> Health {
        self.gate.health()
    }

    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        debug_assert_eq!(vrs.len(), out.len());
        call!(self, fmi2GetReal(vrs.as_ptr(), vrs.len(), out.as_mut_ptr()); "vr={:?}, value={:?}", vrs, &*out)
    }

    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        debug_assert_eq!(vrs.len(), values.len());
        call!(self, fmi2SetReal(vrs.as_ptr(), vrs.len(), values.as_ptr()); "vr={:?}, value={:?}", vrs, values)
    }

    #[inline(always)]
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        debug_assert_eq!(vrs.len(), out.len());
        call!(self, fmi2GetInteger(vrs.as_ptr(), vrs.len(), out.as_mut_ptr()); "vr={:?}, value={:?}", vrs, &*out)
    }

    #[inline(always)]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        debug_assert_eq!(vrs.len(), values.len());
        call!(self, fmi2SetInteger(vrs.as_ptr(), vrs.len(), values.as_ptr()); "vr={:?}, value={:?}", vrs, values)
    }

    #[inline(always)]
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        debug_assert_eq!(vrs.len(), out.len());
        if self.booleans.len() < vrs.len() {
            self.booleans.resize(vrs.len(), 0);
        }
        let ints = &mut self.booleans[..vrs.len()];
        let r =
            call!(self, fmi2GetBoolean(vrs.as_ptr(), vrs.len(), ints.as_mut_ptr()); "vr={:?}, value={:?}", vrs, &*ints);
        for (o, i) in out.iter_mut().zip(ints.iter()) {
            *o = *i != 0;
        }
        r
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        debug_assert_eq!(vrs.len(), values.len());
        let mut ints = std::mem::take(&mut self.booleans);
        ints.clear();
        ints.extend(values.iter().map(|&v| v as b::fmi2Boolean));
        let r = call!(self, fmi2SetBoolean(vrs.as_ptr(), vrs.len(), ints.as_ptr()); "vr={:?}, value={:?}", vrs, &*ints);
        self.booleans = ints;
        r
    }

    /// The strings copied before any other call can invalidate them.
    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<Vec<String>> {
        let mut ptrs: Vec<b::fmi2String> = vec![std::ptr::null(); vrs.len()];
        // SAFETY (the log's): the FMU's strings (or NULL), read before any other call on it.
        call!(self, fmi2GetString(vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()); "vr={vrs:?}, value={}", unsafe {
            CStrings::new(&ptrs)
        })?;
        // SAFETY: the FMU's strings, valid until the next call on it.
        Ok(ptrs.into_iter().map(|p| unsafe { copied(p) }).collect())
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[CString]) -> CallResult {
        debug_assert_eq!(vrs.len(), values.len());
        let ptrs: Vec<b::fmi2String> = values.iter().map(|s| s.as_ptr()).collect();
        call!(self, fmi2SetString(vrs.as_ptr(), vrs.len(), ptrs.as_ptr()); "vr={:?}, value={:?}", vrs, values)
    }

    /// `fmi2DoStep`; a Discard asks `fmi2Terminated` whether the FMU ended
    /// the simulation (then it is no error) and where it stopped.
    #[inline(always)]
    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult<Stepped> {
        let step = call!(
            self,
            fmi2DoStep(t, h, 1);
            "currentCommunicationPoint={:?}, communicationStepSize={:?}, noSetFMUStatePriorToCurrentPoint=true",
            t,
            h
        );
        match step {
            Ok(()) => Ok(Stepped::default()),
            Err(e) if e.status == Status::Discard => {
                let mut terminated: b::fmi2Boolean = 0;
                let mut last = f64::NAN;
                let asked = call!(
                    self,
                    fmi2GetBooleanStatus(b::fmi2StatusKind_fmi2Terminated, &mut terminated);
                    "s=fmi2Terminated, value={terminated}"
                );
                let _ = call!(
                    self,
                    fmi2GetRealStatus(b::fmi2StatusKind_fmi2LastSuccessfulTime, &mut last);
                    "s=fmi2LastSuccessfulTime, value={last:?}"
                );
                if asked.is_ok() && terminated != 0 {
                    Ok(Stepped { terminated: true, last_time: last.is_finite().then_some(last), event: false })
                } else {
                    Err(e)
                }
            }
            Err(e) => Err(e),
        }
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        call!(self, fmi2EnterEventMode())
    }

    pub fn new_discrete_states(&mut self) -> CallResult<EventInfo> {
        let mut info = b::fmi2EventInfo {
            newDiscreteStatesNeeded: 0,
            terminateSimulation: 0,
            nominalsOfContinuousStatesChanged: 0,
            valuesOfContinuousStatesChanged: 0,
            nextEventTimeDefined: 0,
            nextEventTime: 0.0,
        };
        call!(
            self,
            fmi2NewDiscreteStates(&mut info);
            "newDiscreteStatesNeeded={}, terminateSimulation={}, nominalsOfContinuousStatesChanged={}, \
             valuesOfContinuousStatesChanged={}, nextEventTimeDefined={}, nextEventTime={:?}",
            info.newDiscreteStatesNeeded,
            info.terminateSimulation,
            info.nominalsOfContinuousStatesChanged,
            info.valuesOfContinuousStatesChanged,
            info.nextEventTimeDefined,
            info.nextEventTime
        )?;
        Ok(EventInfo {
            discrete_states_need_update: info.newDiscreteStatesNeeded != 0,
            terminate_simulation: info.terminateSimulation != 0,
            nominals_changed: info.nominalsOfContinuousStatesChanged != 0,
            values_changed: info.valuesOfContinuousStatesChanged != 0,
            next_event_time: (info.nextEventTimeDefined != 0).then_some(info.nextEventTime),
        })
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        call!(self, fmi2EnterContinuousTimeMode())
    }

    /// `(enter event mode, terminate simulation)`.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        let (mut event, mut terminate): (b::fmi2Boolean, b::fmi2Boolean) = (0, 0);
        call!(
            self,
            fmi2CompletedIntegratorStep(1, &mut event, &mut terminate);
            "noSetFMUStatePriorToCurrentPoint=true, enterEventMode={event}, terminateSimulation={terminate}"
        )?;
        Ok((event != 0, terminate != 0))
    }

    pub fn set_time(&mut self, t: f64) -> CallResult {
        call!(self, fmi2SetTime(t); "time={:?}", t)
    }

    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        call!(self, fmi2SetContinuousStates(x.as_ptr(), x.len()); "x={:?}", x)
    }

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        call!(self, fmi2GetContinuousStates(x.as_mut_ptr(), x.len()); "x={:?}", &*x)
    }

    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        call!(self, fmi2GetDerivatives(dx.as_mut_ptr(), dx.len()); "derivatives={:?}", &*dx)
    }

    pub fn get_event_indicators(&mut self, z: &mut [f64]) -> CallResult {
        call!(self, fmi2GetEventIndicators(z.as_mut_ptr(), z.len()); "eventIndicators={:?}", &*z)
    }

    pub fn get_nominals(&mut self, nominals: &mut [f64]) -> CallResult {
        call!(self, fmi2GetNominalsOfContinuousStates(nominals.as_mut_ptr(), nominals.len()); "x_nominal={:?}", &*nominals)
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        // no call at all after Fatal, not even this one
        if self.gate.health().may_free() {
            // SAFETY: the module's argument; the instance is not used again.
            unsafe { self.lib.binding.fmi2FreeInstance(self.c) };
            if let Some(calls) = &self.calls {
                calls.returned("fmi2FreeInstance", format_args!(""), "");
            }
        }
    }
}

/// An error of a call the FMU could not be asked (never made).
pub fn not_supported(call: &'static str, why: &str) -> CallError {
    CallError { call, status: Status::Error, reason: Some(why.to_string()) }
}
