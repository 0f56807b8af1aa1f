//! The trait a model implements to be exported as an FMU.

use model_description::Interface;
use serde::{de::DeserializeOwned, Serialize};

/// Messages a model wants logged under the `logEvents` category.
#[derive(Debug, Default)]
pub struct Events(pub(crate) Vec<String>);

impl Events {
    pub fn event(&mut self, message: impl Into<String>) {
        self.0.push(message.into());
    }
}

/// A model that the FMI layer can export.
///
/// The variable table ([`Interface::VARIABLES`]) serves every get and set;
/// `Default` is the start; `Clone` and serde give FMU state save/restore, so
/// everything that evolves must live in the struct.
pub trait FmuModel: Interface + Clone + Serialize + DeserializeOwned {
    /// Called by `fmi2ExitInitializationMode`: check the parameters (the
    /// error names the one at fault) and set up the initial state.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), String>;

    /// Bring outputs up to date with the inputs set at time `t` (direct
    /// feedthrough). Called before a get, and before a step, whenever an
    /// input or parameter changed since the last call.
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), String> {
        Ok(())
    }

    /// Advance the model from `t` to `t + h`. On error the model should
    /// keep its last consistent state.
    fn do_step(&mut self, t: f64, h: f64, events: &mut Events) -> Result<(), String>;

    // ---- Model Exchange: only for a model that lists `Interface::STATES`.
    // The slices have one element per state, in the order of STATES.

    /// Copy the continuous states into `x`.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Take the continuous states from `x` (the master's integrator).
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// The states' time derivatives at time `t`, with the inputs as set.
    fn derivatives(&self, _t: f64, _dx: &mut [f64]) -> Result<(), String> {
        Err("this model has no continuous states".into())
    }
}
