//! FMU log messages. The `fmi` crate hands the FMUs' logger callbacks to the
//! `log` crate (target: the instance name); this logger keeps the latest
//! error of each instance so that a failed call can be reported with the
//! FMU's own reason, and prints warnings and errors to stderr.

use std::collections::HashMap;
use std::sync::Mutex;

struct Capture {
    last_error: Mutex<HashMap<String, String>>,
    verbose: bool,
}

static CAPTURE: std::sync::OnceLock<Capture> = std::sync::OnceLock::new();

impl log::Log for Capture {
    fn enabled(&self, m: &log::Metadata) -> bool {
        m.level() <= log::Level::Warn || self.verbose
    }

    fn log(&self, record: &log::Record) {
        if !self.enabled(record.metadata()) {
            return;
        }
        let msg = record.args().to_string();
        if record.level() == log::Level::Error {
            self.last_error.lock().unwrap().insert(record.target().to_string(), msg.clone());
        }
        if record.level() <= log::Level::Warn || self.verbose {
            eprintln!("[{} {}] {msg}", record.level(), record.target());
        }
    }

    fn flush(&self) {}
}

/// Install the logger (once per process; later calls are no-ops).
pub fn install(verbose: bool) {
    let cap = CAPTURE.get_or_init(|| Capture { last_error: Mutex::new(HashMap::new()), verbose });
    if log::set_logger(cap).is_ok() {
        log::set_max_level(if verbose { log::LevelFilter::Trace } else { log::LevelFilter::Warn });
    }
}

/// The latest error message an instance logged, taken (cleared).
pub fn take_error(instance: &str) -> Option<String> {
    CAPTURE.get()?.last_error.lock().unwrap().remove(instance)
}

/// Was the logger installed with `--verbose` (FMU debug logging on)?
pub fn verbose() -> bool {
    CAPTURE.get().is_some_and(|c| c.verbose)
}
