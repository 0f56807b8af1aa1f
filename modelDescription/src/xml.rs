//! An XML document from a serde value (quick-xml), indented, with the
//! declaration: the one writer of every XML file the project generates.

use serde::Serialize;

pub fn xml_document<T: Serialize>(root: &T) -> Result<String, String> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    root.serialize(ser).map_err(|e| format!("XML serialization failed: {e}"))?;
    Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
}
