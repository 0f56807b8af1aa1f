//! The rules of each variable: the standard's table of causality,
//! variability and initial (FMI 2.0 section 2.2.7, FMI 3.0 section
//! 2.4.7.4) with the start values it asks for or forbids, the independent
//! variable, min ≤ start ≤ max and nominal > 0, value references, units
//! and declared types.

use super::{quoted, type_name, Context, Elements};
use crate::read::tree::{Node, Pos};
use crate::read::types::{Causality, VarType, Variability, Variable};
use std::cmp::Ordering;
use std::collections::HashMap;

pub(super) fn check(c: &mut Context<'_>) {
    for (_, v, e) in c.variables().collect::<Vec<_>>() {
        if v.alias_of.is_none() {
            table(c, v, e);
            ranges(c, v, e);
            clocks(c, v, e);
        }
        units(c, v, e);
    }
    independent(c);
    value_references(c);
    definitions(c);
}

/// The variabilities the table allows a causality.
fn variabilities(causality: Causality) -> &'static [Variability] {
    use Variability as V;
    match causality {
        Causality::Parameter | Causality::CalculatedParameter | Causality::StructuralParameter => {
            &[V::Fixed, V::Tunable]
        }
        Causality::Input => &[V::Discrete, V::Continuous],
        Causality::Output => &[V::Constant, V::Discrete, V::Continuous],
        Causality::Local => &[V::Constant, V::Fixed, V::Tunable, V::Discrete, V::Continuous],
        Causality::Independent => &[V::Continuous],
    }
}

/// The values of `initial` the table allows a legal combination, and its
/// default (none: `initial` may not be given).
pub(super) fn initials(
    fmi3: bool,
    causality: Causality,
    variability: Variability,
) -> (&'static [&'static str], Option<&'static str>) {
    use Causality as C;
    use Variability as V;
    match (causality, variability) {
        (C::Output | C::Local, V::Constant) | (C::Parameter | C::StructuralParameter, _) => (&["exact"], Some("exact")),
        (C::CalculatedParameter, _) | (C::Local, V::Fixed | V::Tunable) => {
            (&["calculated", "approx"], Some("calculated"))
        }
        (C::Output | C::Local, _) => (&["calculated", "exact", "approx"], Some("calculated")),
        // FMI 3.0's inputs are exact; FMI 2.0's take no `initial`
        (C::Input, _) if fmi3 => (&["exact"], Some("exact")),
        (C::Input | C::Independent, _) => (&[], None),
    }
}

/// "a" or "an", before a word.
fn article(word: &str) -> &'static str {
    if word.starts_with(['a', 'e', 'i', 'o', 'u']) {
        "an"
    } else {
        "a"
    }
}

/// Where to point at a fault of a variable's attribute: the attribute, else
/// the element.
fn place(n: &Node, attribute: &str) -> Pos {
    n.attr_at(attribute).map_or(n.at, |a| a.at)
}

/// Whether the variable gives a start value (FMI 3.0's String and Binary:
/// `<Start>` elements).
fn has_start(v: &Variable, e: Elements<'_>) -> bool {
    match v.ty {
        VarType::String | VarType::Binary if e.body.child("Start").is_some() => true,
        _ => e.body.attr("start").is_some(),
    }
}

/// Causality, variability and initial against the table, and the start
/// value the effective initial asks for or forbids.
fn table(c: &mut Context<'_>, v: &Variable, e: Elements<'_>) {
    let (fmi3, name, own) = (c.fmi3, quoted(&v.name), e.own);
    let given = own.attr("variability").is_some();
    let by_default = if given { "" } else { " (by default)" };
    if v.variability == Variability::Continuous && !v.ty.is_float() {
        let floats = if fmi3 { "a Float32 or Float64" } else { "a Real" };
        let ty = type_name(v.ty, fmi3);
        let message =
            format!("variable {name}: variability=\"continuous\"{by_default}, which only {floats} may have, not {ty}");
        c.problem(place(own, "variability"), message);
        return;
    }
    if !fmi3 && !given && !v.ty.is_float() {
        let ty = type_name(v.ty, fmi3);
        let message = format!(
            "variable {name}: no variability, and FMI 2.0's default is continuous, which only a Real may be, \
             not {ty} (give variability=\"discrete\", \"fixed\", \"tunable\" or \"constant\")"
        );
        c.problem(own.at, message);
    }
    let (causality, variability) = (v.causality.as_str(), v.variability.as_str());
    let allowed = variabilities(v.causality);
    if !allowed.contains(&v.variability) {
        let words: Vec<&str> = allowed.iter().map(|a| a.as_str()).collect();
        let message = format!(
            "variable {name}: causality=\"{causality}\" with variability=\"{variability}\"{by_default} is not in {}'s \
             table ({} {causality} is {})",
            c.standard(),
            article(causality),
            words.join(" or ")
        );
        let at = if given { place(own, "variability") } else { place(own, "causality") };
        c.problem(at, message);
        return;
    }
    let (allowed, default) = initials(fmi3, v.causality, v.variability);
    let mut initial = default;
    if let Some(a) = own.attr_at("initial") {
        let given = a.value.trim();
        if allowed.contains(&given) {
            initial = allowed.iter().copied().find(|i| *i == given);
        } else {
            let why = if allowed.is_empty() {
                format!("{} gives no initial to {} {causality}", c.standard(), article(causality))
            } else {
                format!("the table allows {} for it", allowed.join(" or "))
            };
            let message = format!(
                "variable {name}: initial=\"{given}\" with causality=\"{causality}\" and variability=\"{variability}\": {why}"
            );
            c.problem(a.at, message);
        }
    }
    if v.ty != VarType::Clock {
        start_by_initial(c, v, e, initial);
    }
}

