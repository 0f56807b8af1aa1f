//! The `export_fmi2!` macro: every FMI 2.0 entry point (common,
//! Co-Simulation and Model Exchange), each one call into [`abi`](super::abi).

/// Export `$model` as an FMI 2.0 FMU: Co-Simulation, and Model Exchange if
/// it lists continuous states (`fmi2Instantiate` refuses `fmi2ModelExchange`
/// otherwise). Invoke once, in the model's `cdylib` crate.
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        const _: () = {
            use $crate::fmi2::abi;
            use $crate::fmi2::types::*;
            use $crate::libc::size_t;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi2GetTypesPlatform() -> Fmi2String {
                abi::get_types_platform()
            }

            #[no_mangle]
            pub extern "C" fn fmi2GetVersion() -> Fmi2String {
                abi::get_version()
            }

            // SAFETY (every function below): the caller is an FMI 2.0 master,
            // bound by the standard to pass a component from fmi2Instantiate
            // and arrays of the lengths it names; `abi` checks NULLs, states
            // and values, and contains panics.

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetDebugLogging(c: Fmi2Component, on: Fmi2Boolean, n: size_t, cats: *const Fmi2String) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_debug_logging::<M>(c, on, n, cats) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Instantiate(name: Fmi2String, kind: Fmi2Type, guid: Fmi2String, resources: Fmi2String, functions: *const Fmi2CallbackFunctions, visible: Fmi2Boolean, logging_on: Fmi2Boolean) -> Fmi2Component {
                // SAFETY: see above.
                unsafe { abi::instantiate::<M>(name, kind, guid, resources, functions, visible, logging_on) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
                // SAFETY: see above.
                unsafe { abi::free_instance::<M>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetupExperiment(c: Fmi2Component, tol_defined: Fmi2Boolean, tol: Fmi2Real, start: Fmi2Real, stop_defined: Fmi2Boolean, stop: Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::setup_experiment::<M>(c, tol_defined, tol, start, stop_defined, stop) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2EnterInitializationMode", |i| i.enter_initialization_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2ExitInitializationMode", |i| i.exit_initialization_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2Terminate", |i| i.terminate()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2Reset", |i| i.reset()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_real::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Integer) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_integer::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2Boolean) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_boolean::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *mut Fmi2String) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_string::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetReal(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_real::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetInteger(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Integer) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_integer::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetBoolean(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2Boolean) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_boolean::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetString(c: Fmi2Component, vr: *const Fmi2ValueReference, n: size_t, v: *const Fmi2String) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_string::<M>(c, vr, n, v) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, s: Fmi2FmuState) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2FreeFMUstate(c: Fmi2Component, s: *mut Fmi2FmuState) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializedFMUstateSize(c: Fmi2Component, s: Fmi2FmuState, size: *mut size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::serialized_fmu_state_size::<M>(c, s, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SerializeFMUstate(c: Fmi2Component, s: Fmi2FmuState, bytes: *mut Fmi2Byte, size: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2DeSerializeFMUstate(c: Fmi2Component, bytes: *const Fmi2Byte, size: size_t, s: *mut Fmi2FmuState) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDirectionalDerivative(c: Fmi2Component, _u: *const Fmi2ValueReference, _nu: size_t, _k: *const Fmi2ValueReference, _nk: size_t, _dk: *const Fmi2Real, _du: *mut Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi2GetDirectionalDerivative", "providesDirectionalDerivative is false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetRealInputDerivatives(c: Fmi2Component, _vr: *const Fmi2ValueReference, _n: size_t, _order: *const Fmi2Integer, _v: *const Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi2SetRealInputDerivatives", "canInterpolateInputs is false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(c: Fmi2Component, _vr: *const Fmi2ValueReference, _n: size_t, _order: *const Fmi2Integer, _v: *mut Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi2GetRealOutputDerivatives", "maxOutputDerivativeOrder is 0") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2DoStep(c: Fmi2Component, t: Fmi2Real, h: Fmi2Real, no_prior: Fmi2Boolean) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::do_step::<M>(c, t, h, no_prior) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi2CancelStep", "doStep is synchronous and never pending") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStatus(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut Fmi2Status) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_status_value::<M, Fmi2Status>(c, "fmi2GetStatus", kind, v, |_, _| None) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetRealStatus(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe {
                    abi::get_status_value::<M, Fmi2Real>(c, "fmi2GetRealStatus", kind, v, |i, k| {
                        (k == FMI2_LAST_SUCCESSFUL_TIME).then(|| i.time())
                    })
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut Fmi2Integer) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_status_value::<M, Fmi2Integer>(c, "fmi2GetIntegerStatus", kind, v, |_, _| None) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut Fmi2Boolean) -> Fmi2Status {
                // SAFETY: see above.
                unsafe {
                    abi::get_status_value::<M, Fmi2Boolean>(c, "fmi2GetBooleanStatus", kind, v, |_, k| {
                        (k == FMI2_TERMINATED).then_some(FMI2_FALSE)
                    })
                }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetStringStatus(c: Fmi2Component, kind: Fmi2StatusKind, v: *mut Fmi2String) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_status_value::<M, Fmi2String>(c, "fmi2GetStringStatus", kind, v, |_, _| None) }
            }
            // ---- Model Exchange ----

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterEventMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2EnterEventMode", |i| i.enter_event_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2NewDiscreteStates(c: Fmi2Component, info: *mut Fmi2EventInfo) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::new_discrete_states::<M>(c, info) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: Fmi2Component) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi2EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2CompletedIntegratorStep(c: Fmi2Component, no_prior: Fmi2Boolean, enter_event_mode: *mut Fmi2Boolean, terminate: *mut Fmi2Boolean) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::completed_integrator_step::<M>(c, no_prior, enter_event_mode, terminate) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetTime(c: Fmi2Component, t: Fmi2Real) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::set_time::<M>(c, t) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2SetContinuousStates(c: Fmi2Component, x: *const Fmi2Real, n: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::vector_in::<M>(c, "fmi2SetContinuousStates", x, n, |i, x| i.set_continuous_states(x)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetDerivatives(c: Fmi2Component, dx: *mut Fmi2Real, n: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi2GetDerivatives", dx, n, |i, dx| i.get_derivatives(dx)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetEventIndicators(c: Fmi2Component, _z: *mut Fmi2Real, n: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::get_event_indicators::<M>(c, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetContinuousStates(c: Fmi2Component, x: *mut Fmi2Real, n: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi2GetContinuousStates", x, n, |i, x| i.get_continuous_states(x)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(c: Fmi2Component, x: *mut Fmi2Real, n: size_t) -> Fmi2Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi2GetNominalsOfContinuousStates", x, n, |i, x| i.get_nominals(x)) }
            }
        };
    };
}
