//! Every FMI 2.0 and 3.0 function the engine calls, over the bindings the
//! `fmi-sys` crate generates from the standard's own headers: the import
//! side's only `unsafe` (the export side's is `fmi-export/src/ffi`).
//!
//! Written over `fmi-sys` rather than with the safe layer of the `fmi`
//! crate (0.8, the latest), which a master for other people's FMUs cannot
//! use as it is: it refuses valid model descriptions (its schema types
//! lack attributes the XSDs allow, e.g. `nominal` on an FMI 3.0
//! `Float64`), hands FMI 3.0 FMUs a `resourcePath` without its trailing
//! separator, panics (`expect`) on input it does not foresee, and passes
//! FMI 3.0 FMUs no instance environment, so that a logged message cannot be
//! told from one of another instance.
//!
//! One argument of safety for everything here: a [`Library`] is loaded
//! only after its headers were checked (`crate::binaries`: format,
//! architecture, every segment within the file) and after every function
//! the chosen interface needs was found in it (an optional one, the FMU
//! state's, is looked for before each call); each call then passes what
//! the standard's C signature asks for: the instance pointer the FMU
//! returned, and for each array a pointer and its length taken from the
//! same Rust slice. What the FMU does with them is the FMU's to get right.

/// One standard's library: the functions of its interface by name (those
/// every instance calls, and those of Co-Simulation and of Model
/// Exchange, and the optional ones), [`required`](fmi2::required) and the
/// `Library` that loads a binary and checks that every function the chosen
/// interface needs was found in it. One list of names per standard, written
/// once.
macro_rules! library {
    ($standard:literal, $binding:ty,
     common: [$($c:ident),* $(,)?],
     co_simulation: [$($cs:ident),* $(,)?],
     model_exchange: [$($me:ident),* $(,)?],
     optional: [$($o:ident),* $(,)?] $(,)?) => {
        const COMMON: &[&str] = &[$(stringify!($c)),*];
        const CO_SIMULATION: &[&str] = &[$(stringify!($cs)),*];
        const MODEL_EXCHANGE: &[&str] = &[$(stringify!($me)),*];
        /// Functions the master calls only when asked to (the FMU state),
        /// never required: [`Library::exports`] says whether a binary has each.
        pub const OPTIONAL: &[&str] = &[$(stringify!($o)),*];

        /// The functions an instance of `kind` calls: what [`Library::load`]
        /// requires and what the binary's exports are checked for.
        pub fn required(kind: Kind) -> Vec<&'static str> {
            let own = match kind {
                Kind::CoSimulation => CO_SIMULATION,
                Kind::ModelExchange => MODEL_EXCHANGE,
            };
            COMMON.iter().chain(own).copied().collect()
        }

        #[doc = concat!("A loaded FMI ", $standard, " library, every function of its interface found.")]
        pub struct Library {
            binding: $binding,
        }

        impl Library {
            /// Load `path` for `kind`. Called only on a binary whose headers
            /// were checked for this machine (`crate::Archive`).
            pub(crate) fn load(path: &std::path::Path, kind: Kind) -> Result<std::sync::Arc<Library>, LoadError> {
                // SAFETY: loading runs the library's initializers; the binary
                // was checked for this machine's format and architecture and
                // found whole, and an FMU's initializers are the FMU's to get
                // right.
                let binding = unsafe { <$binding>::new(path) }.map_err(|e| LoadError::Library(e.to_string()))?;
                let found = |name: &str| match name {
                    $(stringify!($c) => binding.$c.is_ok(),)*
                    $(stringify!($cs) => binding.$cs.is_ok(),)*
                    $(stringify!($me) => binding.$me.is_ok(),)*
                    _ => false,
                };
                let missing: Vec<&'static str> = required(kind).into_iter().filter(|name| !found(name)).collect();
                if !missing.is_empty() {
                    return Err(LoadError::Missing(missing));
                }
                Ok(std::sync::Arc::new(Library { binding }))
            }

            /// Whether the binary exports `name`, a function of the lists.
            pub fn exports(&self, name: &str) -> bool {
                match name {
                    $(stringify!($c) => self.binding.$c.is_ok(),)*
                    $(stringify!($cs) => self.binding.$cs.is_ok(),)*
                    $(stringify!($me) => self.binding.$me.is_ok(),)*
                    $(stringify!($o) => self.binding.$o.is_ok(),)*
                    _ => false,
                }
            }
        }
    };
}

