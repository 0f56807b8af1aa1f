//! `modelDescription.xml` for FMI 2.0 Co-Simulation, written with serde and
//! quick-xml from the variable table.

use crate::{
    check_table, guid, units, Access, Deps, Interface, TableError, Variable, LOG_CATEGORIES,
};
use serde::Serialize;
use std::collections::BTreeSet;

/// What the FMI layer can do; the XML declares it and the layer keeps it.
#[derive(Debug, Clone, Copy)]
pub struct Capabilities {
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
}

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Root {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@author")]
    author: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: String,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: CoSimulation,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

#[derive(Serialize)]
struct CoSimulation {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "is_zero")]
    kg: i8,
    #[serde(rename = "@m", skip_serializing_if = "is_zero")]
    m: i8,
    #[serde(rename = "@s", skip_serializing_if = "is_zero")]
    s: i8,
    #[serde(rename = "@rad", skip_serializing_if = "is_zero")]
    rad: i8,
}

fn is_zero(x: &i8) -> bool {
    *x == 0
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
    #[serde(rename = "@stepSize")]
    step_size: f64,
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
    initial: Option<&'static str>,
    #[serde(rename = "$value")]
    typed: Typed,
}

#[derive(Serialize)]
enum Typed {
    Real {
        #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
        unit: Option<&'static str>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
    Integer {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<i32>,
    },
    Boolean {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<bool>,
    },
    String {
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
    },
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Outputs", skip_serializing_if = "Option::is_none")]
    outputs: Option<Unknowns>,
    #[serde(rename = "InitialUnknowns", skip_serializing_if = "Option::is_none")]
    initial_unknowns: Option<Unknowns>,
}

#[derive(Serialize)]
struct Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

/// Real start values are written in Rust's shortest round-trip form, so the
/// XML and the binary hold the same double.
fn real_text(x: f64) -> String {
    format!("{x:?}")
}

fn typed<M: Interface>(v: &Variable<M>, start: &M) -> Typed {
    let with_start = v.has_start();
    match &v.access {
        Access::Real { unit, get, .. } => Typed::Real {
            unit: *unit,
            start: with_start.then(|| real_text(get(start))),
        },
        Access::Integer { get, .. } => Typed::Integer { start: with_start.then(|| get(start)) },
        Access::Boolean { get, .. } => Typed::Boolean { start: with_start.then(|| get(start)) },
        Access::String { get, .. } => Typed::String { start: with_start.then(|| get(start)) },
    }
}

/// 1-based index of a variable in `ModelVariables`, as `ModelStructure` wants.
fn index_of<M: Interface>(name: &str) -> usize {
    M::VARIABLES.iter().position(|v| v.name == name).expect("checked by check_table") + 1
}

fn deps_text<M: Interface>(deps: Deps) -> Option<String> {
    match deps {
        Deps::All => None,
        Deps::On(list) => {
            let mut idx: Vec<usize> = list.iter().map(|n| index_of::<M>(n)).collect();
            idx.sort_unstable();
            Some(idx.iter().map(usize::to_string).collect::<Vec<_>>().join(" "))
        }
    }
}

/// The complete `modelDescription.xml` text.
pub fn model_description_xml<M: Interface>(
    caps: Capabilities,
    generation_tool: &str,
) -> Result<String, TableError> {
    check_table::<M>()?;
    let info = M::INFO;
    let start = M::default();
    let vars = M::VARIABLES;

    let used_units: BTreeSet<&'static str> = vars.iter().filter_map(|v| v.unit()).collect();
    let unit_definitions = UnitDefinitions {
        units: used_units
            .into_iter()
            .map(|name| {
                let b = units::base_unit(name).expect("checked by check_table");
                Unit { name, base: BaseUnit { kg: b.kg, m: b.m, s: b.s, rad: b.rad } }
            })
            .collect(),
    };

    let variables = vars
        .iter()
        .map(|v| ScalarVariable {
            name: v.name,
            value_reference: v.value_reference,
            description: v.description,
            causality: v.causality.as_str(),
            variability: v.variability.as_str(),
            initial: v.initial.map(|i| i.as_str()),
            typed: typed(v, &start),
        })
        .collect();

    let outputs: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == crate::Causality::Output)
        .map(|(i, v)| Unknown { index: i + 1, dependencies: deps_text::<M>(v.output_deps) })
        .collect();
    let initial_unknowns: Vec<Unknown> = vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_initial_unknown())
        .map(|(i, v)| Unknown { index: i + 1, dependencies: deps_text::<M>(v.initial_deps) })
        .collect();

    let root = Root {
        fmi_version: "2.0",
        model_name: info.model_name,
        guid: guid::<M>(),
        description: info.description,
        author: info.author,
        version: info.version,
        generation_tool: generation_tool.to_string(),
        naming: "flat",
        event_indicators: 0,
        co_simulation: CoSimulation {
            model_identifier: info.model_identifier,
            variable_step: true,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: caps.can_get_and_set_fmu_state,
            serialize_state: caps.can_serialize_fmu_state,
            directional_derivative: false,
        },
        unit_definitions,
        log_categories: LogCategories {
            categories: LOG_CATEGORIES
                .iter()
                .map(|(name, description)| Category { name, description })
                .collect(),
        },
        default_experiment: DefaultExperiment {
            start_time: info.default_experiment.start_time,
            stop_time: info.default_experiment.stop_time,
            step_size: info.default_experiment.step_size,
        },
        model_variables: ModelVariables { variables },
        model_structure: ModelStructure {
            outputs: (!outputs.is_empty()).then_some(Unknowns { unknowns: outputs }),
            initial_unknowns: (!initial_unknowns.is_empty())
                .then_some(Unknowns { unknowns: initial_unknowns }),
        },
    };

    crate::xml_document(&root).map_err(TableError)
}
