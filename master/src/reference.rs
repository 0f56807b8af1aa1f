//! `simulate FMU --check-reference`: the FMU's own reference experiment
//! replayed and compared, the compliance test FMU authors run on their
//! archives. The experiment is the archive's FMI-LS-REF
//! (`extra/org.fmi-standard.fmi-ls-ref/`), in either of its drafts:
//!
//! * `fmi-ls-manifest.xml` (1.0.0-rc.1, our archives): an `<Experiment>`
//!   with its start, stop and step, its `<Stimuli>` (an input table) and
//!   its `<References>` (the result);
//! * `fmi-ls-ref.xml` (1.0.0-alpha.1, the Reference FMUs): a `<Related
//!   role="result">` file, for the default experiment with the inputs at
//!   their start values.
//!
//! A step the experiment does not give is the default experiment's, then
//! the Co-Simulation's fixed internal step, then the reference's own
//! spacing. Each column is compared with the reference's (an array given
//! in one cell, its elements separated by spaces, as fmusim writes it):
//! numbers by their largest deviation relative to the column's largest
//! magnitude, everything else as text.

use crate::fmu::{Cell, Interface, LoadOptions, ModelDescription};
use crate::record::{Kind, Trace};
use crate::simulate::run_one;
use anyhow::{anyhow, bail, Context, Result};
use cosim::Experiment;
use fmi_import::archive::{archive_path, Archive, ArchiveError, MAX_DESCRIPTION_BYTES};
use model_description::read::tree;
use std::path::{Path, PathBuf};

/// The folder of the layered standard in an archive.
const LS_REF: &str = "extra/org.fmi-standard.fmi-ls-ref";

/// The experiment to run: what is given, else the model description's.
pub fn default_experiment(
    md: &ModelDescription,
    interface: Interface,
    stop: Option<f64>,
    step: Option<f64>,
    spacing: Option<f64>,
) -> Experiment {
    let d = md.default_experiment.unwrap_or_default();
    let start = d.start_time.unwrap_or(0.0);
    let stop = stop.or(d.stop_time).unwrap_or(10.0);
    // the Co-Simulation interface's own step says nothing of Model Exchange
    let fixed = match interface {
        Interface::CoSimulation => md.co_simulation.as_ref().and_then(|c| c.fixed_internal_step_size),
        Interface::ModelExchange => None,
    };
    let step = step.or(d.step_size).or(fixed).or(spacing).unwrap_or((stop - start) / 500.0);
    Experiment { start, stop, step }
}

/// What the archive's FMI-LS-REF says to run and compare.
struct Reference {
    experiment_stop: Option<f64>,
    experiment_step: Option<f64>,
    experiment_start: Option<f64>,
    stimuli: Option<PathBuf>,
    result: PathBuf,
}

/// Read the reference experiment of `archive`: its manifest read from the
/// zip file, and each file it names unpacked alone, resolved inside the
/// archive (a name leaving it is refused).
fn find(archive: &Archive, fmu: &Path) -> Result<Reference> {
    let manifest = format!("{LS_REF}/fmi-ls-manifest.xml");
    let alpha = format!("{LS_REF}/fmi-ls-ref.xml");
    let Some(path) = [&manifest, &alpha].into_iter().find(|p| archive.holds(p)) else {
        bail!("{}: no reference experiment (no {LS_REF}/fmi-ls-manifest.xml or fmi-ls-ref.xml)", fmu.display())
    };
    let text = archive.read_text(path, MAX_DESCRIPTION_BYTES).map_err(|e| anyhow!("{}: {e}", fmu.display()))?;
    let root = tree::parse(&text).map_err(|e| anyhow!("{}: {path}:{e}", fmu.display()))?;
    // a file the manifest names: relative to its folder, inside the archive
    let named = |n: Option<&tree::Node>| -> Result<Option<PathBuf>> {
        let Some(source) = n.and_then(|n| n.attr("source")) else { return Ok(None) };
        let name = archive_path(LS_REF, source).map_err(|e| anyhow!("{}: {path} names {e}", fmu.display()))?;
        match archive.file(&name) {
            Ok(p) => Ok(Some(p)),
            Err(ArchiveError::NoFile(_)) => {
                bail!("{}: {path} names {source}, which the archive does not hold", fmu.display())
            }
            Err(e) => bail!("{}: {path} names {source}: {e}", fmu.display()),
        }
    };
    if let Some(e) = root.child("Experiment") {
        let number = |k: &str| e.attr(k).and_then(|v| v.trim().parse().ok());
        let result = named(e.child("References"))?.ok_or_else(|| anyhow!("the experiment names no References"))?;
        return Ok(Reference {
            experiment_start: number("startTime"),
            experiment_stop: number("stopTime"),
            experiment_step: number("stepSize"),
            stimuli: named(e.child("Stimuli"))?,
            result,
        });
    }
    let related = root.children_named("Related").find(|r| r.attr("role") == Some("result"));
    let result = named(related)?
        .ok_or_else(|| anyhow!("{}: {path} names no <Experiment> and no <Related role=\"result\">", fmu.display()))?;
    Ok(Reference { experiment_start: None, experiment_stop: None, experiment_step: None, stimuli: None, result })
}

