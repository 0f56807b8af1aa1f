//! `simulate --initial-fmu-state-file FILE` and `--final-fmu-state-file
//! FILE`: start from a serialized FMU state, write one at the end. The
//! file holds the FMU's own serialized bytes, raw, as fmusim reads and
//! writes them, so that a state written by one is read by the other.
//!
//! As fmusim does, the state is restored in place of the initialization:
//! after instantiation the state is deserialized and set (it holds the
//! mode it was saved in, after a run: stepping), `--set` values are set
//! after it (inputs; a parameter the FMU no longer takes is its error),
//! and the run goes on from `--start-time`, which should be the time the
//! state was saved at. A Model Exchange FMU then runs its event iteration,
//! which hands the master its states and its next time event. The final
//! state is written after the last step, before `terminate`, and only when
//! the run ends without a fault (a file of an earlier run is left as it
//! was otherwise). A run that writes its final state gives the FMU no
//! stop time (`stopTimeDefined = false`, fmusim's default): the state
//! holds the stop time, and an FMU may refuse to step past it. Both flags are refused, before anything is loaded, for
//! an interface that does not declare `canGetAndSetFMUstate` and
//! `canSerializeFMUstate` (FMI 3.0: `...FMUState`).

use crate::fmu::{state_unsupported, Fmu, Interface, LoadOptions, ModelDescription};
use crate::simulate::{prepare_logged, set_values, Experiment};
use crate::staging::Staged;
use anyhow::{bail, Context, Result};
use fmi_import::CallLog;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The state files of a run: the initial state read, the final state's
/// file staged (moved into place by [`Files::write_final`]).
pub struct Files {
    pub initial: Option<Vec<u8>>,
    final_path: Option<PathBuf>,
    final_state: Option<Staged>,
}

impl Files {
    /// Check both flags against the FMU's interface and read the initial
    /// state: before the FMU is loaded, so that a refusal costs nothing.
    pub fn check(
        fmu: &Path,
        md: &ModelDescription,
        interface: Interface,
        initial: Option<&Path>,
        final_state: Option<&Path>,
    ) -> Result<Files> {
        for (flag, given) in [("--initial-fmu-state-file", initial), ("--final-fmu-state-file", final_state)] {
            if let (Some(_), Some(why)) = (given, state_unsupported(md, interface)) {
                bail!("{flag}: {}: {why}", fmu.display());
            }
        }
        if let Some(p) = final_state.filter(|p| p.is_dir()) {
            bail!("--final-fmu-state-file {}: is a folder; it names the file to write", p.display());
        }
        let initial = initial
            .map(|p| std::fs::read(p).with_context(|| format!("--initial-fmu-state-file {}: cannot read", p.display())))
            .transpose()?;
        Ok(Files { initial, final_path: final_state.map(Path::to_path_buf), final_state: None })
    }

    /// Stage the final state's file (after the FMU is loaded: a refused
    /// FMU leaves an earlier file as it was).
    pub fn stage_final(&mut self) -> Result<()> {
        self.final_state =
            self.final_path.as_deref().map(|p| Staged::file(p).context("--final-fmu-state-file")).transpose()?;
        Ok(())
    }

    /// Write the FMU's state to the final state's file, if one was asked
    /// for; returns where.
    pub fn write_final(&mut self, fmu: &mut Fmu) -> Result<Option<PathBuf>> {
        let Some(staged) = self.final_state.take() else { return Ok(None) };
        let bytes = fmu.serialize_state().context("--final-fmu-state-file")?;
        let mut file = staged.writer()?;
        file.write_all(&bytes).with_context(|| format!("{}: cannot write", staged.path().display()))?;
        drop(file);
        staged.commit().map(Some)
    }
}

/// Load the FMU for a run: with `--set` applied for an initialization,
/// without it for a restored state (set after the state, by [`start`]).
pub fn load(
    path: &Path,
    opts: LoadOptions,
    sets: &[String],
    files: &Files,
    calls: Option<&Arc<CallLog>>,
) -> Result<Fmu> {
    match files.initial {
        None => prepare_logged(path, opts, sets, calls),
        Some(_) => Ok(Fmu::load_logged(path, "instance", opts, calls)?),
    }
}

/// Initialize the loaded FMU for `e`, or restore its initial state and
/// set `--set` after it. `Ok(true)`: the FMU ended the simulation there.
pub fn start(fmu: &mut Fmu, e: Experiment, sets: &[String], files: &Files) -> Result<bool> {
    match &files.initial {
        None => {
            if files.final_path.is_some() {
                fmu.setup_without_stop(e.start)?;
            } else {
                fmu.setup(e.start, e.stop)?;
            }
            Ok(fmu.exit_initialization()?)
        }
        Some(bytes) => {
            let ended = fmu.restore_state(bytes).context("--initial-fmu-state-file")?;
            set_values(fmu, sets)?;
            Ok(ended)
        }
    }
}
