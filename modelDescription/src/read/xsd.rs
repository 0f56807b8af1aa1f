//! A model description checked against the official schemas (`schema/`,
//! the Modelica Association's XSD files, unmodified): every element and
//! attribute they allow is accepted, what they refuse is refused at the
//! line and column of the fault, as a validating XML parser (xmllint)
//! would.
//!
//! Written by hand because no well-kept Rust crate validates against an
//! XSD (the one pure-Rust validator is a 0.0 release that reports no
//! places; `libxml` binds libxml2, a C library the master would then need
//! on every machine). It interprets the part of XML Schema 1.0 the FMI
//! schemas use, read from the XSD files themselves: global and local
//! elements and references, named and inline complex and simple types,
//! sequences, choices and groups with their occurrences, `any` (lax and
//! skip) and `anyAttribute`, attribute groups, extension and restriction
//! of complex content, simple types by restriction (enumerations,
//! patterns), list and union, and the built-in types the schemas name.
//! Anything else in a schema file is a fault of this file, found by the
//! tests that read every schema.

use super::lexical::{builtin, fault, pattern_matches};
pub use super::lexical::{SchemaError, SchemaFault, ValueFault};
use super::tree::{parse, Node};
use std::collections::{BTreeSet, HashMap};
use std::sync::OnceLock;

/// The schema files of one standard, by file name.
const FMI2: &[(&str, &str)] = &[
    ("fmi2ModelDescription.xsd", include_str!("../../schema/fmi2/fmi2ModelDescription.xsd")),
    ("fmi2Annotation.xsd", include_str!("../../schema/fmi2/fmi2Annotation.xsd")),
    ("fmi2AttributeGroups.xsd", include_str!("../../schema/fmi2/fmi2AttributeGroups.xsd")),
    ("fmi2ScalarVariable.xsd", include_str!("../../schema/fmi2/fmi2ScalarVariable.xsd")),
    ("fmi2Type.xsd", include_str!("../../schema/fmi2/fmi2Type.xsd")),
    ("fmi2Unit.xsd", include_str!("../../schema/fmi2/fmi2Unit.xsd")),
    ("fmi2VariableDependency.xsd", include_str!("../../schema/fmi2/fmi2VariableDependency.xsd")),
];
const FMI3: &[(&str, &str)] = &[
    ("fmi3ModelDescription.xsd", include_str!("../../schema/fmi3/fmi3ModelDescription.xsd")),
    ("fmi3Annotation.xsd", include_str!("../../schema/fmi3/fmi3Annotation.xsd")),
    ("fmi3AttributeGroups.xsd", include_str!("../../schema/fmi3/fmi3AttributeGroups.xsd")),
    ("fmi3InterfaceType.xsd", include_str!("../../schema/fmi3/fmi3InterfaceType.xsd")),
    ("fmi3Type.xsd", include_str!("../../schema/fmi3/fmi3Type.xsd")),
    ("fmi3Unit.xsd", include_str!("../../schema/fmi3/fmi3Unit.xsd")),
    ("fmi3Variable.xsd", include_str!("../../schema/fmi3/fmi3Variable.xsd")),
    ("fmi3VariableDependency.xsd", include_str!("../../schema/fmi3/fmi3VariableDependency.xsd")),
];

/// The definitions of one standard's schema, by kind and name.
pub struct Schema {
    elements: HashMap<String, Node>,
    complex: HashMap<String, Node>,
    simple: HashMap<String, Node>,
    groups: HashMap<String, Node>,
    attribute_groups: HashMap<String, Node>,
}

/// The XSD element's own name, without the `xs:` prefix.
fn kind(n: &Node) -> &str {
    n.name.rsplit(':').next().unwrap_or(&n.name)
}

/// A name without its prefix (`xs:double` → `double`).
fn local(name: &str) -> &str {
    name.rsplit(':').next().unwrap_or(name)
}

