//! Robustness campaigns: the paper mission over many drawn vehicles (and
//! autopilot settings), in parallel on every core.
//!
//! * [`spec`]: the campaign file;
//! * [`draw`]: what each run sets, a pure function of the run index;
//! * [`report`]: the row of a run, `summary.json`, plots;
//! * [`estimation`]: the estimates' relative errors per combination of levels, a figure;
//! * [`table`]: `runs.csv`, written as runs complete and read back by
//!   `--resume`, and the folder's fingerprint;
//! * `progress`: the progress lines where stderr is no terminal.
//!
//! Each worker thread loads its own FMU instances once (instances are not
//! `Send`) and resets them between runs; runs are handed out one at a time,
//! so the table depends only on the campaign, never on the number of
//! workers or on which worker ran what.

pub mod draw;
pub mod estimation;
mod progress;
pub mod report;
pub mod spec;
pub mod table;

use crate::fmu::{Causality, Value, VarType};
use crate::system::{Port, System};
use anyhow::{anyhow, bail, Context, Result};
use cosim::INTERRUPTED;
use draw::{Draw, Setting};
use progress::ProgressLines;
use report::Row;
use spec::Campaign;
use std::collections::HashMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

#[derive(clap::Args)]
pub struct Args {
    /// The campaign file (TOML), e.g. campaigns/adaptation_study.toml
    campaign: PathBuf,
    /// Output folder [default: results/campaigns/<campaign file name>]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Worker threads [default: every core]
    #[arg(long)]
    workers: Option<usize>,
    /// Run only the runs first .. first + count (a chunk, for a cluster)
    #[arg(long, default_value_t = 0)]
    first: usize,
    /// How many runs from --first [default: all the rest]
    #[arg(long)]
    count: Option<usize>,
    /// Do not write the plots (SVG and PNG)
    #[arg(long)]
    no_plots: bool,
    /// Draw the plots without their titles, for a paper's own captions
    #[arg(long)]
    no_titles: bool,
    /// Print the number of runs (draws x level combinations) and exit
    #[arg(long)]
    print_runs: bool,
    /// Continue an interrupted campaign in its --out folder: keep its rows, run the rest
    #[arg(long)]
    resume: bool,
    /// Print the files a run needs (campaign, system file, FMUs), one a line, and exit
    #[arg(long)]
    print_files: bool,
    /// Print the fingerprint of --first/--count (as fingerprint.json holds it) and exit
    #[arg(long)]
    print_fingerprint: bool,
}

/// Where a target goes and the value a `scale` multiplies.
#[derive(Clone)]
struct Target {
    goes: Goes,
    base: Option<f64>,
}

#[derive(Clone)]
enum Goes {
    /// A Real parameter or input, set before the run.
    Variable(Port),
    /// The time of the system file's `[[event]]` of this index in the
    /// file (from 0): `event.N.time` names the N-th, from 1, in file order.
    EventTime(usize),
}

/// `event.N.time`: the N-th `[[event]]` (from 1), if `t` is of that form.
fn event_time_target(t: &str) -> Option<Result<usize>> {
    let n = t.strip_prefix("event.")?.strip_suffix(".time")?;
    Some(
        n.parse::<usize>()
            .ok()
            .filter(|n| *n >= 1)
            .map(|n| n - 1)
            .ok_or_else(|| anyhow!("`{t}`: N of `event.N.time` counts from 1")),
    )
}

