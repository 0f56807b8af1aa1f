//! The system description: a TOML file naming the FMU instances and their
//! files, parameter overrides, connections (explicit, and optionally every
//! output to the input of the same name), the step, the stop time and an
//! optional stop condition. Errors name the file, the line and the
//! instance or variable at fault.

use crate::source::Source;
use crate::fmu::{Causality, Fmu, Interface, LoadOptions, Solver, Tolerance, Value, VarInfo, VarType};
use anyhow::{anyhow, Context, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SystemToml {
    experiment: ExperimentToml,
    instances: BTreeMap<Spanned<String>, InstanceToml>,
    #[serde(default, rename = "connection")]
    connections: Vec<ConnectionToml>,
    #[serde(default)]
    output: OutputToml,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ExperimentToml {
    #[serde(default)]
    start_time: f64,
    stop_time: Spanned<f64>,
    step: Spanned<f64>,
    stop_when: Option<Spanned<String>>,
    #[serde(default)]
    connect_by_name: bool,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct InstanceToml {
    fmu: Spanned<String>,
    /// "co-simulation" (default) or "model-exchange": the master then
    /// integrates the FMU's states itself
    #[serde(default)]
    interface: Interface,
    /// the master's integrator for Model Exchange: "rk4" (default) or
    /// "dopri5" (adaptive, with `tolerance`, relative and absolute)
    #[serde(default)]
    solver: Solver,
    tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ConnectionToml {
    from: Spanned<String>,
    to: Spanned<String>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct OutputToml {
    record: Option<Vec<Spanned<String>>>,
}

/// A variable of one instance: index into `System::fmus` and its info.
#[derive(Debug, Clone)]
pub struct Port {
    pub fmu: usize,
    pub var: VarInfo,
}

#[derive(Debug, Clone)]
pub struct Connection {
    pub from: Port,
    pub to: Port,
}

pub struct System {
    pub path: PathBuf,
    pub start_time: f64,
    pub stop_time: f64,
    pub step: f64,
    pub fmus: Vec<Fmu>,
    pub parameters: Vec<(Port, Value)>,
    pub connections: Vec<Connection>,
    pub stop_when: Option<Port>,
    pub record: Vec<Port>,
}

fn value_for(var: &VarInfo, v: &toml::Value) -> Option<Value> {
    Some(match (var.ty, v) {
        (VarType::Real, toml::Value::Float(x)) => Value::Real(*x),
        (VarType::Real, toml::Value::Integer(i)) => Value::Real(*i as f64),
        (VarType::Integer, toml::Value::Integer(i)) => Value::Integer(i32::try_from(*i).ok()?),
        (VarType::Boolean, toml::Value::Boolean(b)) => Value::Boolean(*b),
        (VarType::String, toml::Value::String(s)) => Value::String(s.clone()),
        _ => return None,
    })
}

impl System {
    /// Read and check a system file, load its FMUs, resolve every name.
    pub fn load(path: &Path) -> Result<System> {
        let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
        let src = Source { path, text: &text };
        let doc: SystemToml = src.parse()?;
        let ex = &doc.experiment;
        if !(*ex.step.get_ref() > 0.0 && ex.step.get_ref().is_finite()) {
            return src.err(ex.step.span(), format!("step = {} must be > 0", ex.step.get_ref()));
        }
        if !(*ex.stop_time.get_ref() > ex.start_time) {
            return src.err(ex.stop_time.span(), "stop_time must be after start_time");
        }

        let base = path.parent().unwrap_or(Path::new("."));
        let mut fmus = Vec::new();
        let mut names = Vec::new();
        for (name, inst) in &doc.instances {
            let file = base.join(inst.fmu.get_ref());
            let mut tolerance = Tolerance::default();
            if let Some(tol) = &inst.tolerance {
                let v = *tol.get_ref();
                if !(v > 0.0 && v < 1.0) {
                    return src.err(tol.span(), format!("tolerance = {v} must be in (0, 1)"));
                }
                tolerance = Tolerance { rtol: v, atol: v };
            }
            let opts = LoadOptions { interface: inst.interface, solver: inst.solver, tolerance };
            let fmu = Fmu::load_with(&file, name.get_ref(), opts)
                .map_err(|e| anyhow!("{}: instance `{}`: {e:#}", src.at(inst.fmu.span()), name.get_ref()))?;
            fmus.push(fmu);
            names.push(name.get_ref().clone());
        }
        let find = |text: &Spanned<String>| -> Result<Port> {
            let s = text.get_ref();
            let (inst, var) = s.split_once('.').ok_or_else(|| {
                anyhow!("{}: `{s}` is not `instance.variable`", src.at(text.span()))
            })?;
            let i = names.iter().position(|n| n == inst).ok_or_else(|| {
                anyhow!("{}: unknown instance `{inst}` in `{s}` (instances: {})", src.at(text.span()), names.join(", "))
            })?;
            let v = fmus[i].var(var).ok_or_else(|| {
                anyhow!("{}: instance `{inst}` ({}) has no variable `{var}`", src.at(text.span()), fmus[i].model_name)
            })?;
            Ok(Port { fmu: i, var: v.clone() })
        };

        let mut parameters = Vec::new();
        for (i, (_, inst)) in doc.instances.iter().enumerate() {
            for (key, value) in &inst.parameters {
                let var = fmus[i].var(key.get_ref()).ok_or_else(|| {
                    anyhow!("{}: instance `{}` ({}) has no variable `{}`", src.at(key.span()), names[i], fmus[i].model_name, key.get_ref())
                })?;
                if !matches!(var.causality, Causality::Parameter | Causality::Input) {
                    return src.err(key.span(), format!("`{}.{}` is not a parameter or input", names[i], var.name));
                }
                let v = value_for(var, value.get_ref()).ok_or_else(|| {
                    anyhow!("{}: `{}.{}` is {:?}; {} does not fit", src.at(value.span()), names[i], var.name, var.ty, value.get_ref())
                })?;
                parameters.push((Port { fmu: i, var: var.clone() }, v));
            }
        }

        let mut connections: Vec<Connection> = Vec::new();
        for c in &doc.connections {
            let (from, to) = (find(&c.from)?, find(&c.to)?);
            if from.var.causality != Causality::Output {
                return src.err(c.from.span(), format!("`{}` is not an output", c.from.get_ref()));
            }
            if to.var.causality != Causality::Input {
                return src.err(c.to.span(), format!("`{}` is not an input", c.to.get_ref()));
            }
            if from.var.ty != to.var.ty {
                return src.err(c.to.span(), format!("`{}` ({:?}) cannot feed `{}` ({:?})", c.from.get_ref(), from.var.ty, c.to.get_ref(), to.var.ty));
            }
            if connections.iter().any(|k| k.to.fmu == to.fmu && k.to.var.vr == to.var.vr && k.to.var.ty == to.var.ty) {
                return src.err(c.to.span(), format!("input `{}` is connected twice", c.to.get_ref()));
            }
            connections.push(Connection { from, to });
        }
        if ex.connect_by_name {
            for (b, fb) in fmus.iter().enumerate() {
                for input in fb.vars.iter().filter(|v| v.causality == Causality::Input) {
                    if connections.iter().any(|k| k.to.fmu == b && k.to.var.name == input.name) {
                        continue; // an explicit connection wins
                    }
                    let sources: Vec<usize> = (0..fmus.len())
                        .filter(|&a| a != b)
                        .filter(|&a| fmus[a].var(&input.name).is_some_and(|o| o.causality == Causality::Output && o.ty == input.ty))
                        .collect();
                    match sources.as_slice() {
                        [] => {}
                        [a] => connections.push(Connection {
                            from: Port { fmu: *a, var: fmus[*a].var(&input.name).unwrap().clone() },
                            to: Port { fmu: b, var: input.clone() },
                        }),
                        many => {
                            let who: Vec<_> = many.iter().map(|&a| names[a].as_str()).collect();
                            return Err(anyhow!(
                                "{}: connect_by_name: input `{}.{}` matches outputs of several instances ({}); connect it explicitly",
                                path.display(), names[b], input.name, who.join(", ")
                            ));
                        }
                    }
                }
            }
        }

        let stop_when = match &ex.stop_when {
            None => None,
            Some(s) => {
                let p = find(s)?;
                if p.var.ty != VarType::Boolean || p.var.causality != Causality::Output {
                    return src.err(s.span(), format!("stop_when `{}` must be a Boolean output", s.get_ref()));
                }
                Some(p)
            }
        };
        let record = match &doc.output.record {
            Some(list) => list.iter().map(find).collect::<Result<Vec<_>>>()?,
            None => fmus
                .iter()
                .enumerate()
                .flat_map(|(i, f)| f.outputs().filter(|v| v.ty != VarType::String).map(move |v| Port { fmu: i, var: v.clone() }))
                .collect(),
        };
        Ok(System {
            path: path.to_path_buf(),
            start_time: ex.start_time,
            stop_time: *ex.stop_time.get_ref(),
            step: *ex.step.get_ref(),
            fmus,
            parameters,
            connections,
            stop_when,
            record,
        })
    }

    pub fn port_name(&self, p: &Port) -> String {
        format!("{}.{}", self.fmus[p.fmu].name, p.var.name)
    }
}
