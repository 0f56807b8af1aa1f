//! The paper mission for other masters, written from the same system file
//! the Rust master runs (`missions/paper.toml`): an SSP 1.0 archive
//! (`SystemStructure.ssd` with both FMUs, their connectors, parameters and
//! connections) and an Open Simulation Platform `OspSystemStructure.xml`.
//! Connections by name are resolved from the variable tables.

use model_description::{Access, Causality, Interface};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A variable of an FMU as a connector: name, direction, type.
#[derive(Debug, Clone)]
pub struct Port {
    pub name: &'static str,
    pub input: bool,
    pub ty: &'static str,
}

pub fn ports<M: Interface>() -> Vec<Port> {
    M::VARIABLES
        .iter()
        .filter(|v| matches!(v.causality, Causality::Input | Causality::Output))
        .map(|v| Port {
            name: v.name,
            input: v.causality == Causality::Input,
            ty: match v.access {
                Access::Real { .. } => "Real",
                Access::Integer { .. } => "Integer",
                Access::Boolean { .. } => "Boolean",
                Access::String { .. } => "String",
            },
        })
        .collect()
}

/// The mission as read from the system file, with connections resolved.
pub struct Mission {
    pub name: String,
    pub start_time: f64,
    pub stop_time: f64,
    pub step: f64,
    /// (instance, FMU file name, its ports, parameters)
    pub instances: Vec<(String, String, Vec<Port>, BTreeMap<String, toml::Value>)>,
    /// (from instance, from variable, to instance, to variable)
    pub connections: Vec<(String, String, String, String)>,
}

/// Read a system file; `ports_of` gives the ports of an FMU file name.
pub fn read_mission(path: &Path, ports_of: impl Fn(&str) -> Option<Vec<Port>>) -> Result<Mission, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let doc: toml::Table = text.parse().map_err(|e| format!("{}: {e}", path.display()))?;
    let ex = doc.get("experiment").and_then(|v| v.as_table()).ok_or(format!("{}: no [experiment]", path.display()))?;
    let num = |k: &str, d: f64| ex.get(k).and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64))).unwrap_or(d);
    let mut instances = Vec::new();
    for (name, inst) in doc.get("instances").and_then(|v| v.as_table()).into_iter().flatten() {
        let fmu = inst.get("fmu").and_then(|v| v.as_str()).ok_or(format!("{}: instance `{name}` has no fmu", path.display()))?;
        let file = Path::new(fmu).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        let ports = ports_of(&file).ok_or(format!("{}: `{file}` is not one of the FMUs packaging builds", path.display()))?;
        let params = inst.get("parameters").and_then(|v| v.as_table()).cloned().unwrap_or_default();
        instances.push((name.clone(), file, ports, params.into_iter().collect()));
    }
    let mut connections = Vec::new();
    for c in doc.get("connection").and_then(|v| v.as_array()).into_iter().flatten() {
        let end = |k: &str| -> Result<(String, String), String> {
            let s = c.get(k).and_then(|v| v.as_str()).ok_or(format!("{}: connection without `{k}`", path.display()))?;
            let (i, v) = s.split_once('.').ok_or(format!("{}: `{s}` is not instance.variable", path.display()))?;
            Ok((i.to_string(), v.to_string()))
        };
        let ((fi, fv), (ti, tv)) = (end("from")?, end("to")?);
        connections.push((fi, fv, ti, tv));
    }
    if ex.get("connect_by_name").and_then(|v| v.as_bool()).unwrap_or(false) {
        for (b, _, bports, _) in &instances {
            for input in bports.iter().filter(|p| p.input) {
                if connections.iter().any(|c| &c.2 == b && c.3 == input.name) {
                    continue;
                }
                // the engine's rule (cosim/src/system.rs): one source, or
                // none; several are refused
                let sources: Vec<&String> = instances
                    .iter()
                    .filter(|(a, _, aports, _)| a != b && aports.iter().any(|p| !p.input && p.name == input.name && p.ty == input.ty))
                    .map(|(a, ..)| a)
                    .collect();
                match sources.as_slice() {
                    [] => {}
                    [a] => connections.push(((*a).clone(), input.name.to_string(), b.clone(), input.name.to_string())),
                    many => {
                        let who: Vec<&str> = many.iter().map(|a| a.as_str()).collect();
                        return Err(format!(
                            "{}: connect_by_name: input `{b}.{}` matches outputs of several instances ({}); connect it explicitly",
                            path.display(), input.name, who.join(", ")
                        ));
                    }
                }
            }
        }
    }
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "system".into());
    // as the engine: stop_time and step are required, start_time is 0 by default
    let required = |k: &str| {
        ex.get(k).and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)))
            .ok_or(format!("{}: [experiment] has no number `{k}`", path.display()))
    };
    Ok(Mission { name, start_time: num("start_time", 0.0), stop_time: required("stop_time")?, step: required("step")?, instances, connections })
}

// ---- SSP 1.0 ---------------------------------------------------------------