/// Check every target against the loaded system: a Real parameter or
/// input of one of its instances; `scale` needs a base value (the mission's
/// own setting, or the start value of the model description).
fn resolve(c: &Campaign, sys: &System) -> Result<HashMap<String, Target>> {
    let mut out = HashMap::new();
    let mut wanted: Vec<(&str, &str, bool, bool)> = Vec::new();
    for e in &c.entries {
        for (t, at) in &e.targets {
            wanted.push((t, at, e.scale, !e.choices.is_empty()));
        }
    }
    for p in &c.polars {
        wanted.push((&p.north.0, &p.north.1, false, false));
        wanted.push((&p.east.0, &p.east.1, false, false));
    }
    for (t, at, scale, text) in wanted {
        if let Some(index) = event_time_target(t) {
            let index = index.map_err(|e| anyhow!("{at}: {e}"))?;
            if text {
                bail!("{at}: `{t}` is a time: give it numbers, not `choices`");
            }
            // the file's N-th event, wherever the time order puts it
            let position = sys.events.iter().position(|e| e.index == index).ok_or_else(|| {
                anyhow!("{at}: `{t}` names event {} but the mission has {} `[[event]]`s", index + 1, sys.events.len())
            })?;
            let base = sys.events[position].time;
            out.insert(t.to_string(), Target { goes: Goes::EventTime(index), base: Some(base) });
            continue;
        }
        let (inst, var) = t.split_once('.').ok_or_else(|| anyhow!("{at}: `{t}` is not `instance.variable`"))?;
        let i = sys.fmus.iter().position(|f| f.name == inst).ok_or_else(|| {
            let names: Vec<&str> = sys.fmus.iter().map(|f| f.name.as_str()).collect();
            let hint = crate::fmu::did_you_mean(inst, names.iter().copied());
            anyhow!("{at}: the mission has no instance `{inst}` (instances: {}){hint}", names.join(", "))
        })?;
        let f = &sys.fmus[i];
        let v = f.var(var).ok_or_else(|| {
            let hint = crate::fmu::did_you_mean(var, f.vars.iter().map(|v| v.name.as_str()));
            anyhow!("{at}: instance `{inst}` ({}) has no variable `{var}`{hint}", f.model_name)
        })?;
        if text {
            if v.ty.is_float() || v.causality != Causality::Parameter || v.elements != 1 {
                bail!("{at}: `{t}` must be a String, Boolean, integer or Enumeration parameter to take `choices`");
            }
            for e in c.entries.iter().filter(|e| e.targets.iter().any(|x| x.0 == t)) {
                if let Some(bad) = e.choices.iter().find(|x| crate::fmu::value_from_text(v.ty, Some(1), x).is_none()) {
                    bail!("{at}: `{t}` is {}; the choice `{bad}` is not one", crate::fmu::Var::type_name(v));
                }
            }
            out.insert(t.to_string(), Target { goes: Goes::Variable(Port { fmu: i, var: v.clone() }), base: None });
            continue;
        }
        let numeric = v.ty.is_float() || (v.ty.is_integer() && v.ty != VarType::Enumeration);
        if !numeric || v.elements != 1 || !matches!(v.causality, Causality::Parameter | Causality::Input) {
            bail!("{at}: `{t}` must be a numeric (float or integer) scalar parameter or input to be varied");
        }
        let set_by_mission = sys
            .parameters
            .iter()
            .find(|(p, _)| p.fmu == i && p.var.vr == v.vr && p.var.ty == v.ty)
            .and_then(|(_, val)| val.as_f64());
        let base = set_by_mission.or(v.start);
        if scale && base.is_none() {
            bail!("{at}: `{t}` has no start value to scale");
        }
        out.insert(t.to_string(), Target { goes: Goes::Variable(Port { fmu: i, var: v.clone() }), base });
    }
    Ok(out)
}

/// One worker's system, reused from run to run.
struct Worker<'a> {
    campaign: &'a Campaign,
    sys: System,
    base_parameters: Vec<(Port, Value)>,
    base_events: Vec<crate::system::Event>,
    targets: HashMap<String, Target>,
    fresh: bool,
}

impl<'a> Worker<'a> {
    fn new(c: &'a Campaign) -> Result<Self> {
        let mut sys = System::load(&c.system)?;
        if let Some(t) = c.stop_time {
            sys.stop_time = t;
            // the engine's one check of the experiment, with the system's start and step
            sys.experiment().check().map_err(|fault| {
                let what = match fault.field {
                    cosim::Field::Stop => "stop_time",
                    cosim::Field::Start => "the system's start_time",
                    cosim::Field::Step => "the system's step",
                };
                anyhow!("{}: {what} = {fault} (with stop_time = {t})", c.path.display())
            })?;
        }
        let targets = resolve(c, &sys)?;
        let base_parameters = sys.parameters.clone();
        let base_events = sys.events.clone();
        Ok(Worker { campaign: c, sys, base_parameters, base_events, targets, fresh: true })
    }

