//! Typed interfaces of the Open Simulation Platform Interface Specification
//! (OSP-IS 1.0.1): a model's variables grouped into physical quantities
//! (a Force of up to three axes, a LinearMechanicalPort of a Force and the
//! LinearVelocity that makes power with it, …) and written as
//! `<modelName>_OspModelDescription.xml`, which libcosim reads beside the
//! FMU to resolve a `VariableGroupConnection`.
//!
//! A model lists its groups once, in [`Interface::GROUPS`]; the unit of
//! each variable comes from the variable table. [`check_groups`] keeps the
//! rules OSP-IS states in words (the schema cannot): every variable exists
//! and is real, a leaf group's variables share one causality and one unit,
//! a port's two halves have opposite causalities, names are unique.

use crate::shared::{BaseUnit, Unit};
use crate::{units, Causality, Interface, Variable};
use serde::Serialize;
use std::collections::BTreeSet;

/// The OSP-IS group types the models use. The order is the schema's: the
/// `VariableGroups` element lists its children in this order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum GroupKind {
    Force,
    Torque,
    LinearVelocity,
    AngularVelocity,
    LinearDisplacement,
    AngularDisplacement,
    /// A Force and the LinearVelocity of the same point, opposite causality.
    LinearMechanicalPort,
    /// A Torque and the AngularVelocity of the same body, opposite causality.
    AngularMechanicalPort,
}

impl GroupKind {
    /// The element name in OspModelDescription.xml.
    pub fn element(self) -> &'static str {
        match self {
            GroupKind::Force => "Force",
            GroupKind::Torque => "Torque",
            GroupKind::LinearVelocity => "LinearVelocity",
            GroupKind::AngularVelocity => "AngularVelocity",
            GroupKind::LinearDisplacement => "LinearDisplacement",
            GroupKind::AngularDisplacement => "AngularDisplacement",
            GroupKind::LinearMechanicalPort => "LinearMechanicalPort",
            GroupKind::AngularMechanicalPort => "AngularMechanicalPort",
        }
    }

    /// The two halves of a port, in the schema's order; none for a leaf.
    fn halves(self) -> Option<(GroupKind, GroupKind)> {
        match self {
            GroupKind::LinearMechanicalPort => Some((GroupKind::Force, GroupKind::LinearVelocity)),
            GroupKind::AngularMechanicalPort => Some((GroupKind::Torque, GroupKind::AngularVelocity)),
            _ => None,
        }
    }
}

/// The axis of a vector component, in the model's frame (OSP-IS `axis`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    X,
    Y,
    Z,
}

/// One variable group: a leaf lists variables, a port lists its two halves.
#[derive(Debug, Clone, Copy)]
pub struct Group {
    pub kind: GroupKind,
    /// Unique within the model; connections name it.
    pub name: &'static str,
    pub variables: &'static [(&'static str, Axis)],
    pub halves: &'static [Group],
}

impl Group {
    pub const fn leaf(kind: GroupKind, name: &'static str, variables: &'static [(&'static str, Axis)]) -> Group {
        Group { kind, name, variables, halves: &[] }
    }

    pub const fn port(kind: GroupKind, name: &'static str, halves: &'static [Group]) -> Group {
        Group { kind, name, variables: &[], halves }
    }

    /// Every variable of the group, a port's halves one after the other:
    /// what libcosim pairs, position by position, in a group connection.
    pub fn leaf_variables(&self) -> Vec<&'static str> {
        let mut out: Vec<&'static str> = self.variables.iter().map(|(n, _)| *n).collect();
        for h in self.halves {
            out.extend(h.leaf_variables());
        }
        out
    }

    /// This group and every group inside it, outermost first.
    pub fn with_nested(&self) -> Vec<&Group> {
        let mut out = vec![self];
        for h in self.halves {
            out.extend(h.with_nested());
        }
        out
    }
}

fn find<M: Interface>(name: &str) -> Option<&'static Variable<M>> {
    M::VARIABLES.iter().find(|v| v.name == name)
}

