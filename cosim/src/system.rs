//! A system ready to run: the system file read and resolved by the
//! `system_format` crate (errors name the file, line and column, and the
//! instance or variable at fault), its FMUs loaded.

use crate::error::{Error, Result};
use crate::fmu::{Fmu, LoadOptions, Tolerance, Value, VarInfo, VarType};
use fmi_import::CallLog;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use system_format::{resolve_with, Model, Source, SystemFile};

pub use system_format::Overrides;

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
    /// Where the file or the command line gave a parameter, by instance,
    /// type and value reference: the prefix of a message about it.
    pub origins: HashMap<(usize, VarType, u32), String>,
    pub connections: Vec<Connection>,
    pub stop_when: Option<Port>,
    pub record: Vec<Port>,
    /// The file's events, by time.
    pub events: Vec<Event>,
    /// results.csv holds every this many rows, and the last.
    pub record_every: usize,
    /// Integer and Boolean columns of results.csv as reals (`[output]
    /// discrete_as_reals`).
    pub discrete_as_reals: bool,
    /// A lone FMU's state carried across runs (`simulate`'s state files).
    pub states: States,
}

/// A lone FMU's state carried from one run to the next, as its own
/// serialized bytes (`simulate --initial-fmu-state-file` and
/// `--final-fmu-state-file`). Only for a system of one FMU
/// ([`System::of_one`]); [`crate::start`] refuses it for more.
#[derive(Debug, Clone, Default)]
pub struct States {
    /// Restore this state in place of the configuration and the
    /// initialization ([`crate::start`]): the FMU is put in it (it holds
    /// the mode it was saved in), then the parameters are set.
    pub restore: Option<Restore>,
    /// Save the FMU's state at the end of a run without a fault, before
    /// it is terminated ([`crate::Ended::state`]). The FMU is then given
    /// no stop time at its set-up: the state holds it, and a run from the
    /// state may go on past this run's end.
    pub save: bool,
}

/// A saved state to restore, and where it was given (a file, a flag):
/// the prefix of a message about restoring it.
#[derive(Debug, Clone)]
pub struct Restore {
    pub bytes: Vec<u8>,
    pub origin: String,
}

impl States {
    /// Anything asked of the FMU's state.
    pub fn any(&self) -> bool {
        self.restore.is_some() || self.save
    }
}

pub use system_format::experiment::{Experiment, ExperimentFault, Field};

/// Inputs set at a time of the run (`[[event]]` of the system file).
#[derive(Debug, Clone)]
pub struct Event {
    pub time: f64,
    pub sets: Vec<(Port, Value)>,
    /// Where the file gave each value, for a message about it.
    pub origins: Vec<String>,
    /// Its place among the file's `[[event]]`s, from 0 (`events` is in
    /// time order).
    pub index: usize,
}

impl System {
    /// Read and check a system file, load its FMUs, resolve every name
    /// (with `system_format`, as packaging does).
    pub fn load(path: &Path) -> Result<System> {
        Self::load_with(path, &Overrides::default())
    }

    /// [`System::load`], with values given outside the file (`--set`,
    /// `--stop-time`) in place of the file's.
    pub fn load_with(path: &Path, overrides: &Overrides) -> Result<System> {
        Self::load_logged(path, overrides, None)
    }

