//! `bench`: the paper mission through FMI against the same mission calling
//! the model crates directly, and the time to load and instantiate the
//! FMUs. Medians over repeats, measured side by side in one run. The FMI
//! side is the loop `run` uses ([`cosim::run_with`]: transfers, the recorded
//! row read from the FMUs, the stop check, the steps), with a recorder that
//! keeps nothing; the direct side builds the same row ([`crate::direct::run`]).

use crate::record::NoRecord;
use crate::system::System;
use anyhow::Result;
use fmu_autopilot::AutopilotConfig;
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
        let (_, t_end) = crate::direct::run(PlantParams::default(), AutopilotConfig::default(), sys.step, sys.stop_time, |_| {});
        let m = (t_end / sys.step).round() as usize;
        direct_ns.push(t2.elapsed().as_secs_f64() * 1e9 / m as f64);
        steps = ended.steps;
        anyhow::ensure!(steps == m, "the FMI run took {steps} steps, the direct run {m}");
    }
    let (f, d, l) = (median(fmi_ns), median(direct_ns), median(load_ms));
    println!("paper mission, {steps} communication steps, median of {} repeats", args.repeats.max(1));
    println!("  through FMI (2 FMUs, fmi crate):   {f:8.0} ns/step   {:7.1} ms/mission", f * steps as f64 / 1e6);
    println!("  direct calls of the model crates:  {d:8.0} ns/step   {:7.1} ms/mission", d * steps as f64 / 1e6);
    println!("  ratio FMI / direct:                {:8.3}", f / d);
    println!("  load + instantiate both FMUs: {l:.2} ms");
    Ok(())
}
