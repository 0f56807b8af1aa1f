//! One loaded FMU instance: FMI 2.0 or 3.0, Co-Simulation, or Model
//! Exchange integrated by the master with its events; every variable type,
//! arrays, variables by name, output dependencies, typed get/set.
//! Everything above this module is the same for every kind of FMU.
//!
//! The archive is opened, unpacked and its binary checked and loaded by
//! `fmi_import`; its model description is read, against the official
//! schemas, by `model_description::read`.

mod backend;
pub mod buffer;
pub mod events;
mod solver;
mod state;

pub use buffer::{Buffer, Cell};
pub use events::EVENT_TIME_TOLERANCE;
pub use model_description::read::{ModelDescription, Variability};
pub use solver::{Dopri5Fault, IntegrationError, Tolerance};
pub use state::state_unsupported;
pub use system_format::values::hex;
pub use system_format::{did_you_mean, not_a_time, value_from_text, Causality, Interface, Solver, Value, Var, VarType};

use crate::error::{Error, Result, ValueFault};
use backend::Backend;
use events::Integrated;
use fmi_import::ffi::{fmi2, fmi3};
use fmi_import::{Archive, CallError, CallLog, Health, Kind, Library, LogSink, Standard, Stepped};
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// A variable as the engine moves it.
#[derive(Debug, Clone)]
pub struct VarInfo {
    pub name: String,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    /// For outputs: the inputs (by name) it depends on directly; `None`
    /// where the model description says "all".
    pub output_deps: Option<Vec<String>>,
    /// Its first start value as a number, where it has a numeric one.
    pub start: Option<f64>,
    /// 1 for a scalar; an array's elements, its dimensions set by their
    /// structural parameters.
    pub elements: usize,
    /// The size of each of an array's dimensions (empty for a scalar).
    pub sizes: Vec<usize>,
    /// FMI 3.0 (for the names of types in messages, and Enumeration's width).
    pub fmi3: bool,
    /// A structural parameter sets the size of this array.
    pub resizable: bool,
    /// `initial` as the model description gives it (`exact`, `approx`,
    /// `calculated`), if it does.
    pub initial: Option<String>,
}

impl system_format::Var for VarInfo {
    fn name(&self) -> &str {
        &self.name
    }
    fn ty(&self) -> VarType {
        self.ty
    }
    fn causality(&self) -> Causality {
        self.causality
    }
    fn elements(&self) -> usize {
        self.elements
    }
    fn fmi3(&self) -> bool {
        self.fmi3
    }
    fn resizable(&self) -> bool {
        self.resizable
    }
    fn settable(&self) -> bool {
        let start = matches!(self.initial.as_deref(), Some("exact" | "approx"));
        system_format::settable(self.causality) || (start && self.variability != Variability::Constant)
    }
}

impl VarInfo {
    /// Its values move in a buffer of this type (and size).
    pub fn buffer(&self) -> Buffer {
        Buffer::zeros(self.ty, self.fmi3, self.elements)
    }

    /// A discrete value: set in event mode only, for Model Exchange.
    pub fn is_discrete(&self) -> bool {
        !(self.ty.is_float() && self.variability == Variability::Continuous)
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    pub interface: Interface,
    pub solver: Solver,
    pub tolerance: Tolerance,
}

pub struct Fmu {
    pub name: String,
    pub path: PathBuf,
    pub model_name: String,
    /// 2 or 3
    pub fmi_version: u8,
    pub interface: Interface,
    pub vars: Vec<VarInfo>,
    /// The whole model description, as read.
    pub description: ModelDescription,
    by_name: HashMap<String, usize>,
    // field order: the instance is freed before the library is unloaded,
    // and the library before the unpacked archive is removed
    backend: Backend,
    /// Past `exitInitializationMode` (or put in a saved state) and not
    /// terminated or reset since:
    /// `terminate` is due (once).
    running: bool,
    _library: Library,
    _archive: Archive,
}

fn archive_error(path: &Path, reason: impl Into<String>) -> Error {
    Error::Archive { path: path.to_path_buf(), reason: reason.into() }
}

fn interface_word(i: Interface) -> &'static str {
    match i {
        Interface::CoSimulation => "Co-Simulation",
        Interface::ModelExchange => "Model Exchange",
    }
}

