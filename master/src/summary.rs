//! The mission summary: completion, way-points, tracking errors (also
//! before and after the run's first event), command peaks, each thruster's
//! peak thrust, final estimates beside the true values with their relative
//! errors, and each DOF's information matrix ([`crate::information`]).
//! Columns are found by the models' variable names (`*.x_d`, `*.tau_X`,
//! `*.thrust_1`, ...).

use crate::information::{self, DofInformation};
use crate::record::Trace;
use crate::roles::{self, NAVIGATION_SIGMA};
use cosim::Outcome;
use fmu_autopilot::fmu::{COMMANDS, ESTIMATES, EXTENDED_ESTIMATES};
use fmu_autopilot::names::{REFERENCE, WAYPOINT_INDEX};
use fmu_plant::names::ETA;
use fmu_thrusters::fmu::THRUSTS;

use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write;

#[derive(Serialize, Debug, Clone, Copy)]
pub struct Stats {
    pub rms: f64,
    pub max: f64,
}

#[derive(Serialize, Debug)]
pub struct Estimate {
    pub name: String,
    pub initial: f64,
    #[serde(rename = "final")]
    pub final_value: f64,
    #[serde(rename = "true")]
    pub true_value: Option<f64>,
    /// (final − true) / |true|, where the true value is known and not 0.
    pub relative_error: Option<f64>,
}

#[derive(Serialize, Debug)]
pub struct Summary {
    pub system: String,
    pub completed: bool,
    pub completion_time: Option<f64>,
    pub end_time: f64,
    pub steps: usize,
    pub error: Option<String>,
    /// The FMU that ended the simulation, and when (FMI 3.0's
    /// terminateSimulation, FMI 2.0's Discard with fmi2Terminated).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ended_by: Option<cosim::EndedBy>,
    pub waypoints_reached: usize,
    /// (way-point index, time reached)
    pub waypoint_times: Vec<(usize, f64)>,
    /// |p − p_d| in metres.
    pub tracking_error: Option<Stats>,
    /// |wrap(ψ − ψ_d)| in radians.
    pub heading_error: Option<Stats>,
    /// With a navigation in the loop: |p̂ − p|, its estimate against the
    /// plant's true position (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub navigation_error: Option<Stats>,
    /// Its own uncertainty √(σ_x² + σ_y² + σ_z²) (m).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_uncertainty: Option<Stats>,
    pub max_abs_tau: BTreeMap<String, f64>,
    /// The law's estimates: the paper's six, and the extended regressor's
    /// four when the law estimates them (they are 0 otherwise).
    pub estimates: Vec<Estimate>,
    /// Each DOF's information matrix at the end.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub information: Vec<DofInformation>,
    /// The tracking error before and after the first event (a thruster
    /// failing, a current stepping on), for a run with events.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub event: Option<EventSplit>,
    /// The largest |thrust| of each thruster (N), for a run with thrusters.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub peak_thrust: BTreeMap<String, f64>,
}

#[derive(Serialize, Debug)]
pub struct EventSplit {
    /// The communication point of the first event (s).
    pub time: f64,
    pub tracking_error_before: Option<Stats>,
    pub tracking_error_after: Option<Stats>,
}

fn stats(values: impl Iterator<Item = f64>) -> Option<Stats> {
    let (mut n, mut sq, mut max) = (0usize, 0.0, 0.0f64);
    for v in values {
        n += 1;
        sq += v * v;
        max = max.max(v.abs());
    }
    (n > 0).then(|| Stats { rms: (sq / n as f64).sqrt(), max })
}

fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor()
}

/// Columns of the vehicle's true position and heading ([`roles::plant`]).
fn position_columns(t: &Trace) -> Option<[usize; 4]> {
    let p = roles::plant(t)?;
    let [x, y, z, _, _, psi] = ETA;
    Some([
        t.column(&format!("{p}.{x}"))?,
        t.column(&format!("{p}.{y}"))?,
        t.column(&format!("{p}.{z}"))?,
        t.column(&format!("{p}.{psi}"))?,
    ])
}

/// The navigation's position error against the plant's, and its own
/// uncertainty, for a run with a navigation.
fn navigation_errors(t: &Trace) -> (Option<Stats>, Option<Stats>) {
    let (Some(nav), Some([x, y, z, _])) = (roles::navigation(t), position_columns(t)) else { return (None, None) };
    let position = &fmu_navigation::names::ESTIMATE[..3];
    let Some(est) = position.iter().map(|n| t.column(&format!("{nav}.{n}"))).collect::<Option<Vec<_>>>() else {
        return (None, None);
    };
    let error =
        |r: &Vec<f64>| ((r[est[0]] - r[x]).powi(2) + (r[est[1]] - r[y]).powi(2) + (r[est[2]] - r[z]).powi(2)).sqrt();
    let sigma = t.column(&format!("{nav}.{NAVIGATION_SIGMA}")).and_then(|c| stats(t.series(c)));
    (stats(t.rows.iter().map(error)), sigma)
}

