//! `ModelStructure` (FMI 2.0 section 2.2.8, FMI 3.0 section 2.4.8): every
//! output and every state derivative listed once, the initial unknowns
//! the standard names and no others, `dependencies` and
//! `dependenciesKind` of one length, a `derivative` attribute that names
//! a state (a continuous float). Indices and value references that name
//! no variable are the reader's refusals
//! ([`crate::read::description::read_all`]).

use super::{quoted, Context, Elements};
use crate::read::tree::{Node, Pos};
use crate::read::types::{Causality, Unknown, VarType, Variability, Variable};
use std::collections::{BTreeMap, BTreeSet};

pub(super) fn check(c: &mut Context<'_>) {
    let md = c.md;
    let fmi3 = c.fmi3;
    let (outputs, derivatives, initial) = if fmi3 {
        ("ModelStructure <Output>", "ModelStructure <ContinuousStateDerivative>", "ModelStructure <InitialUnknown>")
    } else {
        ("ModelStructure/Outputs", "ModelStructure/Derivatives", "ModelStructure/InitialUnknowns")
    };
    let expected: BTreeSet<usize> = c
        .variables()
        .filter(|(_, v, _)| v.alias_of.is_none() && v.causality == Causality::Output)
        .map(|(i, ..)| i)
        .collect();
    listed_once(c, &md.outputs, outputs, &expected, "an output");
    for u in &md.outputs {
        let i = c.original(u.variable);
        if !expected.contains(&i) {
            let v = &md.variables[i];
            let what = format!("causality=\"{}\"", v.causality.as_str());
            c.problem(u.at, format!("{outputs} names variable {}, which is no output ({what})", quoted(&v.name)));
        }
    }
    let states = state_derivatives(c);
    listed_once(c, &md.derivatives, derivatives, &states, "a state derivative (it has a derivative attribute)");
    for u in &md.derivatives {
        let i = c.original(u.variable);
        let v = &md.variables[i];
        if c.elements[i].is_some_and(|e| e.body.attr("derivative").is_none()) {
            let message = format!(
                "{derivatives} names variable {}, which has no derivative attribute (it is no state derivative)",
                quoted(&v.name)
            );
            c.problem(u.at, message);
        }
    }
    if fmi3 {
        event_indicators(c);
        clocked_states(c);
    }
    let expected = initial_unknowns(c);
    listed_once(c, &md.initial_unknowns, initial, &expected, "an initial unknown (an output, state or state derivative with initial=\"approx\" or \"calculated\", or a calculated parameter)");
    for u in &md.initial_unknowns {
        let i = c.original(u.variable);
        if !expected.contains(&i) {
            let message = format!(
                "{initial} names variable {}, which is no initial unknown (those are the outputs, state derivatives \
                 and states with initial=\"approx\" or \"calculated\", and the calculated parameters)",
                quoted(&md.variables[i].name)
            );
            c.problem(u.at, message);
        }
    }
    dependencies_kind(c);
}

/// Each of `expected` listed in `list` once.
fn listed_once(c: &mut Context<'_>, list: &[Unknown], section: &str, expected: &BTreeSet<usize>, what: &str) {
    let mut first: BTreeMap<usize, Pos> = BTreeMap::new();
    for u in list {
        let i = c.original(u.variable);
        match first.get(&i) {
            Some(at) => {
                let name = quoted(&c.md.variables[i].name);
                c.problem(u.at, format!("variable {name} is listed twice in {section} (first at {at})"));
            }
            None => {
                first.insert(i, u.at);
            }
        }
    }
    let missing: Vec<usize> = expected.iter().copied().filter(|i| !first.contains_key(i)).collect();
    for i in missing {
        let v = &c.md.variables[i];
        c.problem(v.at, format!("variable {}: {what}, not listed in {section}", quoted(&v.name)));
    }
}

/// The variable a `derivative` attribute names, by index: FMI 2.0's
/// index (from 1) into the variables, FMI 3.0's value reference; `None`
/// if it names none (the reader names FMI 2.0's fault).
fn state_of(c: &Context<'_>, e: Elements<'_>) -> Option<Result<usize, String>> {
    let text = e.body.attr("derivative")?;
    let found = if c.fmi3 {
        text.trim().parse::<u32>().ok().and_then(|vr| c.by_vr.get(&vr).copied())
    } else {
        text.trim().parse::<usize>().ok().and_then(|k| k.checked_sub(1)).filter(|k| *k < c.md.variables.len())
    };
    Some(found.ok_or_else(|| text.to_string()))
}

/// Whether a variable is a continuous float, as a state and its
/// derivative must be; else what it is.
fn not_continuous_float(c: &Context<'_>, v: &Variable) -> Option<String> {
    if !v.ty.is_float() {
        return Some(format!("of type {}", v.ty.name(c.fmi3)));
    }
    (v.variability != Variability::Continuous).then(|| format!("of variability=\"{}\"", v.variability.as_str()))
}

