//! `simulate`: one FMU alone, inputs from a CSV, outputs to a CSV, like
//! `fmpy simulate` and fmusim. Every variable type; an array's elements in
//! columns of their own (`y[1]`, `y[2]`, …). The run is the engine's one
//! stepping loop ([`cosim::Started::run_with`]) on a system of this one
//! FMU: the same configuration and initialization as `run`, the same rule
//! for the last row, the same one check of the experiment.
//!
//! Inputs as fmpy and fmusim set them: a continuous Real input (Float32,
//! Float64, continuous variability) is interpolated linearly between the
//! rows around the time, a discrete one (Integer, Boolean, String, a
//! discrete or tunable Real, ...) holds its row's value until the next
//! row; at a time given twice (an input event) the earlier row is the
//! value before it (the first row, at the start) and the later row the
//! value after it (for the step from it). `--hold-inputs` holds every
//! input, as earlier releases did. Outputs are sampled as fmpy samples
//! them: the row of t_k after the step to t_k, before the inputs of t_k
//! are set. A Model Exchange FMU is integrated by the master's solver,
//! with its events, its inputs held over each communication step. An FMU
//! that ends the simulation ends it: its last row, and a line saying so,
//! exit status 0. `--check-reference` replays the FMU's own reference
//! experiment (FMI-LS-REF) and compares ([`crate::reference`]).
//!
//! As fmusim 0.8: `--log-fmi-calls` ([`crate::calls`]), the state files
//! ([`crate::fmu_state`]: a saved state restored in place of the
//! initialization, the final state saved before `Terminate`, both by the
//! engine, [`cosim::States`]), `--start-time`, and `--plot` (drawn from
//! the rows, kept in a trace beside the CSV: [`crate::plots::simulate`]).

use crate::fmu::{Buffer, Causality, Fmu, Interface, LoadOptions, Solver, Tolerance, Value, VarInfo, VarType};
use crate::record::{CsvSink, Kind, Recorder, Trace};
use crate::system::{Port, System};
use anyhow::{anyhow, bail, Context, Result};
use cosim::{Ended, Experiment, Field};
use fmi_import::CallLog;
use std::path::{Path, PathBuf};
use std::sync::Arc;

