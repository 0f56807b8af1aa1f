//! The calling sequence in one place: for each call whose legality depends
//! on the phase, the phases that allow it (the state machines of FMI 2.0
//! sections 3.2.3 and 4.2.4 and FMI 3.0 sections 3.2 and 4.2, reduced to
//! what these models have: no events, no clocks), and which variables may be
//! set in each phase. As Reference-FMUs keeps its masks, every rule is a
//! row here; `tests/call_table.rs` walks the table against the instance.

use super::{CallResult, Fail, Instance, Kind, Phase};
use crate::model::FmuModel;

/// A call checked against the table.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    DoStep,
    /// Any typed get of a variable.
    Get,
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetTime,
    SetContinuousStates,
    GetContinuousStates,
    GetDerivatives,
}

use Phase::{ContinuousTimeMode as Cont, Error as Failed, EventMode as Event, InitializationMode as Init, Instantiated as Inst, StepMode as Step, Terminated as Term};

/// A row: the name used in messages, the phases that allow the call, and
/// whether only a Model Exchange instance has it.
pub struct Rule {
    pub name: &'static str,
    pub allowed: &'static [Phase],
    pub model_exchange_only: bool,
}

const fn row(name: &'static str, allowed: &'static [Phase], model_exchange_only: bool) -> Rule {
    Rule { name, allowed, model_exchange_only }
}

impl Call {
    pub const ALL: [Call; 14] = [
        Call::SetupExperiment,
        Call::EnterInitializationMode,
        Call::ExitInitializationMode,
        Call::Terminate,
        Call::DoStep,
        Call::Get,
        Call::EnterEventMode,
        Call::UpdateDiscreteStates,
        Call::EnterContinuousTimeMode,
        Call::CompletedIntegratorStep,
        Call::SetTime,
        Call::SetContinuousStates,
        Call::GetContinuousStates,
        Call::GetDerivatives,
    ];

    /// The table.
    pub const fn rule(self) -> Rule {
        match self {
            Call::SetupExperiment => row("setupExperiment", &[Inst], false),
            Call::EnterInitializationMode => row("enterInitializationMode", &[Inst], false),
            Call::ExitInitializationMode => row("exitInitializationMode", &[Init], false),
            Call::Terminate => row("terminate", &[Step, Event, Cont], false),
            Call::DoStep => row("doStep", &[Step], false),
            Call::Get => row("get", &[Init, Step, Event, Cont, Term, Failed], false),
            Call::EnterEventMode => row("enterEventMode", &[Cont, Event], true),
            Call::UpdateDiscreteStates => row("updateDiscreteStates", &[Event], true),
            Call::EnterContinuousTimeMode => row("enterContinuousTimeMode", &[Event], true),
            Call::CompletedIntegratorStep => row("completedIntegratorStep", &[Cont], true),
            Call::SetTime => row("setTime", &[Event, Cont], true),
            Call::SetContinuousStates => row("setContinuousStates", &[Event, Cont], true),
            Call::GetContinuousStates => row("getContinuousStates", &[Init, Event, Cont, Term, Failed], true),
            Call::GetDerivatives => row("getDerivatives", &[Init, Event, Cont, Term, Failed], true),
        }
    }
}

/// Which variables a set may change in a phase, by what the slot says of
/// the variable (FMI 2.0 4.2.4 and 3.2.3): before the first step, those
/// with an exact or approximate start (and inputs); in step mode and event
/// mode, inputs and tunable parameters; in continuous-time mode, inputs only.
#[inline]
pub(super) fn settable_in(phase: Phase, before_step: bool, in_step: bool, input: bool) -> bool {
    match phase {
        Inst | Init => before_step,
        Step | Event => in_step,
        Cont => input,
        Term | Failed => false,
    }
}

impl<M: FmuModel> Instance<M> {
    /// Refuse `call` unless the table allows it in the current phase (and
    /// for this kind of instance).
    #[inline]
    pub(super) fn require(&self, call: Call) -> CallResult {
        let rule = call.rule();
        if rule.model_exchange_only && self.kind != Kind::ModelExchange {
            return Err(Fail::error(format!(
                "{} is a Model Exchange function; this is a Co-Simulation instance",
                rule.name
            )));
        }
        if rule.allowed.contains(&self.phase) {
            Ok(())
        } else {
            let allowed: Vec<String> = rule.allowed.iter().map(|p| format!("{p:?}")).collect();
            Err(Fail::error(format!(
                "not allowed in phase {:?} (allowed in {}); {} ignored",
                self.phase,
                allowed.join(", "),
                rule.name
            )))
        }
    }

    /// May a variable with these flags be set now?
    #[inline]
    pub(super) fn settable_now(&self, before_step: bool, in_step: bool, input: bool) -> bool {
        settable_in(self.phase, before_step, in_step, input)
    }
}
