//! One loaded FMU instance (FMI 2.0 Co-Simulation) through the `fmi`
//! crate: variables by name, output dependencies, typed get/set.

use anyhow::{anyhow, bail, Context, Result};
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::fmi2::schema::{Causality, ScalarVariableElement};
use fmi::traits::FmiImport;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
}

#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    /// For outputs: the inputs (by name) it depends on directly; `None`
    /// where the model description says "all".
    pub output_deps: Option<Vec<String>>,
}

/// A value of any FMI 2.0 type, as read from a system file.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

pub struct Fmu {
    pub name: String,
    pub path: PathBuf,
    pub model_name: String,
    pub vars: Vec<VarInfo>,
    by_name: HashMap<String, usize>,
    // field order: the instance is dropped before the import's directory
    instance: InstanceCS,
    _import: Fmi2Import,
}

/// `ModelStructure/Outputs` read directly: the `fmi-schema` types make an
/// absent `dependencies` attribute ("depends on all") and an empty one
/// ("depends on none") the same empty list, and the master's ordering needs
/// the difference. Returns, per 1-based variable index, `Some(deps)` or
/// `None` for "all".
fn output_dependencies(xml: &str) -> Result<HashMap<usize, Option<Vec<usize>>>> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let mut in_outputs = false;
    let mut out = HashMap::new();
    loop {
        match reader.read_event().context("reading modelDescription.xml")? {
            Event::Start(e) if e.name().as_ref() == b"Outputs" => in_outputs = true,
            Event::End(e) if e.name().as_ref() == b"Outputs" => in_outputs = false,
            Event::Empty(e) | Event::Start(e) if in_outputs && e.name().as_ref() == b"Unknown" => {
                let (mut index, mut deps) = (None, None);
                for a in e.attributes() {
                    let a = a.context("attribute of Outputs/Unknown")?;
                    let v = a.unescape_value().context("attribute value")?;
                    match a.key.as_ref() {
                        b"index" => index = Some(v.trim().parse::<usize>().context("Unknown index")?),
                        b"dependencies" => {
                            deps = Some(
                                v.split_whitespace()
                                    .map(|d| d.parse::<usize>())
                                    .collect::<Result<Vec<_>, _>>()
                                    .context("Unknown dependencies")?,
                            )
                        }
                        _ => {}
                    }
                }
                out.insert(index.ok_or_else(|| anyhow!("Outputs/Unknown without index"))?, deps);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    Ok(out)
}

impl Fmu {
    /// Unzip, read the model description, load the binary, instantiate.
    pub fn load(path: &Path, instance_name: &str) -> Result<Fmu> {
        if !path.exists() {
            bail!("{}: no such FMU file", path.display());
        }
        let import: Fmi2Import = fmi::import::from_path(path)
            .map_err(|e| anyhow!("{}: cannot load as an FMI 2.0 FMU: {e}", path.display()))?;
        let md = import.model_description();
        let Some(cs) = md.co_simulation.as_ref() else {
            bail!("{}: the FMU has no Co-Simulation interface", path.display());
        };
        let binary = import.shared_lib_path(&cs.model_identifier).map_err(|e| anyhow!("{}: {e}", path.display()))?;
        if !import.archive_path().join(&binary).exists() {
            bail!("{}: no binary for this platform: the archive has no {}", path.display(), binary.display());
        }
        let xml = std::fs::read_to_string(import.archive_path().join("modelDescription.xml"))
            .with_context(|| format!("{}: reading modelDescription.xml", path.display()))?;
        let deps = output_dependencies(&xml).with_context(|| format!("{}: ModelStructure", path.display()))?;
        let names: Vec<String> = md.model_variables.variables.iter().map(|v| v.name.clone()).collect();
        let vars = md
            .model_variables
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let ty = match v.elem {
                    ScalarVariableElement::Real(_) => VarType::Real,
                    ScalarVariableElement::Integer(_) | ScalarVariableElement::Enumeration => VarType::Integer,
                    ScalarVariableElement::Boolean(_) => VarType::Boolean,
                    ScalarVariableElement::String => VarType::String,
                };
                let output_deps = match deps.get(&(i + 1)) {
                    Some(Some(list)) => Some(list.iter().filter_map(|&j| names.get(j - 1).cloned()).collect()),
                    _ => None,
                };
                VarInfo { name: v.name.clone(), vr: v.value_reference, ty, causality: v.causality.clone(), output_deps }
            })
            .collect::<Vec<_>>();
        let by_name = vars.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
        let model_name = md.model_name.clone();
        // debug logging only when asked for: errors reach the logger anyway,
        // and formatting every call's trace is costly on the hot path
        let instance = import
            .instantiate_cs(instance_name, false, crate::capture::verbose())
            .map_err(|e| anyhow!("{}: fmi2Instantiate of `{instance_name}` failed: {e}", path.display()))?;
        Ok(Fmu {
            name: instance_name.to_string(),
            path: path.to_path_buf(),
            model_name,
            vars,
            by_name,
            instance,
            _import: import,
        })
    }

    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    pub fn outputs(&self) -> impl Iterator<Item = &VarInfo> {
        self.vars.iter().filter(|v| v.causality == Causality::Output)
    }

    /// Turn an FMI error into a message with the FMU's own logged reason.
    fn fail(&self, call: &str, e: impl std::fmt::Display) -> anyhow::Error {
        match crate::capture::take_error(&self.name) {
            Some(reason) => anyhow!("{} ({}): {call} failed: {reason}", self.name, self.path.display()),
            None => anyhow!("{} ({}): {call} failed: {e}", self.name, self.path.display()),
        }
    }

    pub fn set_value(&mut self, var: &VarInfo, value: &Value) -> Result<()> {
        let vr = [var.vr];
        let r = match (var.ty, value) {
            (VarType::Real, Value::Real(x)) => self.instance.set_real(&vr, &[*x]).map(|_| ()),
            (VarType::Real, Value::Integer(x)) => self.instance.set_real(&vr, &[*x as f64]).map(|_| ()),
            (VarType::Integer, Value::Integer(x)) => self.instance.set_integer(&vr, &[*x]).map(|_| ()),
            (VarType::Boolean, Value::Boolean(b)) => self.instance.set_boolean(&vr, &[*b as i32]).map(|_| ()),
            (VarType::String, Value::String(s)) => {
                let c = std::ffi::CString::new(s.as_str()).map_err(|_| anyhow!("string has a NUL byte"))?;
                self.instance.set_string(&vr, &[c]).map(|_| ())
            }
            (ty, v) => bail!("{}.{} is {ty:?}, but the value {v:?} is not", self.name, var.name),
        };
        r.map_err(|e| self.fail(&format!("setting {} = {value:?}", var.name), e))
    }

    pub fn setup(&mut self, start: f64, stop: f64) -> Result<()> {
        self.instance.setup_experiment(None, start, Some(stop)).map_err(|e| self.fail("fmi2SetupExperiment", e))?;
        Common::enter_initialization_mode(&mut self.instance).map_err(|e| self.fail("fmi2EnterInitializationMode", e))?;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Result<()> {
        Common::exit_initialization_mode(&mut self.instance).map_err(|e| self.fail("fmi2ExitInitializationMode", e))?;
        Ok(())
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        match self.instance.get_real(vrs, out) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2GetReal", e)),
        }
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        match self.instance.set_real(vrs, values) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2SetReal", e)),
        }
    }

    #[inline]
    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        match self.instance.get_integer(vrs, out) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2GetInteger", e)),
        }
    }

    #[inline]
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        match self.instance.set_integer(vrs, values) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2SetInteger", e)),
        }
    }

    #[inline]
    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        match self.instance.get_boolean(vrs, out) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2GetBoolean", e)),
        }
    }

    #[inline]
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        match self.instance.set_boolean(vrs, values) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail("fmi2SetBoolean", e)),
        }
    }

    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<()> {
        match self.instance.do_step(t, h, true) {
            Ok(_) => Ok(()),
            Err(e) => Err(self.fail(&format!("fmi2DoStep at t = {t} s"), e)),
        }
    }

    pub fn terminate(&mut self) {
        let _ = Common::terminate(&mut self.instance);
    }
}
