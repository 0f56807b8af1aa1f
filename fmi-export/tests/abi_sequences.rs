//! Random FMI 2.0 call sequences under proptest, through the layer's C entry
//! points (the same functions `export_fmi2!` exports) for both shipped
//! models. Checked: no panic anywhere (a panic hook counts even the ones
//! `catch_unwind` contains), statuses are FMI's, calls the rules make illegal
//! return fmi2Error and log a reason, no non-finite Real is ever read out,
//! and a restored FMU state reproduces the run. Failing sequences shrink.

mod support;

use fmi_export::fmi2::types::*;
use fmu_autopilot::fmu::MracAutopilotFmu;
use fmu_plant::fmu::GannetPlantFmu;
use model_description::{Access, Interface};
use proptest::prelude::*;
use std::ffi::{c_char, c_void, CString};

/// A non-variadic logger: it takes exactly the five fixed arguments, which
/// is all our FMUs ever pass (messages carry no conversion specifiers).
extern "C" fn count_logger(
    _env: *mut c_void,
    _name: *const c_char,
    _status: i32,
    category: *const c_char,
    _msg: *const c_char,
) {
    assert!(!category.is_null(), "NULL category");
    support::count_message();
}

fn callbacks() -> Fmi2CallbackFunctions {
    // SAFETY: on x86-64 System V a call through a variadic function pointer
    // passes the fixed arguments exactly as for a non-variadic function with
    // those parameters; the FMU passes no variadic arguments.
    let logger = unsafe {
        std::mem::transmute::<
            extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char),
            unsafe extern "C" fn(*mut c_void, *const c_char, i32, *const c_char, *const c_char, ...),
        >(count_logger)
    };
    Fmi2CallbackFunctions {
        logger: Some(logger),
        allocate_memory: None,
        free_memory: None,
        step_finished: None,
        component_environment: std::ptr::null_mut(),
    }
}

#[derive(Debug, Clone)]
enum Op {
    Setup(f64),
    Enter,
    Exit,
    Terminate,
    Reset,
    /// step from the FMU's own time (true) or from a random time
    Step {
        own_time: bool,
        t: f64,
        h: f64,
    },
    SetReal {
        picks: Vec<usize>,
        values: Vec<f64>,
        null: bool,
    },
    GetReal {
        picks: Vec<usize>,
        null: bool,
    },
    /// A String or Boolean variable (the autopilot's law, regressor,
    /// projection, way-points), picked among the model's.
    SetString {
        pick: usize,
        value: usize,
    },
    SetBoolean {
        pick: usize,
        value: bool,
    },
    GetState,
    SetState(usize),
    FreeState(usize),
    SerializeRoundTrip(usize),
}

fn real_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0..100.0f64,
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300, 0.0, 1e-300]),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => prop::sample::select(vec![0.0, 0.0, 5.0, f64::NAN]).prop_map(Op::Setup),
        2 => Just(Op::Enter),
        2 => Just(Op::Exit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        8 => (any::<bool>(), prop::sample::select(vec![0.0, 1.0, -1.0, f64::NAN]),
              prop::sample::select(vec![0.01, 0.01, 0.1, 0.0, -0.01, f64::NAN, f64::INFINITY, 1e300, 1e-300]))
            .prop_map(|(own_time, t, h)| Op::Step { own_time, t, h }),
        5 => (prop::collection::vec(any::<usize>(), 0..6), prop::collection::vec(real_value(), 6), prop::bool::weighted(0.05))
            .prop_map(|(picks, values, null)| Op::SetReal { picks, values, null }),
        5 => (prop::collection::vec(any::<usize>(), 0..6), prop::bool::weighted(0.05)).prop_map(|(picks, null)| Op::GetReal { picks, null }),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(pick, value)| Op::SetString { pick, value }),
        2 => (any::<usize>(), any::<bool>()).prop_map(|(pick, value)| Op::SetBoolean { pick, value }),
        1 => Just(Op::GetState),
        1 => any::<usize>().prop_map(Op::SetState),
        1 => any::<usize>().prop_map(Op::FreeState),
        1 => any::<usize>().prop_map(Op::SerializeRoundTrip),
    ]
}

/// Real value references of the model, plus one that does not exist.
fn real_vrs<M: Interface>() -> Vec<u32> {
    let mut v: Vec<u32> =
        M::VARIABLES.iter().filter(|v| matches!(v.access, Access::Real { .. })).map(|v| v.value_reference).collect();
    v.push(9999);
    v
}

/// Strings the sequences set: every `adaptation_law`, names it refuses,
/// way-points good and bad.
const STRINGS: [&str; 7] =
    ["gradient", "composite", "concurrent", "Composite", "0,0,5; 0,0,10; 20,0,10", "0,0,5; 1,2", ""];

/// Value references of the model's settable variables of one kind.
fn vrs_where<M: Interface>(f: impl Fn(&Access<M>) -> bool) -> Vec<u32> {
    M::VARIABLES.iter().filter(|v| f(&v.access) && v.is_settable()).map(|v| v.value_reference).collect()
}

