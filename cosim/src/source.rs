//! A TOML file being read: errors say `file:line`, for the system files and
//! the campaign files alike.

use anyhow::{anyhow, Result};
use serde::de::DeserializeOwned;
use std::ops::Range;
use std::path::Path;

pub struct Source<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl Source<'_> {
    /// Where a span of the text is: `file:line`.
    pub fn at(&self, span: Range<usize>) -> String {
        let line = self.text[..span.start.min(self.text.len())].matches('\n').count() + 1;
        format!("{}:{line}", self.path.display())
    }

    pub fn err<T>(&self, span: Range<usize>, msg: impl std::fmt::Display) -> Result<T> {
        Err(anyhow!("{}: {msg}", self.at(span)))
    }

    /// Deserialize the whole text; a TOML or schema error names its line.
    pub fn parse<T: DeserializeOwned>(&self) -> Result<T> {
        toml::from_str(self.text).map_err(|e| {
            let at = e.span().map(|s| self.at(s)).unwrap_or_else(|| self.path.display().to_string());
            anyhow!("{at}: {}", e.message())
        })
    }
}