/// An archive opened, its entries checked, and its model description read
/// from it (validated against the schema of its standard, its
/// `modelIdentifier`s C identifiers), without unpacking anything:
/// [`Fmu::load_with`] unpacks it to load it.
pub fn open(path: &Path) -> Result<(Archive, ModelDescription)> {
    let archive = Archive::open(path).map_err(|e| archive_error(path, e.to_string()))?;
    let text = archive.model_description().map_err(|e| archive_error(path, e.to_string()))?;
    let md = model_description::read::read(&text).map_err(|e| archive_error(path, e.to_string()))?;
    Ok((archive, md))
}

/// What the master cannot run of an FMU, named, for a refusal before the
/// run: `None` if it can.
pub fn unsupported(md: &ModelDescription, interface: Interface) -> Option<String> {
    let offered: Vec<&str> = [
        (md.co_simulation.is_some(), "Co-Simulation"),
        (md.model_exchange.is_some(), "Model Exchange"),
        (md.scheduled_execution.is_some(), "Scheduled Execution (which the master does not run)"),
    ]
    .into_iter()
    .filter_map(|(has, name)| has.then_some(name))
    .collect();
    if md.interface(interface == Interface::ModelExchange).is_none() {
        return Some(format!(
            "the FMU has no {} interface (it has {})",
            interface_word(interface),
            if offered.is_empty() { "none".to_string() } else { offered.join(", ") }
        ));
    }
    let clocks: Vec<&str> = md
        .variables
        .iter()
        .filter(|v| v.ty == VarType::Clock || !v.clocks.is_empty())
        .map(|v| v.name.as_str())
        .collect();
    if !clocks.is_empty() {
        return Some(format!(
            "the FMU has clocks ({}): FMI 3.0 clocks and clocked variables are not run by this master",
            clocks.join(", ")
        ));
    }
    None
}

/// The dependencies of each output, by name.
fn output_dependencies(md: &ModelDescription) -> HashMap<String, Option<Vec<String>>> {
    md.outputs
        .iter()
        .map(|u| {
            let deps = u.dependencies.as_ref().map(|d| d.iter().map(|&i| md.variables[i].name.clone()).collect());
            (md.variables[u.variable].name.clone(), deps)
        })
        .collect()
}

impl Fmu {
    /// Unpack, read the model description, check and load the binary,
    /// instantiate for the chosen interface (and the master's solver for
    /// Model Exchange). The FMI version is read from the archive.
    pub fn load_with(path: &Path, instance_name: &str, opts: LoadOptions) -> Result<Fmu> {
        Self::load_logged(path, instance_name, opts, None)
    }

