//! The trait a model implements to be exported as an FMU.

use crate::error::{BlockAt, Error};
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

/// Real variables with consecutive value references whose values the model
/// keeps side by side (η, ν or τ as one vector): a get or set of a run of
/// them is one slice copy instead of one accessor call per value. Element
/// `i` is the variable at value reference `first_vr + i`; it must be
/// exactly what that variable's accessors in the table read and write,
/// which [`check_real_blocks`] verifies (each model's tests call it).
pub struct RealBlock<M> {
    pub first_vr: u32,
    pub len: u32,
    pub get: fn(&M) -> &[f64],
    pub get_mut: fn(&mut M) -> &mut [f64],
}

impl<M> RealBlock<M> {
    pub(crate) fn holds(&self, vr: u32) -> bool {
        vr >= self.first_vr && vr - self.first_vr < self.len
    }
}

/// Check `M::REAL_BLOCKS` against the table: every element is a Real of
/// the table at its value reference, the table's getter reads what the
/// block holds, and the table's setter (if any) changes the model exactly
/// as writing the block does (compared in the FMU state's serialized form).
/// No two blocks overlap.
pub fn check_real_blocks<M: FmuModel>() -> Result<(), Error> {
    use model_description::Access;
    let bytes = |m: &M| postcard::to_stdvec(m).map_err(Error::ModelBytes);
    for (k, b) in M::REAL_BLOCKS.iter().enumerate() {
        let at = |element: u32| BlockAt { block: k, first_vr: b.first_vr, last_vr: b.first_vr + b.len - 1, element };
        let len = (b.get)(&M::default()).len();
        if len != b.len as usize {
            return Err(Error::BlockLength { at: at(0), len });
        }
        if let Some(other) =
            M::REAL_BLOCKS[..k].iter().position(|c| (b.first_vr..b.first_vr + b.len).any(|vr| c.holds(vr)))
        {
            return Err(Error::BlockOverlap { at: at(0), other });
        }
        for i in 0..b.len {
            let vr = b.first_vr + i;
            let Some(v) =
                M::VARIABLES.iter().find(|v| v.value_reference == vr && matches!(v.access, Access::Real { .. }))
            else {
                return Err(Error::BlockNoVariable { at: at(i), vr });
            };
            let Access::Real { get, set, .. } = &v.access else { unreachable!() };
            let value = 1.25 + f64::from(i);
            let mut m = M::default();
            (b.get_mut)(&mut m)[i as usize] = value;
            if get(&m) != value {
                return Err(Error::BlockReads { at: at(i), variable: v.name, reads: get(&m), holds: value });
            }
            if let Some(set) = set {
                let mut by_table = M::default();
                set(&mut by_table, value);
                if bytes(&by_table)? != bytes(&m)? {
                    return Err(Error::BlockSetter { at: at(i), variable: v.name });
                }
            }
        }
    }
    Ok(())
}

/// A model that the FMI layer can export.
///
/// Its calls fail with the model's own typed error, [`Interface::Error`],
/// whose text the instance logs with the call and returns `fmi2Error` for.
/// The variable table ([`Interface::VARIABLES`]) serves every get and set;
/// `Default` is the start; `Clone` and serde give FMU state save/restore, so
/// everything that evolves must live in the struct.
pub trait FmuModel: Interface + Clone + Serialize + DeserializeOwned {
    /// Runs of Real variables kept side by side, for bulk get and set
    /// (none by default: every value goes through its accessor).
    const REAL_BLOCKS: &'static [RealBlock<Self>] = &[];

    /// Called by `fmi2ExitInitializationMode`: check the parameters (the
    /// error names the one at fault) and set up the initial state.
    fn exit_initialization(&mut self, start_time: f64) -> Result<(), Self::Error>;

    /// Bring outputs up to date with the inputs set at time `t` (direct
    /// feedthrough). Called before a get, and before a step, whenever an
    /// input or parameter changed since the last call.
    fn update_outputs(&mut self, _t: f64, _events: &mut Events) -> Result<(), Self::Error> {
        Ok(())
    }

    /// Advance the model from `t` to `t + h`. On error the model should
    /// keep its last consistent state.
    fn do_step(&mut self, t: f64, h: f64, events: &mut Events) -> Result<(), Self::Error>;

    // ---- Model Exchange: only for a model that lists `Interface::STATES`.
    // The slices have one element per state, in the order of STATES.

    /// Copy the continuous states into `x`.
    fn continuous_states(&self, _x: &mut [f64]) {}

    /// Take the continuous states from `x` (the master's integrator).
    fn set_continuous_states(&mut self, _x: &[f64]) {}

    /// The states' time derivatives at time `t`, with the inputs as set
    /// (none for a model without `STATES`: the layer refuses Model Exchange
    /// for it at instantiation).
    fn derivatives(&self, _t: f64, _dx: &mut [f64]) -> Result<(), Self::Error> {
        Ok(())
    }
}
