//! The FMI calling sequence and table-driven access, on a small test model,
//! through the safe `Instance` (the C ABI is exercised from fmpy in tests/).

use fmi_export::instance::{Instance, LogSink, Phase, Status};
use fmi_export::{Events, FmuModel};
use model_description::{DefaultExperiment, Deps, Interface, ModelInfo, Variable};
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::rc::Rc;

/// y = gain·u + k·n, n counts steps; fails a step when u > 100.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct Counter {
    gain: f64,
    k: f64,
    u: f64,
    y: f64,
    n: i32,
    label: String,
}

impl Default for Counter {
    fn default() -> Self {
        Counter { gain: 2.0, k: 0.5, u: 0.0, y: 0.0, n: 0, label: "start".into() }
    }
}

type V = Variable<Counter>;

impl Interface for Counter {
    type Error = String; // a test model: its messages are all it needs
    const INFO: ModelInfo = ModelInfo {
        model_name: "Counter",
        model_identifier: "Counter",
        description: "test model",
        author: "tests",
        version: "0",
        default_experiment: DefaultExperiment { start_time: 0.0, stop_time: 1.0, step_size: 0.1 },
    };
    const VARIABLES: &'static [V] = &[
        V::real_parameter("gain", 1, None, "fixed gain", |m| m.gain, |m, v| m.gain = v),
        V::real_parameter("k", 2, None, "tunable gain", |m| m.k, |m, v| m.k = v).tunable(),
        V::real_input("u", 3, None, "input", |m| m.u, |m, v| m.u = v),
        V::real_output("y", 4, None, "output", |m| m.y).output_deps(Deps::On(&["u"])),
        V::integer_output("n", 5, "steps taken", |m| m.n),
        V::string_parameter(
            "label",
            6,
            "refuses `bad`",
            |m| m.label.clone(),
            |m, s| {
                if s == "bad" {
                    Err("at character 1: `bad` is not allowed".into())
                } else {
                    m.label = s.to_string();
                    Ok(())
                }
            },
        ),
    ];
}

impl FmuModel for Counter {
    fn exit_initialization(&mut self, _t: f64) -> Result<(), String> {
        if self.gain <= 0.0 {
            return Err(format!("parameter gain = {} must be > 0", self.gain));
        }
        Ok(())
    }
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), String> {
        self.y = self.gain * self.u + self.k * self.n as f64;
        Ok(())
    }
    fn do_step(&mut self, t: f64, _h: f64, events: &mut Events) -> Result<(), String> {
        if self.u > 100.0 {
            return Err(format!("input u = {} too large", self.u));
        }
        self.n += 1;
        events.event(format!("step {} at t = {t}", self.n));
        Ok(())
    }
}

#[derive(Clone, Default)]
struct Log(Rc<RefCell<Vec<(Status, String, String)>>>);

impl LogSink for Log {
    fn log(&self, status: Status, category: &str, message: &str) {
        self.0.borrow_mut().push((status, category.to_string(), message.to_string()));
    }
}

impl Log {
    fn last(&self) -> String {
        self.0.borrow().last().map(|e| e.2.clone()).unwrap_or_default()
    }
    fn count(&self, category: &str) -> usize {
        self.0.borrow().iter().filter(|e| e.1 == category).count()
    }
}

fn new_instance() -> (Instance<Counter>, Log) {
    let log = Log::default();
    let inst = Instance::new("c1", model_description::guid::<Counter>(), Box::new(log.clone()), false, None);
    (inst, log)
}

fn initialized() -> (Instance<Counter>, Log) {
    let (mut i, log) = new_instance();
    i.setup_experiment(0.0, Some(10.0)).unwrap();
    i.enter_initialization_mode().unwrap();
    i.exit_initialization_mode().unwrap();
    (i, log)
}

fn real(i: &mut Instance<Counter>, vrs: &[u32]) -> Result<Vec<f64>, fmi_export::instance::Fail> {
    let mut out = vec![0.0; vrs.len()];
    i.get_real(vrs, &mut out).map(|_| out)
}

fn integer(i: &mut Instance<Counter>, vrs: &[u32]) -> Result<Vec<i32>, fmi_export::instance::Fail> {
    let mut out = vec![0; vrs.len()];
    i.get_integer(vrs, &mut out).map(|_| out)
}

/// Run a call through `finish`, as the binding does, returning its status.
fn status<T>(i: &Instance<Counter>, r: Result<T, fmi_export::instance::Fail>) -> Status {
    i.finish("call", r)
}

#[test]
fn table_is_consistent() {
    model_description::check_table::<Counter>().unwrap();
}