#[derive(clap::Args)]
pub struct Args {
    /// The FMU to simulate
    fmu: PathBuf,
    /// Input table: a `time` column and columns named like the FMU's inputs
    /// (an array as `u[1]`, `u[2]`, … or one `u` cell, spaces between);
    /// continuous Real inputs interpolated linearly between rows, the
    /// others held, a time given twice an input event. Without it every
    /// input keeps its start value (see `gannet-master info`) or its --set value
    #[arg(long)]
    input: Option<PathBuf>,
    /// Hold every input of --input from its row's time to the next row's
    /// (no interpolation), as earlier releases did
    #[arg(long)]
    hold_inputs: bool,
    /// Record only this variable (repeatable; any variable of the FMU, an
    /// array whole) [default: every output]
    #[arg(long = "output-variable", value_name = "NAME")]
    output_variables: Vec<String>,
    /// Stop time (s) [default: the FMU's default experiment's, else 10]
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    stop_time: Option<f64>,
    /// Communication step (s) [default: the default experiment's, else the
    /// FMU's fixed internal step, else the run / 500]
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    step: Option<f64>,
    /// Start time (s) [default: the FMU's default experiment's, else 0]
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    start_time: Option<f64>,
    /// Log every FMI call with its arguments and status, one line each, to
    /// standard error, or to FILE (--log-fmi-calls=FILE)
    #[arg(long, num_args = 0..=1, require_equals = true, value_name = "FILE")]
    log_fmi_calls: Option<Option<PathBuf>>,
    /// Start from the FMU state serialized in FILE (as fmusim writes it), in
    /// place of the initialization; give --start-time the state's time
    #[arg(long, value_name = "FILE")]
    initial_fmu_state_file: Option<PathBuf>,
    /// Write the FMU's serialized state to FILE at the end of the run
    #[arg(long, value_name = "FILE")]
    final_fmu_state_file: Option<PathBuf>,
    /// Draw up to 8 outputs over time, one panel each, into FILE.svg and a PNG beside it
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Set a parameter or input start value: name=value (repeatable; an
    /// array's elements with spaces between)
    #[arg(long = "set", value_name = "NAME=VALUE")]
    set: Vec<String>,
    /// Output CSV [default: standard output]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Which interface of the FMU to use: co-simulation or model-exchange
    #[arg(long, default_value = "co-simulation", value_parser = ["co-simulation", "model-exchange"])]
    interface: String,
    /// Model Exchange only: the master's solver, rk4 (one step per
    /// communication step) or dopri5 (adaptive)
    #[arg(long, default_value = "rk4", value_parser = ["rk4", "dopri5"])]
    solver: String,
    /// dopri5's relative and absolute tolerance
    #[arg(long)]
    tolerance: Option<f64>,
    /// Replay the FMU's own reference experiment (FMI-LS-REF) and print
    /// each column's largest deviation; exit status 1 beyond --check-tolerance
    #[arg(long)]
    check_reference: bool,
    /// The deviation --check-reference allows, relative to a column's largest value
    #[arg(long, default_value_t = 1e-9, value_name = "TOL")]
    check_tolerance: f64,
}

/// The engine's one check of the experiment, its fault named by the flag
/// that gives the number (or the model description, for a start not
/// given by `--start-time`).
pub fn check_experiment(e: &Experiment, start_given: bool) -> Result<()> {
    e.check().map_err(|fault| {
        let flag = match fault.field {
            Field::Start if start_given => "--start-time",
            Field::Start => "the default experiment's startTime",
            Field::Stop => "--stop-time",
            Field::Step => "--step",
        };
        anyhow!("{flag} {fault}")
    })
}

/// An input column: the variable, and the element it sets (None: all of
/// an array, from one cell separated by spaces).
struct InputColumn {
    var: VarInfo,
    element: Option<usize>,
}

/// The input table: one row of values per time, every input's values as
/// a buffer ready to set.
pub struct Inputs {
    times: Vec<f64>,
    vars: Vec<VarInfo>,
    rows: Vec<Vec<Buffer>>,
    /// Every input held (`--hold-inputs`): no interpolation, no input event.
    hold: bool,
    /// The time of the first values set (before the first row).
    first_at: Option<f64>,
}

/// The variable a column names: itself, or an element of an array
/// (`u[2]`, 1-based).
fn column_variable(fmu: &Fmu, name: &str) -> Option<(VarInfo, Option<usize>)> {
    if let Some(v) = fmu.var(name) {
        return Some((v.clone(), None));
    }
    let (base, rest) = name.split_once('[')?;
    let v = fmu.var(base)?;
    let names = cosim::exchange::element_names(v);
    let element = names.iter().position(|e| e.as_str() == format!("[{rest}"))?;
    Some((v.clone(), Some(element)))
}

/// Read an input table for `fmu`: each column an input (by name, or an
/// element of an array input), each cell of its type.
pub fn read_inputs(path: &Path, fmu: &Fmu) -> Result<Inputs> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let headers = r.headers().with_context(|| format!("{}: header", path.display()))?.clone();
    if headers.get(0).map(str::trim) != Some("time") {
        bail!("{}:1: the first column must be `time`", path.display());
    }
    let mut columns = Vec::new();
    for h in headers.iter().skip(1) {
        let h = h.trim();
        let (var, element) = column_variable(fmu, h).ok_or_else(|| {
            let hint = crate::fmu::did_you_mean(h, fmu.vars.iter().map(|v| v.name.as_str()));
            anyhow!("{}:1: the FMU has no variable `{h}`{hint}", path.display())
        })?;
        if var.causality != Causality::Input {
            bail!("{}:1: `{h}` is not an input", path.display());
        }
        columns.push(InputColumn { var, element });
    }
    let mut vars: Vec<VarInfo> = Vec::new();
    for c in &columns {
        if !vars.iter().any(|v| v.vr == c.var.vr && v.ty == c.var.ty) {
            vars.push(c.var.clone());
        }
    }
    let (mut times, mut rows): (Vec<f64>, Vec<Vec<Buffer>>) = (Vec::new(), Vec::new());
    for (i, rec) in r.records().enumerate() {
        let line = i + 2;
        let rec = rec.with_context(|| format!("{}:{line}", path.display()))?;
        if rec.len() != columns.len() + 1 {
            bail!("{}:{line}: {} values, expected {}", path.display(), rec.len(), columns.len() + 1);
        }
        let time: f64 =
            rec[0].trim().parse().map_err(|e| anyhow!("{}:{line}: time `{}`: {e}", path.display(), &rec[0]))?;
        // each variable's values: the previous row's (or the start), then this row's cells
        let mut values: Vec<Vec<Value>> = match rows.last() {
            Some(prev) => prev.iter().map(|b: &Buffer| flatten(b.to_value())).collect(),
            None => vars.iter().map(|v| flatten(start_value(fmu, v))).collect(),
        };
        for (c, cell) in columns.iter().zip(rec.iter().skip(1)) {
            let Some(k) = vars.iter().position(|v| v.vr == c.var.vr && v.ty == c.var.ty) else { continue };
            let elements = if c.element.is_some() { 1 } else { c.var.elements };
            let value = cosim::fmu::value_from_text(c.var.ty, Some(elements), cell).ok_or_else(|| {
                anyhow!(
                    "{}:{line}: `{cell}` is not a {} for `{}`",
                    path.display(),
                    c.var.ty.name(c.var.fmi3),
                    c.var.name
                )
            })?;
            match c.element {
                Some(e) => values[k][e] = value,
                None => values[k] = flatten(value),
            }
        }
        let row = vars
            .iter()
            .zip(values)
            .map(|(v, vals)| {
                let value = if vals.len() == 1 { vals[0].clone() } else { Value::Array(vals) };
                Buffer::from_value(&v.buffer(), &value)
                    .map_err(|e| anyhow!("{}:{line}: `{}` {e}", path.display(), v.name))
            })
            .collect::<Result<Vec<_>>>()?;
        times.push(time);
        rows.push(row);
    }
    Ok(Inputs { times, vars, rows, hold: false, first_at: None })
}

