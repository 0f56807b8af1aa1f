//! Every problem of a model description, FMI 2.0 or 3.0, listed at its
//! line and column (`gannet-master validate`): the reader's own refusals
//! (the XML, the schema, [`super::description::read_all`]'s rules),
//! collected rather than stopped at, and the rules of the standard that
//! the FMU runs without, which the reader leaves to this module:
//!
//! * [`variables`]: the table of causality, variability and initial with
//!   its start values, min ≤ start ≤ max and nominal > 0, value references
//!   (FMI 2.0's aliases, FMI 3.0's one per variable), units, display units
//!   and declared types that resolve;
//! * [`names`]: `modelIdentifier` a C name, the structured-name grammar
//!   (`variableNamingConvention="structured"`);
//! * [`structure`]: `ModelStructure`, every output and state derivative
//!   listed once, the initial unknowns the standard names, `dependencies`
//!   and `dependenciesKind` of one length, a `derivative` that names a
//!   state.
//!
//! It works on the parsed tree, which keeps the place of every element and
//! attribute, and on the [`ModelDescription`] read from it.

mod names;
mod structure;
mod variables;

pub use names::{is_c_identifier, structured_name_fault};

use super::tree::{Node, Pos};
use super::types::{ModelDescription, VarType, Variable};
use super::{description, tree, xsd, ReadError};
use std::collections::HashMap;
use std::fmt;

/// One problem, with where (none: the document as a whole).
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub at: Option<Pos>,
    pub message: String,
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.at {
            Some(at) => write!(f, "modelDescription.xml:{at}: {}", self.message),
            None => write!(f, "modelDescription.xml: {}", self.message),
        }
    }
}

impl From<ReadError> for Problem {
    fn from(e: ReadError) -> Problem {
        match e {
            ReadError::Rule { at, message } => Problem { at: Some(at), message },
            ReadError::Xml(x) => Problem { at: Some(x.at), message: x.message },
            ReadError::Schema(s) => Problem { at: Some(s.at), message: format!("{} (the FMI schema)", s.fault) },
            ReadError::Version(_) => {
                Problem { at: None, message: e.to_string().replacen("modelDescription.xml: ", "", 1) }
            }
        }
    }
}

/// At most this many refusals of the schema are listed: each is found by
/// checking the document again without what the last one refused.
pub const MAX_SCHEMA_PROBLEMS: usize = 100;

/// Every problem of `text`, the content of a `modelDescription.xml`, in
/// the order of the document. A document the XML parser or the schema
/// refuses gets those problems only: the rules are checked on what the
/// schema accepts.
pub fn validate(text: &str) -> Vec<Problem> {
    let root = match tree::parse(text) {
        Ok(root) => root,
        Err(e) => return vec![ReadError::Xml(e).into()],
    };
    let version = root.attr("fmiVersion").unwrap_or_default().trim().to_string();
    if !(version.starts_with("2.") || version.starts_with("3.")) {
        let version = if version.is_empty() { "(none)".into() } else { version };
        return vec![ReadError::Version(version).into()];
    }
    let mut problems = if xsd::check(&root).is_ok() { Vec::new() } else { schema_problems(root.clone()) };
    if problems.is_empty() {
        let (md, faults) = description::read_all(&root);
        let mut c = Context::new(&root, &md);
        let labels = if faults.is_empty() { HashMap::new() } else { c.labels() };
        for fault in faults {
            let mut p = Problem::from(fault);
            if let Some(label) = p.at.and_then(|at| labels.get(&(at.line, at.column))) {
                p.message = format!("{label}: {}", p.message);
            }
            c.problems.push(p);
        }
        problems.extend(check(c));
    }
    problems.sort_by_key(|p| p.at.map(|at| (at.line, at.column)));
    problems.dedup();
    problems
}