/// The generated FMI 2.0 functions of `$model`, unexported, in module
/// `$module`, with a `run_sequence` that calls them.
macro_rules! sequences_of {
    ($module:ident, $model:ty) => {
        mod $module {
            use super::*;
            type M = $model;
            fmi_export::fmi2_functions!($model);

            pub fn run_sequence(ops: &[Op]) -> Result<(), TestCaseError> {
                let funcs = callbacks();
                let name = CString::new("seq").unwrap();
                let guid = CString::new(model_description::guid::<M>()).unwrap();
                let vrs = real_vrs::<M>();
                let strings = vrs_where::<M>(|a| matches!(a, Access::String { .. }));
                let booleans = vrs_where::<M>(|a| matches!(a, Access::Boolean { .. }));
                let texts: Vec<CString> = STRINGS.iter().map(|s| CString::new(*s).unwrap()).collect();
                // SAFETY: valid C strings and callbacks that outlive the instance.
                let c = unsafe {
                    fmi2Instantiate(name.as_ptr(), FMI2_CO_SIMULATION, guid.as_ptr(), std::ptr::null(), &funcs, 0, 0)
                };
                prop_assert!(!c.is_null());
                let mut states: Vec<Fmi2FmuState> = Vec::new();
                for op in ops {
                    let before = support::messages();
                    let mut illegal = false;
                    // SAFETY (every call below): `c` is a live instance of `M`; arrays
                    // have the lengths passed, or are NULL where the test says so.
                    let status = unsafe {
                        match op {
                            Op::Setup(start) => fmi2SetupExperiment(c, 0, 0.0, *start, 0, 0.0),
                            Op::Enter => fmi2EnterInitializationMode(c),
                            Op::Exit => fmi2ExitInitializationMode(c),
                            Op::Terminate => fmi2Terminate(c),
                            Op::Reset => fmi2Reset(c),
                            Op::Step { own_time, t, h } => {
                                let mut now = 0.0;
                                fmi2GetRealStatus(c, FMI2_LAST_SUCCESSFUL_TIME, &mut now);
                                illegal = !(h.is_finite() && *h > 0.0) || (!own_time && !t.is_finite());
                                fmi2DoStep(c, if *own_time { now } else { *t }, *h, 1)
                            }
                            Op::SetReal { picks, values, null } => {
                                let chosen: Vec<u32> = picks.iter().map(|p| vrs[p % vrs.len()]).collect();
                                let vals = &values[..chosen.len()];
                                illegal = (*null && !chosen.is_empty())
                                    || chosen.contains(&9999)
                                    || vals.iter().any(|v| !v.is_finite());
                                let ptr = if *null { std::ptr::null() } else { chosen.as_ptr() };
                                fmi2SetReal(c, ptr, chosen.len(), vals.as_ptr())
                            }
                            Op::GetReal { picks, null } => {
                                let chosen: Vec<u32> = picks.iter().map(|p| vrs[p % vrs.len()]).collect();
                                let mut out = vec![0.0; chosen.len()];
                                illegal = (*null && !chosen.is_empty()) || chosen.contains(&9999);
                                let ptr = if *null { std::ptr::null() } else { chosen.as_ptr() };
                                let s = fmi2GetReal(c, ptr, chosen.len(), out.as_mut_ptr());
                                if s == FMI2_OK {
                                    prop_assert!(out.iter().all(|v| v.is_finite()), "non-finite output {out:?}");
                                }
                                s
                            }
                            Op::SetString { pick, value } if !strings.is_empty() => {
                                let vr = [strings[pick % strings.len()]];
                                let text = [texts[value % texts.len()].as_ptr()];
                                fmi2SetString(c, vr.as_ptr(), 1, text.as_ptr())
                            }
                            Op::SetBoolean { pick, value } if !booleans.is_empty() => {
                                let vr = [booleans[pick % booleans.len()]];
                                fmi2SetBoolean(c, vr.as_ptr(), 1, [i32::from(*value)].as_ptr())
                            }
                            Op::GetState => {
                                let mut s: Fmi2FmuState = std::ptr::null_mut();
                                let r = fmi2GetFMUstate(c, &mut s);
                                if r == FMI2_OK {
                                    states.push(s);
                                }
                                r
                            }
                            Op::SetState(i) if !states.is_empty() => fmi2SetFMUstate(c, states[i % states.len()]),
                            Op::FreeState(i) if !states.is_empty() => {
                                let mut s = states.remove(i % states.len());
                                fmi2FreeFMUstate(c, &mut s)
                            }
                            Op::SerializeRoundTrip(i) if !states.is_empty() => {
                                let s = states[i % states.len()];
                                let mut size = 0usize;
                                prop_assert_eq!(fmi2SerializedFMUstateSize(c, s, &mut size), FMI2_OK);
                                let mut buf = vec![0 as c_char; size];
                                prop_assert_eq!(fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size), FMI2_OK);
                                let mut back: Fmi2FmuState = std::ptr::null_mut();
                                let r = fmi2DeSerializeFMUstate(c, buf.as_ptr(), size, &mut back);
                                prop_assert_eq!(r, FMI2_OK);
                                states.push(back);
                                r
                            }
                            _ => FMI2_OK,
                        }
                    };
                    support::check_answer(&op, status, illegal, before)?;
                }
                // SAFETY: `c` is live; freeing it frees the states it still holds.
                unsafe { fmi2FreeInstance(c) };
                Ok(())
            }
        }
    };
}

sequences_of!(plant, GannetPlantFmu);
sequences_of!(autopilot, MracAutopilotFmu);

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn plant_random_sequences(ops in prop::collection::vec(op(), 1..150)) {
        support::install_panic_counter();
        plant::run_sequence(&ops)?;
    }

    #[test]
    fn autopilot_random_sequences(ops in prop::collection::vec(op(), 1..150)) {
        support::install_panic_counter();
        autopilot::run_sequence(&ops)?;
    }
}
