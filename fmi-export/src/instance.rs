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

/// Where in the calling sequence an instance is: the FMI 2.0 and 3.0 state
/// machines of Co-Simulation (`StepMode`) and Model Exchange (`EventMode`,
/// `ContinuousTimeMode`), which share every other phase.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Instantiated,
    InitializationMode,
    StepMode,
    EventMode,
    ContinuousTimeMode,
    Terminated,
    Error,
}

/// The interface an instance was created for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

/// What `fmi2NewDiscreteStates` / `fmi3UpdateDiscreteStates` report. The
/// models have no discrete states and no events, so every flag is false.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct DiscreteStates {
    pub need_update: bool,
    pub terminate: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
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
    kind: Kind,
    /// FMI 3.0 serves the independent variable `time` at this reference.
    time_vr: Option<u32>,
    guid: String,
    sink: Box<dyn LogSink>,
    logging_on: bool,
    categories: Vec<bool>,
    phase: Phase,
    start_time: f64,
    time: f64,
    model: M,
    outputs_stale: bool,
    slots: Slots<M>,
    resource_dir: Option<PathBuf>,
    /// Keeps the strings returned by the last string get alive, as FMI
    /// requires, until the next one.
    pub string_buffer: Vec<CString>,
    /// Addresses of the FMU states this instance handed out and has not
    /// freed: the binding checks state arguments against them and frees the
    /// rest with the instance.
    pub live_states: Vec<usize>,
}

impl<M: FmuModel> Instance<M> {
    pub fn new(
        name: &str,
        guid: String,
        sink: Box<dyn LogSink>,
        logging_on: bool,
        resource_dir: Option<PathBuf>,
    ) -> Self {
        let slots = Slots::new(M::VARIABLES);
        Instance {
            name: name.to_string(),
            kind: Kind::CoSimulation,
            time_vr: None,
            guid,
            sink,
            logging_on,
            categories: vec![true; LOG_CATEGORIES.len()],
            phase: Phase::Instantiated,
            start_time: 0.0,
            time: 0.0,
            model: M::default(),
            outputs_stale: true,
            slots,
            resource_dir,
            string_buffer: Vec::new(),
            live_states: Vec::new(),
        }
    }

    /// Make this a Model Exchange instance (the binding checked that the
    /// model has continuous states).
    pub fn model_exchange(mut self) -> Self {
        self.kind = Kind::ModelExchange;
        self
    }

    /// Serve the independent variable `time` at value reference `vr`
    /// (FMI 3.0 declares it).
    pub fn with_time_variable(mut self, vr: u32) -> Self {
        self.time_vr = Some(vr);
        self
    }