#[test]
fn calls_out_of_sequence_are_refused_and_logged() {
    let (mut i, log) = new_instance();
    let r = i.do_step(0.0, 0.1);
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("not allowed in phase Instantiated"), "{}", log.last());
    assert_eq!(i.phase(), Phase::Instantiated, "a refused call changes nothing");
    let r = real(&mut i, &[4]);
    assert_eq!(status(&i, r), Status::Error);
    let r = i.exit_initialization_mode();
    assert_eq!(status(&i, r), Status::Error);
    i.setup_experiment(0.0, None).unwrap();
    i.enter_initialization_mode().unwrap();
    assert!(i.setup_experiment(0.0, None).is_err(), "setupExperiment only before initialization");
    assert!(i.enter_initialization_mode().is_err());
    i.exit_initialization_mode().unwrap();
    assert_eq!(i.phase(), Phase::StepMode);
    i.terminate().unwrap();
    assert!(i.do_step(0.0, 0.1).is_err());
}

#[test]
fn non_finite_values_are_refused_and_nothing_is_applied() {
    let (mut i, log) = initialized();
    i.set_real(&[3], &[1.0]).unwrap();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let r = i.set_real(&[3, 2], &[5.0, bad]);
        assert_eq!(status(&i, r), Status::Error);
        assert!(log.last().contains("is not finite"), "{}", log.last());
    }
    assert_eq!(real(&mut i, &[3, 2]).unwrap(), vec![1.0, 0.5], "the valid first value was not applied either");
}

#[test]
fn unknown_and_wrong_type_value_references_are_refused() {
    let (mut i, log) = initialized();
    assert!(real(&mut i, &[99]).is_err());
    let r = integer(&mut i, &[4]); // y is Real
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("no Integer variable has value reference 4"), "{}", log.last());
    assert!(i.set_real(&[4], &[1.0]).is_err(), "outputs cannot be set");
}

#[test]
fn outputs_follow_inputs_before_the_step() {
    let (mut i, _) = initialized();
    i.set_real(&[3], &[3.0]).unwrap();
    assert_eq!(real(&mut i, &[4]).unwrap(), vec![6.0], "y = gain·u at the current point");
    i.do_step(0.0, 0.1).unwrap();
    assert_eq!(real(&mut i, &[4]).unwrap(), vec![6.5]);
    assert_eq!(integer(&mut i, &[5]).unwrap(), vec![1]);
}

#[test]
fn fixed_parameters_only_before_step_mode_tunable_any_time() {
    let (mut i, _) = new_instance();
    i.set_real(&[1], &[4.0]).unwrap();
    i.enter_initialization_mode().unwrap();
    i.set_real(&[1], &[3.0]).unwrap();
    i.exit_initialization_mode().unwrap();
    assert!(i.set_real(&[1], &[5.0]).is_err(), "fixed parameter in step mode");
    i.set_real(&[2], &[1.5]).unwrap();
    assert_eq!(real(&mut i, &[1, 2]).unwrap(), vec![3.0, 1.5]);
}

#[test]
fn invalid_parameter_is_named_and_can_be_corrected() {
    let (mut i, log) = new_instance();
    i.enter_initialization_mode().unwrap();
    i.set_real(&[1], &[-1.0]).unwrap();
    let r = i.exit_initialization_mode();
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("parameter gain = -1 must be > 0"), "{}", log.last());
    assert_eq!(i.phase(), Phase::InitializationMode);
    i.set_real(&[1], &[1.0]).unwrap();
    i.exit_initialization_mode().unwrap();
}

#[test]
fn step_arguments_are_checked() {
    let (mut i, log) = initialized();
    for (t, h) in [(0.0, 0.0), (0.0, -0.1), (0.0, f64::NAN), (f64::INFINITY, 0.1)] {
        assert!(i.do_step(t, h).is_err(), "t={t} h={h}");
    }
    let r = i.do_step(5.0, 0.1);
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("is not the instance's time 0"), "{}", log.last());
    i.do_step(0.0, 0.1).unwrap();
    i.do_step(0.1, 0.1).unwrap();
    assert!((i.time() - 0.2).abs() < 1e-15);
}

#[test]
fn model_failure_moves_to_error_and_reset_recovers() {
    let (mut i, log) = initialized();
    i.set_real(&[3], &[1000.0]).unwrap();
    let r = i.do_step(0.0, 0.1);
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("step from t = 0 s failed: input u = 1000 too large"), "{}", log.last());
    assert_eq!(i.phase(), Phase::Error);
    assert_eq!(integer(&mut i, &[5]).unwrap(), vec![0], "getters still answer in the error phase");
    assert!(i.do_step(0.0, 0.1).is_err());
    i.reset().unwrap();
    assert_eq!(i.phase(), Phase::Instantiated);
    i.enter_initialization_mode().unwrap();
    assert_eq!(real(&mut i, &[3]).unwrap(), vec![0.0], "reset restores start values");
}

