//! The paper mission with the two model crates called directly, no FMI in
//! between: the reference for the end-to-end test and the benchmark. It
//! follows the master's loop exactly, including the clocks the FMUs see
//! (each FMU's time after a step is t_k + H, as the FMI layer keeps it).

use fmu_autopilot::fmu::{MracAutopilotFmu, ESTIMATES};
use fmu_autopilot::{Autopilot, AutopilotParams, Measurement};
use fmu_plant::fmu::GannetPlantFmu;
use fmu_plant::{Plant, PlantParams, Vector3, Vector6};
use model_description::{Causality, Interface};

/// One row per communication point: time, η (6), ν (6), τ_X τ_Z τ_N,
/// x_d y_d z_d ψ_d, the estimates (`ESTIMATES`), way-point index, mission
/// complete.
pub fn run(
    plant: PlantParams,
    config: AutopilotParams,
    h: f64,
    stop_time: f64,
    mut record: impl FnMut(&[f64]),
) -> (bool, f64) {
    let mut plant = Plant::new(plant);
    let mut ap = Autopilot::new(config);
    let n_max = (stop_time / h).round() as usize;
    let mut events = Vec::new();
    const E: usize = ESTIMATES.len();
    let mut row = [0.0; 22 + E];
    let clock = cosim::Clock::new(0.0, h);
    for k in 0..=n_max {
        let t_model = if k == 0 { 0.0 } else { (k - 1) as f64 * h + h };
        let m = Measurement { eta: plant.eta, nu: plant.nu };
        events.clear();
        let c = ap.command(t_model, &m, &mut events);
        row[0] = clock.time(k);
        row[1..7].copy_from_slice(plant.eta.as_slice());
        row[7..13].copy_from_slice(plant.nu.as_slice());
        row[13..16].copy_from_slice(&c.tau());
        row[16..19].copy_from_slice(c.reference.pos.as_slice());
        row[19] = c.reference.psi;
        row[20..20 + E].copy_from_slice(&ap.estimates());
        row[20 + E] = ap.waypoint_index() as f64;
        row[21 + E] = ap.mission_complete() as u8 as f64;
        record(&row);
        if ap.mission_complete() || k == n_max {
            return (ap.mission_complete(), row[0]);
        }
        ap.step(&c, h);
        let tau = Vector6::new(c.surge.tau, 0.0, c.heave.tau, 0.0, 0.0, c.yaw.tau);
        plant.step(h, &tau, &Vector3::zeros()).expect("the paper mission stays integrable");
    }
    unreachable!()
}

/// Column names of [`run`]'s rows, as the master names them: `time`, then
/// the outputs of the plant and of the autopilot in the order of their
/// variable tables (the order in which `run` fills the row).
pub fn columns() -> Vec<String> {
    fn outputs<M: Interface>(instance: &str) -> impl Iterator<Item = String> + '_ {
        M::VARIABLES.iter().filter(|v| v.causality == Causality::Output).map(move |v| format!("{instance}.{}", v.name))
    }
    let mut c = vec!["time".to_string()];
    c.extend(outputs::<GannetPlantFmu>("plant"));
    c.extend(outputs::<MracAutopilotFmu>("autopilot"));
    c
}
