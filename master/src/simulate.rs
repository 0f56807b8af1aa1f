//! `simulate`: one FMU alone, inputs from a CSV, outputs to a CSV, like
//! `fmpy simulate` and fmusim. Every variable type; an array's elements in
//! columns of their own (`y[1]`, `y[2]`, …). Input rows hold from their
//! time on; at a repeated time the later row applies (fmpy's convention at
//! a discontinuity). Outputs are sampled as fmpy samples them: the row of
//! t_k after the step to t_k, before the inputs of t_k are set. A Model
//! Exchange FMU is integrated by the master's solver, with its events. An
//! FMU that ends the simulation ends it: its last row, and a line saying
//! so, exit status 0. `--check-reference` replays the FMU's own reference
//! experiment (FMI-LS-REF) and compares ([`crate::reference`]).

use crate::fmu::{Buffer, Causality, Cell, Fmu, Interface, LoadOptions, Solver, Tolerance, Value, VarInfo, VarType};
use crate::record::{CsvSink, Kind, Recorder, Trace};
use anyhow::{anyhow, bail, Context, Result};
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The FMU to simulate
    fmu: PathBuf,
    /// Input table: a `time` column and columns named like the FMU's inputs
    /// (an array as `u[1]`, `u[2]`, … or one `u` cell, spaces between);
    /// a row holds from its time on. Without it every input keeps its start
    /// value (see `gannet-master info`) or its --set value
    #[arg(long)]
    input: Option<PathBuf>,
    /// Stop time (s) [default: the FMU's default experiment's, else 10]
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    stop_time: Option<f64>,
    /// Communication step (s) [default: the default experiment's, else the
    /// FMU's fixed internal step, else the run / 500]
    #[arg(long, allow_hyphen_values = true, value_name = "SECONDS")]
    step: Option<f64>,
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
}

/// The experiment a run takes: start, stop, step.
#[derive(Debug, Clone, Copy)]
pub struct Experiment {
    pub start: f64,
    pub stop: f64,
    pub step: f64,
}