#[test]
fn string_setter_refusal_names_the_fault_and_changes_nothing() {
    let (mut i, log) = new_instance();
    let r = i.set_string(&[6, 6], &["good", "bad"]);
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.last().contains("`label` refused: at character 1"), "{}", log.last());
    i.enter_initialization_mode().unwrap();
    assert_eq!(i.get_string(&[6]).unwrap(), vec!["start".to_string()]);
}

#[test]
fn snapshot_restores_and_serialization_round_trips_exactly() {
    let (mut i, _) = initialized();
    i.set_real(&[3], &[0.1]).unwrap();
    i.do_step(0.0, 0.1).unwrap();
    let snap = i.snapshot();
    let bytes = i.serialize_state(&snap).unwrap();
    let mut t = 0.1;
    let mut first = Vec::new();
    for _ in 0..5 {
        i.set_real(&[2], &[t / 3.0]).unwrap();
        i.do_step(t, 0.1).unwrap();
        t += 0.1;
        first.push(real(&mut i, &[4]).unwrap()[0]);
    }
    for restored in [snap.clone(), i.deserialize_state(&bytes).unwrap()] {
        i.restore(&restored).unwrap();
        let mut t = 0.1;
        let mut again = Vec::new();
        for _ in 0..5 {
            i.set_real(&[2], &[t / 3.0]).unwrap();
            i.do_step(t, 0.1).unwrap();
            t += 0.1;
            again.push(real(&mut i, &[4]).unwrap()[0]);
        }
        assert_eq!(
            first.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
            again.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
        );
    }
    let guid = model_description::guid::<Counter>();
    let at = bytes.windows(guid.len()).position(|w| w == guid.as_bytes()).expect("the GUID is in the state");
    let mut tampered = bytes.clone();
    tampered[at..at + guid.len()].copy_from_slice(b"{00000000-0000-0000-0000-000000000000}");
    assert!(i.deserialize_state(&tampered).is_err(), "a state of another FMU is refused");
    assert!(i.deserialize_state(b"garbage").is_err());
    assert!(i.deserialize_state(&bytes[..bytes.len() / 2]).is_err(), "a truncated state is refused");
}

/// A model pushed past its range may hold ±∞ or NaN: its state still
/// serializes and comes back bit for bit.
#[test]
fn states_holding_non_finite_values_round_trip() {
    let (i, _) = initialized();
    let mut snap = i.snapshot();
    for (value, k) in [(f64::NAN, f64::INFINITY), (f64::NEG_INFINITY, -0.0)] {
        snap.model.y = value;
        snap.model.k = k;
        let back = i.deserialize_state(&i.serialize_state(&snap).unwrap()).unwrap();
        assert_eq!((back.model.y.to_bits(), back.model.k.to_bits()), (value.to_bits(), k.to_bits()));
    }
}

#[test]
fn debug_categories_gate_events_but_never_errors() {
    let (mut i, log) = initialized();
    i.do_step(0.0, 0.1).unwrap();
    assert_eq!(log.count("logEvents"), 0, "logging is off");
    i.set_debug_logging(true, &["logEvents"]).unwrap();
    i.do_step(0.1, 0.1).unwrap();
    assert_eq!(log.count("logEvents"), 1);
    i.set_debug_logging(false, &[]).unwrap();
    i.do_step(0.2, 0.1).unwrap();
    assert_eq!(log.count("logEvents"), 1);
    let r = i.set_debug_logging(true, &["noSuchCategory"]);
    assert_eq!(status(&i, r), Status::Error);
    assert!(log.count("logStatusError") >= 1, "errors are logged with logging off");
}

// ---- Model Exchange, on the plant (a model with continuous states) ------

mod model_exchange {
    use super::Log;
    use fmi_export::instance::{Instance, Phase};
    use fmi_export::Kind;
    use fmu_plant::fmu::GannetPlantFmu;

    fn plant(me: bool) -> (Instance<GannetPlantFmu>, Log) {
        let log = Log::default();
        let inst = Instance::new("p", model_description::guid::<GannetPlantFmu>(), Box::new(log.clone()), false, None);
        (if me { inst.model_exchange() } else { inst }, log)
    }

