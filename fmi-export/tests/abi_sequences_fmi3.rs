//! Random FMI 3.0 call sequences under proptest, through the layer's C
//! entry points (the same functions `export_fmi3!` exports), for the plant
//! as Co-Simulation and as Model Exchange and for the autopilot. Checked: no
//! panic anywhere, statuses are FMI's, calls the rules make illegal return
//! fmi3Error and log a reason, no non-finite Float64 is read out, and the
//! Model Exchange vectors keep their length rule.

mod support;

use fmi_export::fmi3::types::*;
use fmi_export::Kind;
use fmu_autopilot::fmu::MracAutopilotFmu;
use fmu_plant::fmu::GannetPlantFmu;
use model_description::{Access, Interface};
use proptest::prelude::*;
use std::ffi::{c_char, c_void, CString};

unsafe extern "C" fn count_logger(
    _env: *mut c_void,
    _status: Fmi3Status,
    category: *const c_char,
    message: *const c_char,
) {
    assert!(!category.is_null() && !message.is_null(), "NULL category or message");
    support::count_message();
}

#[derive(Debug, Clone)]
enum Op {
    Enter(f64),
    Exit,
    Terminate,
    Reset,
    Step {
        own_time: bool,
        t: f64,
        h: f64,
    },
    UpdateDiscrete,
    EnterContinuousTime,
    EnterEvent,
    SetTime(f64),
    SetStates {
        n: usize,
        bad: bool,
    },
    GetDerivatives(usize),
    SetFloat64 {
        picks: Vec<usize>,
        values: Vec<f64>,
        extra: bool,
    },
    GetFloat64 {
        picks: Vec<usize>,
        extra: bool,
    },
    /// A String or Boolean variable (the autopilot's law, regressor,
    /// projection, way-points), picked among the model's settable ones.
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
    SerializeRoundTrip(usize),
}

fn real_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -100.0..100.0f64,
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, 0.0]),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![
        1 => prop::sample::select(vec![0.0, 5.0, f64::NAN]).prop_map(Op::Enter),
        2 => Just(Op::Exit),
        1 => Just(Op::Terminate),
        1 => Just(Op::Reset),
        6 => (any::<bool>(), prop::sample::select(vec![0.0, 1.0, f64::NAN]),
              prop::sample::select(vec![0.01, 0.01, 0.1, 0.0, -0.01, f64::NAN, 1e300]))
            .prop_map(|(own_time, t, h)| Op::Step { own_time, t, h }),
        2 => Just(Op::UpdateDiscrete),
        2 => Just(Op::EnterContinuousTime),
        1 => Just(Op::EnterEvent),
        2 => prop::sample::select(vec![0.0, 0.5, 2.0, f64::NAN]).prop_map(Op::SetTime),
        3 => (prop::sample::select(vec![12usize, 12, 12, 0, 5, 13]), prop::bool::weighted(0.2))
            .prop_map(|(n, bad)| Op::SetStates { n, bad }),
        3 => prop::sample::select(vec![12usize, 12, 0, 11]).prop_map(Op::GetDerivatives),
        4 => (prop::collection::vec(any::<usize>(), 0..5), prop::collection::vec(real_value(), 5), prop::bool::weighted(0.1))
            .prop_map(|(picks, values, extra)| Op::SetFloat64 { picks, values, extra }),
        4 => (prop::collection::vec(any::<usize>(), 0..5), prop::bool::weighted(0.1)).prop_map(|(picks, extra)| Op::GetFloat64 { picks, extra }),
        2 => (any::<usize>(), any::<usize>()).prop_map(|(pick, value)| Op::SetString { pick, value }),
        2 => (any::<usize>(), any::<bool>()).prop_map(|(pick, value)| Op::SetBoolean { pick, value }),
        1 => Just(Op::GetState),
        1 => any::<usize>().prop_map(Op::SetState),
        1 => any::<usize>().prop_map(Op::SerializeRoundTrip),
    ]
}

