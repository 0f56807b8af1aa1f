//! `modelDescription.xml` for FMI 2.0 Co-Simulation (and Model Exchange for
//! a model with continuous states), written with serde and
//! quick-xml from the variable table.

use crate::shared::{self, default_experiment, deps_text, log_categories, real_text, unit_definitions};
use crate::shared::{DefaultExperiment, Entry, LogCategories, UnitDefinitions};
use crate::{check_table, guid, Access, Capabilities, Interface, Variable};
use serde::Serialize;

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
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    model_exchange: Option<InterfaceType>,
    #[serde(rename = "CoSimulation")]
    co_simulation: InterfaceType,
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

/// `<CoSimulation>` or `<ModelExchange>` (declared only by models with
/// continuous states; the same binary serves both): one attribute each of
/// their own, the rest shared.
#[derive(Serialize)]
struct InterfaceType {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    /// Co-Simulation only.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", skip_serializing_if = "Option::is_none")]
    variable_step: Option<bool>,
    /// Model Exchange only.
    #[serde(rename = "@completedIntegratorStepNotNeeded", skip_serializing_if = "Option::is_none")]
    completed_step_not_needed: Option<bool>,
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
struct ModelVariables {
    #[serde(rename = "ScalarVariable")]
    variables: Vec<ScalarVariable>,
}

#[derive(Serialize)]
struct ScalarVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@description")]
    description: String,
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
        #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
        min: Option<String>,
        #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
        max: Option<String>,
        #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
        start: Option<String>,
        #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
        nominal: Option<String>,
        /// For a state derivative: the 1-based index of its state.
        #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
        derivative: Option<usize>,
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
    #[serde(rename = "Derivatives", skip_serializing_if = "Option::is_none")]
    derivatives: Option<Unknowns>,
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

fn typed<M: Interface>(row: usize, v: &Variable<M>, start: &M) -> Typed {
    let with_start = v.has_start();
    match &v.access {
        Access::Real { unit, get, .. } => Typed::Real {
            unit: *unit,
            min: v.range.map(|r| real_text(r.0)),
            max: v.range.map(|r| real_text(r.1)),
            start: with_start.then(|| real_text(get(start))),
            nominal: crate::state_of_row::<M>(row).map(|i| real_text(M::STATES[i].nominal)),
            derivative: None,
        },
        Access::Integer { get, .. } => Typed::Integer { start: with_start.then(|| get(start)) },
        Access::Boolean { get, .. } => Typed::Boolean { start: with_start.then(|| get(start)) },
        Access::String { get, .. } => Typed::String { start: with_start.then(|| get(start)) },
    }
}

/// The complete `modelDescription.xml` text.
pub fn model_description_xml<M: Interface>(caps: Capabilities, generation_tool: &str) -> Result<String, crate::Error> {
    check_table::<M>()?;
    let info = M::INFO;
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
        model_exchange: (!M::STATES.is_empty()).then_some(InterfaceType {
            completed_step_not_needed: Some(true),
            ..interface(info.model_identifier, caps)
        }),
        co_simulation: InterfaceType { variable_step: Some(true), ..interface(info.model_identifier, caps) },
        unit_definitions: unit_definitions::<M>(),
        log_categories: log_categories(),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables { variables: model_variables::<M>() },
        model_structure: model_structure::<M>(),
    };
    crate::xml_document(&root)
}

/// The table's variables, then the derivatives: der(x) of STATES[i] has
/// index VARIABLES.len() + i + 1.
fn model_variables<M: Interface>() -> Vec<ScalarVariable> {
    let start = M::default();
    let mut variables: Vec<ScalarVariable> = M::VARIABLES
        .iter()
        .enumerate()
        .map(|(row, v)| ScalarVariable {
            name: v.name.to_string(),
            value_reference: v.value_reference,
            description: v.description.to_string(),
            causality: v.causality.as_str(),
            variability: v.variability.as_str(),
            initial: v.initial.map(|i| i.as_str()),
            typed: typed(row, v, &start),
        })
        .collect();
    for s in M::STATES {
        let (state_row, _) = s.state_variable::<M>().expect("checked by check_table");
        variables.push(ScalarVariable {
            name: s.derivative_name(),
            value_reference: s.derivative_vr,
            description: s.derivative_description(),
            causality: "local",
            variability: "continuous",
            initial: Some("calculated"),
            typed: Typed::Real {
                unit: s.derivative_unit::<M>(),
                min: None,
                max: None,
                start: None,
                nominal: None,
                derivative: Some(state_row + 1),
            },
        });
    }
    variables
}

/// Outputs, derivatives and initial unknowns with their dependencies (1-based
/// indices into the model variables: the table's, then the derivatives).
fn model_structure<M: Interface>() -> ModelStructure {
    let n = M::VARIABLES.len();
    let index = |e: Entry| match e {
        Entry::Row(row) => row + 1,
        Entry::Derivative(i) => n + i + 1,
    };
    let unknowns = |list: Vec<shared::Unknown>| {
        let unknowns: Vec<Unknown> = list
            .iter()
            .map(|u| Unknown { index: index(u.of), dependencies: deps_text(&u.deps, |e| index(e) as u64) })
            .collect();
        (!unknowns.is_empty()).then_some(Unknowns { unknowns })
    };
    let s = shared::structure::<M>();
    ModelStructure {
        outputs: unknowns(s.outputs),
        derivatives: unknowns(s.derivatives),
        initial_unknowns: unknowns(s.initial_unknowns),
    }
}

/// The attributes both interfaces share.
fn interface(model_identifier: &'static str, caps: Capabilities) -> InterfaceType {
    InterfaceType {
        model_identifier,
        variable_step: None,
        completed_step_not_needed: None,
        once_per_process: false,
        no_memory_functions: true,
        get_set_state: caps.can_get_and_set_fmu_state,
        serialize_state: caps.can_serialize_fmu_state,
        directional_derivative: false,
    }
}
