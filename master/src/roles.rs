//! Which instance of a run plays which part, found by the variable names
//! of our FMUs' tables (each crate's `names` constants): the autopilot has `x_d`,
//! the navigation `sigma_position`, the sensors `usbl_count`; the plant is
//! the instance with `x` that is none of these. A system of other FMUs has
//! none of these parts, and the summary reports what it can.

use crate::record::Trace;
use fmu_autopilot::names::REFERENCE;

/// The navigation's position uncertainty, by which its instance is known.
pub const NAVIGATION_SIGMA: &str = fmu_navigation::names::SIGMA_POSITION;
/// An output only the sensors have.
const SENSORS_MARK: &str = fmu_sensors::names::USBL_COUNT;

/// The instance of the first column ending in `.<name>`.
fn instance_of(t: &Trace, name: &str) -> Option<String> {
    Some(t.columns[t.column_ending(name)?].split('.').next()?.to_string())
}

pub fn autopilot(t: &Trace) -> Option<String> {
    instance_of(t, REFERENCE[0])
}

pub fn navigation(t: &Trace) -> Option<String> {
    instance_of(t, NAVIGATION_SIGMA)
}

/// The vehicle: the instance with an output `x` that is neither the
/// autopilot, nor the sensors (their USBL fix is `x`), nor the navigation
/// (its estimate is `x`).
pub fn plant(t: &Trace) -> Option<String> {
    let others: Vec<String> =
        [autopilot(t), instance_of(t, SENSORS_MARK), navigation(t)].into_iter().flatten().map(|i| i + ".").collect();
    let x = t.columns.iter().find(|c| c.ends_with(".x") && !others.iter().any(|o| c.starts_with(o.as_str())))?;
    Some(x.split('.').next()?.to_string())
}

/// What the autopilot reads: the navigation's estimate where one is in the
/// loop, the plant's true state otherwise.
pub fn measured(t: &Trace) -> Option<String> {
    navigation(t).or_else(|| plant(t))
}

/// The column `instance.name`.
pub fn column(t: &Trace, instance: &str, name: &str) -> Option<usize> {
    t.column(&format!("{instance}.{name}"))
}
