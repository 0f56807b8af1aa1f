//! What the master needs from `modelDescription.xml` beyond the `fmi`
//! crate's reading, read directly with quick-xml for FMI 2.0 and FMI 3.0
//! alike: each output's direct dependencies, the number of continuous
//! states, and every variable as `gannet-master info` lists it.
//!
//! Read by hand because the `fmi-schema` types make an absent
//! `dependencies` attribute ("depends on all") and an empty one ("depends
//! on none") the same empty list, which the master's ordering must tell
//! apart, and because they drop the `unit` of an FMI 2.0 `Real`.

use quick_xml::events::{BytesStart, Event};
use std::collections::HashMap;

type Result<T> = std::result::Result<T, String>;

pub struct Structure {
    /// Output name → `Some(names it depends on)`, or `None` for "all".
    pub output_deps: HashMap<String, Option<Vec<String>>>,
    /// `Derivatives/Unknown` (FMI 2.0) or `ContinuousStateDerivative` (3.0).
    pub continuous_states: usize,
    /// Every variable, in the file's order.
    pub variables: Vec<Listed>,
}

/// A variable as the model description declares it, its unit resolved
/// through its declared type.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Listed {
    pub name: String,
    pub value_reference: String,
    pub causality: String,
    pub variability: String,
    /// FMI 2.0 Real, Integer, Boolean, String; FMI 3.0 Float64, Int32, …
    pub ty: String,
    pub unit: String,
    pub start: String,
    pub description: String,
}

fn attrs(e: &BytesStart) -> Result<HashMap<String, String>> {
    let mut out = HashMap::new();
    for a in e.attributes() {
        let a = a.map_err(|e| format!("attribute: {e}"))?;
        let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
        out.insert(key, a.unescape_value().map_err(|e| format!("attribute value: {e}"))?.into_owned());
    }
    Ok(out)
}

fn numbers(text: &str, what: &str) -> Result<Vec<u32>> {
    text.split_whitespace().map(|d| d.parse::<u32>().map_err(|e| format!("{what} `{d}`: {e}"))).collect()
}

