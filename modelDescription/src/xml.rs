//! An XML document from a serde value (quick-xml), indented, with the
//! declaration: the one writer of every XML file the project generates.

use crate::Error;
use serde::Serialize;

/// `root` as an XML document: the declaration, then the body indented by
/// two spaces.
pub fn xml_document<T: Serialize>(root: &T) -> Result<String, Error> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    root.serialize(ser)?;
    Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
}
