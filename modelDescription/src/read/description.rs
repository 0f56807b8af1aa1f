//! The validated document read into a [`ModelDescription`], for FMI 2.0
//! and 3.0, with the checks the schemas cannot make (names unique,
//! references that resolve), each refused at its line and column.
//! [`read`] refuses the first fault; [`read_all`] reads on past each one
//! and lists them all (`gannet-master validate`).

use super::tree::{Node, Pos};
use super::types::*;
use super::ReadError;
use std::collections::{HashMap, HashSet};

/// The rules broken so far, in the order the reader met them.
type Faults = Vec<ReadError>;

fn semantic(faults: &mut Faults, at: Pos, message: impl Into<String>) {
    faults.push(ReadError::Rule { at, message: message.into() });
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

/// `[A-Za-z_][A-Za-z0-9_]*`: what the standards make a `modelIdentifier`
/// (the name of the binary, and the prefix of its functions), so that it
/// names a file in its platform folder and nothing outside.
pub fn is_c_identifier(s: &str) -> bool {
    let mut bytes = s.bytes();
    bytes.next().is_some_and(|b| b.is_ascii_alphabetic() || b == b'_')
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

/// `s` in backquotes for a message: control characters escaped (a NUL is
/// `\0`), and cut after 80 characters (the length given).
pub fn shown(s: &str) -> String {
    const MAX: usize = 80;
    let cut = s.char_indices().nth(MAX).map_or(s.len(), |(i, _)| i);
    let mut out = String::from("`");
    for c in s[..cut].chars() {
        if c.is_control() {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out.push('`');
    if cut < s.len() {
        out.push_str(&format!("… ({} bytes)", s.len()));
    }
    out
}

/// Every interface's `modelIdentifier` a C identifier ([`is_c_identifier`]),
/// or the refusal at its place.
pub fn check_model_identifiers(root: &Node) -> Result<(), ReadError> {
    let interfaces = ["CoSimulation", "ModelExchange", "ScheduledExecution"];
    // the first in the document
    for i in root.children.iter().filter(|c| interfaces.contains(&c.name.as_str())) {
        let (value, at) = i.attr_at("modelIdentifier").map_or(("", i.at), |a| (a.value.as_str(), a.at));
        if !is_c_identifier(value) {
            let why = "is not a C identifier (a letter or _, then letters, digits and _): it would name a binary \
                       outside its platform folder";
            let message = format!("<{}> modelIdentifier {} {why}", i.name, shown(value));
            return Err(ReadError::Rule { at, message });
        }
    }
    Ok(())
}

/// The validated root element read; the first rule it breaks refused.
pub fn read(root: &Node) -> Result<ModelDescription, ReadError> {
    check_model_identifiers(root)?;
    let (md, faults) = read_all(root);
    match faults.into_iter().next() {
        Some(first) => Err(first),
        None => Ok(md),
    }
}

/// The validated root element read as far as it goes, with every rule it
/// breaks (each a [`ReadError::Rule`], in document order within each
/// check): a variable or entry at fault is read without the part that is
/// wrong (an unknown index left out, a derivative that names no variable
/// read as none).
pub fn read_all(root: &Node) -> (ModelDescription, Vec<ReadError>) {
    let mut faults = Faults::new();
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
    let f = &mut faults;
    let variables = if fmi3 { variables3(root, &types, f) } else { variables2(root, &types, f) };
    let mut seen: HashMap<&str, &Variable> = HashMap::new();
    for v in &variables {
        if let Some(first) = seen.get(v.name.as_str()) {
            let message = format!("a second variable named {} (the first is at {})", shown(&v.name), first.at);
            semantic(f, v.at, message);
        } else {
            seen.insert(&v.name, v);
        }
    }
    check_dimensions(&variables, f);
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
            structure3(s, &mut md, &mut faults);
        } else {
            structure2(s, &mut md, &mut faults);
        }
    }
    (md, faults)
}

/// The declared types: each one's unit, and the enumerations' items.
struct TypeDefinitions {
    units: HashMap<String, String>,
    names: HashSet<String>,
    enumerations: Vec<EnumerationType>,
}

impl TypeDefinitions {
    fn read(root: &Node, fmi3: bool) -> TypeDefinitions {
        let mut t = TypeDefinitions { units: HashMap::new(), names: HashSet::new(), enumerations: Vec::new() };
        let Some(defs) = root.child("TypeDefinitions") else { return t };
        for d in &defs.children {
            // FMI 2.0: <SimpleType name><Real unit/></SimpleType>; FMI 3.0: <Float64Type name unit/>
            let (name, body) = if fmi3 { (d.attr("name"), Some(d)) } else { (d.attr("name"), d.children.first()) };
            let (Some(name), Some(body)) = (name, body) else { continue };
            t.names.insert(name.to_string());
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
    fn check(&self, declared: Option<&str>, at: Pos, faults: &mut Faults) {
        if let Some(d) = declared.filter(|d| !self.names.contains(*d)) {
            semantic(faults, at, format!("declaredType {} is not among the TypeDefinitions", shown(d)));
        }
    }
}

fn causality(n: &Node) -> Causality {
    n.attr("causality").and_then(|c| Causality::parse(c.trim())).unwrap_or(Causality::Local)
}

/// The variability given, or [`default_variability`].
fn variability(n: &Node, ty: VarType, causality: Causality, fmi3: bool) -> Variability {
    n.attr("variability")
        .and_then(|v| Variability::parse(v.trim()))
        .unwrap_or_else(|| default_variability(fmi3, ty, causality))
}

/// The variability of a variable that gives none: FMI 3.0's default,
/// fixed for the parameters (structural and calculated too), continuous
/// for the other floats, discrete for every other type. FMI 2.0's is
/// continuous whatever the type, which only a Real may be: its other types
/// are read as discrete (`gannet-master validate` names the fault).
pub(crate) fn default_variability(fmi3: bool, ty: VarType, causality: Causality) -> Variability {
    let parameter =
        matches!(causality, Causality::Parameter | Causality::CalculatedParameter | Causality::StructuralParameter);
    if fmi3 && parameter {
        Variability::Fixed
    } else if ty.is_float() {
        Variability::Continuous
    } else {
        Variability::Discrete
    }
}

/// FMI 2.0's variables. A ScalarVariable without a type element (which
/// the schema refuses) is left out.
fn variables2(root: &Node, types: &TypeDefinitions, faults: &mut Faults) -> Vec<Variable> {
    let Some(list) = root.child("ModelVariables") else { return Vec::new() };
    let scalars: Vec<&Node> = list.children_named("ScalarVariable").collect();
    let mut out = Vec::new();
    for sv in &scalars {
        let Some(body) = sv.children.iter().find(|c| c.name != "Annotations") else {
            semantic(faults, sv.at, "a ScalarVariable without its type element");
            continue;
        };
        let ty = match body.name.as_str() {
            "Real" => VarType::Float64,
            "Integer" => VarType::Int32,
            "Boolean" => VarType::Boolean,
            "String" => VarType::String,
            "Enumeration" => VarType::Enumeration,
            other => {
                semantic(faults, body.at, format!("<{other}> is no FMI 2.0 type"));
                continue;
            }
        };
        let declared = body.attr("declaredType").map(str::to_string);
        types.check(declared.as_deref(), body.at, faults);
        let derivative = match body.attr("derivative") {
            None => None,
            Some(i) => {
                let index: usize = i.trim().parse().unwrap_or(0);
                match index.checked_sub(1).and_then(|k| scalars.get(k)) {
                    Some(of) => of.attr("valueReference").and_then(|v| v.trim().parse().ok()),
                    None => {
                        let n = scalars.len();
                        semantic(faults, body.at, format!("derivative=\"{i}\" names no variable (1 to {n})"));
                        None
                    }
                }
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
            variability: variability(sv, ty, causality(sv), false),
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
    out
}

/// FMI 3.0's variables, then their aliases. An element of no variable
/// type (which the schema refuses) is left out, and so is a Dimension
/// that gives neither or both of its attributes.
fn variables3(root: &Node, types: &TypeDefinitions, faults: &mut Faults) -> Vec<Variable> {
    let Some(list) = root.child("ModelVariables") else { return Vec::new() };
    let mut out = Vec::new();
    // after every variable, so that the indices of ModelStructure hold
    let mut aliases = Vec::new();
    for v in &list.children {
        let Some(ty) = VarType::from_fmi3(&v.name) else {
            semantic(faults, v.at, format!("<{}> is no FMI 3.0 variable type", v.name));
            continue;
        };
        let declared = v.attr("declaredType").map(str::to_string);
        types.check(declared.as_deref(), v.at, faults);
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
                _ => semantic(faults, d.at, "a Dimension gives exactly one of `start` and `valueReference`"),
            }
        }
        let unit =
            v.attr("unit").map(str::to_string).or_else(|| declared.as_ref().and_then(|d| types.units.get(d).cloned()));
        out.push(Variable {
            name: text(v, "name"),
            value_reference: v.attr("valueReference").and_then(|x| x.trim().parse().ok()).unwrap_or(0),
            ty,
            causality: causality(v),
            variability: variability(v, ty, causality(v), true),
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
    out
}

/// Each array's dimensions must name an integer variable (FMI 3.0).
fn check_dimensions(variables: &[Variable], faults: &mut Faults) {
    // the value references that may size an array, gathered once (a scan
    // per dimension is quadratic in the number of variables)
    let sizes: HashSet<u32> = variables
        .iter()
        .filter(|s| {
            s.ty.is_integer()
                && (s.causality == Causality::StructuralParameter || s.variability == Variability::Constant)
        })
        .map(|s| s.value_reference)
        .collect();
    for v in variables {
        for d in &v.dimensions {
            if let Dimension::Variable(vr) = d {
                let ok = sizes.contains(vr);
                if !ok {
                    let message = format!(
                        "`{}`: a Dimension names valueReference {vr}, which is no integer structural parameter \
                         or constant",
                        v.name
                    );
                    semantic(faults, v.at, message);
                }
            }
        }
    }
}

/// FMI 2.0's `ModelStructure`: unknowns by index (from 1). An unknown
/// whose index names no variable is left out, and so is such a dependency.
fn structure2(s: &Node, md: &mut ModelDescription, faults: &mut Faults) {
    let n = md.variables.len();
    let mut index = |at: Pos, i: &str| -> Option<usize> {
        match i.trim().parse::<usize>() {
            Ok(k) if (1..=n).contains(&k) => Some(k - 1),
            _ => {
                semantic(faults, at, format!("index {i} names no variable (1 to {n})"));
                None
            }
        }
    };
    let mut read = |section: &str| -> Vec<Unknown> {
        let mut out = Vec::new();
        let Some(sec) = s.child(section) else { return out };
        for u in sec.children_named("Unknown") {
            let at = u.attr_at("index").map_or(u.at, |a| a.at);
            let variable = index(at, u.attr("index").unwrap_or_default());
            let dependencies =
                u.attr_at("dependencies").map(|a| a.value.split_whitespace().filter_map(|d| index(a.at, d)).collect());
            if let Some(variable) = variable {
                out.push(Unknown { variable, dependencies, at: u.at });
            }
        }
        out
    };
    md.outputs = read("Outputs");
    md.derivatives = read("Derivatives");
    md.initial_unknowns = read("InitialUnknowns");
}

/// FMI 3.0's `ModelStructure`: unknowns by value reference. An unknown
/// whose value reference names no variable is left out, and so is such a
/// dependency.
fn structure3(s: &Node, md: &mut ModelDescription, faults: &mut Faults) {
    let by_vr: HashMap<u32, usize> = md.variables.iter().enumerate().map(|(i, v)| (v.value_reference, i)).collect();
    let mut find = |at: Pos, vr: &str| -> Option<usize> {
        let found = vr.trim().parse::<u32>().ok().and_then(|vr| by_vr.get(&vr).copied());
        if found.is_none() {
            semantic(faults, at, format!("valueReference {vr} names no variable"));
        }
        found
    };
    for u in &s.children {
        let at = u.attr_at("valueReference").map_or(u.at, |a| a.at);
        let variable = find(at, u.attr("valueReference").unwrap_or_default());
        let dependencies =
            u.attr_at("dependencies").map(|a| a.value.split_whitespace().filter_map(|d| find(a.at, d)).collect());
        let Some(variable) = variable else { continue };
        let unknown = Unknown { variable, dependencies, at: u.at };
        match u.name.as_str() {
            "Output" => md.outputs.push(unknown),
            "ContinuousStateDerivative" => md.derivatives.push(unknown),
            "InitialUnknown" => md.initial_unknowns.push(unknown),
            "EventIndicator" => md.event_indicators.push(unknown),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_model_identifier_is_a_c_identifier_or_refused_at_its_place() {
        for ok in ["a", "_", "Gannet_Plant2", "_x9"] {
            assert!(is_c_identifier(ok), "{ok}");
        }
        for bad in ["", "9a", "../x", "a/b", "a\\b", "a\0", "a.b", "a b", "é", ".."] {
            assert!(!is_c_identifier(bad), "{bad}");
        }
        let root = super::super::tree::parse(
            "<fmiModelDescription>\n <CoSimulation modelIdentifier=\"ok\"/>\n <ModelExchange  modelIdentifier=\"../../tmp/evil\"/>\n</fmiModelDescription>",
        )
        .unwrap();
        let e = check_model_identifiers(&root).unwrap_err().to_string();
        assert!(
            e.starts_with(
                "modelDescription.xml:3:18: <ModelExchange> modelIdentifier `../../tmp/evil` is not a C identifier"
            ),
            "{e}"
        );
        assert_eq!(shown("a\0b"), "`a\\0b`");
        assert!(shown(&"x".repeat(100)).ends_with("x`… (100 bytes)"));
    }
}