/// A value's elements, one by one.
fn flatten(v: Value) -> Vec<Value> {
    match v {
        Value::Array(items) => items,
        v => vec![v],
    }
}

/// A variable's start value from the model description, as a value of its
/// type (0, false or empty where none is given).
fn start_value(fmu: &Fmu, v: &VarInfo) -> Value {
    let texts = fmu
        .description
        .variables
        .iter()
        .find(|d| d.value_reference == v.vr && d.ty == v.ty)
        .map(|d| d.start.clone())
        .unwrap_or_default();
    let text = texts.join(" ");
    cosim::fmu::value_from_text(v.ty, Some(v.elements), &text).unwrap_or_else(|| v.buffer().to_value())
}

/// Where a time falls in the table: the row whose value a held input
/// takes, and for a continuous one the next row and how far towards it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct At {
    row: usize,
    towards: Option<(usize, f64)>,
}

impl Inputs {
    /// Hold every input (`--hold-inputs`).
    pub fn held(self) -> Inputs {
        Inputs { hold: true, ..self }
    }

    /// Where `t` falls. A row within 1e-9 (relative) of `t` is at `t`:
    /// after an event the last of them, before it the first. Before the
    /// first row the first holds, after the last the last.
    fn at(&self, t: f64, after: bool) -> Option<At> {
        let eps = 1e-9 * t.abs().max(1.0);
        let last_at_or_before = self.times.iter().rposition(|&ti| ti <= t + eps);
        let row = if after || self.hold {
            last_at_or_before.unwrap_or(0)
        } else {
            match self.times.iter().position(|&ti| (ti - t).abs() <= eps) {
                Some(first) => first,
                None => last_at_or_before.unwrap_or(0),
            }
        };
        let t0 = *self.times.get(row)?;
        let next = row + 1;
        let towards = match self.times.get(next) {
            Some(&t1) if !self.hold && last_at_or_before.is_some() && (t - t0).abs() > eps && t1 > t0 => {
                Some((next, (t - t0) / (t1 - t0)))
            }
            _ => None,
        };
        Some(At { row, towards })
    }