#[derive(Serialize)]
#[serde(rename = "ssd:SystemStructureDescription")]
struct Ssd {
    #[serde(rename = "@xmlns:ssc")]
    ns_ssc: &'static str,
    #[serde(rename = "@xmlns:ssd")]
    ns_ssd: &'static str,
    #[serde(rename = "@xmlns:ssv")]
    ns_ssv: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssd:System")]
    system: System,
    #[serde(rename = "ssd:DefaultExperiment")]
    default_experiment: DefaultExperiment,
}

#[derive(Serialize)]
struct System {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssd:Elements")]
    elements: Elements,
    #[serde(rename = "ssd:Connections")]
    connections: Connections,
}

#[derive(Serialize)]
struct Elements {
    #[serde(rename = "ssd:Component")]
    components: Vec<Component>,
}

#[derive(Serialize)]
struct Component {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@type")]
    kind: &'static str,
    #[serde(rename = "@source")]
    source: String,
    #[serde(rename = "ssd:Connectors")]
    connectors: Connectors,
    #[serde(rename = "ssd:ParameterBindings", skip_serializing_if = "Option::is_none")]
    parameter_bindings: Option<ParameterBindings>,
}

#[derive(Serialize)]
struct Connectors {
    #[serde(rename = "ssd:Connector")]
    connectors: Vec<Connector>,
}

#[derive(Serialize)]
struct Connector {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@kind")]
    kind: &'static str,
    #[serde(rename = "$value")]
    ty: TypeTag,
}

#[derive(Serialize)]
enum TypeTag {
    #[serde(rename = "ssc:Real")]
    Real,
    #[serde(rename = "ssc:Integer")]
    Integer,
    #[serde(rename = "ssc:Boolean")]
    Boolean,
    #[serde(rename = "ssc:String")]
    String,
}

#[derive(Serialize)]
struct ParameterBindings {
    #[serde(rename = "ssd:ParameterBinding")]
    binding: ParameterBinding,
}

#[derive(Serialize)]
struct ParameterBinding {
    #[serde(rename = "ssd:ParameterValues")]
    values: ParameterValues,
}

#[derive(Serialize)]
struct ParameterValues {
    #[serde(rename = "ssv:ParameterSet")]
    set: ParameterSet,
}

#[derive(Serialize)]
struct ParameterSet {
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "ssv:Parameters")]
    parameters: Parameters,
}

#[derive(Serialize)]
struct Parameters {
    #[serde(rename = "ssv:Parameter")]
    parameters: Vec<Parameter>,
}

#[derive(Serialize)]
struct Parameter {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "$value")]
    value: ParameterValue,
}

#[derive(Serialize)]
enum ParameterValue {
    #[serde(rename = "ssv:Real")]
    Real {
        #[serde(rename = "@value")]
        value: f64,
    },
    #[serde(rename = "ssv:Integer")]
    Integer {
        #[serde(rename = "@value")]
        value: i64,
    },
    #[serde(rename = "ssv:Boolean")]
    Boolean {
        #[serde(rename = "@value")]
        value: bool,
    },
    #[serde(rename = "ssv:String")]
    String {
        #[serde(rename = "@value")]
        value: String,
    },
}

#[derive(Serialize)]
struct Connections {
    #[serde(rename = "ssd:Connection")]
    connections: Vec<Connection>,
}

#[derive(Serialize)]
struct Connection {
    #[serde(rename = "@startElement")]
    start_element: String,
    #[serde(rename = "@startConnector")]
    start_connector: String,
    #[serde(rename = "@endElement")]
    end_element: String,
    #[serde(rename = "@endConnector")]
    end_connector: String,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start_time: f64,
    #[serde(rename = "@stopTime")]
    stop_time: f64,
}

/// `SystemStructure.ssd` of the mission; FMUs under `resources/`.
pub fn ssd(m: &Mission) -> Result<String, String> {
    let components = m
        .instances
        .iter()
        .map(|(name, file, ports, params)| {
            let parameters: Vec<Parameter> = params
                .iter()
                .filter_map(|(k, v)| {
                    let value = match v {
                        toml::Value::Float(x) => ParameterValue::Real { value: *x },
                        toml::Value::Integer(i) => ParameterValue::Integer { value: *i },
                        toml::Value::Boolean(b) => ParameterValue::Boolean { value: *b },
                        toml::Value::String(s) => ParameterValue::String { value: s.clone() },
                        _ => return None,
                    };
                    Some(Parameter { name: format!("{name}.{k}"), value })
                })
                .collect();
            Component {
                name: name.clone(),
                kind: "application/x-fmu-sharedlibrary",
                source: format!("resources/{file}"),
                // Every output, but only the inputs that are connected: fmpy
                        // 0.3.32 wires an unconnected input connector to the source of
                        // the input listed before it (FMPy issue #690); SSP lets a
                        // component declare a subset of its variables.
                connectors: Connectors {
                    connectors: ports
                        .iter()
                        .filter(|p| !p.input || m.connections.iter().any(|c| &c.2 == name && c.3 == p.name))
                        .map(|p| Connector {
                            name: p.name,
                            kind: if p.input { "input" } else { "output" },
                            ty: match p.ty {
                                "Real" => TypeTag::Real,
                                "Integer" => TypeTag::Integer,
                                "Boolean" => TypeTag::Boolean,
                                _ => TypeTag::String,
                            },
                        })
                        .collect(),
                },
                parameter_bindings: (!parameters.is_empty()).then(|| ParameterBindings {
                    binding: ParameterBinding {
                        values: ParameterValues {
                            set: ParameterSet { version: "1.0", name: format!("{name}-parameters"), parameters: Parameters { parameters } },
                        },
                    },
                }),
            }
        })
        .collect();
    model_description::xml_document(&Ssd {
        ns_ssc: "http://ssp-standard.org/SSP1/SystemStructureCommon",
        ns_ssd: "http://ssp-standard.org/SSP1/SystemStructureDescription",
        ns_ssv: "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
        version: "1.0",
        name: m.name.clone(),
        system: System {
            name: m.name.clone(),
            elements: Elements { components },
            connections: Connections {
                connections: m
                    .connections
                    .iter()
                    .map(|(a, av, b, bv)| Connection {
                        start_element: a.clone(),
                        start_connector: av.clone(),
                        end_element: b.clone(),
                        end_connector: bv.clone(),
                    })
                    .collect(),
            },
        },
        default_experiment: DefaultExperiment { start_time: m.start_time, stop_time: m.stop_time },
    })
}

