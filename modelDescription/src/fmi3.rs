//! `modelDescription.xml` for FMI 3.0 Co-Simulation (and Model Exchange for
//! a model with continuous states), written with serde and quick-xml from
//! the same table as FMI 2.0: the same names, value references, units and
//! start values, so a system wired by name works with either.
//!
//! What differs from FMI 2.0: `instantiationToken` (the same GUID), typed
//! elements (`Float64`, `Int32`, `Boolean`, `String` with a `Start`
//! child), the independent variable `time` (value reference 0), and
//! `ModelStructure` naming variables by value reference.
//!
//! Units and nominal values reach the variables through `TypeDefinitions`
//! (`declaredType`), which FMI 3.0 allows for every Float64 attribute: the
//! `fmi-schema` 0.8 reader of rust-fmi refuses `unit` and `nominal` written
//! on a `Float64` variable itself, and a type per quantity reads well.

use crate::shared::{self, default_experiment, deps_text, log_categories, real_text, unit_definitions};
use crate::shared::{DefaultExperiment, Entry, LogCategories, UnitDefinitions};
use crate::Capabilities;
use crate::TIME_VALUE_REFERENCE;
use crate::{check_table, guid, state_of_row, Access, Interface, Variable};
use serde::Serialize;

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Root {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    instantiation_token: String,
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
    #[serde(rename = "ModelExchange", skip_serializing_if = "Option::is_none")]
    model_exchange: Option<InterfaceType>,
    #[serde(rename = "CoSimulation")]
    co_simulation: InterfaceType,
    #[serde(rename = "UnitDefinitions")]
    unit_definitions: UnitDefinitions,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    type_definitions: Option<TypeDefinitions>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    model_variables: ModelVariables,
    #[serde(rename = "ModelStructure")]
    model_structure: ModelStructure,
}

/// `<ModelExchange>` (declared only by models with continuous states) or
/// `<CoSimulation>`: the shared attributes, then each one's own.
#[derive(Serialize)]
struct InterfaceType {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    /// Model Exchange only.
    #[serde(rename = "@needsCompletedIntegratorStep", skip_serializing_if = "Option::is_none")]
    needs_completed_step: Option<bool>,
    /// Co-Simulation only.
    #[serde(rename = "@canHandleVariableCommunicationStepSize", skip_serializing_if = "Option::is_none")]
    variable_step: Option<bool>,
    /// Co-Simulation only.
    #[serde(rename = "@hasEventMode", skip_serializing_if = "Option::is_none")]
    has_event_mode: Option<bool>,
}

#[derive(Serialize)]
struct TypeDefinitions {
    #[serde(rename = "Float64Type")]
    types: Vec<Float64Type>,
}

#[derive(Serialize, Clone, PartialEq)]
struct Float64Type {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@quantity")]
    quantity: &'static str,
    #[serde(rename = "@unit")]
    unit: &'static str,
    #[serde(rename = "@nominal", skip_serializing_if = "Option::is_none")]
    nominal: Option<String>,
}

/// The Float64 types: one per quantity, plus one per (quantity, nominal)
/// of the continuous states (`LengthState` for positions with nominal 10).
struct Types(Vec<Float64Type>);

impl Types {
    /// The name of the type for `unit` (and a state's `nominal`), made on
    /// first use.
    fn declared(&mut self, unit: Option<&'static str>, nominal: Option<f64>) -> Option<String> {
        let unit = unit?;
        let quantity = crate::units::quantity(unit).expect("checked by check_table");
        let nominal = nominal.map(real_text);
        if let Some(t) = self.0.iter().find(|t| t.unit == unit && t.nominal == nominal) {
            return Some(t.name.clone());
        }
        let base = if nominal.is_some() { format!("{quantity}State") } else { quantity.to_string() };
        let free = |n: &String| !self.0.iter().any(|t| &t.name == n);
        let name = std::iter::once(base.clone())
            .chain((2..).map(|k| format!("{base}{k}")))
            .find(free)
            .expect("an unbounded sequence has a free name");
        self.0.push(Float64Type { name: name.clone(), quantity, unit, nominal });
        Some(name)
    }
}

#[derive(Serialize)]
struct ModelVariables {
    #[serde(rename = "$value")]
    variables: Vec<Var>,
}

/// The element name is the FMI 3.0 type.
#[derive(Serialize)]
enum Var {
    Float64(Scalar),
    Int32(Scalar),
    Boolean(Scalar),
    String(Scalar),
}

#[derive(Serialize)]
struct Scalar {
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
    /// Unit, quantity and nominal, through `TypeDefinitions`.
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    declared_type: Option<String>,
    /// For a state derivative: the value reference of its state.
    #[serde(rename = "@derivative", skip_serializing_if = "Option::is_none")]
    derivative: Option<u32>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    /// Strings carry their start value as a child element.
    #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
    start_element: Option<StartValue>,
}

