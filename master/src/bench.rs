//! `bench`: the paper mission through FMI against the same loop calling the
//! model crates directly, and the time to load, instantiate and initialise
//! the FMUs. Medians over repeats, measured side by side in one run.

use crate::system::System;
use anyhow::Result;
use fmu_autopilot::{Autopilot, AutopilotConfig, Measurement};
use fmu_plant::{Plant, PlantParams, Vector3, Vector6};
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

/// The direct loop: command, stop check, adaptation step, plant step.
pub fn direct_mission(h: f64, stop_time: f64) -> usize {
    let mut plant = Plant::new(PlantParams::default());
    let mut ap = Autopilot::new(AutopilotConfig::default());
    let n_max = (stop_time / h).round() as usize;
    let mut events = Vec::new();
    for k in 0..=n_max {
        let t = k as f64 * h;
        let m = Measurement { eta: plant.eta, nu: plant.nu };
        let c = ap.command(t, &m, &mut events);
        if ap.mission_complete() || k == n_max {
            return k;
        }
        ap.step(&c, h);
        let tau = Vector6::new(c.surge.tau, 0.0, c.heave.tau, 0.0, 0.0, c.yaw.tau);
        plant.step(h, &tau, &Vector3::zeros()).expect("integrable");
    }
    n_max
}

pub fn main(args: Args) -> Result<()> {
    let mut fmi_ns = Vec::new();
    let mut direct_ns = Vec::new();
    let mut load_ms = Vec::new();
    let mut steps = 0;
    for _ in 0..args.repeats.max(1) {
        let t0 = Instant::now();
        let mut sys = System::load(&args.system)?;
        let batches = crate::schedule::plan(&sys)?;
        cosim::initialize(&mut sys)?;
        load_ms.push(t0.elapsed().as_secs_f64() * 1e3);

        let t1 = Instant::now();
        let n = cosim::run_bare(&mut sys, &batches)?;
        fmi_ns.push(t1.elapsed().as_secs_f64() * 1e9 / n as f64);

        let t2 = Instant::now();
        let m = direct_mission(sys.step, sys.stop_time);
        direct_ns.push(t2.elapsed().as_secs_f64() * 1e9 / m as f64);
        steps = n;
        anyhow::ensure!(n == m, "the FMI run took {n} steps, the direct run {m}");
    }
    let (f, d, l) = (median(fmi_ns), median(direct_ns), median(load_ms));
    println!("paper mission, {steps} communication steps, median of {} repeats", args.repeats.max(1));
    println!("  through FMI (2 FMUs, fmi crate):   {f:8.0} ns/step   {:7.1} ms/mission", f * steps as f64 / 1e6);
    println!("  direct calls of the model crates:  {d:8.0} ns/step   {:7.1} ms/mission", d * steps as f64 / 1e6);
    println!("  ratio FMI / direct:                {:8.3}", f / d);
    println!("  load + instantiate + initialise both FMUs: {l:.2} ms");
    Ok(())
}
