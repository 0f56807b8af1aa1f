//! `bench`: everything the benchmark docs report, side by side in one run,
//! medians over repeats:
//!
//! 1. the paper mission's loop through FMI against the same mission calling
//!    the model crates directly, and the time to load and instantiate the
//!    FMUs. The FMI side is the loop `run` uses ([`cosim::run_with`]:
//!    transfers, the recorded row read from the FMUs, the stop check, the
//!    steps) with a recorder that keeps nothing; the direct side builds the
//!    same row ([`crate::direct::run`]);
//! 2. the whole `run` in this process (results.csv every step, summary,
//!    figures), and without the figures;
//! 3. a campaign's runs per second on one worker and on every core, and the
//!    scaling efficiency;
//! 4. with `--others`, fmpy's loop and libcosim over the same FMUs
//!    (`scripts/bench_masters.py` in the project's venv), and the whole run
//!    against fmpy's loop.

use crate::record::NoRecord;
use crate::system::System;
use anyhow::Result;
use fmu_autopilot::AutopilotParams;
use fmu_plant::PlantParams;
use std::path::PathBuf;
use std::time::Instant;

#[derive(clap::Args)]
pub struct Args {
    /// The system to run through FMI (its FMUs must be the paper's two)
    #[arg(long, default_value = "missions/paper.toml")]
    system: PathBuf,
    /// Repeats of each measurement (the median is reported)
    #[arg(long, default_value_t = 7)]
    repeats: usize,
    /// The campaign to time (runs per second); `none` to skip
    #[arg(long, value_name = "FILE", default_value = "campaigns/bench.toml")]
    campaign: PathBuf,
    /// Repeats of the campaign timing
    #[arg(long, value_name = "N", default_value_t = 1)]
    campaign_repeats: usize,
    /// Also time fmpy's loop and libcosim (scripts/bench_masters.py in .venv)
    #[arg(long)]
    others: bool,
    /// Only the FMI and direct loops (what the callgrind figures count)
    #[arg(long)]
    loop_only: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

pub fn main(args: Args) -> Result<()> {
    let mut fmi_ns = Vec::new();
    let mut direct_ns = Vec::new();
    let mut load_ms = Vec::new();
    let mut steps = 0;
    for _ in 0..args.repeats.max(1) {
        let t0 = Instant::now();
        let mut sys = System::load(&args.system)?;
        load_ms.push(t0.elapsed().as_secs_f64() * 1e3);

        let t1 = Instant::now();
        let ended = cosim::run_with(&mut sys, &mut NoRecord, None)?;
        fmi_ns.push(t1.elapsed().as_secs_f64() * 1e9 / ended.steps as f64);
        if let Some(e) = ended.error {
            return Err(e.into());
        }

        let t2 = Instant::now();
        let (_, t_end) =
            crate::direct::run(PlantParams::default(), AutopilotParams::default(), sys.step, sys.stop_time, |_| {});
        let m = (t_end / sys.step).round() as usize;
        direct_ns.push(t2.elapsed().as_secs_f64() * 1e9 / m as f64);
        steps = ended.steps;
        anyhow::ensure!(steps == m, "the FMI run took {steps} steps, the direct run {m}");
    }
    let (f, d, l) = (median(fmi_ns), median(direct_ns), median(load_ms));
    crate::outln!("paper mission, {steps} communication steps, median of {} repeats", args.repeats.max(1));
    crate::outln!("  through FMI (2 FMUs, fmi-import):  {f:8.0} ns/step   {:7.1} ms/mission", f * steps as f64 / 1e6);
    crate::outln!("  direct calls of the model crates:  {d:8.0} ns/step   {:7.1} ms/mission", d * steps as f64 / 1e6);
    crate::outln!("  ratio FMI / direct:                {:8.3}", f / d);
    crate::outln!("  load + instantiate both FMUs: {l:.2} ms");
    if args.loop_only {
        return Ok(());
    }

    let (whole, bare) = whole_run(&args)?;
    crate::outln!(
        "whole `gannet-master run` of {} in this process, median of {} repeats",
        args.system.display(),
        args.repeats.max(1)
    );
    crate::outln!("  results.csv every step, summary, figures:  {:7.1} ms", whole * 1e3);
    crate::outln!("  the same without the figures (--no-plots): {:7.1} ms", bare * 1e3);

    if args.campaign.as_os_str() != "none" {
        campaign(&args)?;
    }
    if args.others {
        others(&args, whole)?;
    }
    Ok(())
}

/// The whole run into a temporary folder, with and without the figures:
/// medians in seconds.
fn whole_run(args: &Args) -> Result<(f64, f64)> {
    let dir = std::env::temp_dir().join(format!("gannet-bench-{}", std::process::id()));
    let (mut with, mut without) = (Vec::new(), Vec::new());
    let timed = (|| -> Result<()> {
        for _ in 0..args.repeats.max(1) {
            for (plots, times) in [(true, &mut with), (false, &mut without)] {
                let t = Instant::now();
                crate::run_system(&args.system, &Default::default(), &dir, plots, false)?;
                times.push(t.elapsed().as_secs_f64());
            }
        }
        Ok(())
    })();
    let _ = std::fs::remove_dir_all(&dir);
    timed?;
    Ok((median(with), median(without)))
}

/// Runs per second of the campaign on one worker and on every core.
fn campaign(args: &Args) -> Result<()> {
    let c = crate::campaign::spec::Campaign::load(&args.campaign)?;
    let n = c.runs();
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut one = Vec::new();
    let mut all = Vec::new();
    for _ in 0..args.campaign_repeats.max(1) {
        for (workers, times) in [(1, &mut one), (cores, &mut all)] {
            let t = Instant::now();
            let rows = crate::campaign::execute(&c, 0..n, workers, None)?;
            times.push(t.elapsed().as_secs_f64());
            anyhow::ensure!(rows.len() == n, "the campaign gave {} rows of {n}", rows.len());
        }
    }
    let (one, all) = (median(one), median(all));
    crate::outln!(
        "campaign {} ({n} runs), median of {} repeats, no files written",
        args.campaign.display(),
        args.campaign_repeats.max(1)
    );
    crate::outln!(
        "  1 worker:   {one:6.2} s  {:6.1} runs/s   {:5.1} ms of one core per run",
        n as f64 / one,
        one * 1e3 / n as f64
    );
    crate::outln!(
        "  {cores} workers:  {all:6.2} s  {:6.1} runs/s   scaling efficiency {:.2}",
        n as f64 / all,
        one / (all * cores as f64)
    );
    Ok(())
}

/// fmpy's loop and libcosim, from the project's venv.
fn others(args: &Args, whole: f64) -> Result<()> {
    let python = PathBuf::from(".venv/bin/python");
    let script = PathBuf::from("scripts/bench_masters.py");
    if !python.exists() || !script.exists() {
        crate::outln!("other masters: no .venv/bin/python or scripts/bench_masters.py here (run from the project, after scripts/setup.sh test)");
        return Ok(());
    }
    let out = std::process::Command::new(&python)
        .arg(&script)
        .args(["--repeats", &args.repeats.clamp(1, 5).to_string(), "--json"])
        .output()?;
    anyhow::ensure!(out.status.success(), "scripts/bench_masters.py failed: {}", String::from_utf8_lossy(&out.stderr));
    let medians: std::collections::BTreeMap<String, f64> = serde_json::from_slice(&out.stdout)?;
    crate::outln!("other masters over dist/'s FMUs (scripts/bench_masters.py), medians:");
    for (name, seconds) in &medians {
        crate::outln!("  {name:38} {:7.1} ms", seconds * 1e3);
    }
    if let Some(fmpy) = medians.get("fmpy loop") {
        crate::outln!("  fmpy's loop / the whole run above: {:.1}", fmpy / whole);
    }
    Ok(())
}
