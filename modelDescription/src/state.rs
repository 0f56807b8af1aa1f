//! Continuous-time states, for Model Exchange.
//!
//! A model with states lists them in [`Interface::STATES`](crate::Interface):
//! which table variable holds each state, the value reference of its
//! derivative and a nominal value. The derivative variables `der(<name>)`
//! are generated from this list, for the XML and for the layer's getters,
//! so the variable table itself stays as it is.

use crate::{units, Interface, Variable};

/// One continuous-time state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuousState {
    /// Name of the Real variable of the table that holds the state.
    pub variable: &'static str,
    /// Value reference of the generated `der(<variable>)`.
    pub derivative_vr: u32,
    /// Order of magnitude of the state, for the solver's error scaling
    /// (`fmi2GetNominalsOfContinuousStates`, the XML `nominal`).
    pub nominal: f64,
}

impl ContinuousState {
    pub const fn new(variable: &'static str, derivative_vr: u32, nominal: f64) -> Self {
        ContinuousState { variable, derivative_vr, nominal }
    }

    /// `der(x)`, the FMI naming convention for a state derivative.
    pub fn derivative_name(&self) -> String {
        format!("der({})", self.variable)
    }

    pub fn derivative_description(&self) -> String {
        format!("Time derivative of {}", self.variable)
    }

    /// The table row of the state variable (present: checked by `check_table`).
    pub fn state_variable<M: Interface>(&self) -> Option<(usize, &'static Variable<M>)> {
        M::VARIABLES.iter().enumerate().find(|(_, v)| v.name == self.variable)
    }

    /// Unit of the derivative: the state's unit per second.
    pub fn derivative_unit<M: Interface>(&self) -> Option<&'static str> {
        self.state_variable::<M>().and_then(|(_, v)| v.unit()).and_then(units::per_second)
    }
}

/// The index in `STATES` of the state held by table row `row`, if any.
pub fn state_of_row<M: Interface>(row: usize) -> Option<usize> {
    let name = M::VARIABLES[row].name;
    M::STATES.iter().position(|s| s.variable == name)
}
