//! An XML document as a tree of elements, each element and attribute with
//! its line and column: what the schema check ([`super::xsd`]) walks and
//! the reader ([`super::description`]) reads. Parsed once, by quick-xml,
//! without recursion (an explicit stack of open elements), within the
//! limits below: a document from anywhere is read in bounded memory and
//! time, or refused at the place it passes one.

use std::fmt;

/// The largest document read, in bytes (the archive reads no more of a
/// `modelDescription.xml` either: `fmi_import::archive::MAX_DESCRIPTION_BYTES`).
pub const MAX_DOCUMENT_BYTES: usize = 128 << 20;
/// The deepest nesting of elements, the root at depth 1: libxml2's
/// default, which fmpy keeps (an FMI document nests 6 deep, vendor
/// annotations a few more).
pub const MAX_DEPTH: usize = 256;
/// The most elements in a document (a model of 300 000 variables has
/// about a million).
pub const MAX_ELEMENTS: usize = 2_000_000;
/// The most attributes on one element (FMI's elements declare up to 25).
pub const MAX_ATTRIBUTES: usize = 256;
/// The most attributes in a document.
pub const MAX_ALL_ATTRIBUTES: usize = 8_000_000;
/// The longest attribute value, or text of an element, in bytes (after
/// unescaping): libxml2's default, which fmpy keeps.
pub const MAX_VALUE_BYTES: usize = 10_000_000;
/// The longest element or attribute name, in bytes.
pub const MAX_NAME_BYTES: usize = 1000;

/// A place in the text, 1-based.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pos {
    pub line: usize,
    pub column: usize,
}

impl fmt::Display for Pos {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.column)
    }
}

#[derive(Debug, Clone)]
pub struct Attr {
    pub name: String,
    pub value: String,
    pub at: Pos,
}

/// An element. Its `Drop` is iterative (a deep tree would otherwise drop
/// recursively); `Clone` and `Debug` are derived and recurse, which the
/// depth limit [`MAX_DEPTH`] bounds.
#[derive(Debug, Clone)]
pub struct Node {
    pub name: String,
    pub attrs: Vec<Attr>,
    pub children: Vec<Node>,
    /// The text directly inside the element, concatenated.
    pub text: String,
    pub at: Pos,
}

/// Malformed XML, with where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{at}: {message}")]
pub struct XmlError {
    pub at: Pos,
    pub message: String,
}

impl Drop for Node {
    fn drop(&mut self) {
        let mut stack = std::mem::take(&mut self.children);
        while let Some(mut n) = stack.pop() {
            // `n` goes with no children of its own: no recursion
            stack.append(&mut n.children);
        }
    }
}

impl Node {
    pub fn attr(&self, name: &str) -> Option<&str> {
        self.attrs.iter().find(|a| a.name == name).map(|a| a.value.as_str())
    }

    pub fn attr_at(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }

    /// The child elements named `name`.
    pub fn children_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }

    pub fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
}

/// Line and column of each byte offset, from the line starts. The last
/// place found is kept and the next column counted on from it: the parser
/// asks in the order of the text (a column counted from the line's start
/// each time would make a document of one long line quadratic).
struct Lines {
    starts: Vec<usize>,
    /// The last offset asked, with its line and column.
    last: std::cell::Cell<(usize, usize, usize)>,
}

impl Lines {
    fn new(text: &str) -> Lines {
        let starts = std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1)).collect();
        Lines { starts, last: std::cell::Cell::new((0, 1, 1)) }
    }

    fn at(&self, text: &str, offset: usize) -> Pos {
        let line = self.starts.partition_point(|&start| start <= offset);
        let start = self.starts[line - 1];
        let chars = |from: usize| text.get(from..offset).map_or(offset - from, |s| s.chars().count());
        let (last, last_line, last_column) = self.last.get();
        let column = if last_line == line && (start..=offset).contains(&last) {
            last_column + chars(last)
        } else {
            chars(start) + 1
        };
        self.last.set((offset, line, column));
        Pos { line, column }
    }
}

/// `name` within [`MAX_NAME_BYTES`], as text.
fn name_of(raw: &[u8], what: &str) -> Result<String, String> {
    if raw.len() > MAX_NAME_BYTES {
        let head = String::from_utf8_lossy(&raw[..64]);
        let n = raw.len();
        return Err(format!("{what} `{head}…` is {n} bytes long, more than the reader's limit {MAX_NAME_BYTES}"));
    }
    Ok(String::from_utf8_lossy(raw).into_owned())
}

/// The first attribute of `attrs` whose name an earlier one has, by
/// sorting (a linear scan per attribute is quadratic in their number).
fn repeated(attrs: &[Attr]) -> Option<&Attr> {
    if attrs.len() < 2 {
        return None;
    }
    let mut names: Vec<&str> = attrs.iter().map(|a| a.name.as_str()).collect();
    names.sort_unstable();
    let twice = names.windows(2).find(|w| w[0] == w[1])?[0];
    attrs.iter().filter(|a| a.name == twice).nth(1)
}