    /// Run `d`; `None` for a run that Ctrl-C cut short, which is no result:
    /// it is never a row, and `--resume` runs it again.
    fn run(&mut self, d: &Draw) -> Result<Option<Row>> {
        if !self.fresh {
            let mut reset = Ok(());
            for f in &mut self.sys.fmus {
                reset = reset.and(f.reset());
            }
            if reset.is_err() {
                // an FMU that cannot reset is loaded again
                *self = Worker::new(self.campaign)?;
            }
        }
        self.fresh = false;
        let mut params = self.base_parameters.clone();
        let mut events = self.base_events.clone();
        for (t, s) in &d.settings {
            let target = &self.targets[t];
            // a drawn number for an integer variable: the nearest integer
            let number = |x: f64| match &target.goes {
                Goes::Variable(port) if port.var.ty.is_integer() => match port.var.ty {
                    VarType::UInt64 => Value::Unsigned(x.round().max(0.0) as u64),
                    _ => Value::Integer(x.round() as i64),
                },
                _ => Value::Real(x),
            };
            let value = match s {
                Setting::Value(x) => number(*x),
                Setting::Scale(k) => number(k * target.base.expect("checked by resolve")),
                Setting::Text(text) => match &target.goes {
                    Goes::Variable(port) => {
                        crate::fmu::value_from_text(port.var.ty, Some(1), text).expect("checked by resolve")
                    }
                    Goes::EventTime(_) => unreachable!("resolve refuses choices for an event time"),
                },
            };
            match &target.goes {
                Goes::Variable(port) => {
                    params.retain(|(p, _)| !(p.fmu == port.fmu && p.var.vr == port.var.vr));
                    params.push((port.clone(), value));
                }
                Goes::EventTime(i) => {
                    let Some(value) = value.as_f64() else { unreachable!("an event time is a number") };
                    let (start, stop) = (self.sys.start_time, self.sys.stop_time);
                    if !(value >= start && value < stop) {
                        let e = format!("{t} = {value} s is not within the run [{start}, {stop}) s");
                        return Ok(Some(Row::failed(d.run, d.draw, d.numbers.clone(), e)));
                    }
                    let e = events.iter_mut().find(|e| e.index == *i).expect("checked by resolve");
                    e.time = value;
                }
            }
        }
        events.sort_by(|a, b| a.time.total_cmp(&b.time));
        self.sys.parameters = params;
        self.sys.events = events;
        let label = self.campaign.path.display().to_string();
        let ran = cosim::run(&mut self.sys, None, None);
        // after Ctrl-C, a run that did not end cleanly may have ended because
        // of it; a deterministic failure comes back when --resume runs it again
        if INTERRUPTED.load(Ordering::Relaxed) && !matches!(&ran, Ok(o) if o.error.is_none()) {
            return Ok(None);
        }
        Ok(Some(match ran {
            Ok(outcome) => Row::from_summary(
                d.run,
                d.draw,
                d.numbers.clone(),
                &crate::summary::summarize_as(&label, &outcome, false),
            ),
            Err(e) => Row::failed(d.run, d.draw, d.numbers.clone(), format!("{e:#}")),
        }))
    }
}