/// Call `f` of the instance's library with the instance first, and check
/// its status. The instance's [`Gate`] is one byte, zero only when the
/// instance is healthy and its calls are not logged: the loop's calls test
/// that byte alone. Any other call takes the slow path: a call the
/// instance's [`Health`] does not allow is refused without reaching the
/// FMU, and a logged call is logged with the format and arguments after
/// `;`. Each argument is copied there (`{ arg }`: pass `&*slice` for a
/// mutable one), so that the log takes no address on the fast path.
///
/// `f` must be a function the standard's `Library::load` required, or an
/// optional one the caller found first (`Library::exports`). One macro for
/// both standards: the instance types of [`fmi2`] and [`fmi3`] have the
/// same fields (`lib`, `c`, `sink`, `gate`, `calls`).
macro_rules! call {
    ($self:ident, $f:ident($($arg:expr),* $(,)?)) => {
        call!($self, $f($($arg),*); "")
    };
    ($self:ident, $f:ident($($arg:expr),* $(,)?); $fmt:literal $(, $a:expr)* $(,)?) => {{
        // SAFETY: the function was found at load (a required one, or an
        // optional one the caller looked for), so the binding holds it.
        let f = unsafe { $self.lib.binding.$f.as_ref().unwrap_unchecked() };
        if $self.gate.fast() {
            // SAFETY: the module's argument: the instance pointer this
            // library returned, arguments as the signature asks (each
            // array's pointer and length from one slice).
            let status = unsafe { f($self.c, $($arg),*) };
            #[allow(clippy::unnecessary_cast)] // u32 already on some targets
            let status = status as u32;
            check(stringify!($f), status, &$self.sink, &mut $self.gate)
        } else {
            match $self.gate.health().refuse(stringify!($f)) {
                Some(refused) => Err(refused),
                None => {
                    // SAFETY: as on the fast path.
                    let status = unsafe { f($self.c, $($arg),*) };
                    #[allow(clippy::unnecessary_cast)] // u32 already on some targets
                    let status = status as u32;
                    if let Some(calls) = &$self.calls {
                        calls.call(stringify!($f), format_args!($fmt $(, { $a })*), status);
                    }
                    check(stringify!($f), status, &$self.sink, &mut $self.gate)
                }
            }
        }
    }};
}

mod calls_log;
pub mod fmi2;
pub mod fmi3;
mod fmu_state;
mod log;

pub use calls_log::CallLog;
pub use fmu_state::FmuState;
pub use log::LogSink;

use std::fmt;

/// What an FMI function returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
    Pending,
    /// A number the standard does not define.
    Unknown(u32),
}

impl fmt::Display for Status {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Status::Ok => f.write_str("OK"),
            Status::Warning => f.write_str("Warning"),
            Status::Discard => f.write_str("Discard"),
            Status::Error => f.write_str("Error"),
            Status::Fatal => f.write_str("Fatal"),
            Status::Pending => f.write_str("Pending"),
            Status::Unknown(n) => write!(f, "status {n} (not an FMI status)"),
        }
    }
}

impl Status {
    /// The FMI status number, the same in both standards (FMI 3.0 has no
    /// Pending).
    fn from_number(n: u32) -> Status {
        match n {
            0 => Status::Ok,
            1 => Status::Warning,
            2 => Status::Discard,
            3 => Status::Error,
            4 => Status::Fatal,
            5 => Status::Pending,
            n => Status::Unknown(n),
        }
    }
}

/// A call that did not return OK or Warning, with the reason the FMU
/// logged, if it logged one.
#[derive(Debug, Clone, thiserror::Error)]
#[error("{call} returned {status}{}", .reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default())]
pub struct CallError {
    pub call: &'static str,
    pub status: Status,
    pub reason: Option<String>,
}

pub type CallResult<T = ()> = Result<T, CallError>;

/// What an instance may still be called for, after what its calls
/// returned: each standard's state machine, as far as the master goes.
///
/// * after `Error` (FMI 2.0 §2.1.3, FMI 3.0 §2.2.3: "fmiFreeInstance or
///   fmiReset must be called"): only `Reset` (a successful one makes the
///   instance healthy again), restoring a saved FMU state, and
///   `FreeInstance` (on drop);
/// * after `Fatal` (or a status the standard does not define): nothing,
///   not even `FreeInstance`: the instance is left as it is.
///
/// A call that is not allowed is refused without reaching the FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Health {
    #[default]
    Healthy,
    /// A call returned Error (or Pending, which the master never asks for).
    Failed,
    /// A call returned Fatal, or a number that is no FMI status.
    Dead,
}

impl Health {
    /// The error of a call the instance may not take now, if it may not
    /// (on `call!`'s slow path: a logged instance, or one not healthy).
    #[inline(always)]
    fn refuse(self, call: &'static str) -> Option<CallError> {
        if self == Health::Healthy {
            None
        } else {
            self.refused(call)
        }
    }

    #[cold]
    #[inline(never)]
    fn refused(self, call: &'static str) -> Option<CallError> {
        let after_error = ["Reset", "SetFMUState", "SetFMUstate", "FreeInstance"];
        let (status, why) = match self {
            Health::Healthy => return None,
            Health::Failed if after_error.iter().any(|a| call.ends_with(a)) => return None,
            Health::Failed => {
                (Status::Error, "an earlier call returned Error: the standard allows only Reset or FreeInstance now")
            }
            Health::Dead => (Status::Fatal, "an earlier call returned Fatal: the standard allows no further call"),
        };
        Some(CallError { call, status, reason: Some(format!("not called: {why}")) })
    }

    /// Whether the instance may be freed (`FreeInstance`) when dropped.
    fn may_free(self) -> bool {
        self != Health::Dead
    }
}