/// An element checked: its children (in the document) with their
/// declarations (in the schema), to check next.
type Checked<'n, 's> = Result<Vec<(&'n Node, &'s Node)>, SchemaError>;

impl Schema {
    fn load(files: &[(&str, &str)]) -> Schema {
        let mut s = Schema {
            elements: HashMap::new(),
            complex: HashMap::new(),
            simple: HashMap::new(),
            groups: HashMap::new(),
            attribute_groups: HashMap::new(),
        };
        for (file, text) in files {
            let mut root = parse(text).unwrap_or_else(|e| panic!("{file}: {e}"));
            for def in std::mem::take(&mut root.children) {
                let Some(name) = def.attr("name").map(str::to_string) else { continue };
                let map = match kind(&def) {
                    "element" => &mut s.elements,
                    "complexType" => &mut s.complex,
                    "simpleType" => &mut s.simple,
                    "group" => &mut s.groups,
                    "attributeGroup" => &mut s.attribute_groups,
                    _ => continue,
                };
                map.insert(name, def);
            }
        }
        s
    }

    /// The schema of FMI 2.0 or 3.0, read once.
    pub fn of(fmi3: bool) -> &'static Schema {
        static S2: OnceLock<Schema> = OnceLock::new();
        static S3: OnceLock<Schema> = OnceLock::new();
        if fmi3 {
            S3.get_or_init(|| Schema::load(FMI3))
        } else {
            S2.get_or_init(|| Schema::load(FMI2))
        }
    }

    /// Check a whole document from its root element, in document order
    /// (each element, then its children), with a stack of the elements
    /// still to check in place of recursion over the document.
    pub fn validate(&self, root: &Node) -> Result<(), SchemaError> {
        let Some(decl) = self.elements.get(&root.name) else {
            let roots = self.elements.keys().cloned().collect();
            return fault(root.at, SchemaFault::Root { found: root.name.clone(), roots });
        };
        let mut stack = vec![(root, decl)];
        while let Some((node, decl)) = stack.pop() {
            let children = self.element(node, decl)?;
            stack.extend(children.into_iter().rev());
        }
        Ok(())
    }

    /// An element against its declaration (a global or local `xs:element`),
    /// its children not yet checked: they are returned, each with its
    /// declaration, for the caller to check.
    fn element<'n, 'd>(&'d self, node: &'n Node, decl: &'d Node) -> Checked<'n, 'd> {
        let decl = match decl.attr("ref") {
            Some(r) => self.elements.get(local(r)).unwrap_or_else(|| panic!("schema: no element {r}")),
            None => decl,
        };
        match self.type_of(decl) {
            Type::Complex(ct) => self.complex_element(node, ct),
            Type::Simple(st) => {
                self.attributes(node, &[], false)?;
                if let Some(child) = node.children.first() {
                    let (element, name) = (node.name.clone(), child.name.clone());
                    return fault(child.at, SchemaFault::TextOnly { element, child: name });
                }
                self.simple_value(st, &node.text)
                    .or_else(|f| fault(node.at, SchemaFault::Text { element: node.name.clone(), fault: f }))?;
                Ok(Vec::new())
            }
            Type::Any => Ok(Vec::new()),
        }
    }

    fn type_of<'s>(&'s self, decl: &'s Node) -> Type<'s> {
        if let Some(t) = decl.attr("type") {
            if let Some(ct) = self.complex.get(local(t)) {
                return Type::Complex(ct);
            }
            return Type::Simple(SimpleRef::Named(t));
        }
        for c in &decl.children {
            match kind(c) {
                "complexType" => return Type::Complex(c),
                "simpleType" => return Type::Simple(SimpleRef::Inline(c)),
                _ => {}
            }
        }
        Type::Any
    }

    fn complex_element<'n, 'd>(&'d self, node: &'n Node, ct: &'d Node) -> Checked<'n, 'd> {
        let (declared, any_attribute) = self.attribute_uses(ct);
        self.attributes(node, &declared, any_attribute)?;
        let mixed = ct.attr("mixed") == Some("true")
            || ct.children.iter().any(|c| kind(c) == "complexContent" && c.attr("mixed") == Some("true"));
        if !mixed && !node.text.trim().is_empty() {
            let (element, text) = (node.name.clone(), node.text.trim().to_string());
            return fault(node.at, SchemaFault::ElementsOnly { element, text });
        }
        let particle = self.content(ct);
        let kids: Vec<&Node> = node.children.iter().collect();
        let mut tried = Tried::default();
        let ends = match &particle {
            Some(p) => self.ends(p, &kids, 0, &mut tried),
            None => BTreeSet::from([0]),
        };
        if !ends.contains(&kids.len()) {
            let at = tried.furthest.max(ends.iter().copied().max().unwrap_or(0));
            let expected: Vec<String> = tried.names.get(&at).map_or(Vec::new(), |n| n.iter().cloned().collect());
            return match kids.get(at) {
                Some(k) => {
                    let (element, parent) = (k.name.clone(), node.name.clone());
                    fault(k.at, SchemaFault::Unexpected { element, parent, expected })
                }
                None => fault(node.at, SchemaFault::Incomplete { element: node.name.clone(), expected }),
            };
        }
        let mut decls = HashMap::new();
        let mut wildcard = None;
        if let Some(p) = &particle {
            p.declarations(&mut decls, &mut wildcard);
        }
        let mut children = Vec::new();
        for k in kids {
            match decls.get(k.name.as_str()) {
                Some(d) => children.push((k, *d)),
                // a lax wildcard checks what the schema declares, skips the rest
                None if wildcard == Some(true) => {
                    if let Some(d) = self.elements.get(&k.name) {
                        children.push((k, d));
                    }
                }
                None => {}
            }
        }
        Ok(children)
    }

    /// The attributes a complex type declares (by name: an attribute of a
    /// restriction replaces the base's), and whether it takes any others.
    fn attribute_uses<'s>(&'s self, ct: &'s Node) -> (Vec<&'s Node>, bool) {
        let mut uses: Vec<&Node> = Vec::new();
        let mut any = false;
        self.collect_attributes(ct, &mut uses, &mut any);
        (uses, any)
    }

    fn collect_attributes<'s>(&'s self, n: &'s Node, uses: &mut Vec<&'s Node>, any: &mut bool) {
        for c in &n.children {
            match kind(c) {
                "attribute" => {
                    let name = c.attr("name").unwrap_or_default();
                    uses.retain(|u| u.attr("name") != Some(name));
                    if c.attr("use") != Some("prohibited") {
                        uses.push(c);
                    }
                }
                "attributeGroup" => {
                    let r = c.attr("ref").expect("schema: an attributeGroup reference");
                    let g = self.attribute_groups.get(local(r)).unwrap_or_else(|| panic!("schema: no group {r}"));
                    self.collect_attributes(g, uses, any);
                }
                "anyAttribute" => *any = true,
                "complexContent" | "simpleContent" => {
                    for d in c.children.iter().filter(|d| matches!(kind(d), "extension" | "restriction")) {
                        let base = d.attr("base").expect("schema: a derivation's base");
                        if let Some(b) = self.complex.get(local(base)) {
                            self.collect_attributes(b, uses, any);
                        }
                        self.collect_attributes(d, uses, any);
                    }
                }
                _ => {}
            }
        }
    }

    /// Check `node`'s attributes against the declared ones.
    fn attributes(&self, node: &Node, declared: &[&Node], any: bool) -> Result<(), SchemaError> {
        for a in &node.attrs {
            // namespace declarations and the schema instance's own
            // attributes belong to every element
            if a.name == "xmlns" || a.name.starts_with("xmlns:") || a.name.starts_with("xsi:") {
                continue;
            }
            match declared.iter().find(|d| d.attr("name") == Some(a.name.as_str())) {
                Some(d) => {
                    let st = match d.attr("type") {
                        Some(t) => SimpleRef::Named(t),
                        None => match d.children.iter().find(|c| kind(c) == "simpleType") {
                            Some(inline) => SimpleRef::Inline(inline),
                            None => SimpleRef::Named("xs:anySimpleType"),
                        },
                    };
                    let names = || (node.name.clone(), a.name.clone());
                    if let Err(f) = self.simple_value(st, &a.value) {
                        let (element, attribute) = names();
                        return fault(a.at, SchemaFault::Attribute { element, attribute, fault: f });
                    }
                    if let Some(fixed) = d.attr("fixed").filter(|f| *f != a.value.trim()) {
                        let ((element, attribute), fixed) = (names(), fixed.to_string());
                        return fault(a.at, SchemaFault::Fixed { element, attribute, fixed });
                    }
                }
                None if any => {}
                None => {
                    let (element, attribute) = (node.name.clone(), a.name.clone());
                    return fault(a.at, SchemaFault::UnknownAttribute { element, attribute });
                }
            }
        }
        for d in declared.iter().filter(|d| d.attr("use") == Some("required")) {
            let name = d.attr("name").unwrap_or_default();
            if node.attr(name).is_none() {
                let (element, attribute) = (node.name.clone(), name.to_string());
                return fault(node.at, SchemaFault::MissingAttribute { element, attribute });
            }
        }
        Ok(())
    }

    /// The content particle of a complex type: its own, or for an
    /// extension the base's followed by its own; `None` if empty.
    fn content<'s>(&'s self, ct: &'s Node) -> Option<Particle<'s>> {
        for c in &ct.children {
            match kind(c) {
                "sequence" | "choice" | "group" | "all" => return Some(self.particle(c)),
                "complexContent" => {
                    let d = c.children.iter().find(|d| matches!(kind(d), "extension" | "restriction"))?;
                    let own = d.children.iter().find(|p| matches!(kind(p), "sequence" | "choice" | "group"));
                    let own = own.map(|p| self.particle(p));
                    if kind(d) == "restriction" {
                        return own;
                    }
                    let base = d.attr("base").and_then(|b| self.complex.get(local(b))).and_then(|b| self.content(b));
                    return match (base, own) {
                        (Some(b), Some(o)) => Some(Particle::Seq(vec![b, o], 1, Some(1))),
                        (b, o) => b.or(o),
                    };
                }
                _ => {}
            }
        }
        None
    }

    fn particle<'s>(&'s self, n: &'s Node) -> Particle<'s> {
        let min = n.attr("minOccurs").map_or(1, |m| m.parse().expect("schema: minOccurs"));
        let max = match n.attr("maxOccurs") {
            Some("unbounded") => None,
            Some(m) => Some(m.parse().expect("schema: maxOccurs")),
            None => Some(1),
        };
        let parts = || {
            n.children.iter().filter(|c| !matches!(kind(c), "annotation")).map(|c| self.particle(c)).collect::<Vec<_>>()
        };
        match kind(n) {
            "element" => {
                let name = n.attr("name").or(n.attr("ref").map(local)).expect("schema: an element's name");
                Particle::Element { name, decl: n, min, max }
            }
            "sequence" | "all" => Particle::Seq(parts(), min, max),
            "choice" => Particle::Choice(parts(), min, max),
            "group" => {
                let r = n.attr("ref").expect("schema: a group reference");
                let g = self.groups.get(local(r)).unwrap_or_else(|| panic!("schema: no group {r}"));
                let inner = g.children.iter().find(|c| matches!(kind(c), "sequence" | "choice" | "all"));
                let inner = inner.map_or(Particle::Seq(Vec::new(), 1, Some(1)), |c| self.particle(c));
                Particle::Seq(vec![inner], min, max)
            }
            "any" => Particle::Any { lax: n.attr("processContents") != Some("skip"), min, max },
            other => panic!("schema: <xs:{other}> in a content model is not read by this checker"),
        }
    }

    /// Every position after a match of `p` on `kids` from `from`.
    fn ends(&self, p: &Particle<'_>, kids: &[&Node], from: usize, tried: &mut Tried) -> BTreeSet<usize> {
        let (min, max) = p.occurs();
        if let Particle::Element { name, .. } = p {
            // a run of the element: what the loop below finds, in one pass
            let run =
                kids[from.min(kids.len())..].iter().take(max.unwrap_or(usize::MAX)).take_while(|k| k.name == *name);
            let run = run.count();
            if max.is_none_or(|m| run < m) {
                tried.furthest = tried.furthest.max(from + run);
                tried.names.entry(from + run).or_default().insert(name.to_string());
            } else if run > 0 {
                tried.furthest = tried.furthest.max(from + run - 1);
            }
            return if run >= min { (from + min..=from + run).collect() } else { BTreeSet::new() };
        }
        let mut result = BTreeSet::new();
        let mut frontier = BTreeSet::from([from]);
        let mut seen = BTreeSet::from([from]);
        if min == 0 {
            result.insert(from);
        }
        let mut count = 0;
        while !frontier.is_empty() && max.is_none_or(|m| count < m) {
            let mut next = BTreeSet::new();
            for &i in &frontier {
                tried.furthest = tried.furthest.max(i);
                next.extend(self.once(p, kids, i, tried));
            }
            count += 1;
            if count >= min {
                result.extend(next.iter().copied());
            }
            // positions met before cannot lead anywhere new
            next.retain(|i| seen.insert(*i) || count < min);
            frontier = next;
            if count > kids.len() + min {
                break;
            }
        }
        result
    }

    /// Positions after one occurrence of `p` from `i`.
    fn once(&self, p: &Particle<'_>, kids: &[&Node], i: usize, tried: &mut Tried) -> BTreeSet<usize> {
        match p {
            Particle::Element { name, .. } => {
                if kids.get(i).is_some_and(|k| k.name == *name) {
                    BTreeSet::from([i + 1])
                } else {
                    tried.names.entry(i).or_default().insert(name.to_string());
                    BTreeSet::new()
                }
            }
            Particle::Any { .. } => {
                if i < kids.len() {
                    BTreeSet::from([i + 1])
                } else {
                    BTreeSet::new()
                }
            }
            Particle::Seq(parts, ..) => {
                let mut at = BTreeSet::from([i]);
                for part in parts {
                    let mut next = BTreeSet::new();
                    for &j in &at {
                        next.extend(self.ends(part, kids, j, tried));
                    }
                    at = next;
                    if at.is_empty() {
                        break;
                    }
                }
                at
            }
            Particle::Choice(parts, ..) => parts.iter().flat_map(|part| self.ends(part, kids, i, tried)).collect(),
        }
    }

    /// Check a simple value (an attribute's, or an element's text).
    fn simple_value(&self, st: SimpleRef<'_>, value: &str) -> Result<(), ValueFault> {
        match st {
            SimpleRef::Named(t) => match self.simple.get(local(t)) {
                Some(def) => self.simple_value(SimpleRef::Inline(def), value),
                None => builtin(local(t), value),
            },
            SimpleRef::Inline(def) => {
                for c in &def.children {
                    match kind(c) {
                        "restriction" => return self.restriction(c, value),
                        "list" => {
                            let item = match c.attr("itemType") {
                                Some(t) => SimpleRef::Named(t),
                                None => SimpleRef::Inline(
                                    c.children.iter().find(|s| kind(s) == "simpleType").expect("schema: a list's item"),
                                ),
                            };
                            return value.split_whitespace().try_for_each(|v| self.simple_value(item, v));
                        }
                        "union" => {
                            let members: Vec<SimpleRef<'_>> = c
                                .attr("memberTypes")
                                .into_iter()
                                .flat_map(str::split_whitespace)
                                .map(SimpleRef::Named)
                                .chain(c.children.iter().filter(|s| kind(s) == "simpleType").map(SimpleRef::Inline))
                                .collect();
                            if members.iter().any(|m| self.simple_value(*m, value).is_ok()) {
                                return Ok(());
                            }
                            return Err(ValueFault::Union { value: value.to_string() });
                        }
                        _ => {}
                    }
                }
                Ok(())
            }
        }
    }

    fn restriction(&self, r: &Node, value: &str) -> Result<(), ValueFault> {
        let base = r.attr("base").map_or(SimpleRef::Named("xs:anySimpleType"), SimpleRef::Named);
        self.simple_value(base, value)?;
        let facets =
            |name: &'static str| r.children.iter().filter(move |c| kind(c) == name).filter_map(|c| c.attr("value"));
        let enumeration: Vec<&str> = facets("enumeration").collect();
        // the base is a normalized string: compare collapsed
        let collapsed = value.split_whitespace().collect::<Vec<_>>().join(" ");
        if !enumeration.is_empty() && !enumeration.contains(&collapsed.as_str()) {
            let allowed = enumeration.iter().map(|e| e.to_string()).collect();
            return Err(ValueFault::NotEnumerated { value: value.to_string(), allowed });
        }
        for pattern in facets("pattern") {
            if !pattern_matches(pattern, value) {
                return Err(ValueFault::Pattern { value: value.to_string(), pattern: pattern.to_string() });
            }
        }
        Ok(())
    }
}