pub fn summarize(system: &str, o: &Outcome) -> Summary {
    summarize_as(system, o, true)
}

/// [`summarize`], with each DOF's information matrix or without it (a
/// campaign's rows do not report it, and it costs a pass over the trace).
pub fn summarize_as(system: &str, o: &Outcome, with_information: bool) -> Summary {
    let t = &o.trace;
    let waypoint_times = waypoint_times(o);
    let mut event =
        o.event_times.first().map(|&time| EventSplit { time, tracking_error_before: None, tracking_error_after: None });
    let (tracking_error, heading_error) = tracking_errors(t, &mut event);
    let (navigation_error, position_uncertainty) = navigation_errors(t);
    let peak_thrust = THRUSTS
        .iter()
        .filter_map(|name| Some((name.to_string(), stats(t.series(t.column_ending(name)?))?.max)))
        .collect();
    let mut max_abs_tau = BTreeMap::new();
    for dof in COMMANDS {
        if let Some(c) = t.column_ending(dof) {
            if let Some(s) = stats(t.series(c)) {
                max_abs_tau.insert(dof.to_string(), s.max);
            }
        }
    }
    let information =
        if with_information { information::information(t, &o.parameters).unwrap_or_default() } else { Vec::new() };
    Summary {
        system: system.to_string(),
        completed: o.stopped_by_condition,
        completion_time: o.stopped_by_condition.then_some(o.t_end),
        end_time: o.t_end,
        steps: o.steps,
        error: o.error.as_ref().map(|e| format!("{e:#}")),
        ended_by: o.ended_by.clone(),
        waypoints_reached: waypoint_times.len(),
        waypoint_times,
        tracking_error,
        heading_error,
        navigation_error,
        position_uncertainty,
        max_abs_tau,
        estimates: estimates(o),
        information,
        event,
        peak_thrust,
    }
}

/// (way-point, time) each time `waypoint_index` moves on, and the last one
/// when the run stopped on its condition.
fn waypoint_times(o: &Outcome) -> Vec<(usize, f64)> {
    let t = &o.trace;
    let mut waypoint_times = Vec::new();
    if let Some(c) = t.column_ending(WAYPOINT_INDEX) {
        let mut last = t.rows.first().map_or(1.0, |r| r[c]);
        for r in &t.rows {
            if r[c] != last {
                waypoint_times.push((last as usize, r[0]));
                last = r[c];
            }
        }
        if o.stopped_by_condition {
            waypoint_times.push((last as usize, o.t_end));
        }
    }
    waypoint_times
}

/// The true tracking error |p − p_d| and the heading error, with the
/// tracking error before and after the first event.
fn tracking_errors(t: &Trace, event: &mut Option<EventSplit>) -> (Option<Stats>, Option<Stats>) {
    let (Some([x, y, z, psi]), Some(xd)) = (position_columns(t), t.column_ending(REFERENCE[0])) else {
        return (None, None);
    };
    let (yd, zd, psid) = (xd + 1, xd + 2, xd + 3); // x_d y_d z_d psi_d are adjacent outputs
    let named = |i: usize, n: &str| t.columns[i].ends_with(n);
    if !(named(yd, REFERENCE[1]) && named(zd, REFERENCE[2]) && named(psid, REFERENCE[3])) {
        return (None, None);
    }
    let distance = |r: &Vec<f64>| ((r[x] - r[xd]).powi(2) + (r[y] - r[yd]).powi(2) + (r[z] - r[zd]).powi(2)).sqrt();
    if let Some(e) = event {
        e.tracking_error_before = stats(t.rows.iter().filter(|r| r[0] < e.time).map(distance));
        e.tracking_error_after = stats(t.rows.iter().filter(|r| r[0] >= e.time).map(distance));
    }
    (stats(t.rows.iter().map(distance)), stats(t.rows.iter().map(|r| wrap(r[psi] - r[psid]))))
}

