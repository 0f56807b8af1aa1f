//! The validated document read into a [`ModelDescription`], for FMI 2.0
//! and 3.0, with the checks the schemas cannot make (names unique,
//! references that resolve), each refused at its line and column.

use super::tree::{Node, Pos};
use super::types::*;
use super::ReadError;
use std::collections::HashMap;

fn semantic<T>(at: Pos, message: impl Into<String>) -> Result<T, ReadError> {
    Err(ReadError::Rule { at, message: message.into() })
}

fn text(n: &Node, name: &str) -> String {
    n.attr(name).unwrap_or_default().to_string()
}

fn flag(n: &Node, name: &str) -> bool {
    matches!(n.attr(name).map(str::trim), Some("true" | "1"))
}

fn number(n: &Node, name: &str) -> Option<f64> {
    n.attr(name).and_then(|v| v.trim().parse().ok())
}

/// The validated root element read.
pub fn read(root: &Node) -> Result<ModelDescription, ReadError> {
    let fmi3 = root.attr("fmiVersion").is_some_and(|v| v.trim().starts_with('3'));
    let interface = |name: &str| {
        root.child(name).map(|i| InterfaceInfo {
            model_identifier: text(i, "modelIdentifier"),
            needs_execution_tool: flag(i, "needsExecutionTool"),
            can_be_instantiated_only_once_per_process: flag(i, "canBeInstantiatedOnlyOncePerProcess"),
            can_handle_variable_communication_step_size: flag(i, "canHandleVariableCommunicationStepSize"),
            can_get_and_set_fmu_state: flag(i, "canGetAndSetFMUstate") || flag(i, "canGetAndSetFMUState"),
            can_serialize_fmu_state: flag(i, "canSerializeFMUstate") || flag(i, "canSerializeFMUState"),
            has_event_mode: flag(i, "hasEventMode"),
            provides_intermediate_update: flag(i, "providesIntermediateUpdate"),
            needs_completed_integrator_step: if fmi3 {
                flag(i, "needsCompletedIntegratorStep")
            } else {
                !flag(i, "completedIntegratorStepNotNeeded")
            },
            fixed_internal_step_size: number(i, "fixedInternalStepSize"),
        })
    };
    let default_experiment = root.child("DefaultExperiment").map(|d| DefaultExperiment {
        start_time: number(d, "startTime"),
        stop_time: number(d, "stopTime"),
        tolerance: number(d, "tolerance"),
        step_size: number(d, "stepSize"),
    });
    let types = TypeDefinitions::read(root, fmi3);
    let variables = if fmi3 { variables3(root, &types)? } else { variables2(root, &types)? };
    let mut seen: HashMap<&str, &Variable> = HashMap::new();
    for v in &variables {
        if let Some(first) = seen.insert(&v.name, v) {
            return semantic(v.at, format!("a second variable named `{}` (the first is at {})", v.name, first.at));
        }
    }
    check_dimensions(&variables)?;
    let mut md = ModelDescription {
        fmi_version: text(root, "fmiVersion"),
        fmi3,
        model_name: text(root, "modelName"),
        description: text(root, "description"),
        generation_tool: text(root, "generationTool"),
        token: text(root, if fmi3 { "instantiationToken" } else { "guid" }),
        co_simulation: interface("CoSimulation"),
        model_exchange: interface("ModelExchange"),
        scheduled_execution: interface("ScheduledExecution"),
        default_experiment,
        variables,
        enumerations: types.enumerations,
        outputs: Vec::new(),
        derivatives: Vec::new(),
        initial_unknowns: Vec::new(),
        event_indicators: Vec::new(),
        number_of_event_indicators: if fmi3 {
            None
        } else {
            Some(root.attr("numberOfEventIndicators").and_then(|n| n.trim().parse().ok()).unwrap_or(0))
        },
    };
    if let Some(s) = root.child("ModelStructure") {
        if fmi3 {
            structure3(s, &mut md)?;
        } else {
            structure2(s, &mut md)?;
        }
    }
    Ok(md)
}

/// The declared types: each one's unit, and the enumerations' items.
struct TypeDefinitions {
    units: HashMap<String, String>,
    names: Vec<String>,
    enumerations: Vec<EnumerationType>,
}

impl TypeDefinitions {
    fn read(root: &Node, fmi3: bool) -> TypeDefinitions {
        let mut t = TypeDefinitions { units: HashMap::new(), names: Vec::new(), enumerations: Vec::new() };
        let Some(defs) = root.child("TypeDefinitions") else { return t };
        for d in &defs.children {
            // FMI 2.0: <SimpleType name><Real unit/></SimpleType>; FMI 3.0: <Float64Type name unit/>
            let (name, body) = if fmi3 { (d.attr("name"), Some(d)) } else { (d.attr("name"), d.children.first()) };
            let (Some(name), Some(body)) = (name, body) else { continue };
            t.names.push(name.to_string());
            if let Some(u) = body.attr("unit") {
                t.units.insert(name.to_string(), u.to_string());
            }
            if body.name == "Enumeration" || body.name == "EnumerationType" {
                let items = body
                    .children_named("Item")
                    .map(|i| (text(i, "name"), i.attr("value").and_then(|v| v.trim().parse().ok()).unwrap_or(0)))
                    .collect();
                t.enumerations.push(EnumerationType { name: name.to_string(), items });
            }
        }
        t
    }

