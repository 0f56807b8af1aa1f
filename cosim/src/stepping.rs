//! The fixed-step co-simulation loop, the one every run goes through: a
//! system's (`run`, campaigns) and one FMU's alone (`simulate`, with its
//! input table as a [`Stimulus`]). At each communication point t_k the
//! events due are applied (their inputs set), the values cross the
//! connections in dependency order (so an FMU whose outputs depend directly
//! on its inputs computes them from the values of t_k), the row is
//! recorded, the stop condition is checked, a stimulus sets its inputs for
//! the step, then every FMU steps over [t_k, t_k + H].
//!
//! An FMU that ends the simulation in a step ends the run (without error):
//! the others finish that step, and the row of the time it ended is the
//! last if every FMU is at that time (it ended at t_k + H, or it is the
//! only FMU); otherwise, the others being at t_k + H, no time has a row of
//! one instant and the row of t_k is the last.
//!
//! One way out, whatever ended the loop (the stop time or condition, an
//! FMU ending the simulation, an FMU's fault, a recorder's, Ctrl-C): every
//! FMU past initialization that no call failed with Error or Fatal is
//! terminated, once ([`Fmu::terminate`]); the first failure of a
//! `Terminate` is the run's error if it had none, any other a warning.

use crate::error::{Error, Result};
use crate::exchange::{self, RecordGroup, Transfer};
use crate::fmu::{Cell, Fmu};
use crate::record::{Kind, Recorder, Trace};
use crate::schedule::plan;
use crate::system::System;
use std::collections::BTreeMap;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};

pub use exchange::columns;

/// Set by the Ctrl-C handler; the loop stops at the next communication
/// point, keeping every row computed so far.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

/// Inputs set by the caller at each communication point, after the row of
/// t_k and before the step from it, as fmpy and fmusim set an input table
/// (`simulate`): the row of t_k shows the outputs the step to t_k left.
pub trait Stimulus {
    /// Set the inputs for `t`: `first`, before the first row (at a
    /// discontinuity the value before it, t⁻); else for the step from `t`
    /// (the value after it, t⁺).
    fn apply(&mut self, fmus: &mut [Fmu], t: f64, first: bool) -> Result<()>;
}

/// The one way out: every FMU due for it terminated, once. The first
/// failure is returned, any other logged as a warning.
fn terminate_all(fmus: &mut [Fmu]) -> Option<Error> {
    let mut first = None;
    for f in fmus {
        if let Err(e) = f.terminate() {
            match first {
                None => first = Some(e),
                Some(_) => log::warn!("{e}"),
            }
        }
    }
    first
}

/// An FMU that ended the simulation: which instance, and when.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct EndedBy {
    pub instance: String,
    pub t: f64,
}

/// How the loop ended, with the rows where the run kept them in memory
/// (`R` = [`Trace`]: an [`Outcome`]). `error` holds the failure of an FMU,
/// if any; the rows are then every row computed before it.
pub struct Ended<R = ()> {
    /// The rows kept in memory ([`run`]), or nothing ([`run_with`]).
    pub trace: R,
    pub stopped_by_condition: bool,
    /// The FMU that ended the simulation (terminateSimulation, or FMI
    /// 2.0's Discard with fmi2Terminated), if one did.
    pub ended_by: Option<EndedBy>,
    pub t_end: f64,
    pub steps: usize,
    pub error: Option<Error>,
    /// Float64 parameters of every instance after initialization, by
    /// `instance.name` (the "true values" for the summary).
    pub parameters: BTreeMap<String, f64>,
    /// The communication points at which events were applied.
    pub event_times: Vec<f64>,
    /// The lone FMU's serialized state at the end, before `Terminate`,
    /// where the system asked for it ([`crate::States::save`]) and the run
    /// had no fault: the bytes, or why the FMU could not give them.
    pub state: Option<Result<Vec<u8>>>,
}

/// A run with its rows in memory: what [`run`] returns.
pub type Outcome = Ended<Trace>;

impl Ended {
    /// The same end, with the rows kept.
    fn with_trace(self, trace: Trace) -> Outcome {
        let Ended { trace: (), stopped_by_condition, ended_by, t_end, steps, error, parameters, event_times, state } =
            self;
        Outcome { trace, stopped_by_condition, ended_by, t_end, steps, error, parameters, event_times, state }
    }
}