/// The schema's refusals: the first, then those of the document without
/// the element or attribute it refused, and so on. A refusal that only
/// follows from the one before (an element left incomplete by the removal
/// of a child, a required attribute removed for its value) is not listed.
fn schema_problems(mut root: Node) -> Vec<Problem> {
    use xsd::SchemaFault as F;
    let mut problems = Vec::new();
    // the elements that lost a child, or an attribute: what follows in them
    // is a consequence
    let (mut cut, mut stripped): (Vec<Pos>, Vec<Pos>) = (Vec::new(), Vec::new());
    while problems.len() < MAX_SCHEMA_PROBLEMS {
        let Err(e) = xsd::check(&root) else { break };
        let Some((parent, index)) = locate(&root, e.at) else {
            problems.push(ReadError::Schema(e).into());
            break;
        };
        let node = match index {
            Some(i) => &parent.children[i],
            None => &root,
        };
        let (node_at, parent_at) = (node.at, parent.at);
        let consequence = match &*e.fault {
            F::Incomplete { .. } => cut.contains(&node_at),
            F::Unexpected { .. } => cut.contains(&parent_at),
            F::MissingAttribute { .. } => stripped.contains(&node_at),
            _ => false,
        };
        if !consequence {
            problems.push(ReadError::Schema(e.clone()).into());
        }
        let attribute = node.attrs.iter().position(|a| a.at == e.at);
        match (&*e.fault, index, attribute) {
            (F::Root { .. }, ..) | (_, None, None) => break,
            (F::Attribute { .. } | F::Fixed { .. } | F::UnknownAttribute { .. }, Some(i), Some(a)) => {
                let node = &mut parent_mut(&mut root, parent_at).children[i];
                node.attrs.remove(a);
                stripped.push(node.at);
            }
            (F::TextOnly { .. }, Some(i), _) => parent_mut(&mut root, parent_at).children[i].children.clear(),
            (F::ElementsOnly { .. }, Some(i), _) => parent_mut(&mut root, parent_at).children[i].text.clear(),
            (_, Some(i), _) => {
                parent_mut(&mut root, parent_at).children.remove(i);
                cut.push(parent_at);
            }
            (_, None, Some(a)) => {
                root.attrs.remove(a);
            }
        }
    }
    if problems.len() == MAX_SCHEMA_PROBLEMS {
        problems.push(Problem {
            at: None,
            message: format!("the schema's refusals are listed up to {MAX_SCHEMA_PROBLEMS}; there may be more"),
        });
    }
    problems
}

/// The element at `at`, or whose attribute is at `at`: its parent and its
/// index there (the root: itself and none). Walked with a stack.
fn locate(root: &Node, at: Pos) -> Option<(&Node, Option<usize>)> {
    let holds = |n: &Node| n.at == at || n.attrs.iter().any(|a| a.at == at);
    if holds(root) {
        return Some((root, None));
    }
    let mut stack = vec![root];
    while let Some(parent) = stack.pop() {
        for (i, c) in parent.children.iter().enumerate() {
            if holds(c) {
                return Some((parent, Some(i)));
            }
            stack.push(c);
        }
    }
    None
}

/// The element at `at`, mutable, found as [`locate`] found it.
fn parent_mut(root: &mut Node, at: Pos) -> &mut Node {
    let mut node = root;
    // the path down, from what `locate` walked: each step the child whose
    // subtree holds `at` (elements are in document order)
    while node.at != at {
        let next = node.children.iter().rposition(|c| (c.at.line, c.at.column) <= (at.line, at.column));
        match next {
            Some(i) => node = &mut node.children[i],
            None => break,
        }
    }
    node
}

/// The rules on a document the schema accepts, and its reading.
fn check(mut c: Context<'_>) -> Vec<Problem> {
    names::check(&mut c);
    variables::check(&mut c);
    structure::check(&mut c);
    c.problems
}

/// A variable's elements: its own (`<ScalarVariable>`, FMI 3.0's
/// `<Float64>`, …, or `<Alias>`) and the one that carries its type's
/// attributes (FMI 2.0's `<Real>`, …; FMI 3.0's variable itself, an
/// alias's variable).
#[derive(Clone, Copy)]
struct Elements<'a> {
    own: &'a Node,
    body: &'a Node,
}

/// What the rules read, found once.
struct Context<'a> {
    fmi3: bool,
    root: &'a Node,
    md: &'a ModelDescription,
    /// The elements of each of `md.variables`, by index.
    elements: Vec<Option<Elements<'a>>>,
    /// Each declared type's element with its attributes (FMI 2.0: the
    /// `<Real>` inside `<SimpleType>`; FMI 3.0: `<Float64Type>`, …).
    types: HashMap<&'a str, &'a Node>,
    /// Each unit's element.
    units: HashMap<&'a str, &'a Node>,
    /// The variable of each value reference (the first, if several have
    /// it; not an FMI 3.0 alias), by index.
    by_vr: HashMap<u32, usize>,
    /// Each enumeration type's index in `md.enumerations`.
    enumerations: HashMap<&'a str, usize>,
    problems: Vec<Problem>,
}

