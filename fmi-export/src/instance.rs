//! One FMU instance: the calling sequence, the table-driven get/set, FMU
//! state. Safe Rust, shared by every FMI version binding; a binding only
//! converts C arguments and maps [`Status`].
//!
//! Policy: a call that is refused (wrong phase, unknown value reference,
//! non-finite value, bad argument) returns an error status, logs why and
//! changes nothing, so the master may correct it and go on. A model failure
//! (a step that cannot be integrated, a panic) moves the instance to
//! [`Phase::Error`], from which only getters, FMU state restore, reset and
//! free are accepted.

use crate::model::{Events, FmuModel};
use crate::snapshot::Snapshot;
use model_description::{Access, Causality, Initial, Variability, Variable, VariableType, LOG_CATEGORIES};
use serde::{Deserialize, Serialize};
use std::ffi::CString;
use std::path::PathBuf;

/// Where in the calling sequence an instance is (FMI 2.0 CS state machine).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepMode,
    Terminated,
    Error,
}

/// Outcome of a call, independent of the FMI version.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// Receives log messages; the binding forwards them to the master's logger.
pub trait LogSink {
    fn log(&self, status: Status, category: &str, message: &str);
}

/// A refused or failed call: the status to return and why.
#[derive(Debug, Clone, PartialEq)]
pub struct Fail {
    pub status: Status,
    pub message: String,
}

impl Fail {
    pub fn error(message: impl Into<String>) -> Self {
        Fail { status: Status::Error, message: message.into() }
    }
    pub fn discard(message: impl Into<String>) -> Self {
        Fail { status: Status::Discard, message: message.into() }
    }
}

pub type CallResult<T = ()> = Result<T, Fail>;

/// How far the master's communication point may drift from the instance's
/// own clock (relative to max(1, |t|)) before `do_step` refuses it.
const TIME_TOLERANCE: f64 = 1e-9;

pub struct Instance<M: FmuModel> {
    name: String,
    guid: String,
    sink: Box<dyn LogSink>,
    logging_on: bool,
    categories: Vec<bool>,
    phase: Phase,
    start_time: f64,
    time: f64,
    model: M,
    outputs_stale: bool,
    index: VrIndex,
    resource_dir: Option<PathBuf>,
    /// Keeps the strings returned by the last string get alive, as FMI
    /// requires, until the next one.
    pub string_buffer: Vec<CString>,
}

