//! What can stop packaging, typed; each message names the file, or the
//! argument, at fault.

use crate::binaries::BinaryError;
use crate::build::BuildError;
use crate::merge::MergeError;
use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: {what}: {source}", path.display())]
    Io { path: PathBuf, what: &'static str, source: std::io::Error },
    /// A built or merged binary that is not fit to ship.
    #[error("{}: {source}", path.display())]
    Binary { path: PathBuf, source: BinaryError },
    #[error(transparent)]
    Build(#[from] BuildError),
    #[error(transparent)]
    Merge(#[from] MergeError),
    /// A system file, read with the engine's rules.
    #[error(transparent)]
    System(#[from] system_format::Error),
    /// A `--platforms` entry that names no platform folder; `known` lists
    /// the folders there are.
    #[error("`{name}` is not a platform folder; known: {known}, or all")]
    UnknownPlatform { name: String, known: String },
    /// An instance whose FMU packaging does not build.
    #[error("{at}: `{file}` is not one of the FMUs packaging builds")]
    UnknownFmu { at: system_format::Location, file: String },
    /// Writing XML (a model description, SSP or OSP file).
    #[error("{what}: {source}")]
    Xml { what: String, source: model_description::Error },
    /// Writing JSON (a scenario).
    #[error("{what}: {source}")]
    Json { what: String, source: serde_json::Error },
    /// A scenario was asked of a system file without `[[event]]`.
    #[error("{}: has no [[event]] to write as a scenario", path.display())]
    NoEvents { path: PathBuf },
    /// A reference run of the master, for the archives' reference results.
    #[error("reference results: {what}: {reason}")]
    Reference { what: String, reason: String },
    #[error("{}: zip: {reason}", path.display())]
    Zip { path: PathBuf, reason: String },
}

/// An I/O error on `path`, for `map_err`.
pub(crate) fn io<'a>(path: &'a Path, what: &'static str) -> impl FnOnce(std::io::Error) -> Error + 'a {
    move |source| Error::Io { path: path.to_path_buf(), what, source }
}
