//! A TOML file being read: every error names `file:line:column` (1-based),
//! for system files and campaign files alike.

use serde::de::DeserializeOwned;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// A place in a file, 1-based as editors and compilers count.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub path: PathBuf,
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.path.display(), self.line, self.column)
    }
}

/// What went wrong reading or resolving a file.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{}: cannot read", path.display())]
    Read { path: PathBuf, source: std::io::Error },
    /// A fault at a place in the file.
    #[error("{at}: {message}")]
    At { at: Location, message: String },
    /// A value given outside the file (a command-line option).
    #[error("{argument}: {message}")]
    Argument { argument: String, message: String },
    /// A fault of the file as a whole (no single place).
    #[error("{}: {message}", path.display())]
    File { path: PathBuf, message: String },
    /// A name or value that does not resolve, at a place in the file
    /// (boxed, as in the next: errors pass up by value).
    #[error("{at}: {fault}")]
    Unresolved { at: Location, fault: Box<Unresolved> },
    /// A name or value given outside the file (`--set`) that does not
    /// resolve.
    #[error("{argument}: {fault}")]
    UnresolvedArgument { argument: String, fault: Box<Unresolved> },
}

/// A name that names no instance or variable, or a value its variable
/// cannot take; a suggestion where one name is a near miss.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unresolved {
    #[error("`{target}` is not `instance.variable`")]
    NotInstanceVariable { target: String },
    /// `instances`: those of the file, in its order.
    #[error("unknown instance `{name}` (instances: {}){}", instances.join(", "), hint(suggestion))]
    UnknownInstance { name: String, instances: Vec<String>, suggestion: Option<String> },
    /// `model`: the instance's model name.
    #[error("instance `{instance}` ({model}) has no variable `{name}`{}", hint(suggestion))]
    NoVariable { instance: String, model: String, name: String, suggestion: Option<String> },
    #[error("`{target}` is not a parameter or input")]
    NotSettable { target: String },
    /// `text` is not a value of the variable's type (`type_name`).
    #[error("`{target}` is {type_name}; `{text}` is not one")]
    NotOfType { target: String, type_name: String, text: String },
    /// `connect_by_name`: an input that outputs of several instances
    /// (`outputs_of`) match.
    #[error(
        "connect_by_name: input `{instance}.{input}` matches outputs of several instances ({}); connect it \
         explicitly, or give connect_by_name the pairs of instances to connect",
        outputs_of.join(", ")
    )]
    SeveralOutputs { instance: String, input: String, outputs_of: Vec<String> },
}

/// `; did you mean `x`?`, or nothing.
fn hint(suggestion: &Option<String>) -> String {
    suggestion.as_ref().map(|s| format!("; did you mean `{s}`?")).unwrap_or_default()
}

/// A file's path and text.
pub struct Source<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl Source<'_> {
    /// Where a span of the text starts.
    pub fn at(&self, span: Range<usize>) -> Location {
        let start = span.start.min(self.text.len());
        let before = &self.text[..start];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
        Location { path: self.path.to_path_buf(), line, column }
    }

    /// An error at a span.
    pub fn error(&self, span: Range<usize>, message: impl fmt::Display) -> Error {
        Error::At { at: self.at(span), message: message.to_string() }
    }

    /// A name or value that does not resolve, at a span.
    pub fn unresolved(&self, span: Range<usize>, fault: Unresolved) -> Error {
        Error::Unresolved { at: self.at(span), fault: Box::new(fault) }
    }

    pub fn err<T>(&self, span: Range<usize>, message: impl fmt::Display) -> Result<T, Error> {
        Err(self.error(span, message))
    }

    /// An error of the file as a whole.
    pub fn file_error(&self, message: impl fmt::Display) -> Error {
        Error::File { path: self.path.to_path_buf(), message: message.to_string() }
    }

    /// Deserialize the whole text; a TOML or schema error names its place.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T, Error> {
        toml::from_str(self.text).map_err(|e| match e.span() {
            Some(span) => self.error(span, e.message()),
            None => self.file_error(e.message()),
        })
    }
}
