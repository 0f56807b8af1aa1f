//! `simulate --initial-fmu-state-file FILE` and `--final-fmu-state-file
//! FILE`: start from a serialized FMU state, write one at the end. The
//! file holds the FMU's own serialized bytes, raw, as fmusim reads and
//! writes them, so that a state written by one is read by the other.
//!
//! As fmusim does, the state is restored in place of the initialization,
//! by the engine ([`cosim::States`], [`cosim::start`]): after
//! instantiation the state is deserialized and set (it holds the mode it
//! was saved in, after a run: stepping), `--set` values are set after it
//! (inputs; a parameter the FMU no longer takes is its error), and the
//! run goes on from `--start-time`, which should be the time the state
//! was saved at. A Model Exchange FMU then runs its event iteration,
//! which hands the master its states and its next time event. The final
//! state is taken after the last step, before `Terminate`, and written
//! only when the run ends without a fault (a file of an earlier run is
//! left as it was otherwise). A run that writes its final state gives the
//! FMU no stop time (`stopTimeDefined = false`, fmusim's default): the
//! state holds the stop time, and an FMU may refuse to step past it. Both
//! flags are refused, before anything is loaded, for an interface that
//! does not declare `canGetAndSetFMUstate` and `canSerializeFMUstate`
//! (FMI 3.0: `...FMUState`).

use crate::fmu::{state_unsupported, Interface, ModelDescription};
use crate::staging::Staged;
use anyhow::{bail, Context, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// The state files of a run: the initial state read, the final state's
/// file staged (moved into place by [`Files::write_final`]).
pub struct Files {
    initial: Option<cosim::Restore>,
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
            .map(|p| {
                let bytes = std::fs::read(p)
                    .with_context(|| format!("--initial-fmu-state-file {}: cannot read", p.display()))?;
                Ok::<_, anyhow::Error>(cosim::Restore {
                    bytes,
                    origin: format!("--initial-fmu-state-file {}", p.display()),
                })
            })
            .transpose()?;
        Ok(Files { initial, final_path: final_state.map(Path::to_path_buf), final_state: None })
    }

    /// What the engine is asked: the state to restore, whether to save one.
    pub fn engine(&self) -> cosim::States {
        cosim::States { restore: self.initial.clone(), save: self.final_path.is_some() }
    }

    /// Stage the final state's file (after the FMU is loaded: a refused
    /// FMU leaves an earlier file as it was).
    pub fn stage_final(&mut self) -> Result<()> {
        self.final_state =
            self.final_path.as_deref().map(|p| Staged::file(p).context("--final-fmu-state-file")).transpose()?;
        Ok(())
    }

    /// Write the FMU's state at the end (the engine's [`cosim::Ended::state`])
    /// to the final state's file, if one was asked for; returns where.
    pub fn write_final(&mut self, state: Option<cosim::Result<Vec<u8>>>) -> Result<Option<PathBuf>> {
        let (Some(staged), Some(state)) = (self.final_state.take(), state) else { return Ok(None) };
        let bytes = state.context("--final-fmu-state-file")?;
        let mut file = staged.writer()?;
        file.write_all(&bytes).with_context(|| format!("{}: cannot write", staged.path().display()))?;
        drop(file);
        staged.commit().map(Some)
    }
}