    /// [`Fmu::load_with`], every FMI call of the instance (its
    /// instantiation to its `FreeInstance`) logged to `calls` if given.
    pub fn load_logged(
        path: &Path,
        instance_name: &str,
        opts: LoadOptions,
        calls: Option<&std::sync::Arc<CallLog>>,
    ) -> Result<Fmu> {
        let (archive, md) = open(path)?;
        if let Some(why) = unsupported(&md, opts.interface) {
            return Err(archive_error(path, why));
        }
        let me = opts.interface == Interface::ModelExchange;
        let kind = if me { Kind::ModelExchange } else { Kind::CoSimulation };
        let standard = if md.fmi3 { Standard::Fmi3 } else { Standard::Fmi2 };
        let identifier = md.interface(me).map(|i| i.model_identifier.clone()).unwrap_or_default();
        let library = archive.load(standard, kind, &identifier).map_err(|e| archive_error(path, e.to_string()))?;
        let deps = output_dependencies(&md);
        let vars: Vec<VarInfo> = md
            .variables
            .iter()
            .map(|v| VarInfo {
                name: v.name.clone(),
                vr: v.value_reference,
                ty: v.ty,
                causality: v.causality,
                variability: v.variability,
                output_deps: deps.get(&v.name).cloned().flatten(),
                start: v.start.first().and_then(|s| s.trim().parse().ok()),
                elements: md.elements(v, &|_| None) as usize,
                sizes: md.sizes(v, &|_| None).into_iter().map(|n| n as usize).collect(),
                fmi3: md.fmi3,
                resizable: v.dimensions.iter().any(|d| matches!(d, model_description::read::Dimension::Variable(_))),
                initial: v.initial.clone(),
            })
            .collect();
        let verbose = crate::capture::verbose();
        let sink = LogSink::new(instance_name, verbose);
        let sink = if let Some(log) = calls { sink.log_calls(log.clone()) } else { sink };
        let failed = |e: fmi_import::LoadError| archive_error(path, e.to_string());
        let (states, indicators) = (md.continuous_states(), md.event_indicator_count());
        macro_rules! integrated {
            ($inst:expr) => {
                Integrated::new($inst, opts.solver, opts.tolerance, states, indicators)
            };
        }
        let backend = match &library {
            Library::Fmi2(lib) => {
                let uri = archive.resource_uri();
                let inst = fmi2::Instance::new(lib.clone(), kind, instance_name, &md.token, &uri, sink, verbose)
                    .map_err(failed)?;
                if me {
                    Backend::Me2(integrated!(inst))
                } else {
                    Backend::Cs2(inst)
                }
            }
            Library::Fmi3(lib) => {
                let resources = archive.resource_path();
                let inst = fmi3::Instance::new(lib.clone(), kind, instance_name, &md.token, &resources, sink, verbose)
                    .map_err(failed)?;
                if me {
                    Backend::Me3(integrated!(inst))
                } else {
                    Backend::Cs3(inst)
                }
            }
        };
        let by_name = vars.iter().enumerate().map(|(i, v)| (v.name.clone(), i)).collect();
        Ok(Fmu {
            name: instance_name.to_string(),
            path: path.to_path_buf(),
            model_name: md.model_name.clone(),
            fmi_version: if md.fmi3 { 3 } else { 2 },
            interface: opts.interface,
            vars,
            description: md,
            by_name,
            backend,
            running: false,
            _library: library,
            _archive: archive,
        })
    }

    pub fn var(&self, name: &str) -> Option<&VarInfo> {
        self.by_name.get(name).map(|&i| &self.vars[i])
    }

    pub fn outputs(&self) -> impl Iterator<Item = &VarInfo> {
        self.vars.iter().filter(|v| v.causality == Causality::Output)
    }

    /// A failed call as the engine's error, with the FMU's logged reason.
    #[cold]
    fn fail(&self, what: &str, e: CallError) -> Error {
        let reason = e
            .reason
            .clone()
            .or_else(|| self.backend.take_logged_errors())
            .unwrap_or_else(|| format!("returned {} (the FMU logged no reason)", e.status));
        // the layer's messages start with the call's name, already said
        let reason = reason.strip_prefix(&format!("{}: ", e.call)).map(str::to_string).unwrap_or(reason);
        Error::Call {
            instance: self.name.clone(),
            path: self.path.clone(),
            call: e.call.to_string(),
            what: what.to_string(),
            reason,
        }
    }

    fn value_error(&self, var: &VarInfo, fault: ValueFault) -> Error {
        Error::Value { instance: self.name.clone(), variable: var.name.clone(), fault }
    }

    /// Set `value` (a scalar, or an array's elements) to `var`.
    pub fn set_value(&mut self, var: &VarInfo, value: &Value) -> Result<()> {
        let buf = Buffer::from_value(&var.buffer(), value).map_err(|fault| self.value_error(var, fault))?;
        if buf.len() != var.elements {
            let fault = ValueFault::Elements { elements: var.elements, given: buf.len() };
            return Err(self.value_error(var, fault));
        }
        self.set(&[var.vr], &buf, var.is_discrete()).map_err(|e| match e {
            Error::Call { instance, path, call, reason, .. } => {
                Error::Call { instance, path, call, what: format!("(setting {} = {value}) ", var.name), reason }
            }
            other => other,
        })
    }

    /// The current values of `var`.
    pub fn get_value(&mut self, var: &VarInfo) -> Result<Value> {
        let mut buf = var.buffer();
        self.get(&[var.vr], &mut buf)?;
        Ok(buf.to_value())
    }

