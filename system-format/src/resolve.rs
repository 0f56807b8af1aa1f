//! Names resolved against the instances' variables: the one reading of a
//! system file, shared by the engine (which runs it) and packaging (which
//! writes it as SSP and OSP files). Every refusal names the place in the
//! file.

use crate::experiment::{Experiment, Field};
use crate::file::{ByName, SystemFile};
use crate::source::{Error, Source, Unresolved};
pub use crate::values::{value_for, value_from_text, Causality, Value, VarType};
use std::path::PathBuf;
use toml::Spanned;

/// What resolution needs of a variable; the engine's and packaging's
/// variable records implement it.
pub trait Var {
    fn name(&self) -> &str;
    fn ty(&self) -> VarType;
    fn causality(&self) -> Causality;
    /// Its elements: 1 for a scalar, the product of an array's dimensions.
    fn elements(&self) -> usize {
        1
    }
    /// Whether a structural parameter sets its size (the elements a value
    /// must have are then known only when that parameter is set).
    fn resizable(&self) -> bool {
        false
    }
    /// The elements a value given for it must have (`None`: any number).
    fn fixed_elements(&self) -> Option<usize> {
        (!self.resizable()).then(|| self.elements())
    }
    /// Whether a system file, `--set` or a campaign may give it a value
    /// before the run: a parameter (structural ones too), an input's start,
    /// or a variable whose start the standard lets the master set (FMI's
    /// `initial = "exact"` or `"approx"`).
    fn settable(&self) -> bool {
        settable(self.causality())
    }
    /// Whether it is an FMI 3.0 variable (messages then name its type as
    /// FMI 3.0 does: Float64, not Real).
    fn fmi3(&self) -> bool {
        false
    }
    /// Its type as its standard names it, and its elements for an array
    /// (`Float64[3]`).
    fn type_name(&self) -> String {
        let name = self.ty().name(self.fmi3());
        match self.elements() {
            1 => name.to_string(),
            n => format!("{name}[{n}]"),
        }
    }
}

/// The variables of one instance, and its model's name for messages.
pub struct Model<'a, V> {
    pub model_name: &'a str,
    pub vars: &'a [V],
}

/// A variable of an instance: indices into the instances and into that
/// instance's variables, as given to [`resolve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Port {
    pub instance: usize,
    pub var: usize,
}

/// The system with every name resolved.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub path: PathBuf,
    /// The instance names, in the file's (sorted) order.
    pub instances: Vec<String>,
    pub start_time: f64,
    pub stop_time: f64,
    pub step: f64,
    /// Values to set before initialization, in the file's order, then the
    /// overrides'.
    pub parameters: Vec<(Port, Value)>,
    /// Where each of `parameters` was given: `file:line:column`, or the
    /// command-line argument.
    pub origins: Vec<String>,
    /// (from an output, to an input): the explicit ones first, then those
    /// `connect_by_name` made.
    pub connections: Vec<(Port, Port)>,
    pub stop_when: Option<Port>,
    /// The recorded variables, if the file lists them.
    pub record: Option<Vec<Port>>,
    /// The file's events, by time (the file's order at equal times).
    pub events: Vec<Event>,
    /// results.csv holds every this many communication points (and the last).
    pub record_every: usize,
    /// `[output] discrete_as_reals`: Integer and Boolean columns as reals.
    pub discrete_as_reals: bool,
}

/// A change during the run: at the first communication point t_k with
/// t_k ≥ `time` − 1 ns (libcosim counts time in nanoseconds), before the
/// values cross the connections, each input of `sets` takes its value; it
/// keeps it, since no connection feeds it.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    pub time: f64,
    pub sets: Vec<(Port, Value)>,
    /// Where each of `sets` was given: `file:line:column`.
    pub origins: Vec<String>,
    /// Its place among the file's `[[event]]`s, from 0 (the list is in
    /// time order).
    pub index: usize,
}

/// Whether an event at `time` falls due at communication point `t`: the
/// one rule of every master that runs the file's events.
pub fn is_due(time: f64, t: f64) -> bool {
    t >= time - 1e-9
}

/// What a system file, `--set` and a campaign may set before the run: a
/// parameter (structural ones too) or an input's start.
pub fn settable(c: Causality) -> bool {
    matches!(c, Causality::Parameter | Causality::StructuralParameter | Causality::Input)
}