    /// The declared type named on `at`, which must exist.
    fn check(&self, declared: Option<&str>, at: Pos) -> Result<(), ReadError> {
        match declared {
            Some(d) if !self.names.iter().any(|n| n == d) => {
                semantic(at, format!("declaredType `{d}` is not among the TypeDefinitions"))
            }
            _ => Ok(()),
        }
    }
}

fn causality(n: &Node) -> Causality {
    n.attr("causality").and_then(|c| Causality::parse(c.trim())).unwrap_or(Causality::Local)
}

/// The variability given, or the standard's default: continuous for
/// floats, discrete for every other type.
fn variability(n: &Node, ty: VarType) -> Variability {
    n.attr("variability").and_then(|v| Variability::parse(v.trim())).unwrap_or(if ty.is_float() {
        Variability::Continuous
    } else {
        Variability::Discrete
    })
}

fn variables2(root: &Node, types: &TypeDefinitions) -> Result<Vec<Variable>, ReadError> {
    let Some(list) = root.child("ModelVariables") else { return Ok(Vec::new()) };
    let scalars: Vec<&Node> = list.children_named("ScalarVariable").collect();
    let mut out = Vec::new();
    for sv in &scalars {
        let Some(body) = sv.children.iter().find(|c| c.name != "Annotations") else {
            return semantic(sv.at, "a ScalarVariable without its type element");
        };
        let ty = match body.name.as_str() {
            "Real" => VarType::Float64,
            "Integer" => VarType::Int32,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            other => return semantic(body.at, format!("<{other}> is no FMI 2.0 type")),
        };
        let declared = body.attr("declaredType").map(str::to_string);
        types.check(declared.as_deref(), body.at)?;
        let derivative = match body.attr("derivative") {
            None => None,
            Some(i) => {
                let index: usize = i.trim().parse().unwrap_or(0);
                let Some(of) = index.checked_sub(1).and_then(|k| scalars.get(k)) else {
                    return semantic(body.at, format!("derivative=\"{i}\" names no variable (1 to {})", scalars.len()));
                };
                of.attr("valueReference").and_then(|v| v.trim().parse().ok())
            }
        };
        let unit = body
            .attr("unit")
            .map(str::to_string)
            .or_else(|| declared.as_ref().and_then(|d| types.units.get(d).cloned()));
        out.push(Variable {
            name: text(sv, "name"),
            value_reference: sv.attr("valueReference").and_then(|v| v.trim().parse().ok()).unwrap_or(0),
            ty,
            causality: causality(sv),
            variability: variability(sv, ty),
            initial: sv.attr("initial").map(|s| s.trim().to_string()),
            description: text(sv, "description"),
            declared_type: declared,
            unit,
            start: body.attr("start").map(|s| vec![s.to_string()]).unwrap_or_default(),
            dimensions: Vec::new(),
            derivative,
            clocks: Vec::new(),
            alias_of: None,
            at: sv.at,
        });
    }
    Ok(out)
}