    pub fn name(&self) -> &str {
        &self.name
    }
    pub fn kind(&self) -> Kind {
        self.kind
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
    #[inline]
    pub fn finish<T>(&self, call: &str, result: CallResult<T>) -> Status {
        match result {
            Ok(_) => Status::Ok,
            Err(f) => self.report(call, f),
        }
    }

    #[cold]
    fn report(&self, call: &str, f: Fail) -> Status {
        let category = if f.status >= Status::Error { "logStatusError" } else { "logStatusWarning" };
        self.log(f.status, category, &format!("{call}: {}", f.message));
        f.status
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
        self.phase = match self.kind {
            Kind::CoSimulation => Phase::StepMode,
            Kind::ModelExchange => Phase::EventMode,
        };
        self.outputs_stale = true;
        Ok(())
    }

    pub fn terminate(&mut self) -> CallResult {
        self.require("terminate", &[Phase::StepMode, Phase::EventMode, Phase::ContinuousTimeMode])?;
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
        if !events.0.is_empty() {
            self.log_events(&events);
        }
        if let Err(reason) = result {
            self.phase = Phase::Error;
            return Err(Fail::error(format!("step from t = {t} s failed: {reason}")));
        }
        self.time = t + h;
        self.outputs_stale = true;
        Ok(())
    }

    // ---- variables -------------------------------------------------------

    fn unknown(vt: VariableType, vr: u32) -> Fail {
        Fail::error(format!("no {} variable has value reference {vr}", vt.as_str()))
    }

    fn log_events(&self, events: &Events) {
        for e in &events.0 {
            self.log(Status::Ok, "logEvents", e);
        }
    }

    fn refresh_outputs(&mut self) -> CallResult {
        if self.outputs_stale
            && matches!(
                self.phase,
                Phase::InitializationMode | Phase::StepMode | Phase::EventMode | Phase::ContinuousTimeMode
            )
        {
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

    fn require_get(&mut self) -> CallResult {
        self.require(
            "get",
            &[
                Phase::InitializationMode,
                Phase::StepMode,
                Phase::EventMode,
                Phase::ContinuousTimeMode,
                Phase::Terminated,
                Phase::Error,
            ],
        )?;
        self.refresh_outputs()
    }

    /// Read `vrs` into `out` (same length) through the typed slots; a value
    /// that fails `valid` means the model has failed.
    /// `generated` answers the value references that are not table rows
    /// (FMI 3.0 `time`, state derivatives).
    #[inline]
    fn get_slots<T: Copy + std::fmt::Display>(
        &mut self,
        vt: VariableType,
        pick: impl Fn(&Slots<M>) -> &SlotVec<M, T>,
        vrs: &[u32],
        out: &mut [T],
        valid: impl Fn(T) -> bool,
        generated: impl Fn(&Self, u32) -> Option<CallResult<T>>,
    ) -> CallResult {
        self.require_get()?;
        let slots = pick(&self.slots);
        for (&vr, o) in vrs.iter().zip(out.iter_mut()) {
            match slot(slots, vr) {
                Some(s) => {
                    let v = (s.get)(&self.model);
                    if !valid(v) {
                        let row = s.row;
                        return Err(self.invalid_output(row, &v.to_string()));
                    }
                    *o = v;
                }
                None => *o = Self::not_in_table(self, vt, vr, &generated)?,
            }
        }
        Ok(())
    }

    /// A value reference without a slot: a generated variable, or unknown.
    #[cold]
    #[inline(never)]
    fn not_in_table<T>(&self, vt: VariableType, vr: u32, generated: &impl Fn(&Self, u32) -> Option<CallResult<T>>) -> CallResult<T> {
        generated(self, vr).unwrap_or_else(|| Err(Self::unknown(vt, vr)))
    }

    /// The Reals that the description generates beside the table: `time`
    /// (FMI 3.0) and `der(x)` of each continuous state.
    #[cold]
    fn generated_real(&self, vr: u32) -> Option<CallResult<f64>> {
        if self.time_vr == Some(vr) {
            return Some(Ok(self.time));
        }
        let i = M::STATES.iter().position(|s| s.derivative_vr == vr)?;
        let mut dx = vec![0.0; M::STATES.len()];
        Some(self.compute_derivatives(&mut dx).map(|()| dx[i]))
    }

    #[cold]
    fn invalid_output(&mut self, row: u16, value: &str) -> Fail {
        self.phase = Phase::Error;
        let name = M::VARIABLES[row as usize].name;
        Fail::error(format!("output `{name}` = {value} at t = {} s is not finite: the model has failed", self.time))
    }

    /// No Real that is not finite ever leaves the FMU: a model that produced
    /// one has failed (the error phase), and the call says which variable.
    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get_slots(VariableType::Real, |s| &s.real, vrs, out, |x: f64| x.is_finite(), Self::generated_real)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> CallResult {
        self.get_slots(VariableType::Integer, |s| &s.integer, vrs, out, |_| true, |_, _| None)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get_slots(VariableType::Boolean, |s| &s.boolean, vrs, out, |_| true, |_, _| None)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> CallResult<Vec<String>> {
        self.require_get()?;
        vrs.iter()
            .map(|&vr| match self.slots.string.get(vr as usize).copied().flatten() {
                Some((row, ..)) => match &M::VARIABLES[row as usize].access {
                    Access::String { get, .. } => Ok(get(&self.model)),
                    _ => unreachable!("indexed by type"),
                },
                None => Err(Self::unknown(VariableType::String, vr)),
            })
            .collect()
    }

    /// May a variable with these flags be set in the current phase?
    /// Model Exchange: event mode takes what step mode takes (inputs and
    /// tunable parameters); continuous-time mode only inputs.
    #[inline]
    fn settable_now(&self, before_step: bool, in_step: bool, input: bool) -> bool {
        match self.phase {
            Phase::Instantiated | Phase::InitializationMode => before_step,
            Phase::StepMode | Phase::EventMode => in_step,
            Phase::ContinuousTimeMode => input,
            Phase::Terminated | Phase::Error => false,
        }
    }

    fn not_settable(&self, row: u16) -> Fail {
        let v = &M::VARIABLES[row as usize];
        Fail::error(format!(
            "variable `{}` ({}, {}) cannot be set in phase {:?}",
            v.name,
            v.causality.as_str(),
            v.variability.as_str(),
            self.phase
        ))
    }

    /// Check every value first, then apply them all: a refused call changes
    /// nothing. No allocation.
    fn set_slots<T: Copy>(
        &mut self,
        vt: VariableType,
        pick: impl Fn(&Slots<M>) -> &SlotVec<M, T>,
        vrs: &[u32],
        values: &[T],
        valid: impl Fn(T) -> bool,
        describe: impl Fn(T) -> String,
    ) -> CallResult {
        let slots = pick(&self.slots);
        let step_mode = self.phase == Phase::StepMode;
        for (&vr, &value) in vrs.iter().zip(values) {
            let s = slot(slots, vr).ok_or_else(|| Self::unknown(vt, vr))?;
            let allowed = if step_mode { s.in_step } else { self.settable_now(s.before_step, s.in_step, s.input) };
            if !allowed {
                return Err(self.not_settable(s.row));
            }
            if !valid(value) {
                let name = M::VARIABLES[s.row as usize].name;
                return Err(Fail::error(format!("value {} for `{name}` is not finite; refused", describe(value))));
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let s = slot(slots, vr).expect("checked above");
            (s.set.expect("settable slots have a setter"))(&mut self.model, value);
        }
        self.outputs_stale = true;
        Ok(())
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> CallResult {
        self.set_slots(VariableType::Real, |s| &s.real, vrs, values, |x: f64| x.is_finite(), |x| x.to_string())
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> CallResult {
        self.set_slots(VariableType::Integer, |s| &s.integer, vrs, values, |_| true, |x| x.to_string())
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> CallResult {
        self.set_slots(VariableType::Boolean, |s| &s.boolean, vrs, values, |_| true, |x| x.to_string())
    }

    /// String setters may refuse a value; they run on a copy of the model
    /// that replaces it only when every value was accepted.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> CallResult {
        let mut candidate = self.model.clone();
        for (&vr, &value) in vrs.iter().zip(values) {
            let (row, before_step, in_step, input) = self
                .slots
                .string
                .get(vr as usize)
                .copied()
                .flatten()
                .ok_or_else(|| Self::unknown(VariableType::String, vr))?;
            if !self.settable_now(before_step, in_step, input) {
                return Err(self.not_settable(row));
            }
            let v = &M::VARIABLES[row as usize];
            let Access::String { set: Some(set), .. } = &v.access else {
                unreachable!("checked settable")
            };
            set(&mut candidate, value).map_err(|e| Fail::error(format!("`{}` refused: {e}", v.name)))?;
        }
        self.model = candidate;
        self.outputs_stale = true;
        Ok(())
    }

    // ---- Model Exchange --------------------------------------------------

    fn require_me(&self, call: &str, allowed: &[Phase]) -> CallResult {
        if self.kind != Kind::ModelExchange {
            return Err(Fail::error(format!("{call} is a Model Exchange function; this is a Co-Simulation instance")));
        }
        self.require(call, allowed)
    }

    /// The length the master passed must be the number of states.
    fn check_states_len(n: usize, what: &str) -> CallResult {
        let expected = M::STATES.len();
        if n == expected {
            Ok(())
        } else {
            Err(Fail::error(format!("{what} has {n} elements, but the model has {expected} continuous states")))
        }
    }

    pub fn number_of_states(&self) -> usize {
        M::STATES.len()
    }

    pub fn enter_event_mode(&mut self) -> CallResult {
        self.require_me("enterEventMode", &[Phase::ContinuousTimeMode, Phase::EventMode])?;
        self.phase = Phase::EventMode;
        Ok(())
    }

    /// No discrete states, no time or state events: nothing to iterate.
    pub fn update_discrete_states(&mut self) -> CallResult<DiscreteStates> {
        self.require_me("updateDiscreteStates", &[Phase::EventMode])?;
        self.refresh_outputs()?;
        Ok(DiscreteStates::default())
    }

    pub fn enter_continuous_time_mode(&mut self) -> CallResult {
        self.require_me("enterContinuousTimeMode", &[Phase::EventMode])?;
        self.phase = Phase::ContinuousTimeMode;
        Ok(())
    }

    /// Returns (enter event mode, terminate simulation): never.
    pub fn completed_integrator_step(&mut self) -> CallResult<(bool, bool)> {
        self.require_me("completedIntegratorStep", &[Phase::ContinuousTimeMode])?;
        Ok((false, false))
    }

    pub fn set_time(&mut self, t: f64) -> CallResult {
        self.require_me("setTime", &[Phase::EventMode, Phase::ContinuousTimeMode])?;
        if !t.is_finite() {
            return Err(Fail::error(format!("time {t} is not finite")));
        }
        self.time = t;
        self.outputs_stale = true;
        Ok(())
    }

    /// All values are checked before any is taken.
    pub fn set_continuous_states(&mut self, x: &[f64]) -> CallResult {
        self.require_me("setContinuousStates", &[Phase::EventMode, Phase::ContinuousTimeMode])?;
        Self::check_states_len(x.len(), "the state vector")?;
        if let Some(i) = x.iter().position(|v| !v.is_finite()) {
            return Err(Fail::error(format!(
                "state `{}` = {} is not finite; refused",
                M::STATES[i].variable,
                x[i]
            )));
        }
        self.model.set_continuous_states(x);
        self.outputs_stale = true;
        Ok(())
    }

    const STATE_GETTERS: &'static [Phase] = &[
        Phase::InitializationMode,
        Phase::EventMode,
        Phase::ContinuousTimeMode,
        Phase::Terminated,
        Phase::Error,
    ];

    pub fn get_continuous_states(&mut self, x: &mut [f64]) -> CallResult {
        self.require_me("getContinuousStates", Self::STATE_GETTERS)?;
        Self::check_states_len(x.len(), "the state vector")?;
        self.refresh_outputs()?;
        self.model.continuous_states(x);
        Ok(())
    }

    /// Derivatives at the instance's time; a model failure (e.g. the pitch
    /// singularity) or a non-finite result puts the instance in the error
    /// phase, as a failed step does.
    pub fn get_derivatives(&mut self, dx: &mut [f64]) -> CallResult {
        self.require_me("getDerivatives", Self::STATE_GETTERS)?;
        Self::check_states_len(dx.len(), "the derivative vector")?;
        self.refresh_outputs()?;
        let r = self.compute_derivatives(dx);
        if r.is_err() {
            self.phase = Phase::Error;
        }
        r
    }

    fn compute_derivatives(&self, dx: &mut [f64]) -> CallResult {
        self.model
            .derivatives(self.time, dx)
            .map_err(|e| Fail::error(format!("derivatives at t = {} s: {e}", self.time)))?;
        if let Some(i) = dx.iter().position(|v| !v.is_finite()) {
            return Err(Fail::error(format!(
                "der({}) = {} at t = {} s is not finite: the model has failed",
                M::STATES[i].variable,
                dx[i],
                self.time
            )));
        }
        Ok(())
    }

    pub fn get_nominals(&self, x: &mut [f64]) -> CallResult {
        if self.kind != Kind::ModelExchange {
            return Err(Fail::error("getNominalsOfContinuousStates is a Model Exchange function"));
        }
        Self::check_states_len(x.len(), "the nominal vector")?;
        for (o, s) in x.iter_mut().zip(M::STATES) {
            *o = s.nominal;
        }
        Ok(())
    }

    /// The models have no event indicators: only an empty array is right.
    pub fn get_event_indicators(&self, n: usize) -> CallResult {
        if n == 0 {
            Ok(())
        } else {
            Err(Fail::error(format!("{n} event indicators asked for, but the model has none")))
        }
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

/// One settable-or-readable scalar of type `T`, resolved from the table
/// once at instantiation: its row, its accessors, and when it may be set
/// (FMI 2.0, 4.2.4). Value references are small integers, so slots sit in
/// a dense vector indexed by value reference; a get or set is one load and
/// one call.
struct Slot<M, T> {
    row: u16,
    get: fn(&M) -> T,
    set: Option<fn(&mut M, T)>,
    /// settable in Instantiated and InitializationMode
    before_step: bool,
    /// settable in step mode and event mode
    in_step: bool,
    /// an input: settable in continuous-time mode
    input: bool,
}

impl<M, T> Clone for Slot<M, T> {
    fn clone(&self) -> Self {
        *self
    }
}
impl<M, T> Copy for Slot<M, T> {}

type SlotVec<M, T> = Vec<Option<Slot<M, T>>>;

/// The slots of every type; strings keep their table row only, since their
/// setters may refuse a value and run on a copy of the model.
struct Slots<M> {
    real: SlotVec<M, f64>,
    integer: SlotVec<M, i32>,
    boolean: SlotVec<M, bool>,
    string: Vec<Option<(u16, bool, bool, bool)>>,
}

fn put<T>(v: &mut Vec<Option<T>>, vr: u32, x: T) {
    let vr = vr as usize;
    if v.len() <= vr {
        v.resize_with(vr + 1, || None);
    }
    v[vr] = Some(x);
}

impl<M> Slots<M> {
    fn new(vars: &[Variable<M>]) -> Self {
        let mut s = Slots { real: Vec::new(), integer: Vec::new(), boolean: Vec::new(), string: Vec::new() };
        for (i, v) in vars.iter().enumerate() {
            let row = i as u16;
            let before_step = v.is_settable()
                && v.variability != Variability::Constant
                && (v.causality == Causality::Input
                    || matches!(v.effective_initial(), Some(Initial::Exact | Initial::Approx)));
            let in_step = v.is_settable()
                && (v.causality == Causality::Input
                    || (v.causality == Causality::Parameter && v.variability == Variability::Tunable));
            let input = v.is_settable() && v.causality == Causality::Input;
            let vr = v.value_reference;
            match &v.access {
                Access::Real { get, set, .. } => put(&mut s.real, vr, Slot { row, get: *get, set: *set, before_step, in_step, input }),
                Access::Integer { get, set } => put(&mut s.integer, vr, Slot { row, get: *get, set: *set, before_step, in_step, input }),
                Access::Boolean { get, set } => put(&mut s.boolean, vr, Slot { row, get: *get, set: *set, before_step, in_step, input }),
                Access::String { .. } => put(&mut s.string, vr, (row, before_step, in_step, input)),
            }
        }
        s
    }
}

fn slot<M, T>(slots: &[Option<Slot<M, T>>], vr: u32) -> Option<&Slot<M, T>> {
    slots.get(vr as usize).and_then(Option::as_ref)
}
