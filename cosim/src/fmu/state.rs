//! An instance's state saved as bytes and restored from them (`simulate
//! --final-fmu-state-file` and `--initial-fmu-state-file`). The bytes are
//! the FMU's own serialization, written and read raw, as fmusim writes and
//! reads its state files, so that a file of one tool is read by the other.
//! Only an interface whose model description says it can get, set and
//! serialize its state is asked to: any other is refused by the attribute
//! it lacks, before anything is called.

use super::backend::Backend;
use super::{interface_word, Fmu, Interface, ModelDescription};
use crate::error::{Error, Result};
use fmi_import::CallResult;

/// Why the state of `interface` of `md` cannot be saved and restored
/// (the capability flags it lacks, by name); `None` if it can.
pub fn state_unsupported(md: &ModelDescription, interface: Interface) -> Option<String> {
    let info = md.interface(interface == Interface::ModelExchange)?;
    let (get, serialize) = if md.fmi3 {
        ("canGetAndSetFMUState", "canSerializeFMUState")
    } else {
        ("canGetAndSetFMUstate", "canSerializeFMUstate")
    };
    let lacks: Vec<&str> = [(info.can_get_and_set_fmu_state, get), (info.can_serialize_fmu_state, serialize)]
        .into_iter()
        .filter_map(|(has, name)| (!has).then_some(name))
        .collect();
    (!lacks.is_empty()).then(|| {
        format!(
            "the FMU's {} interface does not declare {}=\"true\": its state cannot be saved or restored",
            interface_word(interface),
            lacks.join("=\"true\" nor ")
        )
    })
}

/// Get, serialize and free, or deserialize, set and free, on one
/// standard's instance: the handle never leaves here, and is freed even
/// when the call between fails.
macro_rules! states {
    ($inst:expr, save) => {{
        let state = $inst.get_fmu_state()?;
        let bytes = $inst.serialize_fmu_state(&state);
        let freed = $inst.free_fmu_state(state);
        let bytes = bytes?;
        freed.map(|()| bytes)
    }};
    ($inst:expr, restore, $bytes:expr) => {{
        let state = $inst.deserialize_fmu_state($bytes)?;
        let set = $inst.set_fmu_state(&state);
        let freed = $inst.free_fmu_state(state);
        set.and(freed)
    }};
}

impl Backend {
    fn save_state(&mut self) -> CallResult<Vec<u8>> {
        match self {
            Backend::Cs2(i) => states!(i, save),
            Backend::Me2(m) => states!(m.inst, save),
            Backend::Cs3(j) => states!(j, save),
            Backend::Me3(m) => states!(m.inst, save),
        }
    }

    fn set_state(&mut self, bytes: &[u8]) -> CallResult {
        match self {
            Backend::Cs2(i) => states!(i, restore, bytes),
            Backend::Cs3(j) => states!(j, restore, bytes),
            Backend::Me2(m) => states!(m.inst, restore, bytes),
            Backend::Me3(m) => states!(m.inst, restore, bytes),
        }
    }

    /// After the state was set, a Model Exchange instance takes up its
    /// states and its next time event (the event iteration) before the
    /// next step. `Ok(true)`: the FMU ended the simulation there.
    fn resume(&mut self) -> CallResult<bool> {
        match self {
            Backend::Cs2(_) | Backend::Cs3(_) => Ok(false),
            Backend::Me2(m) => m.resume(),
            Backend::Me3(m) => m.resume(),
        }
    }
}

impl Fmu {
    /// Set up the experiment from `start` with no stop time
    /// (`stopTimeDefined = false`) and enter initialization mode: for a
    /// run whose final state is saved, which holds the stop time an FMU
    /// was given (the Reference FMUs refuse to step past it), so that the
    /// state can be run on past this run's end.
    pub fn setup_without_stop(&mut self, start: f64) -> Result<()> {
        let entered = match &mut self.backend {
            Backend::Cs2(i) | Backend::Me2(super::Integrated { inst: i, .. }) => {
                i.enter_initialization_mode(None, start, None)
            }
            Backend::Cs3(j) | Backend::Me3(super::Integrated { inst: j, .. }) => {
                j.enter_initialization_mode(None, start, None)
            }
        };
        entered.map_err(|e| self.fail("", e))
    }

    fn refuse_states(&self) -> Result<()> {
        match state_unsupported(&self.description, self.interface) {
            Some(why) => Err(Error::Archive { path: self.path.clone(), reason: why }),
            None => Ok(()),
        }
    }

    /// The instance's state as the FMU serializes it (`GetFMUstate`,
    /// `SerializedFMUstateSize`, `SerializeFMUstate`, `FreeFMUstate`).
    pub fn serialize_state(&mut self) -> Result<Vec<u8>> {
        self.refuse_states()?;
        self.backend.save_state().map_err(|e| self.fail("", e))
    }

    /// The instance put in the state `bytes` hold (`DeSerializeFMUstate`,
    /// `SetFMUstate`, `FreeFMUstate`), in place of its initialization: the
    /// state holds the mode it was saved in (after a run, stepping). A
    /// Model Exchange instance then runs its event iteration, to take up
    /// its states and its next time event. `Ok(true)`: the FMU ended the
    /// simulation there.
    /// Once the state is set, the instance is past initialization, due
    /// for `Terminate` at the end of the run.
    pub fn restore_state(&mut self, bytes: &[u8]) -> Result<bool> {
        self.refuse_states()?;
        self.backend.set_state(bytes).map_err(|e| self.fail("", e))?;
        self.running = true;
        self.backend.resume().map_err(|e| self.fail("", e))
    }
}
