//! Elements that FMI 2.0 and FMI 3.0 model descriptions write alike: unit
//! definitions, log categories, the default experiment, number formatting,
//! and `ModelStructure` before each standard names its variables.

use crate::{state_of_row, units, Causality, Deps, Interface, LOG_CATEGORIES};
use serde::Serialize;
use std::collections::BTreeSet;

#[derive(Serialize)]
pub(crate) struct UnitDefinitions {
    #[serde(rename = "Unit")]
    pub(crate) units: Vec<Unit>,
}

#[derive(Serialize)]
pub(crate) struct Unit {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "BaseUnit")]
    pub(crate) base: BaseUnit,
}

#[derive(Serialize)]
pub(crate) struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    pub(crate) kg: i8,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    pub(crate) m: i8,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    pub(crate) s: i8,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    pub(crate) rad: i8,
}

fn is_zero(x: &i8) -> bool {
    *x == 0
}

#[derive(Serialize)]
pub(crate) struct LogCategories {
    #[serde(rename = "Category")]
    pub(crate) categories: Vec<Category>,
}

#[derive(Serialize)]
pub(crate) struct Category {
    #[serde(rename = "@name")]
    pub(crate) name: &'static str,
    #[serde(rename = "@description")]
    pub(crate) description: &'static str,
}

#[derive(Serialize)]
pub(crate) struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    pub(crate) start_time: f64,
    #[serde(rename = "@stopTime")]
    pub(crate) stop_time: f64,
    #[serde(rename = "@stepSize")]
    pub(crate) step_size: f64,
}

/// Real start values are written in Rust's shortest round-trip form, so the
/// XML and the binary hold the same double.
pub(crate) fn real_text(x: f64) -> String {
    format!("{x:?}")
}

/// Units of every variable (and of the generated state derivatives).
pub(crate) fn unit_definitions<M: Interface>() -> UnitDefinitions {
    let used: BTreeSet<&'static str> = M::VARIABLES
        .iter()
        .filter_map(|v| v.unit())
        .chain(M::STATES.iter().filter_map(|s| s.derivative_unit::<M>()))
        .collect();
    UnitDefinitions {
        units: used
            .into_iter()
            .map(|name| {
                let b = units::base_unit(name).expect("checked by check_table");
                Unit { name, base: BaseUnit { kg: b.kg, m: b.m, s: b.s, rad: b.rad } }
            })
            .collect(),
    }
}

pub(crate) fn log_categories() -> LogCategories {
    LogCategories {
        categories: LOG_CATEGORIES.iter().map(|(name, description)| Category { name, description }).collect(),
    }
}

pub(crate) fn default_experiment<M: Interface>() -> DefaultExperiment {
    let d = M::INFO.default_experiment;
    DefaultExperiment { start_time: d.start_time, stop_time: d.stop_time, step_size: d.step_size }
}

/// A variable as `ModelStructure` names it: a row of the table, or the
/// derivative of `STATES[i]`. FMI 2.0 writes its index in
/// `ModelVariables`, FMI 3.0 its value reference.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Entry {
    Row(usize),
    Derivative(usize),
}

/// One unknown of `ModelStructure`, and what it depends on (`None`: every
/// known).
pub(crate) struct Unknown {
    pub(crate) of: Entry,
    pub(crate) deps: Option<Vec<Entry>>,
}

/// `ModelStructure`, the same for both standards: the outputs, the state
/// derivatives and the initial unknowns.
pub(crate) struct Structure {
    pub(crate) outputs: Vec<Unknown>,
    pub(crate) derivatives: Vec<Unknown>,
    pub(crate) initial_unknowns: Vec<Unknown>,
}

/// The unknowns of `M` with their dependencies. An output that is a
/// continuous state depends on itself too (a known of the outputs and
/// derivatives); the derivatives depend on every known.
pub(crate) fn structure<M: Interface>() -> Structure {
    let vars = M::VARIABLES;
    let row_of = |name: &str| vars.iter().position(|v| v.name == name).expect("checked by check_table");
    let deps = |deps: Deps, own: Option<usize>| match deps {
        Deps::All => None,
        Deps::On(list) => Some(list.iter().map(|n| row_of(n)).chain(own).map(Entry::Row).collect()),
    };
    let derivative = |i: usize| Unknown { of: Entry::Derivative(i), deps: None };
    let outputs = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(row, v)| Unknown { of: Entry::Row(row), deps: deps(v.output_deps, state_of_row::<M>(row).map(|_| row)) })
        .collect();
    let initial_unknowns = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_initial_unknown())
        .map(|(row, v)| Unknown { of: Entry::Row(row), deps: deps(v.initial_deps, None) })
        .chain((0..M::STATES.len()).map(derivative))
        .collect();
    Structure { outputs, derivatives: (0..M::STATES.len()).map(derivative).collect(), initial_unknowns }
}

/// `dependencies` as a standard writes them: the entries' `id`s, ascending.
pub(crate) fn deps_text(deps: &Option<Vec<Entry>>, id: impl Fn(Entry) -> u64) -> Option<String> {
    deps.as_ref().map(|list| {
        let mut ids: Vec<u64> = list.iter().map(|e| id(*e)).collect();
        ids.sort_unstable();
        ids.iter().map(u64::to_string).collect::<Vec<_>>().join(" ")
    })
}
