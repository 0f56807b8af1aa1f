//! The paper mission for other masters, written from the same system file
//! the Rust master runs (`missions/paper.toml`): an SSP 1.0 archive
//! (`SystemStructure.ssd` with both FMUs, their connectors, parameters and
//! connections) and an Open Simulation Platform `OspSystemStructure.xml`.
//! The file is read and resolved by `system_format`, as the engine reads
//! it, against the FMUs' variable tables; the writers take that resolved
//! system.

use model_description::{Access, Interface};
use serde::Serialize;
use std::path::Path;
use crate::Error;
use system_format::{resolve, Causality, Model, Resolved, Source, SystemFile, Value, Var, VarType};

/// A variable of an FMU, as the system file names it.
#[derive(Debug, Clone)]
pub struct Port {
    pub name: &'static str,
    pub causality: Causality,
    pub ty: VarType,
}

impl Var for Port {
    fn name(&self) -> &str {
        self.name
    }
    fn ty(&self) -> VarType {
        self.ty
    }
    fn causality(&self) -> Causality {
        self.causality
    }
}

/// Every variable of a model's table.
pub fn ports<M: Interface>() -> Vec<Port> {
    use model_description::Causality as C;
    M::VARIABLES
        .iter()
        .map(|v| Port {
            name: v.name,
            causality: match v.causality {
                C::Parameter => Causality::Parameter,
                C::CalculatedParameter => Causality::CalculatedParameter,
                C::Input => Causality::Input,
                C::Output => Causality::Output,
                C::Local => Causality::Local,
            },
            ty: match v.access {
                Access::Real { .. } => VarType::Real,
                Access::Integer { .. } => VarType::Integer,
                Access::Boolean { .. } => VarType::Boolean,
                Access::String { .. } => VarType::String,
            },
        })
        .collect()
}

/// The mission as the engine reads it (`system_format`), with the FMU
/// file of each instance and its variables.
pub struct Mission {
    pub name: String,
    pub system: Resolved,
    /// The FMU file name of each instance.
    pub files: Vec<String>,
    pub ports: Vec<Vec<Port>>,
}

impl Mission {
    fn port(&self, p: system_format::Port) -> &Port {
        &self.ports[p.instance][p.var]
    }

    /// (from instance, from variable, to instance, to variable)
    pub fn connections(&self) -> impl Iterator<Item = (&str, &str, &str, &str)> + '_ {
        let names = &self.system.instances;
        self.system.connections.iter().map(move |&(a, b)| {
            (names[a.instance].as_str(), self.port(a).name, names[b.instance].as_str(), self.port(b).name)
        })
    }

    /// The parameter values of instance `i`: (variable, value).
    pub fn parameters(&self, i: usize) -> impl Iterator<Item = (&str, &Value)> + '_ {
        self.system.parameters.iter().filter(move |(p, _)| p.instance == i).map(|(p, v)| (self.port(*p).name, v))
    }
}

