//! The system file as serde reads it: unknown keys are refused, and every
//! value a message may point at keeps its span. The types of its own
//! values live here too (an instance's [`Interface`] and [`Solver`], and
//! [`not_a_time`]), so that [`crate::resolve`] reads this module and not
//! the other way round.

use crate::experiment::{self, Field};
use crate::source::{Error, Location, Source};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use toml::Spanned;

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SystemFile {
    pub experiment: Experiment,
    /// By name; the engine steps and records instances in this (sorted) order.
    pub instances: BTreeMap<Spanned<String>, Instance>,
    #[serde(default, rename = "connection")]
    pub connections: Vec<Connection>,
    #[serde(default)]
    pub output: Output,
    /// Changes at given times of the run, in the file's order.
    #[serde(default, rename = "event")]
    pub events: Vec<Event>,
}

/// `[[event]]`: at `time`, the inputs of `set` take their values and keep
/// them (`set = { "plant.current_N" = 0.1 }`).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    pub time: Spanned<f64>,
    pub set: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    #[serde(default)]
    pub start_time: f64,
    pub stop_time: Spanned<f64>,
    pub step: Spanned<f64>,
    /// `instance.variable`, a Boolean output: the run ends when it is true.
    pub stop_when: Option<Spanned<String>>,
    /// `true`: connect every input to the output of the same name and type
    /// of another instance, if exactly one has it. A list of instance pairs
    /// `[["from", "to"], …]`: the inputs of each `to` take the outputs of
    /// the same name of its `from` only (where several instances give the
    /// same names, as a vehicle's plant and its navigation).
    pub connect_by_name: Option<Spanned<ByName>>,
}

/// The two forms of `connect_by_name`.
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum ByName {
    Every(bool),
    /// (serde's untagged enums lose the spans inside: a message about a
    /// pair points at `connect_by_name`)
    Pairs(Vec<[String; 2]>),
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Instance {
    /// The `.fmu` file, relative to the system file.
    pub fmu: Spanned<String>,
    /// "co-simulation" (default) or "model-exchange": the master then
    /// integrates the FMU's states itself.
    #[serde(default)]
    pub interface: Interface,
    /// The master's integrator for Model Exchange: "rk4" (default) or
    /// "dopri5" (adaptive, with `tolerance`, relative and absolute).
    #[serde(default)]
    pub solver: Solver,
    pub tolerance: Option<Spanned<f64>>,
    #[serde(default)]
    pub parameters: BTreeMap<Spanned<String>, Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Connection {
    pub from: Spanned<String>,
    pub to: Spanned<String>,
}

#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub struct Output {
    /// The columns of results.csv; every non-String output when absent.
    pub record: Option<Vec<Spanned<String>>>,
    /// Seconds between the rows of results.csv, a whole number of steps;
    /// every step when absent. The last row is always written.
    pub interval: Option<Spanned<f64>>,
    /// Write Integer and Boolean columns as reals (`3.0`, `1.0`), as
    /// releases before 0.3 did; otherwise as fmusim writes them (`3`,
    /// `true`).
    #[serde(default)]
    pub discrete_as_reals: bool,
}

/// Which of an FMU's interfaces to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Interface {
    #[default]
    CoSimulation,
    /// The master integrates the FMU's states itself.
    ModelExchange,
}

/// Which integrator the master uses for a Model Exchange FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Solver {
    /// Fixed-step RK4 at the communication step.
    #[default]
    Rk4,
    /// Adaptive Dormand–Prince 5(4), with the instance's tolerance.
    Dopri5,
}

/// Why a time (the file's step, or one given on the command line) is
/// none: not a number, or not finite.
pub fn not_a_time(t: f64) -> Option<String> {
    if t.is_nan() {
        Some("is not a number (a time in seconds)".into())
    } else if t.is_infinite() {
        Some("must be finite (a time in seconds)".into())
    } else {
        None
    }
}

/// One instance as the engine loads it: checked before any FMU is opened.
#[derive(Debug, Clone)]
pub struct InstanceSpec {
    pub name: String,
    pub fmu: String,
    /// Where `fmu = …` is, for a message about loading it.
    pub fmu_at: Location,
    pub interface: Interface,
    pub solver: Solver,
    /// Relative and absolute tolerance of an adaptive solver.
    pub tolerance: Option<f64>,
}

impl SystemFile {
    /// Read a system file: its text (for messages) and its structure.
    pub fn read(path: &Path) -> Result<(SystemFile, String), Error> {
        let text = std::fs::read_to_string(path).map_err(|source| Error::Read { path: path.to_path_buf(), source })?;
        let file = Source { path, text: &text }.parse()?;
        Ok((file, text))
    }

    /// The experiment's numbers, checked ([`experiment::Experiment::check`], the fault
    /// at its key's place): `(start_time, stop_time, step)`.
    pub fn times(&self, src: &Source) -> Result<(f64, f64, f64), Error> {
        let ex = &self.experiment;
        let e =
            experiment::Experiment { start: ex.start_time, stop: *ex.stop_time.get_ref(), step: *ex.step.get_ref() };
        if let Err(fault) = e.check() {
            let span = match fault.field {
                Field::Step => ex.step.span(),
                // start_time has no span of its own (it may be left out):
                // a start after the stop is the stop's fault
                Field::Start | Field::Stop => ex.stop_time.span(),
            };
            return src.err(span, format!("{} = {fault}", fault.field.key()));
        }
        Ok((e.start, e.stop, e.step))
    }

    /// The instances in order, their options checked.
    pub fn instance_specs(&self, src: &Source) -> Result<Vec<InstanceSpec>, Error> {
        self.instances
            .iter()
            .map(|(name, inst)| {
                let tolerance = match &inst.tolerance {
                    None => None,
                    Some(tol) => {
                        let v = *tol.get_ref();
                        if !(v > 0.0 && v < 1.0) {
                            return src.err(tol.span(), format!("tolerance = {v} must be in (0, 1)"));
                        }
                        Some(v)
                    }
                };
                Ok(InstanceSpec {
                    name: name.get_ref().clone(),
                    fmu: inst.fmu.get_ref().clone(),
                    fmu_at: src.at(inst.fmu.span()),
                    interface: inst.interface,
                    solver: inst.solver,
                    tolerance,
                })
            })
            .collect()
    }

    /// The text with every instance's `fmu = "…"` replaced by `new(old)`
    /// (`None` keeps it), all else — comments included — unchanged.
    pub fn with_fmu_paths(&self, text: &str, new: impl Fn(&str) -> Option<String>) -> String {
        let mut edits: Vec<_> = self
            .instances
            .values()
            .filter_map(|i| new(i.fmu.get_ref()).map(|n| (i.fmu.span(), toml::Value::String(n).to_string())))
            .collect();
        edits.sort_by_key(|(span, _)| std::cmp::Reverse(span.start));
        let mut out = text.to_string();
        for (span, quoted) in edits {
            out.replace_range(span, &quoted);
        }
        out
    }
}
