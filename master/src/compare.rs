//! `gannet-master compare FILE --laws gradient,composite,concurrent`: one
//! mission flown once per adaptation law (the autopilot's `adaptation_law`
//! set on top of the file and of `--set`), each run in `OUT/<law>/`
//! (`results.csv`, `summary.json`), a table of the laws side by side
//! (`comparison.json`, and printed) and one figure with every law on it:
//! each estimate's relative error against the plant's true value over
//! time, log scale (`estimation_error_by_law.svg` and `.png`).

use crate::plots::estimation::{estimated, log_figure, relative_error, LogPanel, PALETTE};
use crate::plots::notation::symbol;
use crate::plots::style::Entry;
use crate::summary::{percent, Summary};
use anyhow::{anyhow, bail, Context, Result};
use fmu_autopilot::estimation::Law;
use fmu_autopilot::fmu::{ADAPTATION_LAW, COMMANDS, ESTIMATES};
use serde::Serialize;
use std::fmt::Write;
use std::path::{Path, PathBuf};

#[derive(clap::Args)]
pub struct Args {
    /// The system description (TOML), e.g. missions/estimation-matched.toml
    system: PathBuf,
    /// The laws to fly, comma-separated
    #[arg(long, value_delimiter = ',', default_value = "gradient,composite,concurrent")]
    laws: Vec<String>,
    /// The autopilot's instance in the system file
    #[arg(long, default_value = "autopilot")]
    instance: String,
    /// Output folder [default: results/compare/<system file name>]
    #[arg(long)]
    out: Option<PathBuf>,
    /// Set a parameter or input for every run (repeatable), as `run --set`
    #[arg(long = "set", value_name = "INSTANCE.VAR=VALUE")]
    sets: Vec<String>,
    /// End each run at this time (s) instead of the file's stop_time
    #[arg(long, value_name = "SECONDS")]
    stop_time: Option<f64>,
    /// Do not write the figure
    #[arg(long)]
    no_plots: bool,
    /// Draw the figure without its title, for a paper's own caption
    #[arg(long)]
    no_titles: bool,
}

/// One law's run, as `comparison.json` holds it.
#[derive(Serialize)]
pub struct LawRun {
    pub law: String,
    pub summary: Summary,
}

/// The table of the laws side by side.
pub fn table(runs: &[LawRun]) -> String {
    let mut s = String::new();
    let _ = write!(s, "{:11} {:>9} {:>12} {:>12}", "law", "completed", "track rms m", "track max m");
    for c in COMMANDS {
        let _ = write!(s, " {:>11}", format!("max|{c}|"));
    }
    let _ = writeln!(s, "  relative error of each estimate at the end");
    for r in runs {
        let sm = &r.summary;
        let te = |f: fn(&crate::summary::Stats) -> f64| {
            sm.tracking_error.as_ref().map_or("-".into(), |e| format!("{:.4}", f(e)))
        };
        let _ = write!(s, "{:11} {:>9} {:>12} {:>12}", r.law, sm.completed, te(|e| e.rms), te(|e| e.max));
        for c in COMMANDS {
            let _ = write!(s, " {:>11}", sm.max_abs_tau.get(c).map_or("-".into(), |v| format!("{v:.3}")));
        }
        let errors: Vec<String> = sm
            .estimates
            .iter()
            .filter_map(|e| e.relative_error.map(|r| format!("{} {}", e.name, percent(r))))
            .collect();
        let _ = writeln!(s, "  {}", errors.join(", "));
    }
    s
}

