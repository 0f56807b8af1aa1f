//! `gannet-master`, the application on the [`cosim`] engine: runs a system
//! file and writes results, the mission summary and the paper's plots;
//! campaigns; the benchmark.
//!
//! * [`summary`], [`plots`]: what a mission run leaves on disk beside the
//!   engine's `results.csv`;
//! * [`information`]: each DOF's information matrix, from the trace;
//! * [`direct`]: the same mission without FMI, for tests and the benchmark;
//! * [`simulate`]: one FMU driven by an input CSV (`gannet-master simulate`);
//! * [`bench`]: FMI against direct calls, side by side;
//! * [`campaign`]: robustness campaigns over drawn parameters, on every core;
//! * [`compare`]: one mission flown once per adaptation law;
//! * [`validate`]: an FMU checked against its standard (`gannet-master validate`);
//! * [`out`]: stdout that a closed pipe ends quietly.
//!
//! The engine's modules are re-exported under their old paths
//! (`master::system`, `master::fmu`, ...) for the tests and the binary.

pub mod bench;
pub mod calls; // --log-fmi-calls
pub mod campaign;
pub mod compare;
pub mod describe; // `gannet-master info`
pub mod direct;
pub mod fmu_state; // simulate's --initial- and --final-fmu-state-file
pub mod information;
pub mod out;
pub mod plots;
pub mod reference;
pub mod roles;
pub mod simulate;
pub mod staging;
pub mod summary;
pub mod validate; // `gannet-master validate`

pub use cosim::{capture, fmu, record, schedule, source, system};

use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

/// End the process now, with the FMUs unpacked by it removed first (the
/// ways out that run no destructors: a closed stdout, a second Ctrl-C).
pub fn exit(code: i32) -> ! {
    fmi_import::archive::remove_all();
    std::process::exit(code)
}

/// Write `bytes` to a temporary file beside `path`, then rename it over
/// `path`: a reader (or a crash, or a full disk) never leaves half a file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = path.with_extension(format!("{}.tmp", path.extension().and_then(|e| e.to_str()).unwrap_or("")));
    let written = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = written {
        let _ = std::fs::remove_file(&tmp);
        return Err(e).with_context(|| format!("{}: cannot write", path.display()));
    }
    Ok(())
}

/// Draw figures with `draw` into a fresh folder inside `out`, then put
/// them in `out` in place of the figures an earlier call left there (those
/// not drawn again are removed, so that `out` never mixes two sets): every
/// figure is whole or absent. The campaign's folder, whose `runs.csv`
/// stays in place for `--resume`, draws its figures this way.
pub fn figures_into(out: &Path, draw: impl FnOnce(&Path) -> Result<Vec<PathBuf>>) -> Result<Vec<PathBuf>> {
    let tmp = out.join(".figures.tmp");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp).with_context(|| format!("{}: cannot create", tmp.display()))?;
    let moved = draw(&tmp).and_then(|drawn| {
        let figure = |p: &Path| p.extension().is_some_and(|e| e == "svg" || e == "png");
        let new: Vec<PathBuf> = std::fs::read_dir(&tmp)?.map(|p| p.map(|p| p.path())).collect::<Result<_, _>>()?;
        for old in std::fs::read_dir(out)? {
            let old = old?.path();
            let again = new.iter().any(|n| n.file_name() == old.file_name());
            if old.is_file() && figure(&old) && !again {
                std::fs::remove_file(&old).with_context(|| format!("{}: cannot remove", old.display()))?;
            }
        }
        let mut files = Vec::new();
        for p in new {
            let to = out.join(p.file_name().expect("a file in the folder"));
            std::fs::rename(&p, &to).with_context(|| format!("{}: cannot write", to.display()))?;
            if drawn.contains(&p) {
                files.push(to);
            }
        }
        files.sort_by_key(|f| drawn.iter().position(|d| d.file_name() == f.file_name()));
        Ok(files)
    });
    let _ = std::fs::remove_dir_all(&tmp);
    moved
}

/// `INSTANCE.VAR=VALUE` pairs of `--set`.
pub fn parse_sets(sets: &[String]) -> Result<Vec<(String, String)>> {
    sets.iter()
        .map(|s| match s.split_once('=') {
            Some((k, v)) if !k.trim().is_empty() => Ok((k.trim().to_string(), v.to_string())),
            _ => Err(anyhow::anyhow!("--set {s}: expected INSTANCE.VAR=VALUE")),
        })
        .collect()
}