/// A rule of OSP-IS that a model's groups break, naming the group.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroupError {
    #[error("variable group `{group}` is named twice")]
    NamedTwice { group: &'static str },
    #[error("{} `{group}` must have two halves", kind.element())]
    NotTwoHalves { kind: GroupKind, group: &'static str },
    #[error("{} `{group}` must hold a {} then a {}", kind.element(), first.element(), second.element())]
    Halves { kind: GroupKind, group: &'static str, first: GroupKind, second: GroupKind },
    #[error("the halves of {} `{group}` must have opposite causalities", kind.element())]
    SameCausality { kind: GroupKind, group: &'static str },
    #[error("{} `{group}` must hold one to three variables", kind.element())]
    VariableCount { kind: GroupKind, group: &'static str },
    #[error("group `{group}`: no variable `{variable}`")]
    NoVariable { group: &'static str, variable: &'static str },
    #[error("group `{group}`: `{variable}` must be a real input or output with a unit")]
    NotRealInputOrOutput { group: &'static str, variable: &'static str },
    #[error("group `{group}`: `{variable}` differs from the others in causality or unit")]
    Differs { group: &'static str, variable: &'static str },
}

/// The rules of OSP-IS that its schema does not check, for `M::GROUPS`.
pub fn check_groups<M: Interface>() -> Result<(), GroupError> {
    let mut names = BTreeSet::new();
    for top in M::GROUPS {
        for g in top.with_nested() {
            if !names.insert(g.name) {
                return Err(GroupError::NamedTwice { group: g.name });
            }
        }
        check_group::<M>(top)?;
    }
    Ok(())
}

/// The causality of a group's variables, checked.
fn check_group<M: Interface>(g: &Group) -> Result<Causality, GroupError> {
    let (kind, group) = (g.kind, g.name);
    match g.kind.halves() {
        Some((a, b)) => {
            let [first, second] = g.halves else {
                return Err(GroupError::NotTwoHalves { kind, group });
            };
            if (first.kind, second.kind) != (a, b) || !g.variables.is_empty() {
                return Err(GroupError::Halves { kind, group, first: a, second: b });
            }
            let (ca, cb) = (check_group::<M>(first)?, check_group::<M>(second)?);
            let opposite =
                matches!((ca, cb), (Causality::Input, Causality::Output) | (Causality::Output, Causality::Input));
            if !opposite {
                return Err(GroupError::SameCausality { kind, group });
            }
            Ok(ca)
        }
        None => {
            if g.variables.is_empty() || g.variables.len() > 3 || !g.halves.is_empty() {
                return Err(GroupError::VariableCount { kind, group });
            }
            let mut causality = None;
            let mut unit = None;
            for &(variable, _) in g.variables {
                let v = find::<M>(variable).ok_or(GroupError::NoVariable { group, variable })?;
                if !matches!(v.causality, Causality::Input | Causality::Output) || v.unit().is_none() {
                    return Err(GroupError::NotRealInputOrOutput { group, variable });
                }
                if causality.is_some_and(|c| c != v.causality) || unit.is_some_and(|u| Some(u) != v.unit()) {
                    return Err(GroupError::Differs { group, variable });
                }
                causality = Some(v.causality);
                unit = v.unit();
            }
            Ok(causality.expect("one variable at least"))
        }
    }
}

#[derive(Serialize)]
#[serde(rename = "OspModelDescription")]
struct Document {
    #[serde(rename = "@xmlns")]
    ns: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "UnitDefinitions")]
    units: Units,
    #[serde(rename = "VariableGroups")]
    groups: Groups,
}

#[derive(Serialize)]
struct Units {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Groups {
    #[serde(rename = "$value")]
    groups: Vec<Element>,
}

/// A group element, its tag the group's kind.
#[derive(Serialize)]
enum Element {
    Force(Body),
    Torque(Body),
    LinearVelocity(Body),
    AngularVelocity(Body),
    LinearDisplacement(Body),
    AngularDisplacement(Body),
    LinearMechanicalPort(Body),
    AngularMechanicalPort(Body),
}

#[derive(Serialize)]
struct Body {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Variable", skip_serializing_if = "Vec::is_empty")]
    variables: Vec<Member>,
    #[serde(rename = "$value", skip_serializing_if = "Vec::is_empty")]
    halves: Vec<Element>,
}

#[derive(Serialize)]
struct Member {
    #[serde(rename = "@ref")]
    name: &'static str,
    #[serde(rename = "@unit")]
    unit: &'static str,
    #[serde(rename = "@axis")]
    axis: &'static str,
}

fn element<M: Interface>(g: &Group) -> Element {
    let body = Body {
        name: g.name,
        variables: g
            .variables
            .iter()
            .map(|(name, axis)| Member {
                name,
                unit: find::<M>(name).and_then(|v| v.unit()).expect("checked by check_groups"),
                axis: match axis {
                    Axis::X => "x",
                    Axis::Y => "y",
                    Axis::Z => "z",
                },
            })
            .collect(),
        halves: g.halves.iter().map(element::<M>).collect(),
    };
    match g.kind {
        GroupKind::Force => Element::Force(body),
        GroupKind::Torque => Element::Torque(body),
        GroupKind::LinearVelocity => Element::LinearVelocity(body),
        GroupKind::AngularVelocity => Element::AngularVelocity(body),
        GroupKind::LinearDisplacement => Element::LinearDisplacement(body),
        GroupKind::AngularDisplacement => Element::AngularDisplacement(body),
        GroupKind::LinearMechanicalPort => Element::LinearMechanicalPort(body),
        GroupKind::AngularMechanicalPort => Element::AngularMechanicalPort(body),
    }
}

/// The namespace of OSP-IS 1.0.1 model descriptions.
pub const NAMESPACE: &str = "https://open-simulation-platform.com/OspModelDescription/1.0.1";

/// `<modelName>_OspModelDescription.xml` of model `M`: the units its groups
/// use, then the groups in the schema's order.
pub fn model_description_xml<M: Interface>() -> Result<String, crate::Error> {
    check_groups::<M>().map_err(|fault| crate::Error::Groups { model: M::INFO.model_name, fault })?;
    let used: BTreeSet<&'static str> =
        M::GROUPS.iter().flat_map(|g| g.leaf_variables()).filter_map(|n| find::<M>(n).and_then(|v| v.unit())).collect();
    let units = used
        .into_iter()
        .map(|name| {
            let b = units::base_unit(name).expect("checked by check_table");
            Unit { name, base: BaseUnit { kg: b.kg, m: b.m, s: b.s, rad: b.rad } }
        })
        .collect();
    let mut top: Vec<&Group> = M::GROUPS.iter().collect();
    top.sort_by_key(|g| g.kind); // stable: the model's order within a kind
    crate::xml_document(&Document {
        ns: NAMESPACE,
        version: "1.0",
        units: Units { units },
        groups: Groups { groups: top.into_iter().map(element::<M>).collect() },
    })
}

/// The file name libcosim looks for beside the FMU.
pub fn file_name<M: Interface>() -> String {
    format!("{}_OspModelDescription.xml", M::INFO.model_name)
}