fn variables3(root: &Node, types: &TypeDefinitions) -> Result<Vec<Variable>, ReadError> {
    let Some(list) = root.child("ModelVariables") else { return Ok(Vec::new()) };
    let mut out = Vec::new();
    // after every variable, so that the indices of ModelStructure hold
    let mut aliases = Vec::new();
    for v in &list.children {
        let Some(ty) = VarType::from_fmi3(&v.name) else {
            return semantic(v.at, format!("<{}> is no FMI 3.0 variable type", v.name));
        };
        let declared = v.attr("declaredType").map(str::to_string);
        types.check(declared.as_deref(), v.at)?;
        let start = match ty {
            // one <Start value=""/> per element
            VarType::String | VarType::Binary => v.children_named("Start").map(|s| text(s, "value")).collect(),
            _ => v.attr("start").map(|s| s.split_whitespace().map(str::to_string).collect()).unwrap_or_default(),
        };
        let mut dimensions = Vec::new();
        for d in v.children_named("Dimension") {
            let number = |k: &str| d.attr(k).and_then(|x| x.trim().parse::<u64>().ok());
            match (number("start"), number("valueReference")) {
                (Some(n), None) => dimensions.push(Dimension::Fixed(n)),
                (None, Some(vr)) => dimensions.push(Dimension::Variable(vr as u32)),
                _ => return semantic(d.at, "a Dimension gives exactly one of `start` and `valueReference`"),
            }
        }
        let unit =
            v.attr("unit").map(str::to_string).or_else(|| declared.as_ref().and_then(|d| types.units.get(d).cloned()));
        out.push(Variable {
            name: text(v, "name"),
            value_reference: v.attr("valueReference").and_then(|x| x.trim().parse().ok()).unwrap_or(0),
            ty,
            causality: causality(v),
            variability: variability(v, ty),
            initial: v.attr("initial").map(|s| s.trim().to_string()),
            description: text(v, "description"),
            declared_type: declared,
            unit,
            start,
            dimensions,
            derivative: v.attr("derivative").and_then(|d| d.trim().parse().ok()),
            clocks: v
                .attr("clocks")
                .map(|c| c.split_whitespace().filter_map(|x| x.parse().ok()).collect())
                .unwrap_or_default(),
            alias_of: None,
            at: v.at,
        });
        aliases.extend(v.children_named("Alias").map(|a| (out.len() - 1, a)));
    }
    for (of, a) in aliases {
        let alias = Variable {
            name: text(a, "name"),
            description: text(a, "description"),
            alias_of: Some(of),
            at: a.at,
            ..out[of].clone()
        };
        out.push(alias);
    }
    Ok(out)
}

/// Each array's dimensions must name an integer variable (FMI 3.0).
fn check_dimensions(variables: &[Variable]) -> Result<(), ReadError> {
    for v in variables {
        for d in &v.dimensions {
            if let Dimension::Variable(vr) = d {
                let ok = variables.iter().any(|s| {
                    s.value_reference == *vr
                        && s.ty.is_integer()
                        && (s.causality == Causality::StructuralParameter || s.variability == Variability::Constant)
                });
                if !ok {
                    return semantic(
                        v.at,
                        format!(
                            "`{}`: a Dimension names valueReference {vr}, which is no integer structural \
                             parameter or constant",
                            v.name
                        ),
                    );
                }
            }
        }
    }
    Ok(())
}

/// FMI 2.0's `ModelStructure`: unknowns by index (from 1).
fn structure2(s: &Node, md: &mut ModelDescription) -> Result<(), ReadError> {
    let n = md.variables.len();
    let index = |at: Pos, i: &str| -> Result<usize, ReadError> {
        match i.trim().parse::<usize>() {
            Ok(k) if (1..=n).contains(&k) => Ok(k - 1),
            _ => semantic(at, format!("index {i} names no variable (1 to {n})")),
        }
    };
    let read = |section: &str| -> Result<Vec<Unknown>, ReadError> {
        let mut out = Vec::new();
        let Some(sec) = s.child(section) else { return Ok(out) };
        for u in sec.children_named("Unknown") {
            let at = u.attr_at("index").map_or(u.at, |a| a.at);
            let variable = index(at, u.attr("index").unwrap_or_default())?;
            let dependencies = match u.attr_at("dependencies") {
                None => None,
                Some(a) => Some(a.value.split_whitespace().map(|d| index(a.at, d)).collect::<Result<_, _>>()?),
            };
            out.push(Unknown { variable, dependencies });
        }
        Ok(out)
    };
    md.outputs = read("Outputs")?;
    md.derivatives = read("Derivatives")?;
    md.initial_unknowns = read("InitialUnknowns")?;
    Ok(())
}

/// FMI 3.0's `ModelStructure`: unknowns by value reference.
fn structure3(s: &Node, md: &mut ModelDescription) -> Result<(), ReadError> {
    let by_vr: HashMap<u32, usize> = md.variables.iter().enumerate().map(|(i, v)| (v.value_reference, i)).collect();
    let find = |at: Pos, vr: &str| -> Result<usize, ReadError> {
        vr.trim()
            .parse::<u32>()
            .ok()
            .and_then(|vr| by_vr.get(&vr).copied())
            .map_or_else(|| semantic(at, format!("valueReference {vr} names no variable")), Ok)
    };
    for u in &s.children {
        let at = u.attr_at("valueReference").map_or(u.at, |a| a.at);
        let variable = find(at, u.attr("valueReference").unwrap_or_default())?;
        let dependencies = match u.attr_at("dependencies") {
            None => None,
            Some(a) => Some(a.value.split_whitespace().map(|d| find(a.at, d)).collect::<Result<_, _>>()?),
        };
        let unknown = Unknown { variable, dependencies };
        match u.name.as_str() {
            "Output" => md.outputs.push(unknown),
            "ContinuousStateDerivative" => md.derivatives.push(unknown),
            "InitialUnknown" => md.initial_unknowns.push(unknown),
            "EventIndicator" => md.event_indicators.push(unknown),
            _ => {}
        }
    }
    Ok(())
}
