//! `OspSystemStructure.xml` of a mission, for libcosim, the FMUs beside it
//! with their `<modelName>_OspModelDescription.xml`.
//!
//! Where two instances have OSP-IS groups of the same kind and size whose
//! variables the mission connects position by position, the file connects
//! the groups (`VariableGroupConnection`); every other connection stays a
//! `VariableConnection`. A port is matched before its halves. libcosim
//! itself checks only that the two groups have as many variables; the
//! kinds are matched here.

use super::Mission;
use crate::Error;
use model_description::osp::Group;
use serde::Serialize;
use system_format::Value;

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
    #[serde(rename = "VariableConnection", skip_serializing_if = "Vec::is_empty")]
    connections: Vec<VariableConnection>,
    #[serde(rename = "VariableGroupConnection", skip_serializing_if = "Vec::is_empty")]
    groups: Vec<VariableGroupConnection>,
}

#[derive(Serialize)]
struct VariableGroupConnection {
    #[serde(rename = "VariableGroup")]
    ends: [OspVariable; 2],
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
pub fn system_structure(m: &Mission) -> Result<String, Error> {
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
                                Value::Integer(n) => ParameterValueOsp::Integer { value: *n },
                                Value::Boolean(b) => ParameterValueOsp::Boolean { value: *b },
                                Value::String(s) => ParameterValueOsp::String { value: s.clone() },
                                other => unreachable!("{} ({other})", super::ONLY),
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
        connections: {
            let (groups, single) = group_connections(m);
            let end =
                |i: usize, name: &str| OspVariable { simulator: m.system.instances[i].clone(), name: name.to_string() };
            OspConnections {
                connections: m
                    .connections()
                    .zip(&single)
                    .filter(|(_, single)| **single)
                    .map(|((a, av, b, bv), _)| VariableConnection {
                        ends: [
                            OspVariable { simulator: a.to_string(), name: av.to_string() },
                            OspVariable { simulator: b.to_string(), name: bv.to_string() },
                        ],
                    })
                    .collect(),
                groups: groups
                    .into_iter()
                    .map(|(a, ga, b, gb)| VariableGroupConnection { ends: [end(a, ga.name), end(b, gb.name)] })
                    .collect(),
            }
        },
    })
    .map_err(|source| Error::Xml { what: "OspSystemStructure.xml".into(), source })
}

/// A group connection: (instance, group, instance, group).
pub type GroupConnection<'a> = (usize, &'a Group, usize, &'a Group);

/// The group connections of a mission, and for each of its connections
/// whether it is left to a `VariableConnection`.
pub fn group_connections(m: &Mission) -> (Vec<GroupConnection<'_>>, Vec<bool>) {
    let mut single = vec![true; m.system.connections.len()];
    let mut out = Vec::new();
    let index = |i: usize, name: &str| m.ports[i].iter().position(|p| p.name == name);
    // the connection joining variable `x` of instance `a` and `y` of `b`
    let joining = |a: usize, x: &str, b: usize, y: &str| -> Option<usize> {
        let (x, y) = (index(a, x)?, index(b, y)?);
        m.system.connections.iter().position(|(from, to)| {
            let ends = ((from.instance, from.var), (to.instance, to.var));
            ends == ((a, x), (b, y)) || ends == ((b, y), (a, x))
        })
    };
    let n = m.system.instances.len();
    for a in 0..n {
        for b in a + 1..n {
            for ga in m.groups[a].iter().flat_map(Group::with_nested) {
                for gb in m.groups[b].iter().flat_map(Group::with_nested) {
                    let (va, vb) = (ga.leaf_variables(), gb.leaf_variables());
                    if ga.kind != gb.kind || va.len() != vb.len() {
                        continue;
                    }
                    let found: Option<Vec<usize>> = va.iter().zip(&vb).map(|(x, y)| joining(a, x, b, y)).collect();
                    if let Some(found) = found.filter(|f| f.iter().all(|&c| single[c])) {
                        for c in found {
                            single[c] = false;
                        }
                        out.push((a, ga, b, gb));
                    }
                }
            }
        }
    }
    (out, single)
}