/// The communication points t_k as the decimals the user meant, for the
/// recorded time column: t0 + k·h rounded to the decimals of h (h = 0.01
/// gives k/100, so 264.09 and not 264.09000000000003), the decimals found
/// once. The FMUs are stepped at t0 + k·h itself, which differs from it by
/// at most an ulp or two, well inside every FMU's tolerance on the
/// communication point.
#[derive(Debug, Clone, Copy)]
pub struct Clock {
    t0: f64,
    h: f64,
    /// 10^d for the d decimals of h, if it has at most 12.
    scale: Option<f64>,
}

impl Clock {
    pub fn new(t0: f64, h: f64) -> Clock {
        let scale = (0..=12).map(|d| 10f64.powi(d)).find(|scale| (h * scale).round() / scale == h);
        Clock { t0, h, scale }
    }

    /// t_k as the decimal the user meant.
    pub fn time(&self, k: usize) -> f64 {
        let t = self.t0 + k as f64 * self.h;
        match self.scale {
            Some(scale) => (t * scale).round() / scale,
            None => t,
        }
    }
}

/// Initialize and run to the stop condition or the stop time, keeping the
/// rows in memory and also writing them to `sink` if given.
pub fn run(
    sys: &mut System,
    sink: Option<&mut dyn Recorder>,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Outcome> {
    start(sys)?.run_to_trace(sink, progress)
}

/// [`start`], then [`Started::run`]: the whole run in one call.
pub fn run_with(
    sys: &mut System,
    recorder: &mut dyn Recorder,
    progress: Option<&indicatif::ProgressBar>,
) -> Result<Ended> {
    start(sys)?.run(recorder, progress)
}

/// A system past initialization: every parameter set and every FMU
/// initialized, nothing stepped. What can be refused before a run is
/// refused by [`start`], so that a caller opens its output only after it.
pub struct Started<'s> {
    sys: &'s mut System,
    transfers: Vec<Transfer>,
    parameters: BTreeMap<String, f64>,
    /// An FMU that ended the simulation in its initialization.
    ended_at_start: Option<usize>,
}

/// Set the structural parameters, order the transfers (an algebraic loop
/// is refused), set the other parameters and initialize.
/// A refusal terminates the FMUs it left initialized (a failure to, a
/// warning): nothing is left for the caller to end.
pub fn start(sys: &mut System) -> Result<Started<'_>> {
    if sys.states.any() && sys.fmus.len() != 1 {
        let why = format!("a state is saved or restored for one FMU alone; the system has {}", sys.fmus.len());
        return Err(Error::Schedule(why));
    }
    let begun = (|| {
        exchange::configure(sys)?;
        let transfers: Vec<Transfer> =
            plan(sys)?.into_iter().map(|b| Transfer::new(b.clone(), sys.fmus[b.src].fmi_version == 3)).collect();
        let (parameters, ended_at_start) = exchange::initialize(sys)?;
        Ok((transfers, parameters, ended_at_start))
    })();
    match begun {
        Ok((transfers, parameters, ended_at_start)) => Ok(Started { sys, transfers, parameters, ended_at_start }),
        Err(e) => {
            if let Some(t) = terminate_all(&mut sys.fmus) {
                log::warn!("{t}");
            }
            Err(e)
        }
    }
}

/// Where the loop stopped: the time and step of the last communication
/// point reached, and why.
struct Stop {
    by_condition: bool,
    ended_by: Option<EndedBy>,
    t: f64,
    steps: usize,
    error: Option<Error>,
}

impl Stop {
    fn at(t: f64, steps: usize) -> Stop {
        Stop { by_condition: false, ended_by: None, t, steps, error: None }
    }
}

/// The loop's state between communication points.
struct Stepper<'a> {
    sys: &'a mut System,
    transfers: &'a mut [Transfer],
    groups: Vec<RecordGroup>,
    /// The column of the stop condition, if it is recorded.
    stop_col: Option<usize>,
    real: Vec<f64>,
    row: Vec<f64>,
    cells: Vec<Cell>,
    clock: Clock,
    n_max: usize,
    next_event: usize,
    event_times: Vec<f64>,
    /// An FMU ended the simulation in the last step: this row is the last.
    ending: Option<EndedBy>,
}