/// Parse a model description of either version.
pub fn read(xml: &str) -> Result<Structure> {
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut fmi3 = false;
    let mut depth_in_variables: Option<usize> = None;
    let mut depth = 0usize;
    let mut section = String::new();
    // FMI 2.0 names variables by 1-based index, FMI 3.0 by value reference
    let mut by_index: Vec<String> = Vec::new();
    let mut by_vr: HashMap<u32, String> = HashMap::new();
    let mut outputs: Vec<(u32, Option<Vec<u32>>)> = Vec::new();
    let mut continuous_states = 0;
    let mut variables: Vec<Listed> = Vec::new();
    // declared type name → unit (FMI 2.0 SimpleType/Real, FMI 3.0 <T>Type)
    let mut type_units: HashMap<String, String> = HashMap::new();
    let mut simple_type: Option<String> = None;
    let mut declared: Vec<Option<String>> = Vec::new();
    loop {
        let (e, empty) = match reader.read_event().map_err(|e| format!("reading modelDescription.xml: {e}"))? {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) => {
                depth -= 1;
                if depth_in_variables == Some(depth) {
                    depth_in_variables = None;
                }
                if e.name().as_ref() == section.as_bytes() {
                    section.clear();
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = String::from_utf8_lossy(e.name().as_ref()).into_owned();
        match name.as_str() {
            "fmiModelDescription" => {
                fmi3 = attrs(&e)?.get("fmiVersion").is_some_and(|v| v.starts_with('3'));
            }
            "ModelVariables" if !empty => depth_in_variables = Some(depth),
            "Outputs" | "Derivatives" | "InitialUnknowns" if !empty => section = name.clone(),
            _ => {}
        }
        if name == "SimpleType" || (fmi3 && name.ends_with("Type") && depth_in_variables.is_none()) {
            let a = attrs(&e)?;
            simple_type = a.get("name").cloned();
            if let (true, Some(t), Some(u)) = (fmi3, &simple_type, a.get("unit")) {
                type_units.insert(t.clone(), u.clone());
            }
        } else if let (Some(t), "Real", None) = (&simple_type, name.as_str(), depth_in_variables) {
            if let Some(u) = attrs(&e)?.get("unit") {
                type_units.insert(t.clone(), u.clone());
            }
        }
        // a variable is a direct child of ModelVariables
        if depth_in_variables.is_some_and(|d| d + 1 == depth) {
            let a = attrs(&e)?;
            let vname = a.get("name").cloned().ok_or_else(|| "a variable without a name".to_string())?;
            if let Some(vr) = a.get("valueReference") {
                by_vr.insert(vr.trim().parse().map_err(|e| format!("valueReference: {e}"))?, vname.clone());
            }
            by_index.push(vname.clone());
            let get = |k: &str| a.get(k).cloned().unwrap_or_default();
            let ty = if fmi3 { name.clone() } else { String::new() };
            let variability = a.get("variability").cloned().unwrap_or_else(|| {
                if !fmi3 || name.starts_with("Float") { "continuous" } else { "discrete" }.to_string()
            });
            variables.push(Listed {
                name: vname,
                value_reference: get("valueReference"),
                causality: a.get("causality").cloned().unwrap_or_else(|| "local".into()),
                variability,
                ty,
                unit: get("unit"),
                start: get("start"),
                description: get("description"),
            });
            declared.push(a.get("declaredType").cloned());
        } else if !fmi3 && depth_in_variables.is_some_and(|d| d + 2 == depth) {
            // FMI 2.0: the type element inside a ScalarVariable
            if let Some(v) = variables.last_mut() {
                let a = attrs(&e)?;
                v.ty = name.clone();
                v.unit = a.get("unit").cloned().unwrap_or_default();
                v.start = a.get("start").cloned().unwrap_or_default();
                if let Some(d) = declared.last_mut() {
                    *d = a.get("declaredType").cloned();
                }
            }
        }
        let unknown = |a: &HashMap<String, String>, key: &str| -> Result<(u32, Option<Vec<u32>>)> {
            let id = a.get(key).ok_or_else(|| format!("ModelStructure element without {key}"))?;
            let id = id.trim().parse::<u32>().map_err(|e| format!("{key} `{id}`: {e}"))?;
            let deps = a.get("dependencies").map(|d| numbers(d, "dependency")).transpose()?;
            Ok((id, deps))
        };
        match (fmi3, section.as_str(), name.as_str()) {
            (false, "Outputs", "Unknown") => outputs.push(unknown(&attrs(&e)?, "index")?),
            (false, "Derivatives", "Unknown") => continuous_states += 1,
            (true, _, "Output") => outputs.push(unknown(&attrs(&e)?, "valueReference")?),
            (true, _, "ContinuousStateDerivative") => continuous_states += 1,
            _ => {}
        }
        if !empty {
            depth += 1;
        }
    }
    let name_of = |id: u32| -> Option<String> {
        if fmi3 {
            by_vr.get(&id).cloned()
        } else {
            by_index.get((id as usize).checked_sub(1)?).cloned()
        }
    };
    let mut output_deps = HashMap::new();
    for (id, deps) in outputs {
        let out = name_of(id).ok_or_else(|| format!("ModelStructure names unknown variable {id}"))?;
        let deps = deps.map(|list| list.into_iter().filter_map(name_of).collect());
        output_deps.insert(out, deps);
    }
    for (v, d) in variables.iter_mut().zip(declared) {
        if let (true, Some(unit)) = (v.unit.is_empty(), d.and_then(|d| type_units.get(&d))) {
            v.unit = unit.clone();
        }
    }
    Ok(Structure { output_deps, continuous_states, variables })
}
