//! A Model Exchange FMU integrated by the master, with its events as the
//! standard defines them (FMI 2.0 §3.1, FMI 3.0 §3.1):
//!
//! * **state events**: an event indicator changes its domain (from z > 0
//!   to z ≤ 0, or back) over an integration step. The time is found by
//!   bisection, restarting the solver from the step's start, to
//!   [`EVENT_TIME_TOLERANCE`]; the event is handled at the end of that
//!   interval, the first time the indicator is seen across;
//! * **time events**: the FMU's `nextEventTime`; the solver stops there;
//! * **step events**: `completedIntegratorStep` asks for event mode;
//! * the **event iteration**: `newDiscreteStates` / `updateDiscreteStates`
//!   until no discrete state needs updating, then continuous-time mode and
//!   the states, nominals and indicators read again (the FMU may have
//!   re-initialized them);
//! * **termination**: asked for in the event iteration or by
//!   `completedIntegratorStep`, the step ends there.
//!
//! Inputs are held over the communication step; a discrete input set at a
//! communication point is an event there (event mode first). Without
//! indicators and time events (the Gannet plant), a step is one solver
//! step over the communication step, exactly as before events existed.

use super::backend::MeCalls;
use super::solver::{crossed, dopri5_step, OdeSystem, Rk4, Solver, Tolerance};
use fmi_import::{CallError, CallResult, Status, Stepped};

/// The time within which a state event is located: the bisection stops
/// when its interval is this short (or 4 ulps of the time, if longer).
pub const EVENT_TIME_TOLERANCE: f64 = 1e-10;

/// An FMU that never settles its discrete states is an error after this
/// many rounds of the event iteration.
const MAX_EVENT_ROUNDS: usize = 1000;

/// A Model Exchange instance with its states, indicators and solver.
pub struct Integrated<I> {
    pub inst: I,
    solver: Solver,
    tolerance: Tolerance,
    x: Vec<f64>,
    /// The states at the end of a trial step (and the bisection's).
    trial: Vec<f64>,
    /// The indicators at the current time, and at a trial's end.
    z: Vec<f64>,
    z_trial: Vec<f64>,
    rk4: Rk4,
    next_time_event: Option<f64>,
    /// In event mode at a communication point (a discrete input was set):
    /// the next step starts with the event iteration.
    in_event_mode: bool,
    /// Past initialization (before it, inputs are set without event mode).
    running: bool,
}

/// A failure of the master's integrator as a failed call (fmi-import's
/// `CallError`, whose reason is text): how the stepping loop reports it.
fn integration(reason: impl std::fmt::Display) -> CallError {
    CallError { call: "the master's integrator", status: Status::Error, reason: Some(reason.to_string()) }
}

/// The ODE view of an instance, for the solvers.
pub struct Ode<'a, I>(pub &'a mut I);

impl<I: MeCalls> OdeSystem for Ode<'_, I> {
    #[inline]
    fn derivatives_at(&mut self, t: f64, x: &[f64], dx: &mut [f64]) -> CallResult {
        self.0.set_time(t)?;
        self.0.set_continuous_states(x)?;
        self.0.get_derivatives(dx)
    }

    fn indicators_at(&mut self, t: f64, x: &[f64], z: &mut [f64]) -> CallResult {
        self.0.set_time(t)?;
        self.0.set_continuous_states(x)?;
        self.0.get_event_indicators(z)
    }
}

/// How a trial step over [from, to] ended.
enum Trial {
    /// At `to`, no indicator across.
    Reached,
    /// An indicator across at or before `to`: located later; Dopri5 says
    /// between which of its internal steps.
    Crossed(Option<(f64, f64)>),
}

impl<I: MeCalls> Integrated<I> {
    pub fn new(inst: I, solver: Solver, tolerance: Tolerance, states: usize, indicators: usize) -> Self {
        Integrated {
            inst,
            solver,
            tolerance,
            x: vec![0.0; states],
            trial: vec![0.0; states],
            z: vec![0.0; indicators],
            z_trial: vec![0.0; indicators],
            rk4: Rk4::new(states),
            next_time_event: None,
            in_event_mode: false,
            running: false,
        }
    }

    /// After `exitInitializationMode` (the FMU is in event mode): the
    /// event iteration, continuous-time mode, the initial states.
    /// `Ok(true)`: the FMU ended the simulation there.
    pub fn after_initialization(&mut self) -> CallResult<bool> {
        self.in_event_mode = true;
        self.running = true;
        self.event_iteration()
    }

    /// After the instance was put back in a saved state (which holds its
    /// mode: after a run, continuous-time mode), in place of its
    /// initialization: event mode and the event iteration, which hand over
    /// its states, indicators and next time event. `Ok(true)`: the FMU
    /// ended the simulation there.
    pub fn resume(&mut self) -> CallResult<bool> {
        self.running = true;
        self.event()
    }

    pub fn before_discrete_set(&mut self) -> CallResult {
        if self.running && !self.in_event_mode {
            self.inst.enter_event_mode()?;
            self.in_event_mode = true;
        }
        Ok(())
    }

    /// Back to the state after instantiation.
    pub fn reset(&mut self, reset: impl FnOnce(&mut I) -> CallResult) -> CallResult {
        reset(&mut self.inst)?;
        self.in_event_mode = false;
        self.running = false;
        self.next_time_event = None;
        Ok(())
    }