/// Run `runs` of the campaign on `workers` threads; rows in run order.
pub fn execute(
    c: &Campaign,
    runs: Range<usize>,
    workers: usize,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<Vec<Row>> {
    execute_each(c, runs, workers, bar, &mut |_| Ok(()))
}

/// As [`execute`], handing each row to `each` as its run completes (in
/// the order they complete); an error of `each` stops the campaign.
pub fn execute_each(
    c: &Campaign,
    runs: Range<usize>,
    workers: usize,
    bar: Option<&indicatif::ProgressBar>,
    each: &mut dyn FnMut(&Row) -> Result<()>,
) -> Result<Vec<Row>> {
    // load once here: a campaign that cannot start says so before any thread
    drop(Worker::new(c)?);
    let next = AtomicUsize::new(runs.start);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let (tx, rx) = std::sync::mpsc::channel::<Result<Row>>();
    let n = runs.len();
    let mut rows: Vec<Row> = Vec::with_capacity(n);
    std::thread::scope(|scope| -> Result<()> {
        for _ in 0..workers.max(1).min(n.max(1)) {
            let tx = tx.clone();
            let (next, end, stop) = (&next, runs.end, &stop);
            scope.spawn(move || {
                let mut worker = match Worker::new(c) {
                    Ok(w) => w,
                    Err(e) => {
                        let _ = tx.send(Err(e));
                        return;
                    }
                };
                loop {
                    if INTERRUPTED.load(Ordering::Relaxed) || stop.load(Ordering::Relaxed) {
                        return;
                    }
                    let r = next.fetch_add(1, Ordering::Relaxed);
                    if r >= end {
                        return;
                    }
                    let row = match worker.run(&draw::draw(c, r)) {
                        Ok(Some(row)) => Ok(row),
                        Ok(None) => return, // cut short by Ctrl-C
                        Err(e) => Err(e),
                    };
                    let stop = row.is_err();
                    if tx.send(row).is_err() || stop {
                        return;
                    }
                }
            });
        }
        drop(tx);
        for row in rx {
            let row = row?;
            if let Err(e) = each(&row) {
                stop.store(true, Ordering::Relaxed); // the workers stop at their next run
                return Err(e);
            }
            rows.push(row);
            if let Some(b) = bar {
                b.inc(1);
            }
        }
        Ok(())
    })?;
    if INTERRUPTED.load(Ordering::Relaxed) && rows.len() < n {
        bail!("interrupted (Ctrl-C)");
    }
    rows.sort_by_key(|r| r.run);
    Ok(rows)
}

/// The summary and figures of an earlier campaign in `out`.
fn remove_results(out: &Path) -> Result<()> {
    for entry in std::fs::read_dir(out).with_context(|| format!("{}: cannot read", out.display()))? {
        let p = entry?.path();
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if p.is_file() && (name == "summary.json" || name.ends_with(".svg") || name.ends_with(".png")) {
            std::fs::remove_file(&p).with_context(|| format!("{}: cannot remove", p.display()))?;
        }
    }
    Ok(())
}

/// Indices in the drawn numbers of the levels.
fn level_columns(c: &Campaign) -> Vec<usize> {
    c.level_columns().into_iter().map(|(i, _)| i).collect()
}

pub struct Written {
    pub rows: Vec<Row>,
    /// Rows kept from an interrupted campaign (`--resume`).
    pub kept: usize,
    pub summary: report::CampaignSummary,
    pub files: Vec<PathBuf>,
}

/// How [`run_to`] runs a campaign.
#[derive(Debug, Clone, Copy)]
pub struct RunOptions {
    /// Runs at once (processes' threads).
    pub workers: usize,
    /// Write the campaign's figures at the end.
    pub plots: bool,
    /// A bar on a terminal, elsewhere a line every few seconds.
    pub progress: bool,
    /// Continue an interrupted campaign in `out` (`--resume`).
    pub resume: bool,
}

/// Run a campaign (or a chunk of it) and write its table, summary and
/// plots; with `resume`, its continuation in `out`: the complete rows of
/// `runs.csv` kept, a torn last row dropped, the missing runs run.
/// `runs.csv` grows as runs complete; `summary.json` and the plots are
/// written at the end, each whole or not at all.
pub fn run_to(c: &Campaign, out: &Path, runs: Range<usize>, options: RunOptions) -> Result<Written> {
    let RunOptions { workers, plots, progress, resume } = options;
    let csv = out.join("runs.csv");
    if resume && !csv.exists() && !table::Fingerprint::path(out).exists() {
        bail!(
            "{}: nothing to resume: no campaign was started there (no runs.csv, no fingerprint.json); \
             run without --resume to start it",
            out.display()
        );
    }
    // the system file, its FMUs and the campaign's targets, checked before
    // anything is written: a typo leaves no folder behind
    Worker::new(c)?;
    std::fs::create_dir_all(out).with_context(|| format!("{}: cannot create the output folder", out.display()))?;
    let drawn = c.drawn_columns();
    let (mut rows, mut writer) = open_table(c, out, &csv, &drawn, &runs, resume)?;
    let kept = rows.len();
    let todo = runs.start + kept..runs.end;
    // a bar on a terminal; elsewhere (a log file, CI, nohup) a line every
    // few seconds, so that a long campaign is seen to advance
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let bar = (progress && terminal).then(|| {
        let b = indicatif::ProgressBar::new(todo.len() as u64);
        b.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs {elapsed} (eta {eta})")
                .expect("valid template"),
        );
        b
    });
    let mut lines = (progress && !terminal).then(|| ProgressLines::new(todo.len()));
    if !todo.is_empty() {
        let ran = execute_each(c, todo, workers, bar.as_ref(), &mut |row| {
            if let Some(l) = &mut lines {
                l.one_more();
            }
            writer.push(row.clone())
        });
        match ran {
            Ok(new) => rows.extend(new),
            Err(e) => {
                if let Some(b) = &bar {
                    b.finish_and_clear();
                }
                // the rows on disk: those written in run order (a run done
                // while an earlier one was cut short is not among them)
                let (on_disk, n) = (writer.next() - runs.start, runs.len());
                let rows_in = format!("{on_disk} of the {n} rows are in {}", csv.display());
                if INTERRUPTED.load(Ordering::Relaxed) {
                    bail!("interrupted (Ctrl-C): {rows_in}; --resume runs the other {}", n - on_disk);
                }
                return Err(e.context(rows_in));
            }
        }
    }
    drop(writer);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(l) = &lines {
        l.finish();
    }
    let summary = report::summarize(
        &c.path.display().to_string(),
        c.seed,
        c.draws,
        &drawn,
        &level_columns(c),
        &c.choice_columns(),
        &rows,
    );
    let json = out.join("summary.json");
    crate::write_atomic(&json, (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    let mut files = vec![csv, json];
    if plots {
        files.extend(campaign_figures(c, out, &drawn, &rows, &summary)?);
    }
    Ok(Written { rows, kept, summary, files })
}

/// `runs.csv` opened to write: with `resume`, its complete rows kept (the
/// fingerprint checked first); otherwise a fresh table, the folder's earlier
/// summary and figures removed so that it never mixes two campaigns.
fn open_table(
    c: &Campaign,
    out: &Path,
    csv: &Path,
    drawn: &[spec::Column],
    runs: &Range<usize>,
    resume: bool,
) -> Result<(Vec<Row>, table::Writer)> {
    let fingerprint = table::Fingerprint::of(&c.path, &c.system, runs)?;
    if resume && csv.exists() {
        fingerprint.check(out)?;
        let (kept, len) = table::read_complete(csv, drawn, runs)?;
        let next = runs.start + kept.len();
        return Ok((kept, table::Writer::resume(csv, len, next)?));
    }
    if resume && table::Fingerprint::path(out).exists() {
        fingerprint.check(out)?;
    }
    remove_results(out)?;
    fingerprint.write(out)?;
    Ok((Vec::new(), table::Writer::create(csv, drawn, runs.start)?))
}

/// The campaign's figures, written aside and moved into `out` together.
fn campaign_figures(
    c: &Campaign,
    out: &Path,
    drawn: &[spec::Column],
    rows: &[Row],
    summary: &report::CampaignSummary,
) -> Result<Vec<PathBuf>> {
    let mut levels: Vec<Option<Vec<f64>>> = vec![None; drawn.len()];
    for (i, v) in c.level_columns() {
        levels[i] = Some(v);
    }
    let mut names: Vec<Option<Vec<String>>> = vec![None; drawn.len()];
    for (i, v) in c.choice_columns() {
        names[i] = Some(v);
    }
    crate::figures_into(out, |dir| {
        let mut written = report::plots(dir, drawn, &levels, &names, rows)?;
        let p = dir.join("relative_error_by_level.svg");
        let title = "each estimate's relative error at the end, per combination of levels";
        // the figure writes its PNG beside its SVG
        if estimation::figure(&p, title, &summary.by_level)? {
            written.push(p);
        }
        Ok(written)
    })
}

pub fn main(args: Args) -> Result<()> {
    let c = Campaign::load(&args.campaign)?;
    let total = c.runs();
    if args.print_runs {
        crate::outln!("{total}");
        return Ok(());
    }
    if args.print_files {
        let sys = System::load(&c.system)?;
        let files = [c.path.clone(), c.system.clone()].into_iter().chain(sys.fmus.iter().map(|f| f.path.clone()));
        for f in files {
            let f = f.canonicalize().with_context(|| format!("{}: cannot find", f.display()))?;
            crate::outln!("{}", f.display());
        }
        return Ok(());
    }
    let count = args.count.unwrap_or(total.saturating_sub(args.first));
    let runs = args.first..(args.first + count);
    if runs.end > total || runs.is_empty() {
        bail!("runs {}..{} are not within the campaign's {total} runs", runs.start, runs.end);
    }
    if args.print_fingerprint {
        crate::outln!("{}", serde_json::to_string(&table::Fingerprint::of(&c.path, &c.system, &runs)?)?);
        return Ok(());
    }
    let workers = args.workers.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let stem = args.campaign.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "campaign".into());
    let out = args.out.unwrap_or_else(|| PathBuf::from("results/campaigns").join(stem));
    crate::plots::style::set_titles(!args.no_titles);
    let start = std::time::Instant::now();
    let options = RunOptions { workers, plots: !args.no_plots, progress: true, resume: args.resume };
    let w = run_to(&c, &out, runs.clone(), options)?;
    let secs = start.elapsed().as_secs_f64();
    crate::out!("{}", w.summary.text());
    let ran = runs.len() - w.kept;
    if w.kept > 0 {
        crate::outln!("{} runs kept from the interrupted campaign in {}", w.kept, out.display());
    }
    crate::outln!("{ran} runs on {workers} worker(s) in {secs:.2} s ({:.1} runs/s)", ran as f64 / secs);
    for f in &w.files {
        crate::outln!("wrote {}", f.display());
    }
    Ok(())
}