/// The start value that `initial` (given or the table's default) asks for
/// or forbids.
fn start_by_initial(c: &mut Context<'_>, v: &Variable, e: Elements<'_>, initial: Option<&str>) {
    let name = quoted(&v.name);
    let given = if e.own.attr("initial").is_some() { "" } else { ", the default for its causality and variability" };
    let start = has_start(v, e);
    let at = place(e.body, "start");
    match (start, initial, v.causality) {
        (true, _, Causality::Independent) => {
            c.problem(at, format!("variable {name}: the independent variable takes no start value"));
        }
        (true, Some("calculated"), _) => {
            let message = format!("variable {name}: a start value, which initial=\"calculated\"{given} forbids");
            c.problem(at, message);
        }
        (false, Some(i @ ("exact" | "approx")), _) => {
            let message = format!("variable {name}: no start value, which initial=\"{i}\"{given} requires");
            c.problem(e.own.at, message);
        }
        (false, None, Causality::Input) => {
            c.problem(e.own.at, format!("variable {name}: no start value, which an input requires"));
        }
        _ => {}
    }
}

/// One independent variable (FMI 3.0: exactly one; FMI 2.0: at most one),
/// a float.
fn independent(c: &mut Context<'_>) {
    let fmi3 = c.fmi3;
    let found: Vec<(&Variable, Pos)> = c
        .variables()
        .filter(|(_, v, _)| v.alias_of.is_none() && v.causality == Causality::Independent)
        .map(|(_, v, e)| (v, place(e.own, "causality")))
        .collect();
    for (k, (v, at)) in found.iter().enumerate() {
        let name = quoted(&v.name);
        if let Some((first, first_at)) = found.first().filter(|_| k > 0) {
            let message = format!(
                "variable {name}: a second independent variable (the first is {} at {first_at}): there is one at most",
                quoted(&first.name)
            );
            c.problem(*at, message);
        }
        if !v.ty.is_float() {
            let floats = if fmi3 { "a Float32 or Float64" } else { "a Real" };
            let message =
                format!("variable {name}: the independent variable is {floats}, not {}", type_name(v.ty, fmi3));
            c.problem(*at, message);
        }
    }
    if fmi3 && found.is_empty() {
        let at = c.root.child("ModelVariables").map_or(c.root.at, |l| l.at);
        let message = "no variable has causality=\"independent\": FMI 3.0 needs exactly one (the time)".to_string();
        c.problem(at, message);
    }
}

/// FMI 3.0: each value reference of `clocks` names a Clock.
fn clocks(c: &mut Context<'_>, v: &Variable, e: Elements<'_>) {
    let Some(a) = e.own.attr_at("clocks") else { return };
    for vr in a.value.split_whitespace() {
        let found = vr.parse().ok().and_then(|vr| c.by_vr.get(&vr));
        if found.is_none_or(|i| c.md.variables[*i].ty != VarType::Clock) {
            let message = format!("variable {}: clocks names value reference {vr}, which is no Clock", quoted(&v.name));
            c.problem(a.at, message);
        }
    }
}

/// Compare two values of a numeric type as the type reads them (integers
/// exactly, 64-bit ones too).
fn compare(ty: VarType, a: &str, b: &str) -> Option<Ordering> {
    if ty.is_float() {
        a.trim().parse::<f64>().ok()?.partial_cmp(&b.trim().parse::<f64>().ok()?)
    } else {
        Some(a.trim().parse::<i128>().ok()?.cmp(&b.trim().parse::<i128>().ok()?))
    }
}