pub fn main(args: Args) -> Result<()> {
    for law in &args.laws {
        Law::parse(law).map_err(|e| anyhow!("--laws: {e}"))?;
    }
    if args.laws.is_empty() {
        bail!("--laws: name at least one law");
    }
    let stem = args.system.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    let out = args.out.clone().unwrap_or_else(|| PathBuf::from("results/compare").join(stem));
    let sets = crate::parse_sets(&args.sets)?;
    crate::staging::Staged::check_folder(&out)?;
    // every law's system loaded and initialized before anything is written
    let mut systems = Vec::new();
    for law in &args.laws {
        let mut sets = sets.clone();
        sets.retain(|(k, _)| k != &format!("{}.{ADAPTATION_LAW}", args.instance));
        sets.push((format!("{}.{ADAPTATION_LAW}", args.instance), law.clone()));
        let overrides = crate::system::Overrides { sets, stop_time: args.stop_time, step: None, record_every: None };
        systems.push(crate::system::System::load_with(&args.system, &overrides)?);
    }
    let started = systems.iter_mut().map(cosim::start).collect::<cosim::Result<Vec<_>>>()?;
    let staged = crate::staging::Staged::folder(&out)?;
    let label = args.system.display().to_string();
    let (mut runs, mut traces) = (Vec::new(), Vec::new());
    let mut failed = None;
    for (law, started) in args.laws.iter().zip(started) {
        let dir = staged.path().join(law);
        std::fs::create_dir(&dir).with_context(|| format!("{}: cannot create", dir.display()))?;
        let mut ran = crate::write_run(started, &dir, &label, None)?;
        if let Some(e) = ran.outcome.error.take() {
            let csv = out.join(law).join("results.csv");
            let at = format!(
                "{law}: run stopped at t = {} s; {} rows kept in {}",
                ran.outcome.t_end,
                ran.rows,
                csv.display()
            );
            failed = Some(anyhow::Error::from(e).context(at));
            break;
        }
        runs.push(LawRun { law: law.clone(), summary: ran.summary });
        traces.push(ran.outcome);
    }
    if let Some(e) = failed {
        staged.commit()?;
        return Err(e);
    }
    let json = staged.path().join("comparison.json");
    crate::write_atomic(&json, (serde_json::to_string_pretty(&runs)? + "\n").as_bytes())?;
    let mut written = vec![out.join("comparison.json")];
    let mut drawn = Ok(());
    if !args.no_plots {
        crate::plots::style::set_titles(!args.no_titles);
        let laws: Vec<&str> = args.laws.iter().map(String::as_str).collect();
        let outcomes: Vec<&cosim::Outcome> = traces.iter().collect();
        let p = staged.path().join("estimation_error_by_law.svg");
        drawn = figure(&p, &laws, &outcomes, &args.system);
        written.push(out.join("estimation_error_by_law.svg"));
    }
    staged.commit()?;
    drawn.context("drawing the figure")?;
    crate::out!("{}", table(&runs));
    for (i, f) in written.iter().enumerate() {
        let png = if i > 0 { " and its .png" } else { "" };
        crate::outln!("wrote {}{png}", f.display());
    }
    Ok(())
}

/// Each estimate any run adapts in a panel of its own; one curve per law.
pub fn figure(path: &Path, laws: &[&str], runs: &[&cosim::Outcome], system: &Path) -> Result<()> {
    let mut wanted: Vec<usize> = runs.iter().flat_map(|o| estimated(&o.trace)).collect();
    wanted.sort_unstable();
    wanted.dedup();
    let mut panels = Vec::new();
    for i in wanted {
        // every second law dashed, so that laws on each other both show
        let (curves, names): (Vec<_>, Vec<String>) = runs
            .iter()
            .enumerate()
            .filter_map(|(k, o)| {
                let points = relative_error(&o.trace, &o.parameters, i)?;
                Some(((PALETTE[k % PALETTE.len()], k % 2 == 1, points), laws[k].to_string()))
            })
            .unzip();
        if !curves.is_empty() {
            let note = crate::plots::estimation::coinciding(&curves, &names);
            panels.push(LogPanel { y_desc: format!("{}: relative error", symbol(ESTIMATES[i])), curves, note });
        }
    }
    if panels.is_empty() {
        bail!("no estimate with a known true value to draw");
    }
    let entries: Vec<Entry<'_>> = laws
        .iter()
        .enumerate()
        .map(|(k, l)| {
            let colour = PALETTE[k % PALETTE.len()];
            if k % 2 == 1 {
                Entry::dashed(l, colour)
            } else {
                Entry::line(l, colour)
            }
        })
        .collect();
    let name = system.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
    // one law: no legend (one entry says nothing), the title names it
    let title = match laws {
        [law] => format!("Each estimate's relative error |p̂ − p| / |p|, law {law} ({name})"),
        _ => format!("Each estimate's relative error |p̂ − p| / |p|, law by law ({name})"),
    };
    log_figure(path, &title, &entries, &panels, 2)
}