    /// In event mode: iterate the discrete states, enter continuous-time
    /// mode, read the states and indicators. `Ok(true)`: terminated.
    fn event_iteration(&mut self) -> CallResult<bool> {
        let mut settled = false;
        for _ in 0..MAX_EVENT_ROUNDS {
            let info = self.inst.update_discrete_states()?;
            self.next_time_event = info.next_event_time;
            if info.terminate_simulation {
                return Ok(true);
            }
            if !info.discrete_states_need_update {
                settled = true;
                break;
            }
        }
        if !settled {
            return Err(integration(format!("the discrete states did not settle in {MAX_EVENT_ROUNDS} rounds")));
        }
        self.inst.enter_continuous_time_mode()?;
        self.in_event_mode = false;
        if !self.x.is_empty() {
            self.inst.get_continuous_states(&mut self.x)?;
        }
        if !self.z.is_empty() {
            self.inst.get_event_indicators(&mut self.z)?;
        }
        Ok(false)
    }

    /// An event at the time the instance is at: event mode, the iteration.
    fn event(&mut self) -> CallResult<bool> {
        self.inst.enter_event_mode()?;
        self.in_event_mode = true;
        self.event_iteration()
    }

    /// Advance from `t` to `t + h` with the inputs held, handling every
    /// event on the way; where the FMU ends the simulation, say when.
    pub fn step(&mut self, t: f64, h: f64) -> CallResult<Stepped> {
        let terminated = |at: f64| Ok(Stepped { terminated: true, last_time: Some(at), event: false });
        if self.in_event_mode && self.event_iteration()? {
            return terminated(t);
        }
        let end = t + h;
        let mut now = t;
        loop {
            let time_event = self.next_time_event.filter(|te| *te < end && *te > now);
            let to = time_event.unwrap_or(end);
            // the whole communication step as the caller gave it, so that
            // an FMU without events steps exactly as ever
            let dt = if now == t && to == end { h } else { to - now };
            let reached = match self.trial(now, to, dt, true)? {
                Trial::Reached => to,
                Trial::Crossed(within) => self.locate(now, within.unwrap_or((now, to)))?,
            };
            let state_event = reached < to || !self.z.is_empty() && crossed(&self.z, &self.z_trial);
            if !self.x.is_empty() {
                self.x.copy_from_slice(&self.trial);
            }
            if !self.z.is_empty() {
                std::mem::swap(&mut self.z, &mut self.z_trial);
            }
            let (step_event, terminate) = self.inst.completed_integrator_step()?;
            if terminate {
                return terminated(reached);
            }
            let due = self.next_time_event.is_some_and(|te| reached >= te - tolerance(te));
            if (state_event || due || step_event) && self.event()? {
                return terminated(reached);
            }
            now = reached;
            if now >= end - tolerance(end) {
                return Ok(Stepped::default());
            }
        }
    }

    /// One solver step from (`from`, x) over `dt` to `to`; the instance is
    /// left at `to` with the trial states, whose indicators are compared.
    /// With `watch`, Dopri5 also looks at each of its internal steps, and
    /// stops at the first across (the trial states are then not `to`'s).
    fn trial(&mut self, from: f64, to: f64, dt: f64, watch: bool) -> CallResult<Trial> {
        self.trial.copy_from_slice(&self.x);
        let watch = (watch && !self.z.is_empty() && self.solver == Solver::Dopri5).then_some(self.z.as_slice());
        // no continuous state (a purely discrete model): nothing to integrate
        let solver = if self.x.is_empty() { None } else { Some(self.solver) };
        match solver {
            None => {}
            Some(Solver::Rk4) => {
                self.rk4.step(&mut Ode(&mut self.inst), from, dt, &mut self.trial).map_err(integration)?
            }
            Some(Solver::Dopri5) => {
                let bracket = dopri5_step(&mut Ode(&mut self.inst), from, to, &mut self.trial, self.tolerance, watch)
                    .map_err(integration)?;
                if let Some(b) = bracket {
                    return Ok(Trial::Crossed(Some((b.t_before, b.t_after))));
                }
            }
        }
        let mut ode = Ode(&mut self.inst);
        if self.z.is_empty() {
            ode.0.set_time(to)?;
            ode.0.set_continuous_states(&self.trial)?;
            return Ok(Trial::Reached);
        }
        ode.indicators_at(to, &self.trial, &mut self.z_trial).map_err(integration)?;
        Ok(if crossed(&self.z, &self.z_trial) { Trial::Crossed(None) } else { Trial::Reached })
    }

    /// The first time in (`lo`, `hi`] at which an indicator is across
    /// (the solver restarted from `from` each time), by bisection to
    /// [`EVENT_TIME_TOLERANCE`]; the instance, `trial` and `z_trial` are
    /// left there.
    fn locate(&mut self, from: f64, (mut lo, mut hi): (f64, f64)) -> CallResult<f64> {
        while hi - lo > tolerance(hi) {
            let mid = lo + (hi - lo) / 2.0;
            match self.trial(from, mid, mid - from, true)? {
                Trial::Crossed(_) => hi = mid,
                Trial::Reached => lo = mid,
            }
        }
        // the state at `hi`, the first point found across (integrated to
        // it whole: the instance, `trial` and `z_trial` are `hi`'s)
        self.trial(from, hi, hi - from, false)?;
        Ok(hi)
    }
}

/// The tolerance on a time: [`EVENT_TIME_TOLERANCE`], or 4 ulps of it.
fn tolerance(t: f64) -> f64 {
    EVENT_TIME_TOLERANCE.max(4.0 * f64::EPSILON * t.abs())
}