/// min ≤ max, every start element within them, nominal > 0 (the
/// variable's own attributes, else its declared type's); an enumeration's
/// start one of its items.
fn ranges(c: &mut Context<'_>, v: &Variable, e: Elements<'_>) {
    if !(v.ty.is_float() || v.ty.is_integer()) {
        return;
    }
    let name = format!("variable {}", quoted(&v.name));
    let (min, max) = (c.attribute(e, "min"), c.attribute(e, "max"));
    // a type's own min > max is named at the type
    if e.body.attr("min").is_some() || e.body.attr("max").is_some() {
        min_max(c, &name, v.ty, min, max);
    }
    if v.ty.is_float() && e.body.attr("nominal").is_some() {
        nominal(c, &name, c.attribute(e, "nominal"));
    }
    let Some(start) = e.body.attr_at("start") else { return };
    let elements: Vec<&str> = start.value.split_whitespace().collect();
    for (k, s) in elements.iter().enumerate() {
        let which = if elements.len() > 1 { format!(" (element {})", k + 1) } else { String::new() };
        for (bound, word, bad) in [(min, "below min", Ordering::Less), (max, "above max", Ordering::Greater)] {
            if let Some((b, _)) = bound.filter(|(b, _)| compare(v.ty, s, b) == Some(bad)) {
                c.problem(start.at, format!("{name}: start {s}{which} {word} {}", b.trim()));
            }
        }
        if v.ty == VarType::Enumeration {
            enumeration_item(c, &name, v, s, start.at);
        }
    }
}

fn min_max(c: &mut Context<'_>, name: &str, ty: VarType, min: Option<(&str, Pos)>, max: Option<(&str, Pos)>) {
    if let (Some((lo, _)), Some((hi, at))) = (min, max) {
        if compare(ty, lo, hi) == Some(Ordering::Greater) {
            c.problem(at, format!("{name}: min {} above max {}", lo.trim(), hi.trim()));
        }
    }
}

fn nominal(c: &mut Context<'_>, name: &str, nominal: Option<(&str, Pos)>) {
    if let Some((n, at)) = nominal {
        if !n.trim().parse::<f64>().is_ok_and(|x| x > 0.0 && x.is_finite()) {
            c.problem(at, format!("{name}: nominal {} is not a finite number > 0", n.trim()));
        }
    }
}

fn enumeration_item(c: &mut Context<'_>, name: &str, v: &Variable, start: &str, at: Pos) {
    let Some(declared) = &v.declared_type else { return };
    let Some(t) = c.enumerations.get(declared.as_str()).map(|&i| &c.md.enumerations[i]) else { return };
    let Ok(value) = start.trim().parse::<i64>() else { return };
    if !t.items.iter().any(|(_, x)| *x == value) {
        let items: Vec<String> = t.items.iter().map(|(n, x)| format!("{n}={x}")).collect();
        let message =
            format!("{name}: start {value} is no item of enumeration {} ({})", quoted(declared), items.join(", "));
        c.problem(at, message);
    }
}