/// What `run` leaves on disk.
pub struct RunFiles {
    pub csv: PathBuf,
    pub summary: PathBuf,
    pub plots: Vec<PathBuf>,
}

/// Load a system, run it, write `results.csv` (as it goes), `summary.json`
/// and the plots into `out`. An FMU failure still writes the rows and the
/// summary, then returns the error.
pub fn run_system(
    system_file: &Path,
    overrides: &system::Overrides,
    out: &Path,
    plots: bool,
    progress: bool,
) -> Result<(summary::Summary, RunFiles)> {
    run_system_outcome(system_file, overrides, out, plots, progress).map(|(s, f, _)| (s, f))
}

/// [`run_system`], with the run's outcome (its trace in memory). The
/// system is loaded and initialized before anything is written: a refusal
/// there leaves `out` as it was. The run then writes into a partial folder
/// beside `out`, which replaces `out` when the run ends, well or not
/// ([`staging`]).
pub fn run_system_outcome(
    system_file: &Path,
    overrides: &system::Overrides,
    out: &Path,
    plots: bool,
    progress: bool,
) -> Result<(summary::Summary, RunFiles, cosim::Outcome)> {
    run_logged(system_file, overrides, out, plots, progress, None)
}

/// [`run_system_outcome`], every FMI call of every instance logged to
/// `calls` if given (`run --log-fmi-calls`).
pub fn run_logged(
    system_file: &Path,
    overrides: &system::Overrides,
    out: &Path,
    plots: bool,
    progress: bool,
    calls: Option<&std::sync::Arc<fmi_import::CallLog>>,
) -> Result<(summary::Summary, RunFiles, cosim::Outcome)> {
    staging::Staged::check_folder(out)?;
    let mut sys = system::System::load_logged(system_file, overrides, calls)?;
    let label = system_file.display().to_string();
    let steps = sys.steps();
    let started = cosim::start(&mut sys)?;
    let staged = staging::Staged::folder(out)?;
    let mut ran = match write_run(started, staged.path(), &label, progress.then_some(steps)) {
        Ok(ran) => ran,
        // a write failed (a full disk): the run got past initialization,
        // so what it wrote replaces the earlier run, rows and all
        Err(e) => {
            return Err(match staged.commit() {
                Ok(_) => e,
                Err(c) => e.context(c),
            })
        }
    };
    let error = ran.outcome.error.take();
    let drawn = match (plots, &error) {
        (true, None) => plots::write_all(staged.path(), &ran.outcome),
        _ => Ok(Vec::new()),
    };
    let files = RunFiles {
        csv: out.join("results.csv"),
        summary: out.join("summary.json"),
        plots: drawn.as_ref().map_or_else(|_| Vec::new(), |d| d.iter().map(|p| staged.final_path(p)).collect()),
    };
    staged.commit()?;
    if let Some(e) = error {
        return Err(anyhow::Error::from(e).context(format!(
            "run stopped at t = {} s; {} rows kept in {}",
            ran.outcome.t_end,
            ran.rows,
            files.csv.display()
        )));
    }
    drawn.context("drawing the figures")?;
    Ok((ran.summary, files, ran.outcome))
}

/// A run written into `dir`: its rows, how many reached results.csv, its summary.
pub struct Ran {
    pub summary: summary::Summary,
    pub outcome: cosim::Outcome,
    pub rows: usize,
}

/// Run a started system into `dir`: `results.csv` as the run goes, then
/// `summary.json`. An FMU's fault is in the outcome; an error here is one
/// of writing. `progress`: draw a bar of this many steps.
pub fn write_run(started: cosim::Started<'_>, dir: &Path, label: &str, progress: Option<usize>) -> Result<Ran> {
    let csv = dir.join("results.csv");
    let mut sink =
        record::CsvSink::create(&csv, &started.columns())?.every(started.record_every()).kinds(started.kinds());
    let bar = progress.map(|n| {
        let bar = indicatif::ProgressBar::new(n as u64);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps {elapsed} {msg}")
                .expect("valid template"),
        );
        bar
    });
    let outcome = started.run_to_trace(Some(&mut sink), bar.as_ref())?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let rows = sink.rows();
    drop(sink);
    let summary = summary::summarize(label, &outcome);
    write_atomic(&dir.join("summary.json"), (serde_json::to_string_pretty(&summary)? + "\n").as_bytes())?;
    Ok(Ran { summary, outcome, rows })
}