/// A CSV table, as text cells.
struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

fn read_table(path: &Path) -> Result<Table> {
    let mut r = csv::Reader::from_path(path).with_context(|| format!("{}: cannot read", path.display()))?;
    let header = r.headers()?.iter().map(|h| h.trim().to_string()).collect();
    let rows = r
        .records()
        .map(|rec| rec.map(|r| r.iter().map(str::to_string).collect()))
        .collect::<Result<Vec<_>, _>>()
        .with_context(|| format!("{}: not a CSV table", path.display()))?;
    Ok(Table { header, rows })
}

/// One column's comparison.
struct Deviation {
    column: String,
    /// The largest deviation (numbers: relative to the column's largest
    /// magnitude; text: 1 where they differ), and the time of it.
    worst: f64,
    at: f64,
    text: bool,
    /// The FMU has no such output: not compared.
    missing: bool,
}

/// Our run as compared: its rows, and which columns keep their values in
/// the rows' exact cells (in order).
struct Ours<'a> {
    trace: &'a Trace,
    kinds: &'a [Kind],
}

impl Ours<'_> {
    /// A cell as text, as fmusim writes it: the exact cell where there is
    /// one, an integer or Boolean from its float.
    fn text(&self, row: usize, col: usize) -> String {
        let v = self.trace.rows[row][col];
        match self.kinds[col] {
            Kind::Boolean => (if v != 0.0 { "true" } else { "false" }).to_string(),
            Kind::Integer => format!("{}", v as i64),
            Kind::Float32 | Kind::Float64 => format!("{v:?}"),
            Kind::Wide | Kind::Text | Kind::Bytes => {
                let pos = self.kinds[..col].iter().filter(|k| k.needs_cell()).count();
                match &self.trace.cells[row][pos] {
                    Cell::I64(n) => n.to_string(),
                    Cell::U64(n) => n.to_string(),
                    Cell::Text(s) => s.clone(),
                    Cell::Bytes(b) => crate::fmu::hex(b),
                }
            }
        }
    }
}

/// Compare our run with the reference, column by column.
fn compare(ours: &Ours<'_>, reference: &Table) -> Result<Vec<Deviation>> {
    let (rows, columns) = (&ours.trace.rows, &ours.trace.columns);
    if rows.len() != reference.rows.len() {
        bail!("the run has {} rows, the reference {}", rows.len(), reference.rows.len());
    }
    let mut out = Vec::new();
    for (rc, name) in reference.header.iter().enumerate().skip(1) {
        // the reference's column: ours by name, or an array's elements
        let mine: Vec<usize> = match columns.iter().position(|c| c == name) {
            Some(c) => vec![c],
            None => {
                columns.iter().enumerate().filter(|(_, c)| c.starts_with(&format!("{name}["))).map(|(i, _)| i).collect()
            }
        };
        if mine.is_empty() {
            // (the FMI 2.0 Feedthrough of the Reference FMUs ships the FMI 3.0
            // model's result, with its Float32 to UInt64 columns)
            out.push(Deviation { column: name.clone(), worst: 0.0, at: 0.0, text: false, missing: true });
            continue;
        }
        let mut d = Deviation { column: name.clone(), worst: 0.0, at: 0.0, text: false, missing: false };
        let scale = reference
            .rows
            .iter()
            .flat_map(|r| r[rc].split_whitespace().filter_map(|v| v.parse::<f64>().ok()))
            .fold(0.0f64, |m, v| m.max(v.abs()))
            .max(1e-300);
        for (k, row) in reference.rows.iter().enumerate() {
            let t = rows[k][0];
            let theirs: Vec<&str> =
                if mine.len() > 1 { row[rc].split_whitespace().collect() } else { vec![row[rc].as_str()] };
            if theirs.len() != mine.len() {
                bail!("t = {t} s: the reference's `{name}` has {} elements, the output {}", theirs.len(), mine.len());
            }
            for (&c, their) in mine.iter().zip(theirs) {
                let our = ours.text(k, c);
                let dev = match (their.trim().parse::<f64>(), our.parse::<f64>()) {
                    (Ok(a), Ok(b)) => {
                        if a == b || (a.is_nan() && b.is_nan()) {
                            0.0
                        } else {
                            (a - b).abs() / scale
                        }
                    }
                    _ => {
                        d.text = true;
                        f64::from(u8::from(their.trim() != our))
                    }
                };
                if dev > d.worst {
                    d.worst = dev;
                    d.at = t;
                }
            }
        }
        out.push(d);
    }
    Ok(out)
}