/// The document being parsed: the open elements (an explicit stack, in
/// place of recursion), the root once closed, what the limits counted.
struct Parser<'t> {
    text: &'t str,
    lines: Lines,
    stack: Vec<Node>,
    root: Option<Node>,
    elements: usize,
    attributes: usize,
}

impl<'t> Parser<'t> {
    fn error(&self, offset: usize, message: String) -> XmlError {
        XmlError { at: self.lines.at(self.text, offset.min(self.text.len())), message }
    }

    /// An element's start tag read into a node (no children yet).
    fn element(&mut self, e: &quick_xml::events::BytesStart<'_>, offset: usize) -> Result<Node, XmlError> {
        let name = name_of(e.name().as_ref(), "an element name").map_err(|m| self.error(offset, m))?;
        self.elements += 1;
        if self.elements > MAX_ELEMENTS {
            return Err(self.error(offset, format!("<{name}>: more than {MAX_ELEMENTS} elements (the reader's limit)")));
        }
        if self.stack.len() == MAX_DEPTH {
            let message = format!("<{name}> nests deeper than {MAX_DEPTH} elements (the reader's limit)");
            return Err(self.error(offset, message));
        }
        // places are asked in the order of the text (see `Lines`)
        let at = self.lines.at(self.text, offset);
        let base = self.text.as_ptr() as usize;
        let mut attrs = Vec::new();
        // duplicates are found below, in n log n
        for a in e.attributes().with_checks(false) {
            let a = a.map_err(|err| self.error(offset, format!("<{name}>: {err}")))?;
            // the key borrows from `text`: its place is its offset there
            let key_offset = (a.key.as_ref().as_ptr() as usize).saturating_sub(base);
            let key = name_of(a.key.as_ref(), "an attribute name").map_err(|m| self.error(key_offset, m))?;
            self.attributes += 1;
            let limit = if attrs.len() == MAX_ATTRIBUTES {
                Some(format!("more than {MAX_ATTRIBUTES} attributes on one element"))
            } else if self.attributes > MAX_ALL_ATTRIBUTES {
                Some(format!("more than {MAX_ALL_ATTRIBUTES} attributes in the document"))
            } else if a.value.len() > MAX_VALUE_BYTES {
                Some(format!("a value of {} bytes, more than {MAX_VALUE_BYTES}", a.value.len()))
            } else {
                None
            };
            if let Some(limit) = limit {
                return Err(self.error(key_offset, format!("<{name}> attribute `{key}`: {limit} (the reader's limit)")));
            }
            let value = a
                .unescape_value()
                .map_err(|err| self.error(key_offset, format!("<{name}>: attribute value: {err}")))?;
            attrs.push(Attr { name: key, value: value.into_owned(), at: self.lines.at(self.text, key_offset) });
        }
        if let Some(a) = repeated(&attrs) {
            return Err(XmlError { at: a.at, message: format!("<{name}>: a second attribute `{}`", a.name) });
        }
        Ok(Node { name, attrs, children: Vec::new(), text: String::new(), at })
    }

    /// A closed element into its parent, or as the root.
    fn close(&mut self, node: Node, offset: usize) -> Result<(), XmlError> {
        match self.stack.last_mut() {
            Some(parent) => parent.children.push(node),
            None if self.root.is_none() => self.root = Some(node),
            None => return Err(self.error(offset, "a second root element".into())),
        }
        Ok(())
    }

    /// Text inside the open element (outside: only white space).
    fn text(&mut self, t: &str, offset: usize) -> Result<(), XmlError> {
        let Some(node) = self.stack.last_mut() else {
            if t.trim().is_empty() {
                return Ok(());
            }
            return Err(self.error(offset, "text outside the root element".into()));
        };
        if node.text.len() + t.len() > MAX_VALUE_BYTES {
            let message = format!("<{}>: text of more than {MAX_VALUE_BYTES} bytes (the reader's limit)", node.name);
            return Err(self.error(offset, message));
        }
        node.text.push_str(t);
        Ok(())
    }
}