impl<M: FmuModel> Instance<M> {
    pub fn new(
        name: &str,
        guid: String,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_dir: Option<PathBuf>,
    ) -> Self {
        let index = VrIndex::new(M::VARIABLES);
        Instance {
            name: name.to_string(),
            guid,
            sink,
            logging_on,
            categories: vec![true; LOG_CATEGORIES.len()],
            phase: Phase::Instantiated,
            start_time: 0.0,
            time: 0.0,
            model: M::default(),
            outputs_stale: true,
            index,
            resource_dir,
            string_buffer: Vec::new(),
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn time(&self) -> f64 {
        self.time
    }
    pub fn model(&self) -> &M {
        &self.model
    }
    pub fn resource_dir(&self) -> Option<&std::path::Path> {
        self.resource_dir.as_deref()
    }

    fn category_on(&self, category: &str) -> bool {
        LOG_CATEGORIES
            .iter()
            .position(|(c, _)| *c == category)
            .is_some_and(|i| self.categories[i])
    }

    /// Errors and warnings always reach the master's logger; debug
    /// categories only while logging is on and the category is enabled.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        let always = status >= Status::Warning;
        if always || (self.logging_on && self.category_on(category)) {
            self.sink.log(status, category, message);
        }
    }

    /// Log a call under `logCalls`; the text is built only when enabled.
    pub fn trace_call(&self, text: impl FnOnce() -> String) {
        if self.logging_on && self.category_on("logCalls") {
            self.sink.log(Status::Ok, "logCalls", &text());
        }
    }

    /// Turn a call's result into its status, logging the reason of a failure.
    pub fn finish<T>(&self, call: &str, result: CallResult<T>) -> Status {
        match result {
            Ok(_) => Status::Ok,
            Err(f) => {
                let category = if f.status >= Status::Error { "logStatusError" } else { "logStatusWarning" };
                self.log(f.status, category, &format!("{call}: {}", f.message));
                f.status
            }
        }
    }

    /// A panic was caught at the ABI boundary: the model may be corrupt.
    pub fn poison(&mut self, call: &str, what: &str) {
        self.phase = Phase::Error;
        self.log(Status::Error, "logStatusError", &format!("{call}: internal error (panic): {what}"));
    }

    fn require(&self, call: &str, allowed: &[Phase]) -> CallResult {
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            Err(Fail::error(format!(
                "not allowed in phase {:?} (allowed in {:?}); {call} ignored",
                self.phase, allowed
            )))
        }
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> CallResult {
        if categories.is_empty() {
            self.logging_on = on;
            self.categories.iter_mut().for_each(|c| *c = on);
            return Ok(());
        }
        let mut idx = Vec::new();
        for c in categories {
            match LOG_CATEGORIES.iter().position(|(n, _)| n == c) {
                Some(i) => idx.push(i),
                None => {
                    let known: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(Fail::error(format!("unknown log category `{c}` (known: {known:?})")));
                }
            }
        }
        for i in idx {
            self.categories[i] = on;
        }
        if on {
            self.logging_on = true;
        }
        Ok(())
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> CallResult {
        self.require("setupExperiment", &[Phase::Instantiated])?;
        if !start.is_finite() {
            return Err(Fail::error(format!("startTime {start} is not finite")));
        }
        if let Some(stop) = stop {
            if !(stop >= start) {
                return Err(Fail::error(format!("stopTime {stop} is not a number >= startTime {start}")));
            }
        }
        self.start_time = start;
        self.time = start;
        Ok(())
    }

    pub fn enter_initialization_mode(&mut self) -> CallResult {
        self.require("enterInitializationMode", &[Phase::Instantiated])?;
        self.phase = Phase::InitializationMode;
        Ok(())
    }

    /// Parameters are checked here; a refusal names the parameter and leaves
    /// the instance in initialization mode so that it can be corrected.
    pub fn exit_initialization_mode(&mut self) -> CallResult {
        self.require("exitInitializationMode", &[Phase::InitializationMode])?;
        self.model.exit_initialization(self.start_time).map_err(Fail::error)?;
        self.phase = Phase::StepMode;
        self.outputs_stale = true;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.require("terminate", &[Phase::StepMode])?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Back to the state right after instantiation: start values, time 0.
    pub fn reset(&mut self) -> CallResult {
        self.model = M::default();
        self.phase = Phase::Instantiated;
        self.start_time = 0.0;
        self.time = 0.0;
        self.outputs_stale = true;
        Ok(())
    }

    pub fn do_step(&mut self, t: f64, h: f64) -> CallResult {
        self.require("doStep", &[Phase::StepMode])?;
        if !t.is_finite() || !h.is_finite() || h <= 0.0 {
            return Err(Fail::error(format!(
                "communication point {t} and step size {h} must be finite, with a step size > 0"
            )));
        }
        if (t - self.time).abs() > TIME_TOLERANCE * t.abs().max(1.0) {
            return Err(Fail::error(format!(
                "communication point {t} s is not the instance's time {} s",
                self.time
            )));
        }
        // outputs (and what the step integrates) belong to the inputs at t
        self.refresh_outputs()?;
        let mut events = Events::default();
        let result = self.model.do_step(t, h, &mut events);
        self.log_events(&events);
        if let Err(reason) = result {
            self.phase = Phase::Error;
            return Err(Fail::error(format!("step from t = {t} s failed: {reason}")));
        }
        self.time = t + h;
        self.outputs_stale = true;
        Ok(())
    }

    // ---- variables -------------------------------------------------------

    fn lookup(&self, vt: VariableType, vr: u32) -> CallResult<&'static Variable<M>> {
        match self.index.get(vt, vr) {
            Some(i) => Ok(&M::VARIABLES[i]),
            None => Err(Fail::error(format!("no {} variable has value reference {vr}", vt.as_str()))),
        }
    }

    fn log_events(&self, events: &Events) {
        for e in &events.0 {
            self.log(Status::Ok, "logEvents", e);
        }
    }

    fn refresh_outputs(&mut self) -> CallResult {
        if self.outputs_stale && matches!(self.phase, Phase::InitializationMode | Phase::StepMode) {
            let mut events = Events::default();
            let result = self.model.update_outputs(self.time, &mut events);
            self.log_events(&events);
            if let Err(reason) = result {
                self.phase = Phase::Error;
                return Err(Fail::error(format!("computing outputs at t = {} s failed: {reason}", self.time)));
            }
            self.outputs_stale = false;
        }
        Ok(())
    }

    /// Read `vrs` into `out` (same length), in the phases where getting is
    /// allowed; no allocation on this hot path.
    fn get_with<T>(
        &mut self,
        vt: VariableType,
        vrs: &[u32],
        out: &mut [T],
        pick: impl Fn(&Access<M>, &M) -> T,
    ) -> CallResult {
        self.require(
            "get",
            &[Phase::InitializationMode, Phase::StepMode, Phase::Terminated, Phase::Error],
        )?;
        self.refresh_outputs()?;
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            *o = pick(&self.lookup(vt, vr)?.access, &self.model);
        }
        Ok(())
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get_with(VariableType::Real, vrs, out, |a, m| match a {
            Access::Real { get, .. } => get(m),
            _ => unreachable!("indexed by type"),
        })
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get_with(VariableType::Integer, vrs, out, |a, m| match a {
            Access::Integer { get, .. } => get(m),
            _ => unreachable!("indexed by type"),
        })
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get_with(VariableType::Boolean, vrs, out, |a, m| match a {
            Access::Boolean { get, .. } => get(m),
            _ => unreachable!("indexed by type"),
        })
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<Vec<String>> {
        let mut out = vec![String::new(); vrs.len()];
        self.get_with(VariableType::String, vrs, &mut out, |a, m| match a {
            Access::String { get, .. } => get(m),
            _ => unreachable!("indexed by type"),
        })?;
        Ok(out)
    }

    /// May `v` be set now? (FMI 2.0, 4.2.4: before and during initialization,
    /// variables with a start value; in step mode, inputs and tunable
    /// parameters.)
    fn check_settable(&self, v: &Variable<M>) -> CallResult {
        let ok = match self.phase {
            Phase::Instantiated | Phase::InitializationMode => {
                v.is_settable()
                    && v.variability != Variability::Constant
                    && (v.causality == Causality::Input
                        || matches!(v.effective_initial(), Some(Initial::Exact | Initial::Approx)))
            }
            Phase::StepMode => {
                v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable)
            }
            Phase::Terminated | Phase::Error => false,
        };
        if ok {
            Ok(())
        } else {
            Err(Fail::error(format!(
                "variable `{}` ({}, {}) cannot be set in phase {:?}",
                v.name,
                v.causality.as_str(),
                v.variability.as_str(),
                self.phase
            )))
        }
    }

    /// Check every value first, then apply them all: a refused call changes
    /// nothing. Two passes over the (cheap) index instead of a plan vector,
    /// so the hot path does not allocate.
    fn set_with<T: Copy>(
        &mut self,
        vt: VariableType,
        vrs: &[u32],
        values: &[T],
        setter: impl Fn(&Access<M>) -> Option<fn(&mut M, T)>,
        check: impl Fn(&Variable<M>, T) -> CallResult,
    ) -> CallResult {
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self.lookup(vt, vr)?;
            self.check_settable(v)?;
            check(v, value)?;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self.lookup(vt, vr)?;
            setter(&v.access).expect("checked settable")(&mut self.model, value);
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_with(
            VariableType::Real,
            vrs,
            values,
            |a| match a {
                Access::Real { set, .. } => *set,
                _ => None,
            },
            |v, x| {
                if x.is_finite() {
                    Ok(())
                } else {
                    Err(Fail::error(format!("value {x} for `{}` is not finite; refused", v.name)))
                }
            },
        )
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_with(
            VariableType::Integer,
            vrs,
            values,
            |a| match a {
                Access::Integer { set, .. } => *set,
                _ => None,
            },
            |_, _| Ok(()),
        )
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.set_with(
            VariableType::Boolean,
            vrs,
            values,
            |a| match a {
                Access::Boolean { set, .. } => *set,
                _ => None,
            },
            |_, _| Ok(()),
        )
    }

    /// String setters may refuse a value; they run on a copy of the model
    /// that replaces it only when every value was accepted.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult {
        let mut candidate = self.model.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let v = self.lookup(VariableType::String, vr)?;
            self.check_settable(v)?;
            let Access::String { set: Some(set), .. } = &v.access else {
                unreachable!("checked settable")
            };
            set(&mut candidate, value).map_err(|e| Fail::error(format!("`{}` refused: {e}", v.name)))?;
        }
        self.model = candidate;
        self.outputs_stale = true;
        Ok(())
    }

    // ---- FMU state -------------------------------------------------------

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            guid: self.guid.clone(),
            phase: self.phase,
            time: self.time,
            start_time: self.start_time,
            outputs_stale: self.outputs_stale,
            model: self.model.clone(),
        }
    }

    pub fn restore(&mut self, s: &Snapshot<M>) -> CallResult {
        if s.guid != self.guid {
            return Err(Fail::error("the FMU state belongs to another FMU"));
        }
        self.phase = s.phase;
        self.time = s.time;
        self.start_time = s.start_time;
        self.outputs_stale = s.outputs_stale;
        self.model = s.model.clone();
        Ok(())
    }

    pub fn serialize_state(&self, s: &Snapshot<M>) -> CallResult<Vec<u8>> {
        s.to_bytes().map_err(Fail::error)
    }

    pub fn deserialize_state(&self, bytes: &[u8]) -> CallResult<Snapshot<M>> {
        Snapshot::from_bytes(bytes, &self.guid).map_err(Fail::error)
    }
}

/// Value reference → table row, per type: a dense vector, because FMU
/// value references are small integers and this lookup is on every get/set.
struct VrIndex {
    by_type: [Vec<Option<u16>>; 4],
}

impl VrIndex {
    fn slot(vt: VariableType) -> usize {
        match vt {
            VariableType::Real => 0,
            VariableType::Integer => 1,
            VariableType::Boolean => 2,
            VariableType::String => 3,
        }
    }

    fn new<M>(vars: &[Variable<M>]) -> Self {
        let mut by_type: [Vec<Option<u16>>; 4] = Default::default();
        for (i, v) in vars.iter().enumerate() {
            let t = &mut by_type[Self::slot(v.var_type())];
            let vr = v.value_reference as usize;
            if t.len() <= vr {
                t.resize(vr + 1, None);
            }
            t[vr] = Some(i as u16);
        }
        VrIndex { by_type }
    }

    fn get(&self, vt: VariableType, vr: u32) -> Option<usize> {
        self.by_type[Self::slot(vt)].get(vr as usize).copied().flatten().map(usize::from)
    }
}