/// FMI 3.0: one variable per value reference (an `<Alias>` has none of its
/// own). FMI 2.0: variables of one type may share one (aliases), with its
/// rules (those of the FMU Compliance Checker): only constants alias
/// constants, and then with one start value; of other aliases one gives
/// the start value at most.
fn value_references(c: &mut Context<'_>) {
    let fmi3 = c.fmi3;
    let mut sets: HashMap<(u8, u32), Vec<(&Variable, Elements<'_>)>> = HashMap::new();
    for (_, v, e) in c.variables().filter(|(_, v, _)| v.alias_of.is_none()) {
        // FMI 2.0's Enumeration is got and set as an Integer
        let kind = if fmi3 {
            0
        } else {
            match v.ty {
                VarType::Float64 => 1,
                VarType::Int32 | VarType::Enumeration => 2,
                VarType::Boolean => 3,
                _ => 4,
            }
        };
        sets.entry((kind, v.value_reference)).or_default().push((v, e));
    }
    let mut sets: Vec<_> = sets.into_values().filter(|s| s.len() > 1).collect();
    sets.sort_by_key(|s| (s[0].0.at.line, s[0].0.at.column));
    for set in sets {
        let (first, first_e) = set[0];
        let mut with_start = has_start(first, first_e).then_some(first);
        for &(v, e) in &set[1..] {
            let at = place(e.own, "valueReference");
            let (name, vr, of) = (quoted(&v.name), v.value_reference, quoted(&first.name));
            if fmi3 {
                let message = format!(
                    "variable {name}: value reference {vr} is also that of {of} (at {}): in FMI 3.0 each variable has \
                     its own (an alias is an <Alias> of its variable)",
                    first.at
                );
                c.problem(at, message);
                continue;
            }
            let alias = format!("variable {name}: an alias of {of} (value reference {vr} of the same type)");
            let constant = |v: &Variable| v.variability == Variability::Constant;
            let start = has_start(v, e);
            if constant(first) != constant(v) {
                c.problem(at, format!("{alias}, but only constants may be aliases of constants"));
            } else if constant(v) && (!start || first_e.body.attr("start") != e.body.attr("start")) {
                c.problem(at, format!("{alias}: constants that are aliases give one start value, each the same"));
            } else if !constant(v) && start {
                match with_start {
                    Some(w) => {
                        let message =
                            format!("{alias}: it gives a start value, as {} does: one alias may", quoted(&w.name));
                        c.problem(at, message);
                    }
                    None => with_start = Some(v),
                }
            }
        }
    }
}

/// A variable's unit and display unit defined, its declared type of its
/// own type.
fn units(c: &mut Context<'_>, v: &Variable, e: Elements<'_>) {
    let name = format!("variable {}", quoted(&v.name));
    if let Some(u) = e.body.attr_at("unit").filter(|_| v.alias_of.is_none()) {
        unit_defined(c, &name, &u.value, u.at);
    }
    let display = if v.alias_of.is_some() { e.own } else { e.body };
    if let Some(d) = display.attr_at("displayUnit") {
        display_unit(c, &name, v.unit.as_deref(), &d.value, d.at);
    }
    let Some(declared) = e.body.attr_at("declaredType").filter(|_| v.alias_of.is_none()) else { return };
    let Some(t) = c.types.get(declared.value.as_str()).copied() else { return };
    let expected = if c.fmi3 { format!("{}Type", e.body.name) } else { e.body.name.clone() };
    if t.name != expected {
        let message =
            format!("{name}: declaredType {} is a <{}> type, not a <{expected}> one", quoted(&declared.value), t.name);
        c.problem(declared.at, message);
    }
}

fn unit_defined(c: &mut Context<'_>, name: &str, unit: &str, at: Pos) {
    if !c.units.contains_key(unit) {
        c.problem(at, format!("{name}: unit {} is not among the UnitDefinitions", quoted(unit)));
    }
}

/// A display unit names a `<DisplayUnit>` of the unit.
fn display_unit(c: &mut Context<'_>, name: &str, unit: Option<&str>, display: &str, at: Pos) {
    let Some(unit) = unit else {
        c.problem(at, format!("{name}: displayUnit {} without a unit", quoted(display)));
        return;
    };
    let Some(u) = c.units.get(unit).copied() else { return };
    if !u.children_named("DisplayUnit").any(|d| d.attr("name") == Some(display)) {
        let message = format!("{name}: displayUnit {} is no DisplayUnit of unit {}", quoted(display), quoted(unit));
        c.problem(at, message);
    }
}

/// The type and unit definitions: names unique, a type's unit and display
/// unit defined, its min ≤ max and nominal > 0.
fn definitions(c: &mut Context<'_>) {
    let root = c.root;
    for (list, what) in [("TypeDefinitions", "type"), ("UnitDefinitions", "unit")] {
        let mut seen: HashMap<&str, Pos> = HashMap::new();
        for d in root.child(list).map(|l| l.children.as_slice()).unwrap_or_default() {
            let Some(n) = d.attr_at("name") else { continue };
            if let Some(first) = seen.get(n.value.as_str()) {
                c.problem(n.at, format!("a second {what} named {} (the first is at {first})", quoted(&n.value)));
            } else {
                seen.insert(&n.value, n.at);
            }
        }
    }
    // the variables of each declared type, by name
    let mut users: HashMap<&str, Vec<String>> = HashMap::new();
    for (_, v, e) in c.variables().filter(|(_, v, _)| v.alias_of.is_none()) {
        if let Some(t) = e.body.attr("declaredType") {
            users.entry(t).or_default().push(quoted(&v.name));
        }
    }
    for d in root.child("TypeDefinitions").map(|l| l.children.as_slice()).unwrap_or_default() {
        let body = if c.fmi3 { Some(d) } else { d.children.first() };
        let (Some(n), Some(body)) = (d.attr("name"), body) else { continue };
        let name = format!("type {}", quoted(n));
        let attribute = |a: &str| body.attr_at(a).map(|a| (a.value.as_str(), a.at));
        let unit = attribute("unit").map(|(u, at)| {
            if !c.units.contains_key(u) {
                let users = users.get(n).map_or(String::new(), |u| format!(" (the unit of {})", u.join(", ")));
                c.problem(at, format!("{name}: unit {} is not among the UnitDefinitions{users}", quoted(u)));
            }
            u
        });
        if let Some((d, at)) = attribute("displayUnit") {
            display_unit(c, &name, unit, d, at);
        }
        let ty = if body.name.starts_with("Float") || body.name == "Real" { VarType::Float64 } else { VarType::Int64 };
        min_max(c, &name, ty, attribute("min"), attribute("max"));
        if ty.is_float() {
            nominal(c, &name, attribute("nominal"));
        }
    }
}