    /// Every value of the variables `vrs` (all of `buf`'s type) into `buf`.
    #[inline]
    pub fn get(&mut self, vrs: &[u32], buf: &mut Buffer) -> Result<()> {
        self.backend.get(vrs, buf).map_err(|e| self.fail("", e))
    }

    /// Set `buf` to the variables `vrs`; `discrete`: some are discrete (a
    /// Model Exchange instance takes them in event mode).
    pub fn set(&mut self, vrs: &[u32], buf: &Buffer, discrete: bool) -> Result<()> {
        if discrete {
            self.backend.before_discrete_set().map_err(|e| self.fail("", e))?;
        }
        self.backend.set(vrs, buf).map_err(|e| self.fail("", e))
    }

    /// Float64 (FMI 2.0 Real) values, the hot path of the loop.
    #[inline(always)]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.backend.get_real(vrs, out).map_err(|e| self.fail("", e))
    }

    #[inline(always)]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.backend.set_real(vrs, values).map_err(|e| self.fail("", e))
    }

    pub fn enter_configuration_mode(&mut self) -> Result<()> {
        self.backend.enter_configuration_mode().map_err(|e| self.fail("", e))
    }

    pub fn exit_configuration_mode(&mut self) -> Result<()> {
        self.backend.exit_configuration_mode().map_err(|e| self.fail("", e))
    }

    /// The arrays' elements, their dimensions taken from `size_of` (the
    /// value a structural parameter was set to, by value reference) or
    /// from their start values.
    pub fn resize_arrays(&mut self, size_of: &dyn Fn(u32) -> Option<u64>) {
        for (v, d) in self.vars.iter_mut().zip(&self.description.variables) {
            if !v.sizes.is_empty() {
                v.sizes = self.description.sizes(d, size_of).into_iter().map(|n| n as usize).collect();
                v.elements = v.sizes.iter().product();
            }
        }
    }

    pub fn setup(&mut self, start: f64, stop: f64) -> Result<()> {
        self.backend.setup(start, stop).map_err(|e| self.fail("", e))
    }

    /// Leave initialization; `Ok(true)` if the FMU ended the simulation there.
    pub fn exit_initialization(&mut self) -> Result<bool> {
        let left = self.backend.exit_initialization();
        // past it unless the FMU itself failed (a Model Exchange FMU's
        // event iteration may fail in the master's integrator after it)
        self.running = left.is_ok() || self.healthy();
        left.map_err(|e| self.fail("", e))
    }

    #[inline(always)]
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Stepped> {
        match self.backend.do_step(t, h) {
            Ok(s) => Ok(s),
            Err(e) => Err(self.fail(&format!("at t = {t} s "), e)),
        }
    }

    /// `Terminate`, once, on an instance past initialization that no call
    /// failed with Error or Fatal (the standard allows it on no other);
    /// on any other instance, or a second time, nothing is called.
    pub fn terminate(&mut self) -> Result<()> {
        if !std::mem::take(&mut self.running) || !self.healthy() {
            return Ok(());
        }
        self.backend.terminate().map_err(|e| self.fail("", e))
    }

    /// No call of this instance returned Error or Fatal (since a reset).
    pub fn healthy(&self) -> bool {
        self.backend.health() == Health::Healthy
    }

    /// `Terminate` is due: past initialization, healthy, not terminated.
    pub fn needs_terminate(&self) -> bool {
        self.running && self.healthy()
    }

    /// Back to the state after instantiation (start values), for the next
    /// run of a campaign on the same instance.
    pub fn reset(&mut self) -> Result<()> {
        self.running = false;
        self.backend.reset().map_err(|e| self.fail("", e))
    }
}

impl Drop for Fmu {
    /// A run that never reached the stepping loop's end (its caller
    /// failed between [`crate::start`] and the run): terminate what is
    /// due, a failure a warning. The loop's own way out has already
    /// terminated every instance, so this calls nothing then.
    fn drop(&mut self) {
        if let Err(e) = self.terminate() {
            log::warn!("{e}");
        }
    }
}