    /// Set the inputs at `t` (`after`: the values after an event there).
    fn set_at(&self, fmu: &mut Fmu, t: f64, after: bool) -> cosim::Result<()> {
        let Some(at) = self.at(t, after) else { return Ok(()) };
        for (k, v) in self.vars.iter().enumerate() {
            let held = &self.rows[at.row][k];
            match (at.towards, held) {
                (Some((next, f)), Buffer::F64(x0)) if !v.is_discrete() => {
                    let Buffer::F64(x1) = &self.rows[next][k] else { continue };
                    // fmusim's form: exact where the two rows are equal
                    let x: Vec<f64> = x0.iter().zip(x1).map(|(a, b)| a + f * (b - a)).collect();
                    fmu.set(&[v.vr], &Buffer::F64(x), false)?;
                }
                (Some((next, f)), Buffer::F32(x0)) if !v.is_discrete() => {
                    let Buffer::F32(x1) = &self.rows[next][k] else { continue };
                    let x: Vec<f32> = x0.iter().zip(x1).map(|(a, b)| a + (f as f32) * (b - a)).collect();
                    fmu.set(&[v.vr], &Buffer::F32(x), false)?;
                }
                _ => fmu.set(&[v.vr], held, v.is_discrete())?,
            }
        }
        Ok(())
    }
}

impl cosim::Stimulus for Inputs {
    /// Before the first row the values before an event at the start; for
    /// each step the values after an event at its start. At the start the
    /// table is set again only where it has an event there, so that an
    /// FMU sees each value once.
    fn apply(&mut self, fmus: &mut [Fmu], t: f64, first: bool) -> cosim::Result<()> {
        let [fmu] = fmus else { return Ok(()) };
        if first {
            self.first_at = Some(t);
            return self.set_at(fmu, t, self.hold);
        }
        if self.first_at == Some(t) && self.at(t, true) == self.at(t, self.hold) {
            return Ok(());
        }
        self.set_at(fmu, t, true)
    }
}

/// What a run of one FMU is: the archive, how it is loaded, what is set
/// and recorded, the experiment, the input table.
pub struct OneFmu<'a> {
    pub path: &'a Path,
    pub opts: LoadOptions,
    /// `name=value` of `--set`.
    pub sets: &'a [String],
    /// `--output-variable`: empty for every output.
    pub outputs: &'a [String],
    pub experiment: Experiment,
    pub input: Option<&'a Path>,
    pub hold_inputs: bool,
    /// Where the FMU's calls are logged, if they are.
    pub calls: Option<&'a Arc<CallLog>>,
    /// A state to restore in place of the initialization, and whether to
    /// save the state at the end ([`Ended::state`]).
    pub states: cosim::States,
}

/// The columns of a run: names (`time` first) and how each is written.
pub struct Columns {
    pub names: Vec<String>,
    pub kinds: Vec<Kind>,
}

/// Load the FMU, configure and initialize it as `run` does (the engine's
/// [`cosim::start`]), read the input table, open the recorder with `open`
/// (only once all of that has gone well; it is shown the columns and the
/// initialized FMU), and run the engine's loop. The run's own result
/// comes with the recorder: an FMU's fault is in the [`Ended`], a
/// recorder's is the error.
pub fn run_one<R: Recorder>(
    one: &OneFmu<'_>,
    open: impl FnOnce(&Columns, &Fmu) -> Result<R>,
) -> Result<(R, Columns, cosim::Result<Ended>)> {
    let fmu = Fmu::load_logged(one.path, "instance", one.opts, one.calls)?;
    let (parameters, origins) = parameters(&fmu, one.sets)?;
    let record = recorded(&fmu, one.outputs)?;
    let mut sys = System::of_one(fmu, one.experiment, parameters, origins, record)?;
    sys.states = one.states.clone();
    let started = cosim::start(&mut sys)?;
    let fmu = &started.system().fmus[0];
    let inputs = one.input.map(|p| read_inputs(p, fmu)).transpose()?;
    let mut inputs = inputs.map(|i| if one.hold_inputs { i.held() } else { i });
    let prefix = format!("{}.", fmu.name);
    let names = started.columns().into_iter().map(|c| c.strip_prefix(&prefix).map_or(c.clone(), str::to_string));
    let columns = Columns { names: names.collect(), kinds: started.kinds() };
    let mut recorder = open(&columns, fmu)?;
    let stimulus = inputs.as_mut().map(|i| i as &mut dyn cosim::Stimulus);
    let ended = started.run_with(&mut recorder, None, stimulus);
    Ok((recorder, columns, ended))
}

