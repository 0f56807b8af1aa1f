//! The fixed-step co-simulation loop. At each communication point t_k the
//! events due are applied (their inputs set), the values cross the
//! connections in dependency order (so an FMU whose outputs depend directly
//! on its inputs computes them from the values of t_k), the row is
//! recorded, the stop condition is checked, then every FMU steps over
//! [t_k, t_k + H]. An FMU that ends the simulation in a step ends the run:
//! the others finish that step, the row of t_k + H is recorded, and the
//! run is over (without error).

use crate::error::{Error, Result};
use crate::exchange::{self, RecordGroup, Transfer};
use crate::fmu::Cell;
use crate::record::{Kind, Recorder, Trace};
use crate::schedule::plan;
use crate::system::System;
use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};

pub use exchange::columns;

/// Set by the Ctrl-C handler; the loop stops at the next communication
/// point, keeping every row computed so far.
pub static INTERRUPTED: AtomicBool = AtomicBool::new(false);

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
}

/// A run with its rows in memory: what [`run`] returns.
pub type Outcome = Ended<Trace>;

impl Ended {
    /// The same end, with the rows kept.
    fn with_trace(self, trace: Trace) -> Outcome {
        let Ended { trace: (), stopped_by_condition, ended_by, t_end, steps, error, parameters, event_times } = self;
        Outcome { trace, stopped_by_condition, ended_by, t_end, steps, error, parameters, event_times }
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
pub fn start(sys: &mut System) -> Result<Started<'_>> {
    exchange::configure(sys)?;
    let transfers =
        plan(sys)?.into_iter().map(|b| Transfer::new(b.clone(), sys.fmus[b.src].fmi_version == 3)).collect();
    let (parameters, ended_at_start) = exchange::initialize(sys)?;
    Ok(Started { sys, transfers, parameters, ended_at_start })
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
    /// `recorder`), the stop condition, then the step to k + 1. `Ok(None)`
    /// goes on; an FMU's fault is a [`Stop`] with its error, a recorder's
    /// is returned as it is.
    fn point(
        &mut self,
        k: usize,
        recorder: &mut dyn Recorder,
        progress: Option<&indicatif::ProgressBar>,
    ) -> Result<Option<Stop>> {
        let (t, h) = (self.sys.start_time + k as f64 * self.sys.step, self.sys.step);
        self.row[0] = self.clock.time(k);
        let t_decimal = self.row[0];
        let fault = |error| Ok(Some(Stop { error: Some(error), ..Stop::at(t_decimal, k) }));
        let stop = match self.exchange(t) {
            Ok(stop) => stop,
            Err(e) => return fault(e),
        };
        recorder.row(&self.row, &self.cells)?;
        if stop || k == self.n_max || self.ending.is_some() {
            for f in &mut self.sys.fmus {
                f.terminate();
            }
            return Ok(Some(Stop { by_condition: stop, ended_by: self.ending.take(), ..Stop::at(t_decimal, k) }));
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
            // ended within the step: no row of t_k + H, the run ends at t_k
            for f in &mut self.sys.fmus {
                f.terminate();
            }
            return Ok(Some(Stop { ended_by: Some(e), ..Stop::at(t_decimal, k) }));
        }
        if let (Some(p), 0) = (progress, k % 1000) {
            p.set_position(k as u64);
        }
        if INTERRUPTED.load(Ordering::Relaxed) {
            let t = self.clock.time(k + 1);
            return Ok(Some(Stop { error: Some(Error::Interrupted { t }), ..Stop::at(t, k + 1) }));
        }
        Ok(None)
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
        exchange::transfer(self.sys, self.transfers, &mut self.real)?;
        exchange::read_row(self.sys, &mut self.groups, &mut self.row, &mut self.cells, &mut self.real)?;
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
    /// check the stop condition, step every FMU. One way out: the
    /// recorder flushed, whatever stopped the loop.
    pub fn run(self, recorder: &mut dyn Recorder, progress: Option<&indicatif::ProgressBar>) -> Result<Ended> {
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
        let mut stepped = Ok(None);
        for k in 0..=n_max {
            stepped = stepper.point(k, recorder, progress);
            if !matches!(stepped, Ok(None)) {
                break;
            }
        }
        let flushed = recorder.flush();
        let stop = stepped?.expect("the loop stops at k = n_max");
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
        })
    }
}
