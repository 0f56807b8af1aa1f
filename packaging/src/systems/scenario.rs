//! The events of a system file (`[[event]]`) as an Open Simulation Platform
//! scenario, the JSON file libcosim's scenario manager loads
//! (`CosimManipulator.create_scenario_manager()`, then `load_scenario`).
//!
//! Each set becomes an `override` action on the instance's input from the
//! event's time on. `end` is the stop time: libcosim removes a scenario's
//! overrides when the scenario ends, and without `end` it ends as soon as
//! the last event has run, one step later. Times count from when the
//! scenario is loaded, so load it before the first step.

use super::Mission;
use crate::Error;
use serde::Serialize;
use system_format::Value;

#[derive(Serialize)]
struct Scenario {
    description: String,
    events: Vec<Action>,
    end: f64,
}

#[derive(Serialize)]
struct Action {
    time: f64,
    model: String,
    variable: String,
    action: &'static str,
    value: serde_json::Value,
}

/// The scenario of `m`'s events.
pub fn json(m: &Mission) -> Result<String, Error> {
    let mut events = Vec::new();
    for e in &m.system.events {
        for (p, v) in &e.sets {
            events.push(Action {
                time: e.time - m.system.start_time,
                model: m.system.instances[p.instance].clone(),
                variable: m.ports[p.instance][p.var].name.to_string(),
                action: "override",
                value: match v {
                    Value::Real(x) => serde_json::json!(x),
                    Value::Integer(i) => serde_json::json!(i),
                    Value::Boolean(b) => serde_json::json!(b),
                    Value::String(s) => serde_json::json!(s),
                    other => unreachable!("{} ({other})", super::ONLY),
                },
            });
        }
    }
    if events.is_empty() {
        return Err(Error::NoEvents { path: m.system.path.clone() });
    }
    let scenario = Scenario {
        description: format!(
            "The events of {}, written by packaging",
            m.system.path.file_name().unwrap_or_default().to_string_lossy()
        ),
        events,
        end: m.system.stop_time - m.system.start_time,
    };
    serde_json::to_string_pretty(&scenario)
        .map(|s| s + "\n")
        .map_err(|source| Error::Json { what: "scenario".into(), source })
}