/// The `--set` values as the engine's parameters, each with where it was
/// given (structural parameters are set in configuration mode, first).
/// Parameters with their values, and where each was given.
type Given = (Vec<(Port, Value)>, Vec<String>);

fn parameters(fmu: &Fmu, sets: &[String]) -> Result<Given> {
    let (mut parameters, mut origins) = (Vec::new(), Vec::new());
    for kv in sets {
        let (k, v) = kv.split_once('=').ok_or_else(|| anyhow!("--set `{kv}` is not NAME=VALUE"))?;
        let var = fmu.var(k).ok_or_else(|| {
            let hint = crate::fmu::did_you_mean(k, fmu.vars.iter().map(|v| v.name.as_str()));
            anyhow!("--set: the FMU has no variable `{k}`{hint}")
        })?;
        // an array a structural parameter sizes takes any number here,
        // checked against its size once that is set
        let elements = (!var.resizable).then_some(var.elements);
        let value = cosim::fmu::value_from_text(var.ty, elements, v)
            .ok_or_else(|| anyhow!("--set {k}: `{v}` is not a {}", crate::fmu::Var::type_name(var)))?;
        parameters.push((Port { fmu: 0, var: var.clone() }, value));
        origins.push(format!("--set {kv}"));
    }
    Ok((parameters, origins))
}

/// The variables recorded: those of `--output-variable` (any variable but
/// a Clock, by name), or every output.
fn recorded(fmu: &Fmu, names: &[String]) -> Result<Vec<Port>> {
    if names.is_empty() {
        let outputs = fmu.outputs().filter(|v| v.ty != VarType::Clock);
        return Ok(outputs.map(|v| Port { fmu: 0, var: v.clone() }).collect());
    }
    names
        .iter()
        .map(|name| {
            let var = fmu.var(name).ok_or_else(|| {
                let hint = crate::fmu::did_you_mean(name, fmu.vars.iter().map(|v| v.name.as_str()));
                anyhow!("--output-variable: the FMU has no variable `{name}`{hint}")
            })?;
            if var.ty == VarType::Clock {
                bail!("--output-variable {name}: a Clock has no value to record");
            }
            Ok(Port { fmu: 0, var: var.clone() })
        })
        .collect()
}

fn options(args: &Args) -> Result<LoadOptions> {
    let interface = if args.interface == "model-exchange" { Interface::ModelExchange } else { Interface::CoSimulation };
    let solver = if args.solver == "dopri5" { Solver::Dopri5 } else { Solver::Rk4 };
    let tolerance = match args.tolerance {
        Some(t) if !(t > 0.0 && t < 1.0) => bail!("--tolerance {t} must be in (0, 1)"),
        Some(t) => Tolerance { rtol: t, atol: t },
        None => Tolerance::default(),
    };
    Ok(LoadOptions { interface, solver, tolerance })
}

/// The rows of `simulate`: to the CSV, and into a trace for `--plot`.
struct Rows {
    csv: CsvSink,
    trace: Option<Trace>,
}

impl Recorder for Rows {
    fn row(&mut self, values: &[f64], cells: &[cosim::fmu::Cell]) -> cosim::Result<()> {
        self.csv.row(values, cells)?;
        match &mut self.trace {
            Some(t) => t.row(values, cells),
            None => Ok(()),
        }
    }
    fn flush(&mut self) -> cosim::Result<()> {
        self.csv.flush()
    }
}

/// Flags `--check-reference` does not take: it runs the archive's own
/// experiment, as the archive gives it.
fn refuse_with_reference(args: &Args) -> Result<()> {
    let extras = [
        (args.log_fmi_calls.is_some(), "--log-fmi-calls"),
        (args.initial_fmu_state_file.is_some(), "--initial-fmu-state-file"),
        (args.final_fmu_state_file.is_some(), "--final-fmu-state-file"),
        (args.plot.is_some(), "--plot"),
        (args.start_time.is_some(), "--start-time"),
    ];
    match extras.iter().find(|(given, _)| *given) {
        Some((_, flag)) => bail!("--check-reference runs the archive's own experiment: it takes no {flag}"),
        None => Ok(()),
    }
}