impl Stepper<'_> {
    /// Communication point k: the events due, the transfers, the row (to
    /// `recorder`), the stop condition, the stimulus, then the step to
    /// k + 1. `Continue` goes on; an FMU's fault is a [`Stop`] with its
    /// error, a recorder's is returned as it is. Nothing is terminated
    /// here: the loop's one way out does it ([`Started::run_with`]).
    fn point(
        &mut self,
        k: usize,
        recorder: &mut dyn Recorder,
        progress: Option<&indicatif::ProgressBar>,
        stimulus: &mut Option<&mut dyn Stimulus>,
    ) -> Result<ControlFlow<Stop>> {
        let (t, h) = (self.sys.start_time + k as f64 * self.sys.step, self.sys.step);
        self.row[0] = self.clock.time(k);
        let t_decimal = self.row[0];
        let fault = |error| Ok(ControlFlow::Break(Stop { error: Some(error), ..Stop::at(t_decimal, k) }));
        let stop = match self.exchange(t) {
            Ok(stop) => stop,
            Err(e) => return fault(e),
        };
        recorder.row(&self.row, &self.cells)?;
        if stop || k == self.n_max || self.ending.is_some() {
            let ended_by = self.ending.take();
            return Ok(ControlFlow::Break(Stop { by_condition: stop, ended_by, ..Stop::at(t_decimal, k) }));
        }
        if let Some(s) = stimulus {
            if let Err(e) = s.apply(&mut self.sys.fmus, t, false) {
                return fault(e);
            }
        }
        for i in 0..self.sys.fmus.len() {
            match self.sys.fmus[i].do_step(t, h) {
                Ok(s) if s.terminated && self.ending.is_none() => {
                    let at = s.last_time.unwrap_or(t + h);
                    self.ending = Some(EndedBy { instance: self.sys.fmus[i].name.clone(), t: at });
                }
                Ok(_) => {}
                Err(e) => return fault(e),
            }
        }
        if let Some(e) = self.ending.clone().filter(|e| e.t < t + h - crate::fmu::EVENT_TIME_TOLERANCE) {
            return self.ended_within_step(e, k, recorder);
        }
        if let (Some(p), 0) = (progress, k % 1000) {
            p.set_position(k as u64);
        }
        if INTERRUPTED.load(Ordering::Relaxed) {
            let t = self.clock.time(k + 1);
            return Ok(ControlFlow::Break(Stop { error: Some(Error::Interrupted { t }), ..Stop::at(t, k + 1) }));
        }
        Ok(ControlFlow::Continue(()))
    }

    /// An FMU ended the simulation at `e.t`, within the step from t_k: a
    /// lone FMU is at that time, and its row there is the last; in a
    /// system the others are at t_k + H, and the row of t_k was the last.
    fn ended_within_step(&mut self, e: EndedBy, k: usize, recorder: &mut dyn Recorder) -> Result<ControlFlow<Stop>> {
        self.ending = None;
        if self.sys.fmus.len() != 1 {
            return Ok(ControlFlow::Break(Stop { ended_by: Some(e), ..Stop::at(self.row[0], k) }));
        }
        self.row[0] = e.t;
        let at = Stop::at(e.t, k + 1);
        if let Err(error) = self.read() {
            return Ok(ControlFlow::Break(Stop { error: Some(error), ..at }));
        }
        recorder.row(&self.row, &self.cells)?;
        Ok(ControlFlow::Break(Stop { ended_by: Some(e), ..at }))
    }

    /// The transfers and the row (its time already in `row[0]`).
    fn read(&mut self) -> Result<()> {
        exchange::transfer(self.sys, self.transfers, &mut self.real)?;
        exchange::read_row(self.sys, &mut self.groups, &mut self.row, &mut self.cells, &mut self.real)
    }

    /// The events due at t, the transfers and the row; whether the stop
    /// condition holds.
    fn exchange(&mut self, t: f64) -> Result<bool> {
        let t_decimal = self.row[0];
        while let Some(e) = self.sys.events.get(self.next_event).filter(|e| system_format::is_due(e.time, t)) {
            exchange::apply(&mut self.sys.fmus, e)?;
            self.next_event += 1;
            self.event_times.push(t_decimal);
        }
        self.read()?;
        Ok(match (&self.sys.stop_when, self.stop_col) {
            (None, _) => false,
            (Some(_), Some(c)) => self.row[c] != 0.0,
            (Some(s), None) => {
                let (f, var) = (s.fmu, s.var.clone());
                self.sys.fmus[f].get_value(&var)? == crate::fmu::Value::Boolean(true)
            }
        })
    }
}