    fn in_continuous_time() -> (Instance<GannetPlantFmu>, Log) {
        let (mut i, log) = plant(true);
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.set_real(&[142], &[7.0]).unwrap(); // z0
        i.exit_initialization_mode().unwrap();
        assert_eq!(i.phase(), Phase::EventMode);
        assert_eq!(i.update_discrete_states().unwrap(), Default::default());
        i.enter_continuous_time_mode().unwrap();
        (i, log)
    }

    #[test]
    fn the_calling_sequence_of_model_exchange() {
        let (mut i, _) = in_continuous_time();
        assert_eq!(i.kind(), Kind::ModelExchange);
        let mut x = [0.0; 12];
        i.get_continuous_states(&mut x).unwrap();
        assert_eq!(x[2], 7.0);
        x[6] = 1.0; // u
        i.set_continuous_states(&x).unwrap();
        i.set_time(2.5).unwrap();
        i.set_real(&[1], &[10.0]).unwrap(); // tau_X: an input, settable in continuous time
        let mut dx = [0.0; 12];
        i.get_derivatives(&mut dx).unwrap();
        let mut expected = i.model().plant.clone();
        expected.set_state_vector(&x);
        let mut tau = fmu_plant::Vector6::zeros();
        tau[0] = 10.0;
        let want = expected.state_derivative(&tau, &fmu_plant::Vector3::zeros()).unwrap();
        assert_eq!(dx, want, "the layer hands out the plant's own right-hand side");
        // der(x) through get_real equals the vector
        let mut d = [0.0];
        i.get_real(&[200], &mut d).unwrap();
        assert_eq!(d[0], dx[0]);
        assert_eq!(i.completed_integrator_step().unwrap(), (false, false));
        // parameters are not settable in continuous time; do_step is CS only
        assert!(i.set_real(&[100], &[1.0]).unwrap_err().message.contains("cannot be set in phase ContinuousTimeMode"));
        assert!(i.do_step(2.5, 0.01).is_err());
        i.enter_event_mode().unwrap();
        i.terminate().unwrap();
    }

    #[test]
    fn wrong_lengths_and_non_finite_states_are_refused_and_change_nothing() {
        let (mut i, _) = in_continuous_time();
        let e = i.set_continuous_states(&[0.0; 5]).unwrap_err();
        assert!(e.message.contains("has 5 elements, but the model has 12 continuous states"), "{}", e.message);
        let mut x = [0.0; 12];
        i.get_continuous_states(&mut x).unwrap();
        let mut bad = x;
        bad[3] = f64::INFINITY;
        let e = i.set_continuous_states(&bad).unwrap_err();
        assert!(e.message.contains("state `phi` = inf is not finite"), "{}", e.message);
        let mut after = [0.0; 12];
        i.get_continuous_states(&mut after).unwrap();
        assert_eq!(after, x);
        assert!(i.get_derivatives(&mut [0.0; 13]).is_err());
        assert!(i.get_event_indicators(1).is_err());
        assert!(i.get_event_indicators(0).is_ok());
        assert_eq!(i.phase(), Phase::ContinuousTimeMode, "refusals do not fail the instance");
    }

    #[test]
    fn a_pitch_singularity_in_the_derivatives_fails_the_instance() {
        let (mut i, _) = in_continuous_time();
        let mut x = [0.0; 12];
        i.get_continuous_states(&mut x).unwrap();
        x[4] = std::f64::consts::FRAC_PI_2;
        i.set_continuous_states(&x).unwrap();
        let e = i.get_derivatives(&mut [0.0; 12]).unwrap_err();
        assert!(e.message.contains("singular"), "{}", e.message);
        assert_eq!(i.phase(), Phase::Error);
    }

    #[test]
    fn a_co_simulation_instance_refuses_model_exchange_calls() {
        let (mut i, _) = plant(false);
        i.setup_experiment(0.0, None).unwrap();
        i.enter_initialization_mode().unwrap();
        i.exit_initialization_mode().unwrap();
        assert_eq!(i.phase(), Phase::StepMode);
        for e in [
            i.enter_continuous_time_mode().unwrap_err(),
            i.set_continuous_states(&[0.0; 12]).unwrap_err(),
            i.get_nominals(&mut [0.0; 12]).unwrap_err(),
        ] {
            assert!(e.message.contains("Model Exchange"), "{}", e.message);
        }
    }

    #[test]
    fn nominals_come_from_the_states_table() {
        let (i, _) = plant(true);
        let mut n = [0.0; 12];
        i.get_nominals(&mut n).unwrap();
        assert_eq!(n, [10.0, 10.0, 10.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 0.1, 0.1, 0.1]);
    }
}