pub fn main(args: Args) -> Result<()> {
    let opts = options(&args)?;
    if args.check_reference {
        refuse_with_reference(&args)?;
        return crate::reference::check(&args.fmu, opts, &args.set, args.check_tolerance);
    }
    // given times checked before anything is loaded
    for (flag, t) in [("--step", args.step), ("--stop-time", args.stop_time), ("--start-time", args.start_time)] {
        if let Some(why) = t.and_then(cosim::fmu::not_a_time) {
            bail!("{flag} {} {why}", t.unwrap_or_default());
        }
    }
    let (_, md) = cosim::fmu::open(&args.fmu)?;
    let mut e = crate::reference::default_experiment(&md, opts.interface, args.stop_time, args.step, None);
    e.start = args.start_time.unwrap_or(e.start);
    check_experiment(&e, args.start_time.is_some())?;
    let (initial, last) = (args.initial_fmu_state_file.as_deref(), args.final_fmu_state_file.as_deref());
    let mut states = crate::fmu_state::Files::check(&args.fmu, &md, opts.interface, initial, last)?;
    args.plot.as_deref().map(crate::plots::simulate::check).transpose()?;
    crate::calls::with_calls(&args.log_fmi_calls, |calls| run(&args, opts, e, &mut states, calls))
}

/// The run of `main`, its FMU's calls logged to `calls` if given.
fn run(
    args: &Args,
    opts: LoadOptions,
    e: Experiment,
    states: &mut crate::fmu_state::Files,
    calls: Option<&Arc<CallLog>>,
) -> Result<()> {
    let one = OneFmu {
        path: &args.fmu,
        opts,
        sets: &args.set,
        outputs: &args.output_variables,
        experiment: e,
        input: args.input.as_deref(),
        hold_inputs: args.hold_inputs,
        calls,
        states: states.engine(),
    };
    // the rows go to a partial file beside --out, moved into place at the
    // end, also after a fault (with the rows up to it); a refusal before
    // here leaves --out as it was (and the final state's file)
    let (mut staged, mut plotted) = (None, None);
    let name = args.out.clone().unwrap_or_else(|| PathBuf::from("standard output"));
    let (rows, columns, ended) = run_one(&one, |c, fmu| {
        let s = args.out.as_deref().map(crate::staging::Staged::file).transpose()?;
        states.stage_final()?;
        let writer: Box<dyn std::io::Write> = match &s {
            Some(s) => Box::new(s.writer()?),
            None => Box::new(std::io::stdout().lock()),
        };
        staged = s;
        plotted = args.plot.as_ref().map(|_| crate::plots::simulate::Plotted::choose(fmu, &c.names, &c.kinds));
        let csv = CsvSink::to_writer(&name, writer, &c.names)?.kinds(c.kinds.clone());
        Ok(Rows { csv, trace: plotted.as_ref().map(|_| Trace::new(c.names.clone())) })
    })?;
    let Rows { csv, trace } = rows;
    let n_rows = csv.rows();
    drop(csv);
    if let Some(s) = staged {
        s.commit()?;
    }
    let ended = ended?;
    if let Some(e) = ended.error {
        return Err(e.into());
    }
    let state_file = states.write_final(ended.state)?;
    if let Some(by) = &ended.ended_by {
        eprintln!("simulate: the FMU ended the simulation at t = {} s", by.t);
    }
    if let Some(p) = &args.out {
        let (outputs, t0, t1) = (columns.names.len() - 1, e.start, ended.t_end);
        crate::outln!("wrote {} ({n_rows} rows of {outputs} outputs, t = {t0} to {t1} s)", p.display());
    }
    if let Some(p) = state_file {
        crate::outln!("wrote {} (the FMU's state at t = {} s)", p.display(), ended.t_end);
    }
    if let (Some(path), Some(plotted), Some(trace)) = (&args.plot, plotted, trace) {
        let p = plotted.draw(path, &trace)?;
        crate::outln!("wrote {} and its .png", p.display());
    }
    Ok(())
}
