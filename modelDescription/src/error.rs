//! Why a model's description files cannot be written, typed: the variable
//! table, the OSP-IS groups or the XML writer refused. `Display` is the
//! message packaging prints.

use crate::osp::GroupError;
use crate::TableError;

/// Why `modelDescription.xml`, `<modelName>_OspModelDescription.xml` or
/// another generated XML file cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The variable table breaks a rule of the standard.
    #[error(transparent)]
    Table(#[from] TableError),
    /// The OSP-IS groups of model `model` break a rule.
    #[error("{model}: {fault}")]
    Groups { model: &'static str, fault: GroupError },
    /// quick-xml refused the document.
    #[error("XML serialization failed: {0}")]
    Xml(#[from] quick_xml::SeError),
}