/// The variables with a derivative attribute; each names a state, a
/// continuous float, and is one itself.
fn state_derivatives(c: &mut Context<'_>) -> BTreeSet<usize> {
    let mut out = BTreeSet::new();
    let mut faults = Vec::new();
    for (i, v, e) in c.variables().filter(|(_, v, _)| v.alias_of.is_none()) {
        let Some(state) = state_of(c, e) else { continue };
        out.insert(i);
        let (name, at) = (quoted(&v.name), e.body.attr_at("derivative").map_or(e.own.at, |a| a.at));
        let floats = if c.fmi3 { "a continuous Float32 or Float64" } else { "a continuous Real" };
        if let Some(what) = not_continuous_float(c, v) {
            faults.push((
                at,
                format!("variable {name}: a derivative attribute, but it is {what}: a derivative is {floats}"),
            ));
        }
        match state {
            Err(text) if c.fmi3 => faults
                .push((at, format!("variable {name}: derivative=\"{text}\" names no variable (by value reference)"))),
            Err(_) => {}
            Ok(s) => {
                let state = &c.md.variables[s];
                if let Some(what) = not_continuous_float(c, state) {
                    let message = format!(
                        "variable {name}: derivative=\"{}\" names {}, which is {what}, no state: a state is {floats}",
                        e.body.attr("derivative").unwrap_or_default(),
                        quoted(&state.name)
                    );
                    faults.push((at, message));
                }
            }
        }
    }
    for (at, message) in faults {
        c.problem(at, message);
    }
    out
}

/// The initial a variable has: the one it gives, else the table's default.
fn initial_of<'n>(c: &Context<'_>, v: &Variable, own: &'n Node) -> Option<&'n str> {
    if let Some(i) = own.attr("initial") {
        return Some(i.trim());
    }
    super::variables::initials(c.fmi3, v.causality, v.variability).1
}

/// What the standard lists as initial unknowns: the outputs (FMI 3.0: not
/// clocked) and the listed state derivatives and their states with
/// initial approx or calculated, and the calculated parameters.
fn initial_unknowns(c: &Context<'_>) -> BTreeSet<usize> {
    let unknown = |i: usize| {
        let (v, e) = (&c.md.variables[i], c.elements[i]);
        e.is_some_and(|e| matches!(initial_of(c, v, e.own), Some("approx" | "calculated")))
    };
    let mut out: BTreeSet<usize> = c
        .variables()
        .filter(|(i, v, _)| {
            v.alias_of.is_none()
                && ((v.causality == Causality::Output && v.clocks.is_empty() && unknown(*i))
                    || v.causality == Causality::CalculatedParameter)
        })
        .map(|(i, ..)| i)
        .collect();
    for u in &c.md.derivatives {
        let d = c.original(u.variable);
        if unknown(d) {
            out.insert(d);
        }
        let state = c.elements[d].and_then(|e| state_of(c, e)).and_then(Result::ok);
        if let Some(s) = state.filter(|s| unknown(*s)) {
            out.insert(s);
        }
    }
    out
}

/// FMI 3.0's event indicators are continuous floats.
fn event_indicators(c: &mut Context<'_>) {
    for u in &c.md.event_indicators {
        let v = &c.md.variables[c.original(u.variable)];
        if let Some(what) = not_continuous_float(c, v) {
            let message = format!(
                "<EventIndicator> names variable {}, which is {what}: an event indicator is a continuous Float32 or \
                 Float64",
                quoted(&v.name)
            );
            c.problem(u.at, message);
        }
    }
}

/// FMI 3.0's clocked states: each a variable with clocks and a previous
/// value, not a Clock itself. (The reader keeps no `<ClockedState>`.)
fn clocked_states(c: &mut Context<'_>) {
    let Some(s) = c.root.child("ModelStructure") else { return };
    for u in s.children_named("ClockedState") {
        let Some(a) = u.attr_at("valueReference") else { continue };
        let found = a.value.trim().parse().ok().and_then(|vr: u32| c.by_vr.get(&vr).copied());
        let Some((v, e)) = found.and_then(|i| c.elements[i].map(|e| (&c.md.variables[i], e))) else {
            c.problem(a.at, format!("<ClockedState>: valueReference {} names no variable", a.value.trim()));
            continue;
        };
        let name = quoted(&v.name);
        let faults = [
            (v.clocks.is_empty(), "has no clocks"),
            (e.body.attr("previous").is_none(), "has no previous attribute"),
            (v.ty == VarType::Clock, "is a Clock"),
        ];
        for (_, why) in faults.iter().filter(|(bad, _)| *bad) {
            let message = format!(
                "<ClockedState> names variable {name}, which {why}: a clocked state is a clocked variable with a \
                 previous value"
            );
            c.problem(u.at, message);
        }
    }
}

/// `dependenciesKind` only with `dependencies`, one kind for each.
fn dependencies_kind(c: &mut Context<'_>) {
    let Some(s) = c.root.child("ModelStructure") else { return };
    let entries: Vec<&Node> = if c.fmi3 {
        s.children.iter().collect()
    } else {
        s.children.iter().flat_map(|sec| sec.children.iter()).collect()
    };
    for u in entries {
        let Some(kinds) = u.attr_at("dependenciesKind") else { continue };
        let element = format!("<{}>", u.name);
        match u.attr("dependencies") {
            None => c.problem(kinds.at, format!("{element}: dependenciesKind without dependencies")),
            Some(deps) => {
                let (n, k) = (deps.split_whitespace().count(), kinds.value.split_whitespace().count());
                if n != k {
                    let message = format!(
                        "{element}: dependencies lists {n} variable(s), dependenciesKind {k} kind(s): one kind for each \
                         dependency"
                    );
                    c.problem(kinds.at, message);
                }
            }
        }
    }
}