/// Replay and compare; print each column's deviation; an error beyond `tolerance`.
pub fn check(path: &Path, mut opts: LoadOptions, sets: &[String], tolerance: f64) -> Result<()> {
    let (archive, md) = cosim::fmu::open(path)?;
    // the reference of an FMU without Co-Simulation was made in Model Exchange
    if md.co_simulation.is_none() && md.model_exchange.is_some() {
        opts.interface = crate::fmu::Interface::ModelExchange;
    }
    let r = find(&archive, path)?;
    let reference = read_table(&r.result)?;
    let spacing = match (reference.rows.first(), reference.rows.get(1)) {
        (Some(a), Some(b)) => Some(b[0].trim().parse::<f64>()? - a[0].trim().parse::<f64>()?),
        _ => None,
    };
    let mut e = default_experiment(&md, opts.interface, r.experiment_stop, r.experiment_step, spacing);
    if let Some(start) = r.experiment_start {
        e.start = start;
    }
    let one = crate::simulate::OneFmu {
        path,
        opts,
        sets,
        outputs: &[],
        experiment: e,
        input: r.stimuli.as_deref(),
        hold_inputs: false,
        calls: None,
        states: cosim::States::default(),
    };
    let (trace, columns, ended) = run_one(&one, |c, _| Ok(Trace::new(c.names.clone()).with_cells()))?;
    let ended = ended?;
    if let Some(e) = ended.error {
        return Err(e.into());
    }
    let deviations = compare(&Ours { trace: &trace, kinds: &columns.kinds }, &reference)?;
    let name = r.result.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    crate::outln!(
        "{}: the reference experiment (t = {} to {} s, step {} s{}) against {name}: {} rows{}",
        path.display(),
        e.start,
        e.stop,
        e.step,
        if r.stimuli.is_some() { ", with its stimuli" } else { "" },
        trace.rows.len(),
        ended.ended_by.map_or(String::new(), |by| format!(", the FMU ended the simulation at t = {} s", by.t))
    );
    let width = deviations.iter().map(|d| d.column.chars().count()).max().unwrap_or(6).max(6);
    let mut failed = Vec::new();
    for d in deviations.iter().filter(|d| d.missing) {
        crate::outln!("  {:width$}  not an output of this FMU: not compared", d.column);
    }
    let compared: Vec<&Deviation> = deviations.iter().filter(|d| !d.missing).collect();
    if compared.is_empty() {
        bail!("{}: no column of the reference is an output of the FMU", path.display());
    }
    for d in &compared {
        let ok = d.worst <= if d.text { 0.0 } else { tolerance };
        let what = if d.text {
            if d.worst == 0.0 {
                "equal".to_string()
            } else {
                format!("differs, first at t = {} s", d.at)
            }
        } else {
            format!("{:.3e} (relative to its largest magnitude), at t = {} s", d.worst, d.at)
        };
        crate::outln!("  {:width$}  {what}  {}", d.column, if ok { "ok" } else { "BEYOND THE TOLERANCE" });
        if !ok {
            failed.push(d.column.clone());
        }
    }
    if !failed.is_empty() {
        bail!(
            "{}: {} of {} columns beyond the tolerance {tolerance}: {}",
            path.display(),
            failed.len(),
            compared.len(),
            failed.join(", ")
        );
    }
    Ok(())
}
