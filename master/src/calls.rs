//! `--log-fmi-calls[=FILE]` of `simulate` and `run`: every FMI call the
//! master makes, one line each with its arguments and status
//! ([`fmi_import::CallLog`]), to standard error, or to FILE. FILE is
//! written aside and moved into place when the command ends ([`Staged`]),
//! on every way out once the FMUs are loaded: the calls up to a fault are
//! what one reads a call log for. A command refused before it loads
//! anything leaves FILE as it was.

use crate::staging::Staged;
use anyhow::{bail, Context, Result};
use fmi_import::CallLog;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The flag as clap gives it: absent, given alone (standard error), or
/// given a FILE.
pub type Target = Option<Option<PathBuf>>;

/// Where a command's calls go while it runs.
struct Calls {
    log: Arc<CallLog>,
    /// FILE's partial file, and FILE (`None`: standard error).
    file: Option<(Staged, PathBuf)>,
}

impl Calls {
    fn open(target: Option<&Path>) -> Result<Calls> {
        let Some(path) = target else { return Ok(Calls { log: CallLog::to_stderr(), file: None }) };
        let staged = Staged::file(path).context("--log-fmi-calls")?;
        let writer = std::io::BufWriter::new(staged.writer()?);
        Ok(Calls { log: CallLog::to_writer(Box::new(writer)), file: Some((staged, path.to_path_buf())) })
    }

    /// The command's result, the log flushed and FILE moved into place
    /// first (a failure to write it is the command's error, or is added to
    /// its error).
    fn finish<T>(self, result: Result<T>) -> Result<T> {
        let Calls { log, file } = self;
        let written = match &file {
            Some((_, path)) => {
                log.finish().with_context(|| format!("{}: cannot write the FMI call log", path.display()))
            }
            None => log.finish().context("cannot write the FMI call log to standard error"),
        };
        let committed = match file {
            Some((staged, _)) => written.and_then(|()| staged.commit().map(|_| ())),
            None => written,
        };
        match (result, committed) {
            (Ok(v), Ok(())) => Ok(v),
            (Ok(_), Err(e)) => Err(e),
            (Err(e), Ok(())) => Err(e),
            (Err(e), Err(c)) => Err(e.context(format!("{c:#}"))),
        }
    }
}

/// Run `command` with the call log `target` asks for (none, standard
/// error, or a file), the log finished on every way out.
pub fn with_calls<T>(target: &Target, command: impl FnOnce(Option<&Arc<CallLog>>) -> Result<T>) -> Result<T> {
    let Some(file) = target else { return command(None) };
    let calls = Calls::open(file.as_deref())?;
    let result = command(Some(&calls.log));
    calls.finish(result)
}

/// Refuse a call log inside `out`, the output folder a run replaces whole.
pub fn outside(target: &Target, out: &Path) -> Result<()> {
    let Some(Some(file)) = target else { return Ok(()) };
    let (f, o) = (std::path::absolute(file), std::path::absolute(out));
    if let (Ok(f), Ok(o)) = (f, o) {
        if f.starts_with(&o) {
            bail!(
                "--log-fmi-calls {}: is inside the output folder {}, which the run replaces whole: \
                 give a file outside it",
                file.display(),
                out.display()
            );
        }
    }
    Ok(())
}