impl<'a> Context<'a> {
    fn new(root: &'a Node, md: &'a ModelDescription) -> Context<'a> {
        let fmi3 = md.fmi3;
        let mut by_place: HashMap<(usize, usize), Elements<'a>> = HashMap::new();
        for v in root.child("ModelVariables").map(|l| l.children.as_slice()).unwrap_or_default() {
            let body = if fmi3 { Some(v) } else { v.children.iter().find(|c| c.name != "Annotations") };
            let Some(body) = body else { continue };
            by_place.insert((v.at.line, v.at.column), Elements { own: v, body });
            for a in v.children_named("Alias") {
                by_place.insert((a.at.line, a.at.column), Elements { own: a, body });
            }
        }
        let elements = md.variables.iter().map(|v| by_place.get(&(v.at.line, v.at.column)).copied()).collect();
        let mut types = HashMap::new();
        for d in root.child("TypeDefinitions").map(|t| t.children.as_slice()).unwrap_or_default() {
            let body = if fmi3 { Some(d) } else { d.children.first() };
            if let (Some(name), Some(body)) = (d.attr("name"), body) {
                types.entry(name).or_insert(body);
            }
        }
        let mut units = HashMap::new();
        for u in root.child("UnitDefinitions").into_iter().flat_map(|u| u.children_named("Unit")) {
            if let Some(name) = u.attr("name") {
                units.entry(name).or_insert(u);
            }
        }
        let mut by_vr = HashMap::new();
        for (i, v) in md.variables.iter().enumerate().filter(|(_, v)| v.alias_of.is_none()) {
            by_vr.entry(v.value_reference).or_insert(i);
        }
        let enumerations = md.enumerations.iter().enumerate().map(|(i, t)| (t.name.as_str(), i)).collect();
        Context { fmi3, root, md, elements, types, units, by_vr, enumerations, problems: Vec::new() }
    }

    /// What is at each place of the variables and of ModelStructure (an
    /// element, an attribute, a variable's child), for a refusal of the
    /// reader that names neither variable nor section: `variable "x"`,
    /// `ModelStructure/Outputs <Unknown>`. Found once, for every refusal.
    fn labels(&self) -> HashMap<(usize, usize), String> {
        let mut out = HashMap::new();
        let mut put = |n: &Node, label: &str, children: bool| {
            let places = std::iter::once(n.at).chain(n.attrs.iter().map(|a| a.at));
            let places = places.chain(n.children.iter().filter(|_| children).map(|c| c.at));
            for at in places {
                out.entry((at.line, at.column)).or_insert_with(|| label.to_string());
            }
        };
        for (_, v, e) in self.variables() {
            let label = format!("variable {}", quoted(&v.name));
            put(e.own, &label, true);
            put(e.body, &label, true);
        }
        if let Some(s) = self.root.child("ModelStructure") {
            for sec in &s.children {
                if self.fmi3 {
                    put(sec, &format!("ModelStructure <{}>", sec.name), false);
                } else {
                    for u in &sec.children {
                        put(u, &format!("ModelStructure/{} <{}>", sec.name, u.name), false);
                    }
                }
            }
        }
        out
    }

    fn problem(&mut self, at: Pos, message: String) {
        self.problems.push(Problem { at: Some(at), message });
    }

    /// The standard's name, for messages.
    fn standard(&self) -> &'static str {
        if self.fmi3 {
            "FMI 3.0"
        } else {
            "FMI 2.0"
        }
    }

    /// The variables with their elements (none for a variable the reader
    /// could not place), with their index.
    fn variables(&self) -> impl Iterator<Item = (usize, &'a Variable, Elements<'a>)> + '_ {
        self.md.variables.iter().enumerate().filter_map(|(i, v)| self.elements[i].map(|e| (i, v, e)))
    }

    /// An attribute of a variable's type element, else of its declared
    /// type's: its value and where it is.
    fn attribute(&self, e: Elements<'a>, name: &str) -> Option<(&'a str, Pos)> {
        if let Some(a) = e.body.attr_at(name) {
            return Some((a.value.as_str(), a.at));
        }
        let declared = e.body.attr("declaredType")?;
        let a = self.types.get(declared)?.attr_at(name)?;
        Some((a.value.as_str(), a.at))
    }

    /// The variable that `i` names again, if it is an FMI 3.0 alias, else
    /// itself.
    fn original(&self, i: usize) -> usize {
        self.md.variables.get(i).and_then(|v| v.alias_of).unwrap_or(i)
    }
}

/// `"name"`, for messages.
fn quoted(s: &str) -> String {
    format!("\"{s}\"")
}

/// The element name of a type in its standard (FMI 2.0's `Real`, FMI
/// 3.0's `Float64`).
fn type_name(ty: VarType, fmi3: bool) -> &'static str {
    ty.name(fmi3)
}