/// An instance's [`Health`] and whether its calls are logged, in one byte
/// that is zero only for a healthy instance whose calls are not logged:
/// the loop's calls test that byte alone, and everything else (a call to
/// refuse, a call to log) takes the slow path of `call!`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Gate(u8);

impl Gate {
    const FAILED: u8 = 1;
    const DEAD: u8 = 2;
    const LOGGED: u8 = 4;

    /// A healthy instance's, its calls logged or not.
    pub(crate) fn new(logged: bool) -> Gate {
        Gate(if logged { Self::LOGGED } else { 0 })
    }

    /// Healthy and not logged: the call goes straight to the FMU.
    #[inline(always)]
    pub(crate) fn fast(self) -> bool {
        self.0 == 0
    }

    pub(crate) fn health(self) -> Health {
        match self.0 & (Self::FAILED | Self::DEAD) {
            0 => Health::Healthy,
            Self::FAILED => Health::Failed,
            _ => Health::Dead,
        }
    }

    pub(crate) fn set(&mut self, health: Health) {
        let bits = match health {
            Health::Healthy => 0,
            Health::Failed => Self::FAILED,
            Health::Dead => Self::DEAD,
        };
        self.0 = (self.0 & Self::LOGGED) | bits;
    }
}

/// OK and Warning go on (a warning was logged); anything else is an error
/// with what the instance logged, and Error or Fatal also changes what
/// the instance may take next ([`Health`]). Inlined into every call, the
/// error built out of line: the loop's calls pay one comparison each.
#[inline(always)]
fn check(call: &'static str, status: u32, sink: &LogSink, gate: &mut Gate) -> CallResult {
    if status <= 1 {
        Ok(())
    } else {
        Err(failed(call, status, sink, gate))
    }
}

#[cold]
#[inline(never)]
fn failed(call: &'static str, status: u32, sink: &LogSink, gate: &mut Gate) -> CallError {
    let status = Status::from_number(status);
    match status {
        Status::Ok | Status::Warning | Status::Discard => {}
        // (a Dead instance makes no call: refused before it)
        Status::Error | Status::Pending => gate.set(Health::Failed),
        Status::Fatal | Status::Unknown(_) => gate.set(Health::Dead),
    }
    CallError { call, status, reason: sink.take_errors() }
}

/// Why a library cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    #[error("cannot load the library: {0}")]
    Library(String),
    #[error("lacks {} of the functions the interface needs: {}", .0.len(), .0.join(", "))]
    Missing(Vec<&'static str>),
    #[error("{call} returned NULL: the FMU refused to instantiate{}", .reason.as_ref().map(|r| format!(": {r}")).unwrap_or_default())]
    Instantiate { call: &'static str, reason: Option<String> },
    #[error("{0} holds a NUL byte")]
    Nul(&'static str),
}

/// Which interface an instance is made for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    CoSimulation,
    ModelExchange,
}

/// How `doStep` ended, beyond OK.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stepped {
    /// The FMU ended the simulation: FMI 3.0 `terminateSimulation`, or FMI
    /// 2.0 `fmi2Discard` with `fmi2Terminated`.
    pub terminated: bool,
    /// Where the FMU stopped, if short of the step's end (FMI 3.0
    /// `lastSuccessfulTime`, FMI 2.0 `fmi2LastSuccessfulTime`).
    pub last_time: Option<f64>,
    /// FMI 3.0 `eventHandlingNeeded` (the master did not ask for event mode).
    pub event: bool,
}

/// What `newDiscreteStates` / `updateDiscreteStates` reports.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EventInfo {
    pub discrete_states_need_update: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

/// A C string argument, or the error naming what holds a NUL byte.
fn c_string(what: &'static str, s: &str) -> Result<std::ffi::CString, LoadError> {
    std::ffi::CString::new(s).map_err(|_| LoadError::Nul(what))
}

/// A C string the FMU returned, copied; NULL reads as empty.
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string that lives until the
/// next call on the instance (the standard's rule for returned strings).
unsafe fn copied(p: *const std::os::raw::c_char) -> String {
    if p.is_null() {
        return String::new();
    }
    // SAFETY: as the caller guarantees, a valid C string.
    unsafe { std::ffi::CStr::from_ptr(p) }.to_string_lossy().into_owned()
}

#[cfg(test)]
mod tests {
    use super::{Gate, Health};

    #[test]
    fn the_gate_is_open_only_for_a_healthy_unlogged_instance_and_keeps_the_log_bit() {
        assert!(Gate::new(false).fast());
        let mut logged = Gate::new(true);
        assert!(!logged.fast());
        assert_eq!(logged.health(), Health::Healthy);
        for h in [Health::Failed, Health::Dead, Health::Healthy] {
            logged.set(h);
            assert_eq!(logged.health(), h);
            assert!(!logged.fast(), "{h:?}: still logged");
        }
        let mut plain = Gate::new(false);
        plain.set(Health::Failed);
        assert!(!plain.fast());
        plain.set(Health::Dead);
        assert_eq!(plain.health(), Health::Dead);
        plain.set(Health::Healthy);
        assert!(plain.fast(), "healthy again after a reset");
    }
}
