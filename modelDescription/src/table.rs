//! Consistency checks of a variable table against the FMI 2.0 rules.

use crate::{units, Access, Causality, Deps, Initial, Interface, Variability, Variable, VariableType};
use std::collections::HashSet;

/// What is wrong with a table; each names the variable (or state) at fault.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// A row of the table breaks a rule.
    #[error("variable `{name}`: {fault}")]
    Variable { name: &'static str, fault: VariableFault },
    /// An entry of `Interface::STATES` breaks a rule.
    #[error("state `{variable}`: {fault}")]
    State { variable: &'static str, fault: StateFault },
}

/// The rule a variable of the table breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum VariableFault {
    #[error("name is empty or has control characters")]
    BadName,
    #[error("name is not unique")]
    NameTwice,
    #[error("value reference is used twice")]
    ValueReferenceTwice,
    #[error("value reference 0 is the FMI 3.0 `time`")]
    TimeValueReference,
    #[error("an FMI 2.0 input carries no `initial` attribute")]
    InputWithInitial,
    #[error("illegal combination of causality, variability and initial")]
    IllegalCombination,
    #[error("only Real variables can be continuous")]
    ContinuousNotReal,
    #[error("inputs and parameters need a setter, other variables must not have one")]
    Setter,
    #[error("unit `{0}` is not in units::UNITS and units::QUANTITIES")]
    UnknownUnit(&'static str),
    #[error("start value is not finite")]
    StartNotFinite,
    #[error("range [{min}, {max}] is not finite, empty, or without the start {start}")]
    Range { min: f64, max: f64, start: f64 },
    #[error("only a Real has a range")]
    RangeNotReal,
    #[error("only outputs have output dependencies")]
    OutputDepsNotOutput,
    #[error("dependency `{0}` is not a variable")]
    DependencyUnknown(&'static str),
    #[error("dependency `{0}` is not a known")]
    DependencyNotKnown(&'static str),
}

/// The rule an entry of `Interface::STATES` breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateFault {
    #[error("is not a variable of the table")]
    NotInTable,
    #[error("is listed twice")]
    Twice,
    #[error("a state must be a continuous Real")]
    NotContinuousReal,
    #[error("a state must be an output or a local")]
    NotOutputOrLocal,
    #[error("its unit has no per-second unit in units::UNITS")]
    NoDerivativeUnit,
    #[error("nominal must be finite and > 0")]
    Nominal,
    #[error("the derivative's value reference is 0 or already used")]
    DerivativeValueReference,
}

/// Legal (causality, variability, initial) combinations of the FMI 2.0
/// table (section 2.2.7), after defaults are applied. Inputs carry no
/// `initial`.
fn is_legal(c: Causality, v: Variability, i: Option<Initial>) -> bool {
    use Causality as C;
    use Initial as I;
    use Variability as V;
    matches!(
        (c, v, i),
        (C::Parameter, V::Fixed | V::Tunable, Some(I::Exact))
            | (C::CalculatedParameter, V::Fixed | V::Tunable, Some(I::Calculated | I::Approx))
            | (C::Input, V::Discrete | V::Continuous, None)
            | (C::Output, V::Constant, Some(I::Exact))
            | (C::Output, V::Discrete | V::Continuous, Some(_))
            | (C::Local, V::Constant, Some(I::Exact))
            | (C::Local, V::Fixed | V::Tunable, Some(I::Calculated | I::Approx))
            | (C::Local, V::Discrete | V::Continuous, Some(_))
    )
}

/// Check every rule that a generated model description must keep.
pub fn check_table<M: Interface>() -> Result<(), TableError> {
    let vars = M::VARIABLES;
    use VariableFault as F;
    let err = |v: &Variable<M>, fault: VariableFault| Err(TableError::Variable { name: v.name, fault });
    let mut names = HashSet::new();
    let mut refs = HashSet::new();
    for v in vars {
        if v.name.is_empty() || v.name.chars().any(|c| c.is_control()) {
            return err(v, F::BadName);
        }
        if !names.insert(v.name) {
            return err(v, F::NameTwice);
        }
        // unique across types, as FMI 3.0 requires (FMI 2.0 only per type)
        if !refs.insert(v.value_reference) {
            return err(v, F::ValueReferenceTwice);
        }
        if v.value_reference == crate::TIME_VALUE_REFERENCE {
            return err(v, F::TimeValueReference);
        }
        if v.causality == Causality::Input && v.initial.is_some() {
            return err(v, F::InputWithInitial);
        }
        if !is_legal(v.causality, v.variability, v.effective_initial()) {
            return err(v, F::IllegalCombination);
        }
        if v.var_type() != VariableType::Real && v.variability == Variability::Continuous {
            return err(v, F::ContinuousNotReal);
        }
        let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
        if settable != v.is_settable() {
            return err(v, F::Setter);
        }
        if let Some(u) = v.unit() {
            if units::base_unit(u).is_none() || units::quantity(u).is_none() {
                return err(v, F::UnknownUnit(u));
            }
        }
        if let Access::Real { get, .. } = v.access {
            let start = get(&M::default());
            if !start.is_finite() {
                return err(v, F::StartNotFinite);
            }
            if let Some((min, max)) = v.range {
                if !(min.is_finite() && max.is_finite() && min <= max && (min..=max).contains(&start)) {
                    return err(v, F::Range { min, max, start });
                }
            }
        } else if v.range.is_some() {
            return err(v, F::RangeNotReal);
        }
        for (deps, need_output) in [(v.output_deps, true), (v.initial_deps, false)] {
            if let Deps::On(list) = deps {
                if need_output && v.causality != Causality::Output {
                    return err(v, F::OutputDepsNotOutput);
                }
                for d in list {
                    let Some(k) = vars.iter().find(|k| k.name == *d) else {
                        return err(v, F::DependencyUnknown(d));
                    };
                    let known = k.causality == Causality::Input
                        || (!need_output && k.effective_initial() == Some(Initial::Exact));
                    if !known {
                        return err(v, F::DependencyNotKnown(d));
                    }
                }
            }
        }
    }
    check_states::<M>(&mut refs)
}

/// Every state names a continuous Real output or local of the table, once,
/// with a unit that has a per-second unit, a positive nominal and a fresh
/// derivative value reference.
fn check_states<M: Interface>(refs: &mut HashSet<u32>) -> Result<(), TableError> {
    let mut seen = HashSet::new();
    for s in M::STATES {
        let err = |fault: StateFault| Err(TableError::State { variable: s.variable, fault });
        let Some((_, v)) = s.state_variable::<M>() else {
            return err(StateFault::NotInTable);
        };
        if !seen.insert(s.variable) {
            return err(StateFault::Twice);
        }
        if v.var_type() != VariableType::Real || v.variability != Variability::Continuous {
            return err(StateFault::NotContinuousReal);
        }
        if !matches!(v.causality, Causality::Output | Causality::Local) {
            return err(StateFault::NotOutputOrLocal);
        }
        if v.unit().is_some() && s.derivative_unit::<M>().is_none() {
            return err(StateFault::NoDerivativeUnit);
        }
        if !(s.nominal.is_finite() && s.nominal > 0.0) {
            return err(StateFault::Nominal);
        }
        if s.derivative_vr == crate::TIME_VALUE_REFERENCE || !refs.insert(s.derivative_vr) {
            return err(StateFault::DerivativeValueReference);
        }
    }
    Ok(())
}