impl Started<'_> {
    /// The system, configured and initialized (its arrays sized).
    pub fn system(&self) -> &System {
        self.sys
    }

    /// The column names of the rows (as [`columns`]).
    pub fn columns(&self) -> Vec<String> {
        columns(self.sys)
    }

    /// How each column is written in results.csv.
    pub fn kinds(&self) -> Vec<Kind> {
        exchange::kinds(self.sys)
    }

    /// results.csv holds every this many rows, and the last.
    pub fn record_every(&self) -> usize {
        self.sys.record_every
    }

    /// Keep the rows in memory, and also write them to `sink` if given.
    pub fn run_to_trace(
        self,
        sink: Option<&mut dyn Recorder>,
        progress: Option<&indicatif::ProgressBar>,
    ) -> Result<Outcome> {
        let mut trace = Trace::new(self.columns());
        let ended = match sink {
            Some(sink) => self.run(&mut (&mut trace, sink), progress)?,
            None => self.run(&mut trace, progress)?,
        };
        Ok(ended.with_trace(trace))
    }

    /// The stepping loop, the one every run goes through: at each
    /// communication point transfer, read the row, hand it to `recorder`,
    /// check the stop condition, step every FMU. One way out, whatever
    /// stopped the loop: every FMU due for it terminated, once, then the
    /// recorder flushed.
    pub fn run(self, recorder: &mut dyn Recorder, progress: Option<&indicatif::ProgressBar>) -> Result<Ended> {
        self.run_with(recorder, progress, None)
    }

    /// [`Started::run`], with `stimulus` setting inputs before the first
    /// row and before each step (`simulate`'s input table).
    pub fn run_with(
        self,
        recorder: &mut dyn Recorder,
        progress: Option<&indicatif::ProgressBar>,
        mut stimulus: Option<&mut dyn Stimulus>,
    ) -> Result<Ended> {
        let Started { sys, mut transfers, parameters, ended_at_start } = self;
        let stop_col = sys.stop_when.as_ref().and_then(|s| {
            let mut col = 1;
            for p in &sys.record {
                if p.fmu == s.fmu && p.var.vr == s.var.vr && p.var.ty == s.var.ty {
                    return Some(col);
                }
                col += p.var.elements;
            }
            None
        });
        let widest = sys.fmus.iter().map(|f| f.vars.iter().map(|v| v.elements).sum::<usize>()).max().unwrap_or(0);
        let (groups, cells) = exchange::record_groups(sys);
        let width = 1 + sys.record.iter().map(|p| p.var.elements).sum::<usize>();
        let n_max = sys.steps();
        let ending = ended_at_start.map(|i| EndedBy { instance: sys.fmus[i].name.clone(), t: sys.start_time });
        let mut stepper = Stepper {
            groups,
            stop_col,
            real: vec![0.0; widest],
            row: vec![0.0; width],
            cells: vec![Cell::I64(0); cells],
            clock: Clock::new(sys.start_time, sys.step),
            n_max,
            next_event: 0,
            event_times: Vec::new(),
            ending,
            transfers: &mut transfers,
            sys,
        };
        let first = match &mut stimulus {
            Some(s) => s.apply(&mut stepper.sys.fmus, stepper.sys.start_time, true),
            None => Ok(()),
        };
        let stepped = match first {
            Err(error) => Ok(Stop { error: Some(error), ..Stop::at(stepper.clock.time(0), 0) }),
            Ok(()) => (0..=n_max)
                .map(|k| stepper.point(k, recorder, progress, &mut stimulus))
                .find_map(|p| match p {
                    Ok(ControlFlow::Continue(())) => None,
                    Ok(ControlFlow::Break(stop)) => Some(Ok(stop)),
                    Err(e) => Some(Err(e)),
                })
                .unwrap_or_else(|| Ok(Stop::at(stepper.clock.time(n_max), n_max))),
        };
        // the one way out: the state saved, if asked for, before Terminate
        let state = match &stepped {
            Ok(Stop { error: None, .. }) if stepper.sys.states.save => Some(stepper.sys.fmus[0].serialize_state()),
            _ => None,
        };
        let terminated = terminate_all(&mut stepper.sys.fmus);
        let flushed = recorder.flush();
        let mut stop = match stepped {
            Ok(stop) => stop,
            Err(e) => {
                if let Some(t) = terminated {
                    log::warn!("{t}");
                }
                return Err(e);
            }
        };
        match (&stop.error, terminated) {
            (None, Some(t)) => stop.error = Some(t),
            (Some(_), Some(t)) => log::warn!("{t}"),
            (_, None) => {}
        }
        flushed?;
        Ok(Ended {
            trace: (),
            stopped_by_condition: stop.by_condition,
            ended_by: stop.ended_by,
            t_end: stop.t,
            steps: stop.steps,
            error: stop.error,
            parameters,
            event_times: stepper.event_times,
            state,
        })
    }
}