fn position<V: Var>(vars: &[V], name: &str) -> Option<usize> {
    vars.iter().position(|v| v.name() == name)
}

/// `; did you mean `X`?` for the candidate that `name` misses by case
/// alone, or else by one edit (a letter wrong, missing or added, or two
/// swapped), if there is exactly one such; empty otherwise. Every "has no
/// variable" and "unknown instance" message ends with it.
pub fn did_you_mean<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> String {
    nearest(name, candidates).map(|one| format!("; did you mean `{one}`?")).unwrap_or_default()
}

/// The one candidate that `name` nearly is (the same but for case, or one
/// edit away), if exactly one is.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let candidates: Vec<&str> = candidates.into_iter().collect();
    let by_case: Vec<&str> = candidates.iter().copied().filter(|c| c.eq_ignore_ascii_case(name)).collect();
    let near: Vec<&str> = if by_case.is_empty() {
        candidates.iter().copied().filter(|c| strsim::osa_distance(c, name) == 1).collect()
    } else {
        by_case
    };
    match near.as_slice() {
        [one] => Some(one),
        _ => None,
    }
}

/// `instance `inst` (Model) has no variable `name``, with a suggestion.
fn no_variable<V: Var>(inst: &str, m: &Model<'_, V>, name: &str) -> Unresolved {
    let suggestion = nearest(name, m.vars.iter().map(|v| v.name())).map(str::to_string);
    Unresolved::NoVariable { instance: inst.into(), model: m.model_name.to_string(), name: name.into(), suggestion }
}

/// `unknown instance `inst`` with the instances, and a suggestion.
fn no_instance(inst: &str, names: &[String]) -> Unresolved {
    let suggestion = nearest(inst, names.iter().map(String::as_str)).map(str::to_string);
    Unresolved::UnknownInstance { name: inst.into(), instances: names.to_vec(), suggestion }
}

/// Values given outside the file, e.g. on the command line; they take the
/// place of the file's.
#[derive(Debug, Clone, Default)]
pub struct Overrides {
    /// `(instance.variable, value as text)`: a parameter or input, the text
    /// read as the variable's type (a String's text as it is).
    pub sets: Vec<(String, String)>,
    pub stop_time: Option<f64>,
    /// In place of the file's communication `step` (s); the file's
    /// `[output] interval` must still be a whole number of steps.
    pub step: Option<f64>,
    /// In place of the file's `[output] interval`: every this many steps.
    pub record_every: Option<usize>,
}