    /// [`System::load_with`], every FMI call of every instance logged to
    /// `calls` if given (`--log-fmi-calls`).
    pub fn load_logged(path: &Path, overrides: &Overrides, calls: Option<&std::sync::Arc<CallLog>>) -> Result<System> {
        let (file, text) = SystemFile::read(path)?;
        let src = Source { path, text: &text };
        file.times(&src)?; // before any FMU is opened
        let base = path.parent().unwrap_or(Path::new("."));
        let mut fmus = Vec::new();
        for spec in file.instance_specs(&src)? {
            let tolerance = spec.tolerance.map_or_else(Tolerance::default, |v| Tolerance { rtol: v, atol: v });
            let opts = LoadOptions { interface: spec.interface, solver: spec.solver, tolerance };
            let fmu = Fmu::load_logged(&base.join(&spec.fmu), &spec.name, opts, calls).map_err(|e| {
                Error::Instance { at: spec.fmu_at.clone(), instance: spec.name.clone(), error: Box::new(e) }
            })?;
            fmus.push(fmu);
        }
        let models: Vec<Model<'_, VarInfo>> =
            fmus.iter().map(|f| Model { model_name: &f.model_name, vars: &f.vars }).collect();
        let r = resolve_with(&file, &src, &models, overrides)?;
        let experiment = Experiment { start: r.start_time, stop: r.stop_time, step: r.step };
        experiment.check().map_err(|fault| Error::Experiment { path: path.to_path_buf(), fault })?;
        let port = |p: system_format::Port| Port { fmu: p.instance, var: fmus[p.instance].vars[p.var].clone() };
        let parameters: Vec<(Port, Value)> = r.parameters.iter().map(|(p, v)| (port(*p), v.clone())).collect();
        let origins =
            parameters.iter().zip(&r.origins).map(|((p, _), o)| ((p.fmu, p.var.ty, p.var.vr), o.clone())).collect();
        let connections =
            r.connections.iter().map(|&(from, to)| Connection { from: port(from), to: port(to) }).collect();
        let stop_when = r.stop_when.map(port);
        let events = r
            .events
            .iter()
            .map(|e| Event {
                time: e.time,
                sets: e.sets.iter().map(|(p, v)| (port(*p), v.clone())).collect(),
                origins: e.origins.clone(),
                index: e.index,
            })
            .collect();
        let record = match &r.record {
            Some(list) => list.iter().map(|p| port(*p)).collect(),
            None => fmus
                .iter()
                .enumerate()
                .flat_map(|(i, f)| {
                    f.outputs().filter(|v| v.ty != VarType::Clock).map(move |v| Port { fmu: i, var: v.clone() })
                })
                .collect(),
        };
        Ok(System {
            path: path.to_path_buf(),
            start_time: r.start_time,
            stop_time: r.stop_time,
            step: r.step,
            fmus,
            parameters,
            origins,
            connections,
            stop_when,
            record,
            events,
            record_every: r.record_every,
            discrete_as_reals: r.discrete_as_reals,
            states: States::default(),
        })
    }

    /// One FMU alone (`simulate`): no connections, no events, `record`
    /// recorded at every communication point, `parameters` set before
    /// initialization (structural ones in configuration mode) with where
    /// each was given. The experiment is checked.
    pub fn of_one(
        fmu: Fmu,
        e: Experiment,
        parameters: Vec<(Port, Value)>,
        origins: Vec<String>,
        record: Vec<Port>,
    ) -> Result<System> {
        e.check().map_err(|fault| Error::Experiment { path: fmu.path.clone(), fault })?;
        let origins = parameters.iter().zip(origins).map(|((p, _), o)| ((p.fmu, p.var.ty, p.var.vr), o)).collect();
        Ok(System {
            path: fmu.path.clone(),
            start_time: e.start,
            stop_time: e.stop,
            step: e.step,
            fmus: vec![fmu],
            parameters,
            origins,
            connections: Vec::new(),
            stop_when: None,
            record,
            events: Vec::new(),
            record_every: 1,
            discrete_as_reals: false,
            states: States::default(),
        })
    }

    /// The experiment the system runs.
    pub fn experiment(&self) -> Experiment {
        Experiment { start: self.start_time, stop: self.stop_time, step: self.step }
    }

    /// The communication steps from the start time to the stop time.
    pub fn steps(&self) -> usize {
        ((self.stop_time - self.start_time) / self.step).round() as usize
    }

    pub fn port_name(&self, p: &Port) -> String {
        format!("{}.{}", self.fmus[p.fmu].name, p.var.name)
    }
}
