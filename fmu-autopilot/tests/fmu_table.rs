//! The autopilot's FMU table: FMI rules and the names of the spec.

use fmu_autopilot::fmu::MracAutopilotFmu;
use model_description::{Causality, Interface, VariableType};

#[test]
fn table_keeps_the_fmi2_rules() {
    model_description::check_table::<MracAutopilotFmu>().unwrap();
}

#[test]
fn the_spec_names_are_there() {
    let names = |c: Causality| {
        MracAutopilotFmu::VARIABLES.iter().filter(|v| v.causality == c).map(|v| v.name).collect::<Vec<_>>()
    };
    assert_eq!(names(Causality::Input), ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]);
    let outputs = names(Causality::Output);
    for n in [
        "tau_X", "tau_Z", "tau_N", "x_d", "y_d", "z_d", "psi_d", "m_x_hat", "d_x_hat", "m_z_hat", "d_z_hat",
        "m_N_hat", "d_N_hat", "waypoint_index", "mission_complete",
    ] {
        assert!(outputs.contains(&n), "{n}");
    }
    let ty = |n: &str| MracAutopilotFmu::VARIABLES.iter().find(|v| v.name == n).unwrap().var_type();
    assert_eq!((ty("waypoint_index"), ty("mission_complete"), ty("waypoints")),
               (VariableType::Integer, VariableType::Boolean, VariableType::String));
}

#[test]
fn the_bulk_blocks_agree_with_the_table() {
    fmi_export::check_real_blocks::<MracAutopilotFmu>().unwrap();
}