/// Each estimate the law adapts: initial, final and true value.
fn estimates(o: &Outcome) -> Vec<Estimate> {
    let t = &o.trace;
    let extended = information::extended(t);
    ESTIMATES
        .iter()
        .enumerate()
        .filter(|(i, _)| extended || !EXTENDED_ESTIMATES.contains(i))
        .filter_map(|(i, est)| {
            let c = t.column_ending(est)?;
            let (initial, final_value) = (t.rows.first()?[c], t.rows.last()?[c]);
            let true_value = information::truth(&o.parameters, i);
            let relative_error = true_value.filter(|v| *v != 0.0).map(|v| (final_value - v) / v.abs());
            Some(Estimate { name: est.to_string(), initial, final_value, true_value, relative_error })
        })
        .collect()
}

/// A relative error as a percentage: three decimals, or two significant
/// digits below 0.01 %.
pub fn percent(r: f64) -> String {
    let p = 100.0 * r;
    if p.abs() >= 0.01 || p == 0.0 {
        format!("{p:+.3} %")
    } else {
        format!("{p:+.1e} %")
    }
}

impl Summary {
    pub fn text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "system: {}", self.system);
        match (self.completed, &self.error) {
            (false, None) if self.ended_by.is_some() => {
                let by = self.ended_by.as_ref().expect("matched");
                let _ = writeln!(
                    s,
                    "the FMU `{}` ended the simulation at t = {} s ({} steps)",
                    by.instance, by.t, self.steps
                );
            }
            (true, _) => {
                let _ = writeln!(s, "mission complete at t = {:.2} s ({} steps)", self.end_time, self.steps);
            }
            (false, Some(e)) => {
                let _ = writeln!(s, "FAILED at t = {:.2} s: {e}", self.end_time);
            }
            (false, None) => {
                let _ = writeln!(s, "not complete at the stop time t = {:.2} s", self.end_time);
            }
        }
        let times: Vec<String> = self.waypoint_times.iter().map(|(i, t)| format!("{i}@{t:.2}s")).collect();
        // the list's first way-point is where the vehicle starts: way-point
        // 0, never "reached"; a list of 9 is done with 8 reached
        let _ = writeln!(
            s,
            "way-points reached: {} after the start (way-point 0) [{}]",
            self.waypoints_reached,
            times.join(", ")
        );
        if let Some(e) = self.tracking_error {
            let _ = writeln!(s, "tracking error |p - p_d|: rms {:.4} m, max {:.4} m", e.rms, e.max);
        }
        if let Some(e) = self.heading_error {
            let _ = writeln!(s, "heading error: rms {:.4} rad, max {:.4} rad", e.rms, e.max);
        }
        if let (Some(e), Some(u)) = (self.navigation_error, self.position_uncertainty) {
            let _ = writeln!(
                s,
                "navigation error |p^ - p|: rms {:.4} m, max {:.4} m; its uncertainty: rms {:.4} m, max {:.4} m",
                e.rms, e.max, u.rms, u.max
            );
        }
        if let Some(e) = &self.event {
            let part = |s: &Option<Stats>| s.map_or("-".into(), |s| format!("rms {:.4} m, max {:.4} m", s.rms, s.max));
            let _ = writeln!(s, "  before the event at t = {} s: {}", e.time, part(&e.tracking_error_before));
            let _ = writeln!(s, "  from the event on: {}", part(&e.tracking_error_after));
        }
        for (k, v) in &self.max_abs_tau {
            let _ = writeln!(s, "max |{k}| = {v:.3}");
        }
        for (k, v) in &self.peak_thrust {
            let _ = writeln!(s, "peak |{k}| = {v:.3} N");
        }
        for e in &self.estimates {
            let truth = e.true_value.map_or("?".into(), |v| format!("{v}"));
            let rel = e.relative_error.map_or(String::new(), |r| format!("  error {}", percent(r)));
            let _ =
                writeln!(s, "{:8} initial {:9.4}  final {:9.4}  true {truth}{rel}", e.name, e.initial, e.final_value);
        }
        for d in &self.information {
            let weakest: Vec<String> =
                d.parameters.iter().zip(&d.weakest).map(|(p, x)| format!("{x:+.4} {p}")).collect();
            let eig: Vec<String> = d.eigenvalues.iter().map(|x| format!("{x:.3e}")).collect();
            // the matrix of the regressor with each parameter scaled by its
            // true value (information.rs): the unit of a force squared, times s
            let unit = if d.dof == "yaw" { "N^2 m^2 s" } else { "N^2 s" };
            let _ = writeln!(
                s,
                "information {:5}: eigenvalues {} {unit} (parameters scaled by their true values), weakest direction {}",
                d.dof,
                eig.join(" "),
                weakest.join(" ")
            );
        }
        s
    }
}