/// Read a system file with the engine's rules; `ports_of` gives the
/// variables of an FMU file name.
pub fn read_mission(path: &Path, ports_of: impl Fn(&str) -> Option<Vec<Port>>) -> Result<Mission, Error> {
    let (file, text) = SystemFile::read(path)?;
    let src = Source { path, text: &text };
    let mut files = Vec::new();
    let mut ports = Vec::new();
    for spec in file.instance_specs(&src)? {
        let name = Path::new(&spec.fmu).file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
        let p = ports_of(&name).ok_or_else(|| Error::UnknownFmu { at: spec.fmu_at.clone(), file: name.clone() })?;
        files.push(name);
        ports.push(p);
    }
    let models: Vec<Model<'_, Port>> = files.iter().zip(&ports).map(|(f, p)| Model { model_name: f, vars: p }).collect();
    let system = resolve(&file, &src, &models)?;
    let name = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "system".into());
    Ok(Mission { name, system, files, ports })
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
pub fn ssd(m: &Mission) -> Result<String, Error> {
    let connected: Vec<(&str, &str)> = m.connections().map(|(_, _, b, bv)| (b, bv)).collect();
    let components = m
        .system
        .instances
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let parameters: Vec<Parameter> = m
                .parameters(i)
                // names relative to the component the binding is attached
                // to, as SSP 1.0 reads them (libcosim resolves `waypoints`
                // in `autopilot`; fmpy applies only a set it is given)
                .map(|(k, v)| Parameter {
                    name: k.to_string(),
                    value: match v {
                        Value::Real(x) => ParameterValue::Real { value: *x },
                        Value::Integer(n) => ParameterValue::Integer { value: i64::from(*n) },
                        Value::Boolean(b) => ParameterValue::Boolean { value: *b },
                        Value::String(s) => ParameterValue::String { value: s.clone() },
                    },
                })
                .collect();
            Component {
                name: name.clone(),
                kind: "application/x-fmu-sharedlibrary",
                source: format!("resources/{}", m.files[i]),
                // Every output, but only the inputs that are connected: fmpy
                // 0.3.32 wires an unconnected input connector to the source of
                // the input listed before it (FMPy issue #690); SSP lets a
                // component declare a subset of its variables.
                connectors: Connectors {
                    connectors: m.ports[i]
                        .iter()
                        .filter(|p| match p.causality {
                            Causality::Output => true,
                            Causality::Input => connected.contains(&(name.as_str(), p.name)),
                            _ => false,
                        })
                        .map(|p| Connector {
                            name: p.name,
                            kind: if p.causality == Causality::Input { "input" } else { "output" },
                            ty: match p.ty {
                                VarType::Real => TypeTag::Real,
                                VarType::Integer => TypeTag::Integer,
                                VarType::Boolean => TypeTag::Boolean,
                                VarType::String => TypeTag::String,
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
                    .connections()
                    .map(|(a, av, b, bv)| Connection {
                        start_element: a.to_string(),
                        start_connector: av.to_string(),
                        end_element: b.to_string(),
                        end_connector: bv.to_string(),
                    })
                    .collect(),
            },
        },
        default_experiment: DefaultExperiment { start_time: m.system.start_time, stop_time: m.system.stop_time },
    })
    .map_err(|reason| Error::Xml { what: "SystemStructure.ssd".into(), reason })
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
pub fn osp(m: &Mission) -> Result<String, Error> {
    let step = m.system.step;
    model_description::xml_document(&Osp {
        ns: "http://opensimulationplatform.com/MSMI/OSPSystemStructure",
        version: "0.1",
        start_time: m.system.start_time,
        base_step_size: step,
        algorithm: "fixedStep",
        simulators: Simulators {
            simulators: m
                .system
                .instances
                .iter()
                .enumerate()
                .map(|(i, name)| {
                    let values: Vec<InitialValue> = m
                        .parameters(i)
                        .map(|(k, v)| InitialValue {
                            variable: k.to_string(),
                            value: match v {
                                Value::Real(x) => ParameterValueOsp::Real { value: *x },
                                Value::Integer(n) => ParameterValueOsp::Integer { value: i64::from(*n) },
                                Value::Boolean(b) => ParameterValueOsp::Boolean { value: *b },
                                Value::String(s) => ParameterValueOsp::String { value: s.clone() },
                            },
                        })
                        .collect();
                    Simulator {
                        name: name.clone(),
                        source: m.files[i].clone(),
                        step_size: step,
                        initial_values: (!values.is_empty()).then_some(InitialValues { values }),
                    }
                })
                .collect(),
        },
        connections: OspConnections {
            connections: m
                .connections()
                .map(|(a, av, b, bv)| VariableConnection {
                    ends: [
                        OspVariable { simulator: a.to_string(), name: av.to_string() },
                        OspVariable { simulator: b.to_string(), name: bv.to_string() },
                    ],
                })
                .collect(),
        },
    })
    .map_err(|reason| Error::Xml { what: "OspSystemStructure.xml".into(), reason })
}