/// Resolve `file` against `models`, one per instance in the file's order.
pub fn resolve<V: Var>(file: &SystemFile, src: &Source, models: &[Model<'_, V>]) -> Result<Resolved, Error> {
    resolve_with(file, src, models, &Overrides::default())
}

/// [`resolve`], then apply `overrides` with the same checks as the file's.
pub fn resolve_with<V: Var>(
    file: &SystemFile,
    src: &Source,
    models: &[Model<'_, V>],
    overrides: &Overrides,
) -> Result<Resolved, Error> {
    let mut r = resolve_file(file, src, models)?;
    let e = Experiment {
        start: r.start_time,
        stop: overrides.stop_time.unwrap_or(r.stop_time),
        step: overrides.step.unwrap_or(r.step),
    };
    // the one check of the experiment; a fault is the flag's that gave the
    // number (the file's own numbers were checked as it was read)
    if let Err(fault) = e.check() {
        let (argument, message) = match fault.field {
            Field::Step if overrides.step.is_some() => (format!("--step {}", e.step), fault.why),
            // the file's step, longer than the run the flag leaves
            Field::Step => (
                format!("--stop-time {}", e.stop),
                format!("leaves a run ({} s to {} s) shorter than the file's step = {} s", e.start, e.stop, e.step),
            ),
            Field::Stop | Field::Start => (format!("--stop-time {}", e.stop), fault.why),
        };
        return Err(Error::Argument { argument, message });
    }
    r.stop_time = e.stop;
    if let Some(step) = overrides.step {
        let fail = |message: String| Error::Argument { argument: format!("--step {step}"), message };
        r.step = step;
        if let Some(i) = &file.output.interval {
            let interval = *i.get_ref();
            let n = (interval / step).round();
            if !(n >= 1.0 && (n * step - interval).abs() <= 1e-9 * step.max(1.0)) {
                return Err(fail(format!(
                    "the file's interval = {interval} s ({}) is not a whole number of steps",
                    src.at(i.span())
                )));
            }
            r.record_every = n as usize;
        }
    }
    if let Some(n) = overrides.record_every {
        if n == 0 {
            return Err(Error::Argument { argument: "--record-every 0".into(), message: "must be 1 or more".into() });
        }
        r.record_every = n;
    }
    for (target, text) in &overrides.sets {
        let fail =
            |fault| Error::UnresolvedArgument { argument: format!("--set {target}={text}"), fault: Box::new(fault) };
        let (port, value) = parameter_from_text(models, &r.instances, target, text).map_err(fail)?;
        let origin = format!("--set {target}={text}");
        match r.parameters.iter().position(|(p, _)| *p == port) {
            Some(i) => (r.parameters[i].1, r.origins[i]) = (value, origin),
            None => {
                r.parameters.push((port, value));
                r.origins.push(origin);
            }
        }
    }
    Ok(r)
}

/// `instance.variable` = `text`, checked as a parameter of the file is.
fn parameter_from_text<V: Var>(
    models: &[Model<'_, V>],
    names: &[String],
    target: &str,
    text: &str,
) -> Result<(Port, Value), Unresolved> {
    let (inst, name) =
        target.split_once('.').ok_or_else(|| Unresolved::NotInstanceVariable { target: target.to_string() })?;
    let instance = names.iter().position(|n| n == inst).ok_or_else(|| no_instance(inst, names))?;
    let m = &models[instance];
    let var = position(m.vars, name).ok_or_else(|| no_variable(inst, m, name))?;
    let v = &m.vars[var];
    if !v.settable() {
        return Err(Unresolved::NotSettable { target: target.to_string() });
    }
    let value = value_from_text(v.ty(), v.fixed_elements(), text).ok_or_else(|| Unresolved::NotOfType {
        target: target.to_string(),
        type_name: v.type_name(),
        text: text.to_string(),
    })?;
    Ok((Port { instance, var }, value))
}

fn resolve_file<V: Var>(file: &SystemFile, src: &Source, models: &[Model<'_, V>]) -> Result<Resolved, Error> {
    let (start_time, stop_time, step) = file.times(src)?;
    let names: Vec<String> = file.instances.keys().map(|k| k.get_ref().clone()).collect();
    assert_eq!(names.len(), models.len(), "one model per instance");
    let r = Resolver { file, src, models, names };
    let (parameters, origins) = r.parameters()?;
    let mut connections = r.connections()?;
    r.connect_by_name(&mut connections)?;
    let Output { stop_when, record, record_every } = r.output(step)?;
    let events = r.events(&connections, start_time, stop_time)?;
    Ok(Resolved {
        path: src.path.to_path_buf(),
        instances: r.names,
        start_time,
        stop_time,
        step,
        parameters,
        origins,
        connections,
        stop_when,
        record,
        events,
        record_every,
        discrete_as_reals: file.output.discrete_as_reals,
    })
}

/// The parameters' values and, for each, where in the file it was written.
type Parameters = (Vec<(Port, Value)>, Vec<String>);

/// `stop_when`, `[output] record` and the interval in steps.
struct Output {
    stop_when: Option<Port>,
    record: Option<Vec<Port>>,
    record_every: usize,
}

/// One system file against its instances' variables, part by part.
struct Resolver<'a, 'm, V> {
    file: &'a SystemFile,
    src: &'a Source<'a>,
    models: &'a [Model<'m, V>],
    names: Vec<String>,
}

impl<V: Var> Resolver<'_, '_, V> {
    fn var(&self, p: Port) -> &V {
        &self.models[p.instance].vars[p.var]
    }

    /// `instance.variable` at its place in the file.
    fn find(&self, text: &Spanned<String>) -> Result<Port, Error> {
        let (src, names) = (self.src, &self.names);
        let s = text.get_ref();
        let (inst, name) =
            s.split_once('.').ok_or_else(|| src.error(text.span(), format!("`{s}` is not `instance.variable`")))?;
        let instance = names.iter().position(|n| n == inst).ok_or_else(|| {
            let hint = did_you_mean(inst, names.iter().map(String::as_str));
            src.error(
                text.span(),
                format!("unknown instance `{inst}` in `{s}` (instances: {}){hint}", names.join(", ")),
            )
        })?;
        let m = &self.models[instance];
        let var = position(m.vars, name).ok_or_else(|| src.unresolved(text.span(), no_variable(inst, m, name)))?;
        Ok(Port { instance, var })
    }

    /// Each instance's `parameters`, typed by their variables, with where
    /// each value was written.
    fn parameters(&self) -> Result<Parameters, Error> {
        let (src, names) = (self.src, &self.names);
        let (mut parameters, mut origins) = (Vec::new(), Vec::new());
        for (instance, inst) in self.file.instances.values().enumerate() {
            let m = &self.models[instance];
            for (key, value) in &inst.parameters {
                let name = key.get_ref();
                let Some(v) = position(m.vars, name) else {
                    return Err(src.unresolved(key.span(), no_variable(&names[instance], m, name)));
                };
                let p = Port { instance, var: v };
                let var = self.var(p);
                if !var.settable() {
                    return src.err(key.span(), format!("`{}.{name}` is not a parameter or input", names[instance]));
                }
                let Some(typed) = value_for(var.ty(), var.fixed_elements(), value.get_ref()) else {
                    let (ty, text) = (var.type_name(), value.get_ref());
                    return src.err(value.span(), format!("`{}.{name}` is {ty}; {text} does not fit", names[instance]));
                };
                parameters.push((p, typed));
                origins.push(src.at(value.span()).to_string());
            }
        }
        Ok((parameters, origins))
    }

    /// The explicit `[[connection]]`s: output to input, the same type and
    /// size, each input fed once.
    fn connections(&self) -> Result<Vec<(Port, Port)>, Error> {
        let src = self.src;
        let mut connections: Vec<(Port, Port)> = Vec::new();
        for c in &self.file.connections {
            let (from, to) = (self.find(&c.from)?, self.find(&c.to)?);
            let (out, inp) = (self.var(from), self.var(to));
            if out.causality() != Causality::Output {
                return src.err(c.from.span(), format!("`{}` is not an output", c.from.get_ref()));
            }
            if inp.causality() != Causality::Input {
                return src.err(c.to.span(), format!("`{}` is not an input", c.to.get_ref()));
            }
            if out.ty() != inp.ty() || out.elements() != inp.elements() {
                let (a, b) = (c.from.get_ref(), c.to.get_ref());
                let why = format!("`{a}` ({}) cannot feed `{b}` ({})", out.type_name(), inp.type_name());
                return src.err(c.to.span(), why);
            }
            if connections.iter().any(|(_, t)| *t == to) {
                return src.err(c.to.span(), format!("input `{}` is connected twice", c.to.get_ref()));
            }
            connections.push((from, to));
        }
        Ok(connections)
    }

    /// `connect_by_name`: `true` between every two instances, or the pairs
    /// it lists, after the explicit connections.
    fn connect_by_name(&self, connections: &mut Vec<(Port, Port)>) -> Result<(), Error> {
        let (src, names, models) = (self.src, &self.names, self.models);
        let Some(flag) = self.file.experiment.connect_by_name.as_ref() else {
            return Ok(());
        };
        let pairs: Vec<(usize, usize)> = match flag.get_ref() {
            ByName::Every(false) => return Ok(()),
            ByName::Every(true) => (0..models.len())
                .flat_map(|a| (0..models.len()).filter(move |&b| b != a).map(move |b| (a, b)))
                .collect(),
            ByName::Pairs(list) => {
                let mut pairs = Vec::new();
                for [from, to] in list {
                    let index = |n: &String| {
                        names
                            .iter()
                            .position(|x| x == n)
                            .ok_or_else(|| src.unresolved(flag.span(), no_instance(n, names)))
                    };
                    let (a, b) = (index(from)?, index(to)?);
                    if a == b {
                        return src.err(flag.span(), format!("connect_by_name: `{to}` to itself"));
                    }
                    pairs.push((a, b));
                }
                pairs
            }
        };
        connect_by_name(models, names, &pairs, connections).map_err(|fault| src.unresolved(flag.span(), fault))
    }

    /// `stop_when`, `[output] record` and `interval` (in steps).
    fn output(&self, step: f64) -> Result<Output, Error> {
        let (src, file) = (self.src, self.file);
        let stop_when = match &file.experiment.stop_when {
            None => None,
            Some(s) => {
                let p = self.find(s)?;
                if self.var(p).ty() != VarType::Boolean || self.var(p).causality() != Causality::Output {
                    return src.err(s.span(), format!("stop_when `{}` must be a Boolean output", s.get_ref()));
                }
                Some(p)
            }
        };
        let record = match &file.output.record {
            Some(list) => Some(list.iter().map(|r| self.find(r)).collect::<Result<Vec<_>, _>>()?),
            None => None,
        };
        let record_every = match &file.output.interval {
            None => 1,
            Some(i) => {
                let n = (*i.get_ref() / step).round();
                if !(n >= 1.0 && (n * step - *i.get_ref()).abs() <= 1e-9 * step.max(1.0)) {
                    let why = format!("interval = {} s is not a whole number of steps of {step} s", i.get_ref());
                    return src.err(i.span(), why);
                }
                n as usize
            }
        };
        Ok(Output { stop_when, record, record_every })
    }

    /// The `[[event]]`s, in time order: unconnected inputs set at a time
    /// within the run.
    fn events(&self, connections: &[(Port, Port)], start_time: f64, stop_time: f64) -> Result<Vec<Event>, Error> {
        let src = self.src;
        let mut events = Vec::new();
        for e in &self.file.events {
            let time = *e.time.get_ref();
            if !(time >= start_time && time < stop_time) {
                let why = format!("event time {time} s is outside the run [{start_time}, {stop_time}) s");
                return src.err(e.time.span(), why);
            }
            if e.set.is_empty() {
                return src.err(e.time.span(), "the event sets nothing: give `set = { \"instance.input\" = value }`");
            }
            let (mut sets, mut origins) = (Vec::new(), Vec::new());
            for (key, value) in &e.set {
                let p = self.find(key)?;
                let (name, var) = (key.get_ref(), self.var(p));
                if var.causality() != Causality::Input {
                    return src.err(key.span(), format!("`{name}` is not an input: an event sets inputs"));
                }
                if let Some((from, _)) = connections.iter().find(|(_, to)| *to == p) {
                    let source = format!("{}.{}", self.names[from.instance], self.var(*from).name());
                    let why = format!("`{name}` is connected to `{source}`: an event sets only unconnected inputs");
                    return src.err(key.span(), why);
                }
                let Some(typed) = value_for(var.ty(), var.fixed_elements(), value.get_ref()) else {
                    let ty = var.type_name();
                    return src.err(value.span(), format!("`{name}` is {ty}; {} does not fit", value.get_ref()));
                };
                sets.push((p, typed));
                origins.push(src.at(value.span()).to_string());
            }
            events.push(Event { time, sets, origins, index: events.len() });
        }
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        Ok(events)
    }
}

/// The `connect_by_name` rule over `pairs` of instances `(from, to)`: each
/// input of a `to` not connected explicitly takes the output of the same
/// name, type and size of its `from`s if exactly one has it; none leaves it
/// open; several are refused.
fn connect_by_name<V: Var>(
    models: &[Model<'_, V>],
    names: &[String],
    pairs: &[(usize, usize)],
    connections: &mut Vec<(Port, Port)>,
) -> Result<(), Unresolved> {
    for (b, mb) in models.iter().enumerate() {
        let froms: Vec<usize> = pairs.iter().filter(|(_, to)| *to == b).map(|(from, _)| *from).collect();
        if froms.is_empty() {
            continue;
        }
        for (vi, input) in mb.vars.iter().enumerate().filter(|(_, v)| v.causality() == Causality::Input) {
            let to = Port { instance: b, var: vi };
            if connections.iter().any(|(_, t)| *t == to) {
                continue; // an explicit connection wins
            }
            let sources: Vec<Port> = froms
                .iter()
                .filter_map(|&a| {
                    let v = position(models[a].vars, input.name())?;
                    let o = &models[a].vars[v];
                    let fits =
                        o.causality() == Causality::Output && o.ty() == input.ty() && o.elements() == input.elements();
                    fits.then_some(Port { instance: a, var: v })
                })
                .collect();
            match sources.as_slice() {
                [] => {}
                [from] => connections.push((*from, to)),
                many => {
                    return Err(Unresolved::SeveralOutputs {
                        instance: names[b].clone(),
                        input: input.name().to_string(),
                        outputs_of: many.iter().map(|p| names[p.instance].clone()).collect(),
                    });
                }
            }
        }
    }
    Ok(())
}
