//! The FMUs' log messages, per instance: the instance environment the
//! master hands each FMU at instantiation points to its [`LogSink`], so a
//! message is always its own instance's, whatever the thread or the number
//! of instances of one name (a campaign's workers). Errors are kept for
//! the call that fails (its message says them once); warnings go to
//! stderr as they come, and every message with `verbose`.
//!
//! FMI 2.0's logger is a C variadic function, which stable Rust cannot
//! define: `logger.c` formats the message and calls
//! [`gannet_fmi2_message`]. Written here rather than using `fmi-sys`'s own
//! handler, which drops the component environment and panics on a status
//! it does not expect (a panic that would unwind into the FMU).

use std::collections::VecDeque;
use std::ffi::{c_char, c_void};
use std::sync::Mutex;

/// The errors kept, newest last: an FMU that logs errors on calls that
/// succeed must not grow the list without end.
const KEPT: usize = 8;

/// Where one instance's messages go.
pub struct LogSink {
    instance: String,
    verbose: bool,
    errors: Mutex<VecDeque<String>>,
    /// Where the instance's FMI calls are logged, if they are.
    calls: Option<super::calls_log::CallLogger>,
}

impl LogSink {
    pub fn new(instance: &str, verbose: bool) -> Box<LogSink> {
        Box::new(LogSink { instance: instance.to_string(), verbose, errors: Mutex::new(VecDeque::new()), calls: None })
    }

    /// The same sink, the instance's FMI calls (from its instantiation to
    /// its `FreeInstance`) logged to `log`, one line each.
    pub fn log_calls(mut self: Box<Self>, log: std::sync::Arc<super::CallLog>) -> Box<LogSink> {
        self.calls = Some(super::calls_log::CallLogger::new(&self.instance, log));
        self
    }

    /// The logger of the instance's calls, if they are logged.
    pub(super) fn calls(&self) -> Option<&super::calls_log::CallLogger> {
        self.calls.as_ref()
    }

    /// The errors logged since they were last taken, joined; `None` if none.
    pub fn take_errors(&self) -> Option<String> {
        let mut errors = self.errors.lock().unwrap_or_else(|e| e.into_inner());
        let all: Vec<String> = errors.drain(..).collect();
        (!all.is_empty()).then(|| all.join("; "))
    }

    /// A message from the FMU: `status` is the FMI status number.
    fn message(&self, status: u32, category: &str, message: &str) {
        let level = match status {
            0 => "INFO",
            1 => "WARN",
            2 => "DISCARD",
            _ => "ERROR",
        };
        if status >= 2 {
            let mut errors = self.errors.lock().unwrap_or_else(|e| e.into_inner());
            if errors.len() == KEPT {
                errors.pop_front();
            }
            errors.push_back(message.to_string());
        }
        if status == 1 || self.verbose {
            let category = if category.is_empty() { String::new() } else { format!(" {category}") };
            eprintln!("[{level} {}{category}] {message}", self.instance);
        }
    }

    /// The pointer handed to the FMU as its environment.
    pub(super) fn environment(&self) -> *mut c_void {
        self as *const LogSink as *mut c_void
    }
}

/// A C string argument of a callback, or empty for NULL.
///
/// # Safety
/// `p` is NULL or a NUL-terminated string valid for the callback's duration.
unsafe fn text(p: *const c_char) -> String {
    // SAFETY: as the caller guarantees.
    unsafe { super::copied(p) }
}

/// Hand a message to the sink behind `env`, never unwinding into the FMU.
///
/// # Safety
/// `env` is NULL or the environment of a live instance ([`LogSink::environment`]);
/// the strings are NULL or valid C strings for the duration of the call.
unsafe fn deliver(env: *mut c_void, status: u32, category: *const c_char, message: *const c_char) {
    if env.is_null() {
        return;
    }
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: a live instance's sink, as the caller guarantees; the
        // sink outlives its instance (the instance is freed first).
        let sink = unsafe { &*(env as *const LogSink) };
        // SAFETY: valid C strings or NULL, as the caller guarantees.
        let (category, message) = unsafe { (text(category), text(message)) };
        sink.message(status, &category, &message);
    });
}

/// Called by `logger.c` with the message formatted.
///
/// # Safety
/// Called only by the shim, with the FMU's own arguments.
#[no_mangle]
pub unsafe extern "C" fn gannet_fmi2_message(
    env: *mut c_void,
    _instance: *const c_char,
    status: std::os::raw::c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes back the environment it was given and C strings.
    unsafe { deliver(env, status as u32, category, message) }
}

extern "C" {
    /// `logger.c`: the FMI 2.0 logger, `fmi2CallbackLogger` (its status,
    /// a C enum, is an `int`).
    pub fn gannet_fmi2_logger(
        env: fmi_sys::fmi2::fmi2ComponentEnvironment,
        instance: fmi_sys::fmi2::fmi2String,
        status: fmi_sys::fmi2::fmi2Status,
        category: fmi_sys::fmi2::fmi2String,
        message: fmi_sys::fmi2::fmi2String,
        ...
    );
}

/// The FMI 3.0 logger, `fmi3LogMessageCallback`.
///
/// # Safety
/// Called by the FMU with the environment it was given and C strings.
pub unsafe extern "C" fn fmi3_message(
    env: fmi_sys::fmi3::fmi3InstanceEnvironment,
    status: fmi_sys::fmi3::fmi3Status,
    category: fmi_sys::fmi3::fmi3String,
    message: fmi_sys::fmi3::fmi3String,
) {
    // SAFETY: as the FMU guarantees by the standard. (The status is a C
    // enum: `u32` on some targets, `i32` on others.)
    #[allow(clippy::unnecessary_cast)] // u32 already on some targets (above)
    let status = status as u32;
    unsafe { deliver(env, status, category, message) }
}
