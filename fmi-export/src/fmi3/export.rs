//! The `export_fmi3!` macro: every FMI 3.0 entry point, each one call into
//! [`abi`](super::abi).

/// Export `$model` as an FMI 3.0 FMU: Co-Simulation, and Model Exchange if
/// it lists continuous states. Invoke once, in the model's `cdylib` crate,
/// beside `export_fmi2!` (the function names do not overlap).
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        const _: () = {
            use $crate::fmi3::abi;
            use $crate::fmi3::types::*;
            use $crate::libc::size_t;
            use $crate::Kind;
            type M = $model;

            #[no_mangle]
            pub extern "C" fn fmi3GetVersion() -> Fmi3String {
                abi::get_version()
            }

            // SAFETY (every function below): the caller is an FMI 3.0 master,
            // bound by the standard to pass an instance from fmi3Instantiate*
            // and arrays of the lengths it names; `abi` checks NULLs, states
            // and values, and contains panics.

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetDebugLogging(c: Fmi3Instance, on: Fmi3Boolean, n: size_t, cats: *const Fmi3String) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_debug_logging::<M>(c, on, n, cats) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateModelExchange(name: Fmi3String, token: Fmi3String, resources: Fmi3String, _visible: Fmi3Boolean, logging_on: Fmi3Boolean, env: Fmi3InstanceEnvironment, log: Fmi3LogMessageCallback) -> Fmi3Instance {
                // SAFETY: see above.
                unsafe { abi::instantiate::<M>(Kind::ModelExchange, "fmi3InstantiateModelExchange", name, token, resources, logging_on, None, env, log) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateCoSimulation(name: Fmi3String, token: Fmi3String, resources: Fmi3String, _visible: Fmi3Boolean, logging_on: Fmi3Boolean, event_mode_used: Fmi3Boolean, _early_return_allowed: Fmi3Boolean, _required: *const Fmi3ValueReference, _n_required: size_t, env: Fmi3InstanceEnvironment, log: Fmi3LogMessageCallback, _intermediate: Fmi3IntermediateUpdateCallback) -> Fmi3Instance {
                // SAFETY: see above.
                unsafe { abi::instantiate::<M>(Kind::CoSimulation, "fmi3InstantiateCoSimulation", name, token, resources, logging_on, abi::co_simulation_refusal(event_mode_used), env, log) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(_name: Fmi3String, _token: Fmi3String, _resources: Fmi3String, _visible: Fmi3Boolean, _logging_on: Fmi3Boolean, env: Fmi3InstanceEnvironment, log: Fmi3LogMessageCallback, _clock_update: Fmi3ClockUpdateCallback, _lock: Fmi3LockPreemptionCallback, _unlock: Fmi3UnlockPreemptionCallback) -> Fmi3Instance {
                // SAFETY: see above.
                unsafe { abi::refuse_scheduled_execution(env, log) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
                // SAFETY: see above.
                unsafe { abi::free_instance::<M>(c) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterInitializationMode(c: Fmi3Instance, _tol_defined: Fmi3Boolean, _tol: Fmi3Float64, start: Fmi3Float64, stop_defined: Fmi3Boolean, stop: Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::enter_initialization_mode::<M>(c, start, stop_defined, stop) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi3ExitInitializationMode", |i| i.exit_initialization_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterEventMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi3EnterEventMode", |i| i.enter_event_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Terminate(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi3Terminate", |i| i.terminate()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3Reset(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi3Reset", |i| i.reset()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::simple_call::<M>(c, "fmi3EnterContinuousTimeMode", |i| i.enter_continuous_time_mode()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Float64, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_float64::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Float64, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_float64::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Int32, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_int32::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Int32, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_int32::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBoolean(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3Boolean, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_boolean::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBoolean(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3Boolean, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_boolean::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetString(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *mut Fmi3String, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_string::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetString(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, v: *const Fmi3String, nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_string::<M>(c, vr, nvr, v, nv) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFloat32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3Float32, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetFloat32", "Float32", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFloat32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3Float32, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetFloat32", "Float32", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt8(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3Int8, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetInt8", "Int8", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt8(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3Int8, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetInt8", "Int8", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt8(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3UInt8, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetUInt8", "UInt8", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt8(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3UInt8, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetUInt8", "UInt8", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt16(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3Int16, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetInt16", "Int16", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt16(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3Int16, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetInt16", "Int16", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt16(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3UInt16, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetUInt16", "UInt16", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt16(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3UInt16, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetUInt16", "UInt16", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3UInt32, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetUInt32", "UInt32", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt32(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3UInt32, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetUInt32", "UInt32", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3Int64, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetInt64", "Int64", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3Int64, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetInt64", "Int64", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetUInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3UInt64, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetUInt64", "UInt64", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetUInt64(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3UInt64, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetUInt64", "UInt64", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetBinary(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _sizes: *mut size_t, _v: *mut Fmi3Binary, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetBinary", "Binary", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetBinary(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _sizes: *const size_t, _v: *const Fmi3Binary, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetBinary", "Binary", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetClock(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *mut Fmi3Clock) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3GetClock", "Clock", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetClock(c: Fmi3Instance, vr: *const Fmi3ValueReference, nvr: size_t, _v: *const Fmi3Clock) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::no_such_type::<M>(c, "fmi3SetClock", "Clock", vr, nvr) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(c: Fmi3Instance, _vr: Fmi3ValueReference, _n: *mut size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetNumberOfVariableDependencies", "providesPerElementDependencies is false; the dependencies are in ModelStructure") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetVariableDependencies(c: Fmi3Instance, _dependent: Fmi3ValueReference, _ei_dependent: *mut size_t, _independents: *mut Fmi3ValueReference, _ei_independents: *mut size_t, _kinds: *mut Fmi3DependencyKind, _n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetVariableDependencies", "providesPerElementDependencies is false; the dependencies are in ModelStructure") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, s: *mut Fmi3FmuState) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, s: Fmi3FmuState) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, s: *mut Fmi3FmuState) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::free_fmu_state::<M>(c, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Fmi3Instance, s: Fmi3FmuState, size: *mut size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::serialized_fmu_state_size::<M>(c, s, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SerializeFMUState(c: Fmi3Instance, s: Fmi3FmuState, bytes: *mut Fmi3Byte, size: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::serialize_fmu_state::<M>(c, s, bytes, size) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DeserializeFMUState(c: Fmi3Instance, bytes: *const Fmi3Byte, size: size_t, s: *mut Fmi3FmuState) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::deserialize_fmu_state::<M>(c, bytes, size, s) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetDirectionalDerivative(c: Fmi3Instance, _unknowns: *const Fmi3ValueReference, _n_unknowns: size_t, _knowns: *const Fmi3ValueReference, _n_knowns: size_t, _seed: *const Fmi3Float64, _n_seed: size_t, _sensitivity: *mut Fmi3Float64, _n_sensitivity: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetDirectionalDerivative", "providesDirectionalDerivatives is false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetAdjointDerivative(c: Fmi3Instance, _unknowns: *const Fmi3ValueReference, _n_unknowns: size_t, _knowns: *const Fmi3ValueReference, _n_knowns: size_t, _seed: *const Fmi3Float64, _n_seed: size_t, _sensitivity: *mut Fmi3Float64, _n_sensitivity: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetAdjointDerivative", "providesAdjointDerivatives is false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3EnterConfigurationMode", "the FMU has no structural parameters") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ExitConfigurationMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3ExitConfigurationMode", "the FMU has no structural parameters") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalDecimal(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _intervals: *mut Fmi3Float64, _qualifiers: *mut Fmi3IntervalQualifier) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetIntervalDecimal", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetIntervalFraction(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _counters: *mut Fmi3UInt64, _resolutions: *mut Fmi3UInt64, _qualifiers: *mut Fmi3IntervalQualifier) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetIntervalFraction", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftDecimal(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _shifts: *mut Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetShiftDecimal", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetShiftFraction(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _counters: *mut Fmi3UInt64, _resolutions: *mut Fmi3UInt64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetShiftFraction", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalDecimal(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _intervals: *const Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3SetIntervalDecimal", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetIntervalFraction(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _counters: *const Fmi3UInt64, _resolutions: *const Fmi3UInt64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3SetIntervalFraction", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftDecimal(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _shifts: *const Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3SetShiftDecimal", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetShiftFraction(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _counters: *const Fmi3UInt64, _resolutions: *const Fmi3UInt64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3SetShiftFraction", "the FMU has no clocks") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates is false") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3UpdateDiscreteStates(c: Fmi3Instance, need_update: *mut Fmi3Boolean, terminate: *mut Fmi3Boolean, nominals_changed: *mut Fmi3Boolean, values_changed: *mut Fmi3Boolean, next_time_defined: *mut Fmi3Boolean, next_time: *mut Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::update_discrete_states::<M>(c, need_update, terminate, nominals_changed, values_changed, next_time_defined, next_time) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3CompletedIntegratorStep(c: Fmi3Instance, _no_prior: Fmi3Boolean, enter_event_mode: *mut Fmi3Boolean, terminate: *mut Fmi3Boolean) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::completed_integrator_step::<M>(c, enter_event_mode, terminate) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetTime(c: Fmi3Instance, t: Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::set_time::<M>(c, t) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3SetContinuousStates(c: Fmi3Instance, x: *const Fmi3Float64, n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::vector_in::<M>(c, "fmi3SetContinuousStates", x, n, |i, x| i.set_continuous_states(x)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStateDerivatives(c: Fmi3Instance, dx: *mut Fmi3Float64, n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi3GetContinuousStateDerivatives", dx, n, |i, dx| i.get_derivatives(dx)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetEventIndicators(c: Fmi3Instance, _z: *mut Fmi3Float64, n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_event_indicators::<M>(c, n) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetContinuousStates(c: Fmi3Instance, x: *mut Fmi3Float64, n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi3GetContinuousStates", x, n, |i, x| i.get_continuous_states(x)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNominalsOfContinuousStates(c: Fmi3Instance, x: *mut Fmi3Float64, n: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::vector_out::<M>(c, "fmi3GetNominalsOfContinuousStates", x, n, |i, x| i.get_nominals(x)) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(c: Fmi3Instance, n: *mut size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_count::<M>(c, "fmi3GetNumberOfEventIndicators", n, |_| 0) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(c: Fmi3Instance, n: *mut size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::get_count::<M>(c, "fmi3GetNumberOfContinuousStates", n, |i| i.number_of_states()) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3EnterStepMode(c: Fmi3Instance) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3EnterStepMode", "hasEventMode is false: exitInitializationMode enters step mode") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3GetOutputDerivatives(c: Fmi3Instance, _vr: *const Fmi3ValueReference, _nvr: size_t, _orders: *const Fmi3Int32, _v: *mut Fmi3Float64, _nv: size_t) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder is 0") }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3DoStep(c: Fmi3Instance, t: Fmi3Float64, h: Fmi3Float64, _no_prior: Fmi3Boolean, event_handling_needed: *mut Fmi3Boolean, terminate: *mut Fmi3Boolean, early_return: *mut Fmi3Boolean, last_successful_time: *mut Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::do_step::<M>(c, t, h, event_handling_needed, terminate, early_return, last_successful_time) }
            }

            #[no_mangle]
            pub unsafe extern "C" fn fmi3ActivateModelPartition(c: Fmi3Instance, _clock: Fmi3ValueReference, _t: Fmi3Float64) -> Fmi3Status {
                // SAFETY: see above.
                unsafe { abi::unsupported::<M>(c, "fmi3ActivateModelPartition", "the FMU has no Scheduled Execution interface") }
            }
        };
    };
}