/// Float64 value references: the table's, `time` (0), the derivatives, and
/// one that does not exist.
fn float_vrs<M: Interface>() -> Vec<u32> {
    let mut v: Vec<u32> =
        M::VARIABLES.iter().filter(|v| matches!(v.access, Access::Real { .. })).map(|v| v.value_reference).collect();
    v.push(0);
    v.extend(M::STATES.iter().map(|s| s.derivative_vr));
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

/// The generated FMI 3.0 functions of `$model`, unexported, in module
/// `$module`, with a `run_sequence` that calls them.
macro_rules! sequences_of {
    ($module:ident, $model:ty) => {
        mod $module {
            use super::*;
            type M = $model;
            fmi_export::fmi3_functions!($model);

            pub fn run_sequence(kind: Kind, ops: &[Op]) -> Result<(), TestCaseError> {
                let name = CString::new("seq3").unwrap();
                let token = CString::new(model_description::guid::<M>()).unwrap();
                let vrs = float_vrs::<M>();
                let strings = vrs_where::<M>(|a| matches!(a, Access::String { .. }));
                let booleans = vrs_where::<M>(|a| matches!(a, Access::Boolean { .. }));
                let texts: Vec<CString> = STRINGS.iter().map(|s| CString::new(*s).unwrap()).collect();
                let n_states = M::STATES.len();
                // SAFETY: valid C strings and a logger that outlives the instance.
                let c = unsafe {
                    match kind {
                        Kind::ModelExchange => fmi3InstantiateModelExchange(
                            name.as_ptr(),
                            token.as_ptr(),
                            std::ptr::null(),
                            0,
                            0,
                            std::ptr::null_mut(),
                            Some(count_logger),
                        ),
                        Kind::CoSimulation => fmi3InstantiateCoSimulation(
                            name.as_ptr(),
                            token.as_ptr(),
                            std::ptr::null(),
                            0,
                            0,
                            0,
                            0,
                            std::ptr::null(),
                            0,
                            std::ptr::null_mut(),
                            Some(count_logger),
                            None,
                        ),
                    }
                };
                prop_assert!(!c.is_null());
                let mut states: Vec<Fmi3FmuState> = Vec::new();
                for op in ops {
                    let before = support::messages();
                    let mut illegal = false;
                    // SAFETY (every call below): `c` is a live instance of `M`; arrays
                    // have at least the lengths passed.
                    let status = unsafe {
                        match op {
                            Op::Enter(start) => fmi3EnterInitializationMode(c, 0, 0.0, *start, 0, 0.0),
                            Op::Exit => fmi3ExitInitializationMode(c),
                            Op::Terminate => fmi3Terminate(c),
                            Op::Reset => fmi3Reset(c),
                            Op::Step { own_time, t, h } => {
                                let mut now = [0.0];
                                let _ = fmi3GetFloat64(c, [0u32].as_ptr(), 1, now.as_mut_ptr(), 1);
                                let (mut a, mut b, mut e, mut last) = (0u8, 0u8, 0u8, 0.0);
                                illegal = kind == Kind::ModelExchange
                                    || !(h.is_finite() && *h > 0.0)
                                    || (!own_time && !t.is_finite());
                                fmi3DoStep(
                                    c,
                                    if *own_time { now[0] } else { *t },
                                    *h,
                                    1,
                                    &mut a,
                                    &mut b,
                                    &mut e,
                                    &mut last,
                                )
                            }
                            Op::UpdateDiscrete => {
                                let (mut a, mut b, mut d, mut e, mut f, mut g) = (9u8, 9u8, 9u8, 9u8, 9u8, -1.0);
                                illegal = kind == Kind::CoSimulation;
                                let s = fmi3UpdateDiscreteStates(c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut g);
                                if s == FMI3_OK {
                                    prop_assert_eq!((a, b, d, e, f), (0, 0, 0, 0, 0), "no events, no discrete states");
                                }
                                s
                            }
                            Op::EnterContinuousTime => {
                                illegal = kind == Kind::CoSimulation;
                                fmi3EnterContinuousTimeMode(c)
                            }
                            Op::EnterEvent => {
                                illegal = kind == Kind::CoSimulation;
                                fmi3EnterEventMode(c)
                            }
                            Op::SetTime(t) => {
                                illegal = kind == Kind::CoSimulation || !t.is_finite();
                                fmi3SetTime(c, *t)
                            }
                            Op::SetStates { n, bad } => {
                                let mut x = vec![0.1; *n];
                                if *bad && !x.is_empty() {
                                    x[0] = f64::NAN;
                                }
                                illegal = kind == Kind::CoSimulation || *n != n_states || (*bad && *n > 0);
                                fmi3SetContinuousStates(c, x.as_ptr(), x.len())
                            }
                            Op::GetDerivatives(n) => {
                                let mut dx = vec![0.0; *n];
                                illegal = kind == Kind::CoSimulation || *n != n_states;
                                let s = fmi3GetContinuousStateDerivatives(c, dx.as_mut_ptr(), dx.len());
                                if s == FMI3_OK {
                                    prop_assert!(dx.iter().all(|v| v.is_finite()), "non-finite derivative {dx:?}");
                                }
                                s
                            }
                            Op::SetFloat64 { picks, values, extra } => {
                                let chosen: Vec<u32> = picks.iter().map(|p| vrs[p % vrs.len()]).collect();
                                let n_values = chosen.len() + *extra as usize;
                                let vals = &values[..n_values.min(values.len())];
                                let generated = |vr: &u32| {
                                    *vr == 0 || *vr == 9999 || M::STATES.iter().any(|s| s.derivative_vr == *vr)
                                };
                                illegal = *extra || chosen.iter().any(generated) || vals.iter().any(|v| !v.is_finite());
                                fmi3SetFloat64(c, chosen.as_ptr(), chosen.len(), vals.as_ptr(), n_values)
                            }
                            Op::SetString { pick, value } if !strings.is_empty() => {
                                let vr = [strings[pick % strings.len()]];
                                let text = [texts[value % texts.len()].as_ptr()];
                                fmi3SetString(c, vr.as_ptr(), 1, text.as_ptr(), 1)
                            }
                            Op::SetBoolean { pick, value } if !booleans.is_empty() => {
                                let vr = [booleans[pick % booleans.len()]];
                                fmi3SetBoolean(c, vr.as_ptr(), 1, [u8::from(*value)].as_ptr(), 1)
                            }
                            Op::GetFloat64 { picks, extra } => {
                                let chosen: Vec<u32> = picks.iter().map(|p| vrs[p % vrs.len()]).collect();
                                let n_values = chosen.len() + *extra as usize;
                                let mut out = vec![0.0; n_values];
                                illegal = *extra || chosen.contains(&9999);
                                let s = fmi3GetFloat64(c, chosen.as_ptr(), chosen.len(), out.as_mut_ptr(), n_values);
                                if s == FMI3_OK {
                                    prop_assert!(out.iter().all(|v| v.is_finite()), "non-finite output {out:?}");
                                }
                                s
                            }
                            Op::GetState => {
                                let mut s: Fmi3FmuState = std::ptr::null_mut();
                                let r = fmi3GetFMUState(c, &mut s);
                                if r == FMI3_OK {
                                    states.push(s);
                                }
                                r
                            }
                            Op::SetState(i) if !states.is_empty() => fmi3SetFMUState(c, states[i % states.len()]),
                            Op::SerializeRoundTrip(i) if !states.is_empty() => {
                                let s = states[i % states.len()];
                                let mut size = 0usize;
                                prop_assert_eq!(fmi3SerializedFMUStateSize(c, s, &mut size), FMI3_OK);
                                let mut buf = vec![0u8; size];
                                prop_assert_eq!(fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), size), FMI3_OK);
                                let mut back: Fmi3FmuState = std::ptr::null_mut();
                                let r = fmi3DeserializeFMUState(c, buf.as_ptr(), size, &mut back);
                                prop_assert_eq!(r, FMI3_OK);
                                states.push(back);
                                r
                            }
                            _ => FMI3_OK,
                        }
                    };
                    support::check_answer(&op, status, illegal, before)?;
                }
                // SAFETY: `c` is live; freeing it frees the states it still holds.
                unsafe { fmi3FreeInstance(c) };
                Ok(())
            }
        }
    };
}

sequences_of!(plant, GannetPlantFmu);
sequences_of!(autopilot, MracAutopilotFmu);

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn plant_co_simulation_survives_random_fmi3_sequences(ops in prop::collection::vec(op(), 1..120)) {
        support::install_panic_counter();
        plant::run_sequence(Kind::CoSimulation, &ops)?;
    }

    #[test]
    fn plant_model_exchange_survives_random_fmi3_sequences(ops in prop::collection::vec(op(), 1..120)) {
        support::install_panic_counter();
        plant::run_sequence(Kind::ModelExchange, &ops)?;
    }

    #[test]
    fn autopilot_survives_random_fmi3_sequences(ops in prop::collection::vec(op(), 1..120)) {
        support::install_panic_counter();
        autopilot::run_sequence(Kind::CoSimulation, &ops)?;
    }
}