/// A type as a declaration names it.
enum Type<'s> {
    Complex(&'s Node),
    Simple(SimpleRef<'s>),
    /// No type: anything goes.
    Any,
}

#[derive(Clone, Copy)]
enum SimpleRef<'s> {
    Named(&'s str),
    Inline(&'s Node),
}

/// A content model, with its occurrences (min, max; `None`: unbounded).
enum Particle<'s> {
    Element { name: &'s str, decl: &'s Node, min: usize, max: Option<usize> },
    Seq(Vec<Particle<'s>>, usize, Option<usize>),
    Choice(Vec<Particle<'s>>, usize, Option<usize>),
    Any { lax: bool, min: usize, max: Option<usize> },
}

impl<'s> Particle<'s> {
    fn occurs(&self) -> (usize, Option<usize>) {
        match self {
            Particle::Element { min, max, .. } | Particle::Any { min, max, .. } => (*min, *max),
            Particle::Seq(_, min, max) | Particle::Choice(_, min, max) => (*min, *max),
        }
    }

    /// The element declarations a model holds, by name, and its wildcard
    /// (lax or not), if any.
    fn declarations(&self, decls: &mut HashMap<&'s str, &'s Node>, wildcard: &mut Option<bool>) {
        match self {
            Particle::Element { name, decl, .. } => {
                decls.entry(name).or_insert(decl);
            }
            Particle::Any { lax, .. } => *wildcard = Some(wildcard.unwrap_or(false) || *lax),
            Particle::Seq(parts, ..) | Particle::Choice(parts, ..) => {
                for p in parts {
                    p.declarations(decls, wildcard);
                }
            }
        }
    }
}

/// What the content check tried: the furthest child reached, and the
/// element names expected at each position where one failed.
#[derive(Default)]
struct Tried {
    furthest: usize,
    names: std::collections::BTreeMap<usize, BTreeSet<String>>,
}

/// Check `text` against the schema of its `fmiVersion`.
pub fn check(root: &Node) -> Result<(), SchemaError> {
    let fmi3 = root.attr("fmiVersion").is_some_and(|v| v.trim().starts_with('3'));
    Schema::of(fmi3).validate(root)
}