/// A positive, finite step no longer than a positive, finite run, as `run`
/// would accept from a system file. Checked before the FMU is loaded, so
/// that nothing is written for a refused one.
fn check_experiment(e: Experiment) -> Result<()> {
    for (flag, t) in [("--step", e.step), ("--stop-time", e.stop), ("--start-time", e.start)] {
        if let Some(why) = cosim::fmu::not_a_time(t) {
            bail!("{flag} {t} {why}");
        }
    }
    if e.step <= 0.0 {
        bail!("--step {} must be > 0 (the communication step, in seconds)", e.step);
    }
    if e.stop <= e.start {
        bail!("--stop-time {} must be > {} (seconds, after the start)", e.stop, e.start);
    }
    if e.step > e.stop - e.start {
        bail!("--step {} is longer than --stop-time {}: not one step would be taken", e.step, e.stop);
    }
    Ok(())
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
            let k = vars.iter().position(|v| v.vr == c.var.vr && v.ty == c.var.ty).expect("listed");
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
    Ok(Inputs { times, vars, rows })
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

impl Inputs {
    /// Set the inputs of the last row at or before `t`.
    fn apply(&self, fmu: &mut Fmu, t: f64) -> Result<()> {
        let eps = 1e-9 * t.abs().max(1.0);
        if let Some(i) = self.times.iter().rposition(|&ti| ti <= t + eps) {
            for (v, buf) in self.vars.iter().zip(&self.rows[i]) {
                fmu.set(&[v.vr], buf, v.is_discrete())?;
            }
        }
        Ok(())
    }
}

/// The recorded outputs of one FMU: every output (not Clocks), arrays by element.
pub struct Outputs {
    vars: Vec<VarInfo>,
    bufs: Vec<Buffer>,
    pub columns: Vec<String>,
    pub kinds: Vec<Kind>,
}

impl Outputs {
    pub fn of(fmu: &Fmu) -> Outputs {
        let vars: Vec<VarInfo> = fmu.outputs().filter(|v| v.ty != VarType::Clock).cloned().collect();
        let mut columns = vec!["time".to_string()];
        let mut kinds = vec![Kind::Float64];
        for v in &vars {
            if v.sizes.is_empty() {
                columns.push(v.name.clone());
            } else {
                columns.extend(cosim::exchange::element_names(v).into_iter().map(|e| format!("{}{e}", v.name)));
            }
            kinds.extend(std::iter::repeat_n(Kind::of(v.ty, v.fmi3), v.elements));
        }
        let bufs = vars.iter().map(VarInfo::buffer).collect();
        Outputs { vars, bufs, columns, kinds }
    }

    /// The row at `t`: floats and the exact cells.
    fn read(&mut self, fmu: &mut Fmu, t: f64, row: &mut Vec<f64>, cells: &mut Vec<Cell>) -> Result<()> {
        row.clear();
        cells.clear();
        row.push(t);
        for (v, buf) in self.vars.iter().zip(&mut self.bufs) {
            fmu.get(&[v.vr], buf)?;
            for i in 0..buf.len() {
                row.push(buf.number(i));
                cells.extend(buf.cell(i));
            }
        }
        Ok(())
    }
}

/// How a simulation ended.
pub struct Simulated {
    pub rows: usize,
    pub t_end: f64,
    /// The FMU ended the simulation at this time.
    pub ended_by_fmu: Option<f64>,
}

/// Run `fmu` from `e.start` to `e.stop` at `e.step`, inputs from `inputs`,
/// each row to `recorder`. An FMU's fault is an error (the rows before it
/// recorded).
pub fn simulate(
    fmu: &mut Fmu,
    e: Experiment,
    inputs: Option<&Inputs>,
    recorder: &mut dyn Recorder,
) -> Result<Simulated> {
    let mut outputs = Outputs::of(fmu);
    let n = ((e.stop - e.start) / e.step).round() as usize;
    let clock = cosim::Clock::new(e.start, e.step);
    let (mut row, mut cells) = (Vec::new(), Vec::new());
    let apply = |fmu: &mut Fmu, t: f64| inputs.map_or(Ok(()), |i| i.apply(fmu, t));
    // As fmpy and fmi-sim sample: the row of t_k is read after the step
    // that ends at t_k and before the inputs of t_k are set (at t = 0:
    // after they are), so an output that depends directly on an input
    // shows the input of the step just taken.
    apply(fmu, e.start)?;
    let mut ended_by_fmu = None;
    for k in 0..=n {
        let t = e.start + k as f64 * e.step;
        let t_row = ended_by_fmu.unwrap_or_else(|| clock.time(k));
        outputs.read(fmu, t_row, &mut row, &mut cells)?;
        recorder.row(&row, &cells)?;
        if k == n || ended_by_fmu.is_some() {
            return Ok(Simulated { rows: k + 1, t_end: t_row, ended_by_fmu });
        }
        if k > 0 {
            apply(fmu, t)?;
        }
        let stepped = fmu.do_step(t, e.step)?;
        if stepped.terminated {
            ended_by_fmu = Some(stepped.last_time.unwrap_or_else(|| clock.time(k + 1)));
        }
        if cosim::INTERRUPTED.load(std::sync::atomic::Ordering::Relaxed) {
            bail!("interrupted (Ctrl-C) at t = {} s", clock.time(k));
        }
    }
    unreachable!("the loop returns at k = n")
}

/// Set `name=value` pairs of `--set` (before initialization).
pub fn set_values(fmu: &mut Fmu, sets: &[String]) -> Result<()> {
    for kv in sets {
        let (k, v) = kv.split_once('=').ok_or_else(|| anyhow!("--set `{kv}` is not NAME=VALUE"))?;
        let var = fmu
            .var(k)
            .ok_or_else(|| {
                let hint = crate::fmu::did_you_mean(k, fmu.vars.iter().map(|v| v.name.as_str()));
                anyhow!("--set: the FMU has no variable `{k}`{hint}")
            })?
            .clone();
        let value = cosim::fmu::value_from_text(var.ty, Some(var.elements), v)
            .ok_or_else(|| anyhow!("--set {k}: `{v}` is not a {}", crate::fmu::Var::type_name(&var)))?;
        fmu.set_value(&var, &value).map_err(|e| anyhow!("--set {kv}: {e}"))?;
    }
    Ok(())
}

/// Load, set, initialize: what `simulate` and `--check-reference` share.
/// Structural parameters are set in configuration mode, first.
pub fn prepare(path: &Path, opts: LoadOptions, sets: &[String]) -> Result<Fmu> {
    prepare_logged(path, opts, sets, None)
}

/// [`prepare`], the FMU's calls logged to `calls` if given.
pub fn prepare_logged(
    path: &Path,
    opts: LoadOptions,
    sets: &[String],
    calls: Option<&std::sync::Arc<fmi_import::CallLog>>,
) -> Result<Fmu> {
    let mut fmu = Fmu::load_logged(path, "instance", opts, calls)?;
    let (structural, other): (Vec<String>, Vec<String>) = sets.iter().cloned().partition(|kv| {
        kv.split_once('=').and_then(|(k, _)| fmu.var(k)).is_some_and(|v| v.causality == Causality::StructuralParameter)
    });
    if !structural.is_empty() {
        fmu.enter_configuration_mode()?;
        set_values(&mut fmu, &structural)?;
        fmu.exit_configuration_mode()?;
        let sizes: std::collections::BTreeMap<u32, u64> = structural
            .iter()
            .filter_map(|kv| {
                let (k, v) = kv.split_once('=')?;
                Some((fmu.var(k)?.vr, v.trim().parse().ok()?))
            })
            .collect();
        fmu.resize_arrays(&|vr| sizes.get(&vr).copied());
    }
    set_values(&mut fmu, &other)?;
    Ok(fmu)
}

pub fn main(args: Args) -> Result<()> {
    let interface = if args.interface == "model-exchange" { Interface::ModelExchange } else { Interface::CoSimulation };
    let solver = if args.solver == "dopri5" { Solver::Dopri5 } else { Solver::Rk4 };
    let tolerance = match args.tolerance {
        Some(t) if !(t > 0.0 && t < 1.0) => bail!("--tolerance {t} must be in (0, 1)"),
        Some(t) => Tolerance { rtol: t, atol: t },
        None => Tolerance::default(),
    };
    let opts = LoadOptions { interface, solver, tolerance };
    if args.check_reference {
        let extras = [
            (args.log_fmi_calls.is_some(), "--log-fmi-calls"),
            (args.initial_fmu_state_file.is_some(), "--initial-fmu-state-file"),
            (args.final_fmu_state_file.is_some(), "--final-fmu-state-file"),
            (args.plot.is_some(), "--plot"),
        ];
        if let Some((_, flag)) = extras.iter().find(|(given, _)| *given) {
            bail!("--check-reference runs the archive's own experiment: it takes no {flag}");
        }
        return crate::reference::check(&args.fmu, opts, &args.set, args.check_tolerance);
    }
    // given times checked before anything is loaded
    for (flag, t) in [("--step", args.step), ("--stop-time", args.stop_time), ("--start-time", args.start_time)] {
        if let Some(why) = t.and_then(cosim::fmu::not_a_time) {
            bail!("{flag} {} {why}", t.unwrap_or_default());
        }
    }
    let (_, md) = cosim::fmu::open(&args.fmu)?;
    let mut e = crate::reference::default_experiment(&md, interface, args.stop_time, args.step, None);
    e.start = args.start_time.unwrap_or(e.start);
    check_experiment(e)?;
    let (initial, last) = (args.initial_fmu_state_file.as_deref(), args.final_fmu_state_file.as_deref());
    let mut states = crate::fmu_state::Files::check(&args.fmu, &md, interface, initial, last)?;
    args.plot.as_deref().map(crate::plots::simulate::check).transpose()?;
    crate::calls::with_calls(&args.log_fmi_calls, |calls| run(&args, opts, e, &mut states, calls))
}

/// The run of `main`, its FMU's calls logged to `calls` if given.
fn run(
    args: &Args,
    opts: LoadOptions,
    e: Experiment,
    states: &mut crate::fmu_state::Files,
    calls: Option<&std::sync::Arc<fmi_import::CallLog>>,
) -> Result<()> {
    let mut fmu = crate::fmu_state::load(&args.fmu, opts, &args.set, states, calls)?;
    let inputs = args.input.as_ref().map(|p| read_inputs(p, &fmu)).transpose()?;
    let ended_at_start = crate::fmu_state::start(&mut fmu, e, &args.set, states)?;
    states.stage_final()?;
    let outputs = Outputs::of(&fmu);
    let plotted = args.plot.as_ref().map(|_| crate::plots::simulate::choose(&fmu, &outputs.columns, &outputs.kinds));
    let mut trace = Trace::new(outputs.columns.clone());
    // the rows go to a partial file beside --out, moved into place at the
    // end, also after a fault (with the rows up to it); a refusal before
    // here leaves --out as it was
    let staged = args.out.as_deref().map(crate::staging::Staged::file).transpose()?;
    let writer: Box<dyn std::io::Write> = match &staged {
        Some(s) => Box::new(s.writer()?),
        None => Box::new(std::io::stdout().lock()),
    };
    let name = args.out.clone().unwrap_or_else(|| PathBuf::from("standard output"));
    let mut sink = CsvSink::to_writer(&name, writer, &outputs.columns)?.kinds(outputs.kinds.clone());
    let run_e = if ended_at_start { Experiment { stop: e.start, ..e } } else { e };
    let simulated = if plotted.is_some() {
        simulate(&mut fmu, run_e, inputs.as_ref(), &mut (&mut sink, &mut trace))
    } else {
        simulate(&mut fmu, run_e, inputs.as_ref(), &mut sink)
    };
    let flushed = sink.flush();
    drop(sink);
    if let Some(s) = staged {
        s.commit()?;
    }
    let simulated = simulated?;
    flushed?;
    let state_file = states.write_final(&mut fmu)?;
    fmu.terminate();
    if let Some(t) = simulated.ended_by_fmu.or(ended_at_start.then_some(e.start)) {
        eprintln!("simulate: the FMU ended the simulation at t = {t} s");
    }
    if let Some(p) = &args.out {
        crate::outln!(
            "wrote {} ({} rows of {} outputs, t = {} to {} s)",
            p.display(),
            simulated.rows,
            outputs.columns.len() - 1,
            e.start,
            simulated.t_end
        );
    }
    if let Some(p) = state_file {
        crate::outln!("wrote {} (the FMU's state at t = {} s)", p.display(), simulated.t_end);
    }
    if let (Some(path), Some((series, of))) = (&args.plot, plotted) {
        let title = match of {
            n if n > series.len() => format!("{}: the first {} of its {n} outputs", fmu.model_name, series.len()),
            _ => format!("{}: its outputs", fmu.model_name),
        };
        let p = crate::plots::simulate::draw(path, &title, &trace, &series)?;
        crate::outln!("wrote {} and its .png", p.display());
    }
    Ok(())
}
