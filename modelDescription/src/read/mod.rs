//! Reading a model description, FMI 2.0 or 3.0, as the standard defines
//! it: the XML parsed once ([`tree`]), checked against the official
//! schemas ([`xsd`]), then read into a [`ModelDescription`]
//! ([`description`]) with the rules the schemas cannot state. Every
//! refusal names its line and column. The one reader of the format: the
//! engine imports FMUs with it, and the tests read back what packaging
//! writes with it. A document from anywhere is read in bounded memory and
//! time: the parser refuses one beyond the limits of [`tree`] (depth,
//! elements, attributes, sizes), and nothing recurses over the document.

pub mod description;
mod lexical;
pub mod rules;
pub mod tree;
pub mod types;
pub mod xsd;

pub use description::{check_model_identifiers, is_c_identifier, shown};
pub use tree::{
    Pos, MAX_ALL_ATTRIBUTES, MAX_ATTRIBUTES, MAX_DEPTH, MAX_DOCUMENT_BYTES, MAX_ELEMENTS, MAX_NAME_BYTES,
    MAX_VALUE_BYTES,
};
pub use types::*;

/// Why a model description cannot be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReadError {
    /// Not well-formed XML.
    #[error("modelDescription.xml:{0}")]
    Xml(#[from] tree::XmlError),
    /// Refused by the FMI schema.
    #[error("modelDescription.xml:{0} (the FMI schema)")]
    Schema(#[from] xsd::SchemaError),
    /// A rule of the standard the schema cannot state.
    #[error("modelDescription.xml:{at}: {message}")]
    Rule { at: Pos, message: String },
    /// An `fmiVersion` this reader does not know.
    #[error("modelDescription.xml: fmiVersion {0} is not supported (2.0 and 3.0 are)")]
    Version(String),
}

/// Read `text`, the content of a `modelDescription.xml`.
pub fn read(text: &str) -> Result<ModelDescription, ReadError> {
    let root = tree::parse(text)?;
    let version = root.attr("fmiVersion").unwrap_or_default().trim().to_string();
    if !(version.starts_with("2.") || version.starts_with("3.")) {
        return Err(ReadError::Version(if version.is_empty() { "(none)".into() } else { version }));
    }
    xsd::check(&root)?;
    description::read(&root)
}
