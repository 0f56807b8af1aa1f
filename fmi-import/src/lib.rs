//! The import side of FMI, knowing no model and no master:
//!
//! * [`archive`]: an FMU archive, its entries checked when it is opened
//!   ([`entries`], [`zipdir`]), read on demand, unpacked into a folder of
//!   its own (removed on every way out) only to be loaded; its platform's
//!   binary found and checked, the resource location in each standard's
//!   form;
//! * [`binaries`]: a shared library read from its own headers (ELF, PE,
//!   Mach-O), checked against a platform folder before it is shipped
//!   (packaging) or against this machine before it is loaded, so that a
//!   truncated or foreign binary is refused by name instead of crashing
//!   the process that loads it;
//! * [`ffi`]: every FMI 2.0 and 3.0 call, over the bindings `fmi-sys`
//!   generates from the standard's headers: the import side's only
//!   `unsafe`.
//!
//! The model description is read by `model_description::read`.

pub mod archive;
pub mod binaries;
pub mod entries;
pub mod ffi;
pub mod zipdir;

pub use archive::{Archive, ArchiveError, Library};
pub use ffi::{CallError, CallLog, CallResult, EventInfo, FmuState, Health, Kind, LoadError, LogSink, Status, Stepped};

/// The two standards.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Standard {
    Fmi2,
    Fmi3,
}

impl Standard {
    /// Every function of the standard's C API starts with it.
    pub fn function_prefix(self) -> &'static str {
        match self {
            Standard::Fmi2 => "fmi2",
            Standard::Fmi3 => "fmi3",
        }
    }
}