/// Parse `text` into its root element, within the limits above.
pub fn parse(text: &str) -> Result<Node, XmlError> {
    use quick_xml::events::Event;
    let mut p = Parser { text, lines: Lines::new(text), stack: Vec::new(), root: None, elements: 0, attributes: 0 };
    if text.len() > MAX_DOCUMENT_BYTES {
        let message =
            format!("the document is {} bytes, more than the reader's limit {MAX_DOCUMENT_BYTES}", text.len());
        return Err(p.error(0, message));
    }
    let mut reader = quick_xml::Reader::from_str(text);
    loop {
        let offset = reader.buffer_position() as usize;
        let event = reader.read_event().map_err(|e| p.error(reader.error_position() as usize, e.to_string()))?;
        match event {
            Event::Start(e) => {
                let node = p.element(&e, offset)?;
                if p.root.is_some() && p.stack.is_empty() {
                    return Err(p.error(offset, "a second root element".into()));
                }
                p.stack.push(node);
            }
            Event::Empty(e) => {
                let node = p.element(&e, offset)?;
                p.close(node, offset)?;
            }
            Event::End(e) => {
                let node = p.stack.pop().ok_or_else(|| p.error(offset, "an end tag without a start".into()))?;
                if e.name().as_ref() != node.name.as_bytes() {
                    let found = String::from_utf8_lossy(e.name().as_ref()).into_owned();
                    return Err(p.error(offset, format!("</{found}> closes <{}> (opened at {})", node.name, node.at)));
                }
                p.close(node, offset)?;
            }
            Event::Text(t) => {
                let t = t.unescape().map_err(|e| p.error(offset, e.to_string()))?;
                p.text(&t, offset)?;
            }
            Event::CData(t) if !p.stack.is_empty() => p.text(&String::from_utf8_lossy(&t), offset)?,
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = p.stack.last() {
        return Err(p.error(text.len(), format!("<{}> (opened at {}) is never closed", open.name, open.at)));
    }
    p.root.take().ok_or_else(|| p.error(0, "no root element".into()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elements_and_attributes_know_their_place() {
        let n = parse("<?xml version=\"1.0\"?>\n<a x=\"1\">\n  <b  y=\"&amp;\"/>\n</a>").unwrap();
        assert_eq!((n.name.as_str(), n.at), ("a", Pos { line: 2, column: 1 }));
        assert_eq!(n.attr_at("x").unwrap().at, Pos { line: 2, column: 4 });
        let b = &n.children[0];
        assert_eq!((b.name.as_str(), b.at), ("b", Pos { line: 3, column: 3 }));
        assert_eq!(b.attr("y"), Some("&"));
        assert_eq!(b.attr_at("y").unwrap().at, Pos { line: 3, column: 7 });
    }

    #[test]
    fn malformed_xml_is_refused_with_its_place() {
        let e = parse("<a>\n<b></c>\n</a>").unwrap_err();
        assert_eq!(e.at.line, 2, "{e}");
        assert!(parse("<a x=\"1\" x=\"2\"/>").is_err(), "a repeated attribute");
        assert!(parse("<a></a><b/>").is_err(), "two roots");
        assert!(parse("<a>").is_err(), "never closed");
    }

    #[test]
    fn the_limits_refuse_with_their_place_and_never_overflow_the_stack() {
        let deep = "<a>".repeat(1_000_000);
        let e = parse(&deep).unwrap_err();
        assert_eq!(e.at, Pos { line: 1, column: 3 * MAX_DEPTH + 1 }, "{e}");
        assert!(e.message.contains("nests deeper than 256"), "{e}");
        assert!(parse(&format!("{}{}", "<a>".repeat(MAX_DEPTH), "</a>".repeat(MAX_DEPTH))).is_ok());
        let wide = format!("<a>{}</a>", "<b/>".repeat(MAX_ELEMENTS));
        assert!(parse(&wide).unwrap_err().message.contains("more than 2000000 elements"));
        let many: String = (0..=MAX_ATTRIBUTES).map(|i| format!(" a{i}=\"\"")).collect();
        assert!(parse(&format!("<a{many}/>")).unwrap_err().message.contains("more than 256 attributes"));
        let long = format!("<a x=\"{}\"/>", "y".repeat(MAX_VALUE_BYTES + 1));
        let e = parse(&long).unwrap_err();
        assert!(e.message.contains("attribute `x`: a value of 10000001 bytes"), "{e}");
        let text = format!("<a>{}</a>", "y".repeat(MAX_VALUE_BYTES + 1));
        assert!(parse(&text).unwrap_err().message.contains("text of more than"));
        let name = format!("<{}/>", "n".repeat(MAX_NAME_BYTES + 1));
        assert!(parse(&name).unwrap_err().message.contains("an element name `nnn"));
        let e = parse("<a x=\"1\" y=\"2\" x=\"3\"/>").unwrap_err();
        assert_eq!((e.at.column, e.message.as_str()), (16, "<a>: a second attribute `x`"));
    }

    #[test]
    fn a_document_of_one_long_line_is_placed_in_linear_time() {
        let wide = format!("<a>{}</a>", "<b x=\"1\"/>".repeat(1_000_000));
        let started = std::time::Instant::now();
        let a = parse(&wide).unwrap();
        // quadratic, this takes hours; linear, well under a second optimized
        assert!(started.elapsed() < std::time::Duration::from_secs(60), "{:?}", started.elapsed());
        let last = &a.children[999_999];
        assert_eq!((last.at.column, last.attrs[0].at.column), (4 + 999_999 * 10, 4 + 999_999 * 10 + 3));
    }

    #[test]
    fn a_deep_tree_drops_without_recursion() {
        let leaf = || Node {
            name: "n".into(),
            attrs: Vec::new(),
            children: Vec::new(),
            text: String::new(),
            at: Pos::default(),
        };
        let mut root = leaf();
        for _ in 0..1_000_000 {
            let mut parent = leaf();
            parent.children.push(root);
            root = parent;
        }
        drop(root);
    }
}