#[derive(Serialize)]
struct StartValue {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Serialize)]
struct ModelStructure {
    #[serde(rename = "Output")]
    outputs: Vec<Unknown>,
    #[serde(rename = "ContinuousStateDerivative")]
    derivatives: Vec<Unknown>,
    #[serde(rename = "InitialUnknown")]
    initial_unknowns: Vec<Unknown>,
}

#[derive(Serialize)]
struct Unknown {
    #[serde(rename = "@valueReference")]
    value_reference: u32,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
}

fn scalar<M: Interface>(row: usize, v: &Variable<M>, start: &M, types: &mut Types) -> Var {
    let with_start = v.has_start();
    let nominal = state_of_row::<M>(row).map(|i| M::STATES[i].nominal);
    let mut s = Scalar {
        name: v.name.to_string(),
        value_reference: v.value_reference,
        description: v.description.to_string(),
        causality: v.causality.as_str(),
        variability: v.variability.as_str(),
        initial: v.initial.map(|i| i.as_str()),
        declared_type: types.declared(v.unit(), nominal),
        derivative: None,
        min: v.range.map(|r| real_text(r.0)),
        max: v.range.map(|r| real_text(r.1)),
        start: None,
        start_element: None,
    };
    match &v.access {
        Access::Real { get, .. } => {
            s.start = with_start.then(|| real_text(get(start)));
            Var::Float64(s)
        }
        Access::Integer { get, .. } => {
            s.start = with_start.then(|| get(start).to_string());
            Var::Int32(s)
        }
        Access::Boolean { get, .. } => {
            s.start = with_start.then(|| get(start).to_string());
            Var::Boolean(s)
        }
        Access::String { get, .. } => {
            s.start_element = with_start.then(|| StartValue { value: get(start) });
            Var::String(s)
        }
    }
}

/// The complete FMI 3.0 `modelDescription.xml` text.
pub fn model_description_xml<M: Interface>(caps: Capabilities, generation_tool: &str) -> Result<String, crate::Error> {
    check_table::<M>()?;
    let info = M::INFO;
    let mut types = Types(Vec::new());
    let variables = model_variables::<M>(&mut types);
    let root = Root {
        fmi_version: "3.0",
        model_name: info.model_name,
        instantiation_token: guid::<M>(),
        description: info.description,
        author: info.author,
        version: info.version,
        generation_tool: generation_tool.to_string(),
        naming: "flat",
        model_exchange: (!M::STATES.is_empty())
            .then_some(InterfaceType { needs_completed_step: Some(false), ..interface(info.model_identifier, caps) }),
        co_simulation: InterfaceType {
            variable_step: Some(true),
            has_event_mode: Some(false),
            ..interface(info.model_identifier, caps)
        },
        unit_definitions: unit_definitions::<M>(),
        type_definitions: (!types.0.is_empty()).then_some(TypeDefinitions { types: types.0 }),
        log_categories: log_categories(),
        default_experiment: default_experiment::<M>(),
        model_variables: ModelVariables { variables },
        model_structure: model_structure::<M>(),
    };
    crate::xml_document(&root)
}

/// `time`, the table's variables, then the derivatives; the declared
/// types they use collected in `types`.
fn model_variables<M: Interface>(types: &mut Types) -> Vec<Var> {
    let start = M::default();
    let time = Scalar {
        name: "time".into(),
        value_reference: TIME_VALUE_REFERENCE,
        description: "Simulation time".into(),
        causality: "independent",
        variability: "continuous",
        initial: None,
        declared_type: None,
        derivative: None,
        min: None,
        max: None,
        start: None,
        start_element: None,
    };
    let mut variables = vec![Var::Float64(time)];
    variables.extend(M::VARIABLES.iter().enumerate().map(|(row, v)| scalar(row, v, &start, types)));
    for s in M::STATES {
        let (_, state) = s.state_variable::<M>().expect("checked by check_table");
        variables.push(Var::Float64(Scalar {
            name: s.derivative_name(),
            value_reference: s.derivative_vr,
            description: s.derivative_description(),
            causality: "local",
            variability: "continuous",
            initial: Some("calculated"),
            declared_type: types.declared(s.derivative_unit::<M>(), None),
            derivative: Some(state.value_reference),
            min: None,
            max: None,
            start: None,
            start_element: None,
        }));
    }
    variables
}

/// Outputs, derivatives and initial unknowns with their dependencies (by
/// value reference).
fn model_structure<M: Interface>() -> ModelStructure {
    let vr = |e: Entry| match e {
        Entry::Row(row) => M::VARIABLES[row].value_reference,
        Entry::Derivative(i) => M::STATES[i].derivative_vr,
    };
    let unknowns = |list: Vec<shared::Unknown>| {
        list.iter()
            .map(|u| Unknown { value_reference: vr(u.of), dependencies: deps_text(&u.deps, |e| u64::from(vr(e))) })
            .collect()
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
        once_per_process: false,
        get_set_state: caps.can_get_and_set_fmu_state,
        serialize_state: caps.can_serialize_fmu_state,
        needs_completed_step: None,
        variable_step: None,
        has_event_mode: None,
    }
}