// ---- Open Simulation Platform ----------------------------------------------

#[derive(Serialize)]
#[serde(rename = "OspSystemStructure")]
struct Osp {
    #[serde(rename = "@xmlns")]
    ns: &'static str,
    #[serde(rename = "@version")]
    version: &'static str,
    #[serde(rename = "StartTime")]
    start_time: f64,
    #[serde(rename = "BaseStepSize")]
    base_step_size: f64,
    #[serde(rename = "Algorithm")]
    algorithm: &'static str,
    #[serde(rename = "Simulators")]
    simulators: Simulators,
    #[serde(rename = "Connections")]
    connections: OspConnections,
}

#[derive(Serialize)]
struct Simulators {
    #[serde(rename = "Simulator")]
    simulators: Vec<Simulator>,
}

#[derive(Serialize)]
struct Simulator {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@source")]
    source: String,
    #[serde(rename = "@stepSize")]
    step_size: f64,
    #[serde(rename = "InitialValues", skip_serializing_if = "Option::is_none")]
    initial_values: Option<InitialValues>,
}

#[derive(Serialize)]
struct InitialValues {
    #[serde(rename = "InitialValue")]
    values: Vec<InitialValue>,
}

#[derive(Serialize)]
struct InitialValue {
    #[serde(rename = "@variable")]
    variable: String,
    #[serde(rename = "$value")]
    value: ParameterValueOsp,
}

#[derive(Serialize)]
enum ParameterValueOsp {
    Real {
        #[serde(rename = "@value")]
        value: f64,
    },
    Integer {
        #[serde(rename = "@value")]
        value: i64,
    },
    Boolean {
        #[serde(rename = "@value")]
        value: bool,
    },
    String {
        #[serde(rename = "@value")]
        value: String,
    },
}

#[derive(Serialize)]
struct OspConnections {
    #[serde(rename = "VariableConnection")]
    connections: Vec<VariableConnection>,
}

#[derive(Serialize)]
struct VariableConnection {
    #[serde(rename = "Variable")]
    ends: [OspVariable; 2],
}

#[derive(Serialize)]
struct OspVariable {
    #[serde(rename = "@simulator")]
    simulator: String,
    #[serde(rename = "@name")]
    name: String,
}

/// `OspSystemStructure.xml` of the mission, FMUs beside it.
pub fn osp(m: &Mission) -> Result<String, String> {
    model_description::xml_document(&Osp {
        ns: "http://opensimulationplatform.com/MSMI/OSPSystemStructure",
        version: "0.1",
        start_time: m.start_time,
        base_step_size: m.step,
        algorithm: "fixedStep",
        simulators: Simulators {
            simulators: m
                .instances
                .iter()
                .map(|(name, file, _, params)| Simulator {
                    name: name.clone(),
                    source: file.clone(),
                    step_size: m.step,
                    initial_values: (!params.is_empty()).then(|| InitialValues {
                        values: params
                            .iter()
                            .filter_map(|(k, v)| {
                                let value = match v {
                                    toml::Value::Float(x) => ParameterValueOsp::Real { value: *x },
                                    toml::Value::Integer(i) => ParameterValueOsp::Integer { value: *i },
                                    toml::Value::Boolean(b) => ParameterValueOsp::Boolean { value: *b },
                                    toml::Value::String(s) => ParameterValueOsp::String { value: s.clone() },
                                    _ => return None,
                                };
                                Some(InitialValue { variable: k.clone(), value })
                            })
                            .collect(),
                    }),
                })
                .collect(),
        },
        connections: OspConnections {
            connections: m
                .connections
                .iter()
                .map(|(a, av, b, bv)| VariableConnection {
                    ends: [
                        OspVariable { simulator: a.clone(), name: av.clone() },
                        OspVariable { simulator: b.clone(), name: bv.clone() },
                    ],
                })
                .collect(),
        },
    })
}
