//! The FMI calls the master makes, one line per call with its arguments
//! and status, as fmusim's and fmpy's call logs write them:
//!
//! ```text
//! [plant] fmi2SetReal(vr=[0, 1], value=[1.0, 2.0]) -> OK
//! ```
//!
//! Arguments are named as in the standard's headers; the instance pointer,
//! the callbacks and the lengths of arrays (each the length of the array
//! shown) are left out. Values a call returns (a get's values, `doStep`'s
//! flags) are shown as they are after the call. Instantiation shows `OK`
//! for an instance and `NULL` for none; `FreeInstance` returns nothing.
//!
//! An instance logs its calls only when its [`LogSink`](super::LogSink)
//! was given a [`CallLog`] ([`LogSink::log_calls`](super::LogSink::log_calls)).
//! Without one, a call pays one test of an `Option` (a pointer against
//! NULL); the formatting is out of line and never reached.

use std::fmt;
use std::io::{self, Write};
use std::sync::{Arc, Mutex};

/// Where the calls of one or more instances go, one line per call; lines of
/// instances on other threads never interleave.
pub struct CallLog {
    out: Mutex<Out>,
}

struct Out {
    writer: Box<dyn Write + Send>,
    /// The first write that failed: the log goes on without it, and
    /// [`CallLog::finish`] reports it.
    error: Option<io::Error>,
}

impl CallLog {
    /// A log written to `writer` (buffer a file: every call writes a line).
    pub fn to_writer(writer: Box<dyn Write + Send>) -> Arc<CallLog> {
        Arc::new(CallLog { out: Mutex::new(Out { writer, error: None }) })
    }

    /// A log to standard error, a line as each call returns.
    pub fn to_stderr() -> Arc<CallLog> {
        Self::to_writer(Box::new(io::stderr()))
    }

    /// Write one call's line.
    fn line(&self, instance: &str, function: &str, args: fmt::Arguments<'_>, result: &dyn fmt::Display) {
        let mut line = format!("[{instance}] {function}({args})");
        let result = result.to_string();
        if !result.is_empty() {
            line.push_str(" -> ");
            line.push_str(&result);
        }
        line.push('\n');
        let mut out = self.out.lock().unwrap_or_else(|e| e.into_inner());
        if out.error.is_none() {
            if let Err(e) = out.writer.write_all(line.as_bytes()) {
                out.error = Some(e);
            }
        }
    }

    /// Flush what was written; the first write that failed, if one did.
    pub fn finish(&self) -> io::Result<()> {
        let mut out = self.out.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = out.error.take() {
            return Err(e);
        }
        out.writer.flush()
    }
}

/// One instance's calls, to a [`CallLog`].
#[derive(Clone)]
pub struct CallLogger {
    instance: String,
    log: Arc<CallLog>,
}

impl CallLogger {
    pub(crate) fn new(instance: &str, log: Arc<CallLog>) -> CallLogger {
        CallLogger { instance: instance.to_string(), log }
    }

    /// A call that returned the FMI status number `status`.
    #[cold]
    #[inline(never)]
    pub(crate) fn call(&self, function: &str, args: fmt::Arguments<'_>, status: u32) {
        self.log.line(&self.instance, function, args, &super::Status::from_number(status));
    }

    /// A call that returned something else (an instance, or nothing: `""`).
    #[cold]
    #[inline(never)]
    pub(crate) fn returned(&self, function: &str, args: fmt::Arguments<'_>, result: &str) {
        self.log.line(&self.instance, function, args, &result);
    }
}

/// Binary values as their sizes (`[3 bytes, 0 bytes]`): the bytes
/// themselves would drown the line.
pub(crate) struct Sizes<'a>(pub &'a [usize]);

impl fmt::Display for Sizes<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("[")?;
        for (i, n) in self.0.iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{n} bytes")?;
        }
        f.write_str("]")
    }
}

/// Strings an FMU returned, shown quoted (`["a", "b"]`) as they are when
/// the line is written.
pub(crate) struct CStrings<'a>(&'a [*const std::ffi::c_char]);

impl<'a> CStrings<'a> {
    /// # Safety
    /// Each pointer is NULL or a NUL-terminated string that stays valid
    /// while the value is shown (the standard's rule: until the next call
    /// on the instance).
    pub(crate) unsafe fn new(strings: &'a [*const std::ffi::c_char]) -> Self {
        CStrings(strings)
    }
}

impl fmt::Display for CStrings<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // SAFETY: valid strings or NULL, as `new`'s caller guarantees.
        let strings: Vec<String> = self.0.iter().map(|&p| unsafe { super::copied(p) }).collect();
        write!(f, "{strings:?}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A writer the test can read back.
    #[derive(Clone, Default)]
    struct Shared(Arc<Mutex<Vec<u8>>>);

    impl Write for Shared {
        fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
            self.0.lock().unwrap().extend_from_slice(buf);
            Ok(buf.len())
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_call_is_one_line_with_its_instance_arguments_and_status() {
        let shared = Shared::default();
        let log = CallLog::to_writer(Box::new(shared.clone()));
        let plant = CallLogger::new("plant", log.clone());
        let (vr, value) = ([0u32, 1], [1.0f64, 2.0]);
        plant.call("fmi2SetReal", format_args!("vr={vr:?}, value={value:?}"), 0);
        plant.call("fmi2DoStep", format_args!("currentCommunicationPoint={:?}", 0.5), 3);
        plant.returned("fmi2FreeInstance", format_args!(""), "");
        log.finish().unwrap();
        let text = String::from_utf8(shared.0.lock().unwrap().clone()).unwrap();
        assert_eq!(
            text,
            "[plant] fmi2SetReal(vr=[0, 1], value=[1.0, 2.0]) -> OK\n\
             [plant] fmi2DoStep(currentCommunicationPoint=0.5) -> Error\n\
             [plant] fmi2FreeInstance()\n"
        );
        assert_eq!(Sizes(&[3, 0]).to_string(), "[3 bytes, 0 bytes]");
    }

    struct Full;

    impl Write for Full {
        fn write(&mut self, _: &[u8]) -> io::Result<usize> {
            Err(io::Error::new(io::ErrorKind::StorageFull, "disk full"))
        }
        fn flush(&mut self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_failed_write_is_reported_at_the_end() {
        let log = CallLog::to_writer(Box::new(Full));
        CallLogger::new("x", log.clone()).call("fmi3Terminate", format_args!(""), 0);
        let e = log.finish().expect_err("the failed write is reported");
        assert_eq!(e.kind(), io::ErrorKind::StorageFull);
    }
}
