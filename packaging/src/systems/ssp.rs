//! `SystemStructure.ssd` (SSP 1.0) of a mission; the FMUs under `resources/`.

use super::{Mission, ONLY};
use crate::Error;
use serde::Serialize;
use system_format::{Causality, Value, VarType};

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
    let components = m.system.instances.iter().enumerate().map(|(i, name)| component(m, i, name, &connected)).collect();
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
    .map_err(|source| Error::Xml { what: "SystemStructure.ssd".into(), source })
}

/// Instance `i` (`name`) as an SSP component: its connectors and its
/// parameter set.
fn component(m: &Mission, i: usize, name: &str, connected: &[(&str, &str)]) -> Component {
    let parameters: Vec<Parameter> = m
        .parameters(i)
        // names relative to the component the binding is attached
        // to, as SSP 1.0 reads them (libcosim resolves `waypoints`
        // in `autopilot`; fmpy applies only a set it is given)
        .map(|(k, v)| Parameter {
            name: k.to_string(),
            value: match v {
                Value::Real(x) => ParameterValue::Real { value: *x },
                Value::Integer(n) => ParameterValue::Integer { value: *n },
                Value::Boolean(b) => ParameterValue::Boolean { value: *b },
                Value::String(s) => ParameterValue::String { value: s.clone() },
                other => unreachable!("{ONLY} ({other})"),
            },
        })
        .collect();
    Component {
        name: name.to_string(),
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
                    Causality::Input => connected.contains(&(name, p.name)),
                    _ => false,
                })
                .map(|p| Connector {
                    name: p.name,
                    kind: if p.causality == Causality::Input { "input" } else { "output" },
                    ty: match p.ty {
                        VarType::Float64 => TypeTag::Real,
                        VarType::Int32 => TypeTag::Integer,
                        VarType::Boolean => TypeTag::Boolean,
                        VarType::String => TypeTag::String,
                        other => unreachable!("{ONLY} ({other})"),
                    },
                })
                .collect(),
        },
        parameter_bindings: (!parameters.is_empty()).then(|| ParameterBindings {
            binding: ParameterBinding {
                values: ParameterValues {
                    set: ParameterSet {
                        version: "1.0",
                        name: format!("{name}-parameters"),
                        parameters: Parameters { parameters },
                    },
                },
            },
        }),
    }
}
