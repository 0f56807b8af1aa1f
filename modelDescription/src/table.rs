//! Consistency checks of a variable table against the FMI 2.0 rules.

use crate::{units, Access, Causality, Deps, Initial, Interface, Variability, Variable, VariableType};
use std::collections::HashSet;
use std::fmt;

/// What is wrong with a table; each names the variable at fault.
#[derive(Debug, Clone, PartialEq)]
pub struct TableError(pub String);

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}
impl std::error::Error for TableError {}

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
    let err = |v: &Variable<M>, what: &str| Err(TableError(format!("variable `{}`: {what}", v.name)));
    let mut names = HashSet::new();
    let mut refs = HashSet::new();
    for v in vars {
        if v.name.is_empty() || v.name.chars().any(|c| c.is_control()) {
            return err(v, "name is empty or has control characters");
        }
        if !names.insert(v.name) {
            return err(v, "name is not unique");
        }
        // unique across types, as FMI 3.0 requires (FMI 2.0 only per type)
        if !refs.insert(v.value_reference) {
            return err(v, "value reference is used twice");
        }
        if v.value_reference == crate::TIME_VALUE_REFERENCE {
            return err(v, "value reference 0 is the FMI 3.0 `time`");
        }
        if v.causality == Causality::Input && v.initial.is_some() {
            return err(v, "an FMI 2.0 input carries no `initial` attribute");
        }
        if !is_legal(v.causality, v.variability, v.effective_initial()) {
            return err(v, "illegal combination of causality, variability and initial");
        }
        if v.var_type() != VariableType::Real && v.variability == Variability::Continuous {
            return err(v, "only Real variables can be continuous");
        }
        let settable = matches!(v.causality, Causality::Input | Causality::Parameter);
        if settable != v.is_settable() {
            return err(v, "inputs and parameters need a setter, other variables must not have one");
        }
        if let Some(u) = v.unit() {
            if units::base_unit(u).is_none() || units::quantity(u).is_none() {
                return err(v, &format!("unit `{u}` is not in units::UNITS and units::QUANTITIES"));
            }
        }
        if let Access::Real { get, .. } = v.access {
            let start = get(&M::default());
            if !start.is_finite() {
                return err(v, "start value is not finite");
            }
            if let Some((min, max)) = v.range {
                if !(min.is_finite() && max.is_finite() && min <= max && (min..=max).contains(&start)) {
                    return err(v, &format!("range [{min}, {max}] is not finite, empty, or without the start {start}"));
                }
            }
        } else if v.range.is_some() {
            return err(v, "only a Real has a range");
        }
        for (deps, need_output) in [(v.output_deps, true), (v.initial_deps, false)] {
            if let Deps::On(list) = deps {
                if need_output && v.causality != Causality::Output {
                    return err(v, "only outputs have output dependencies");
                }
                for d in list {
                    let Some(k) = vars.iter().find(|k| k.name == *d) else {
                        return err(v, &format!("dependency `{d}` is not a variable"));
                    };
                    let known = k.causality == Causality::Input
                        || (!need_output && k.effective_initial() == Some(Initial::Exact));
                    if !known {
                        return err(v, &format!("dependency `{d}` is not a known"));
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
        let err = |what: &str| Err(TableError(format!("state `{}`: {what}", s.variable)));
        let Some((_, v)) = s.state_variable::<M>() else {
            return err("is not a variable of the table");
        };
        if !seen.insert(s.variable) {
            return err("is listed twice");
        }
        if v.var_type() != VariableType::Real || v.variability != Variability::Continuous {
            return err("a state must be a continuous Real");
        }
        if !matches!(v.causality, Causality::Output | Causality::Local) {
            return err("a state must be an output or a local");
        }
        if v.unit().is_some() && s.derivative_unit::<M>().is_none() {
            return err("its unit has no per-second unit in units::UNITS");
        }
        if !(s.nominal.is_finite() && s.nominal > 0.0) {
            return err("nominal must be finite and > 0");
        }
        if s.derivative_vr == crate::TIME_VALUE_REFERENCE || !refs.insert(s.derivative_vr) {
            return err("the derivative's value reference is 0 or already used");
        }
    }
    Ok(())
}
