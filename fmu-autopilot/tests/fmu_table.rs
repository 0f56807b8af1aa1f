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
    let commands_and_references = ["tau_X", "tau_Z", "tau_N", "x_d", "y_d", "z_d", "psi_d"];
    let estimates = ["m_x_hat", "d_x_hat", "m_z_hat", "d_z_hat", "m_N_hat", "d_N_hat"];
    for n in commands_and_references.into_iter().chain(estimates).chain(["waypoint_index", "mission_complete"]) {
        assert!(outputs.contains(&n), "{n}");
    }
    let ty = |n: &str| MracAutopilotFmu::VARIABLES.iter().find(|v| v.name == n).unwrap().var_type();
    assert_eq!(
        (ty("waypoint_index"), ty("mission_complete"), ty("waypoints")),
        (VariableType::Integer, VariableType::Boolean, VariableType::String)
    );
}

#[test]
fn the_bulk_blocks_agree_with_the_table() {
    fmi_export::check_real_blocks::<MracAutopilotFmu>().unwrap();
}

#[test]
fn every_estimate_is_an_output_with_a_unit_and_has_its_bounds() {
    use fmu_autopilot::fmu::{DOF_ESTIMATES, ESTIMATED_PLANT_PARAMETERS, ESTIMATES};
    use model_description::Access;
    let unit = |n: &str| {
        let v = MracAutopilotFmu::VARIABLES.iter().find(|v| v.name == n).unwrap_or_else(|| panic!("no variable {n}"));
        match v.access {
            Access::Real { unit, .. } => (v.causality, unit),
            _ => panic!("{n} is not Real"),
        }
    };
    let plant_unit = |n: &str| {
        let v = fmu_plant::fmu::GannetPlantFmu::VARIABLES
            .iter()
            .find(|v| v.name == n)
            .unwrap_or_else(|| panic!("no plant parameter {n}"));
        match v.access {
            Access::Real { unit, .. } => unit,
            _ => panic!("{n} is not Real"),
        }
    };
    for (est, truth) in ESTIMATES.iter().zip(ESTIMATED_PLANT_PARAMETERS) {
        let (causality, u) = unit(est);
        assert_eq!(causality, Causality::Output, "{est}");
        assert!(u.is_some(), "{est} has a unit");
        assert_eq!(u, plant_unit(truth), "{est} is in the unit of the plant's {truth}");
        for bound in ["_min", "_max"] {
            assert_eq!(unit(&format!("{est}{bound}")), (Causality::Parameter, u), "{est}{bound}");
        }
        assert_eq!(unit(&format!("{est}0")).0, Causality::Parameter, "{est}0, the initial estimate");
    }
    // each DOF's entries name each estimate once
    let mut seen: Vec<usize> = DOF_ESTIMATES.iter().flatten().flatten().copied().collect();
    seen.sort_unstable();
    assert_eq!(seen, (0..ESTIMATES.len()).collect::<Vec<_>>());
}

/// The Real outputs of the table read the command the autopilot computed
/// at the communication point (0 before there is one).
#[test]
fn the_outputs_are_the_command_of_the_communication_point() {
    use fmi_export::{Events, FmuModel};
    use model_description::Access;
    let real = |m: &MracAutopilotFmu, name: &str| {
        let v = MracAutopilotFmu::VARIABLES.iter().find(|v| v.name == name).expect(name);
        match &v.access {
            Access::Real { get, .. } => get(m),
            _ => panic!("{name} is not a Real"),
        }
    };
    let mut m = MracAutopilotFmu::default();
    assert_eq!(real(&m, "tau_X"), 0.0, "no command yet");
    m.exit_initialization(0.0).unwrap();
    // the vehicle 2 m north of the first way-point, 1 m too deep, turned
    m.meas.eta[0] = 2.0;
    m.meas.eta[2] = 6.0;
    m.meas.eta[5] = 0.4;
    m.update_outputs(0.0, &mut Events::default()).unwrap();
    let cmd = m.cmd.expect("a command at t = 0");
    for (name, want) in [
        ("tau_X", cmd.surge.tau),
        ("tau_Z", cmd.heave.tau),
        ("tau_N", cmd.yaw.tau),
        ("x_d", cmd.reference.pos.x),
        ("z_d", cmd.reference.pos.z),
        ("psi_d", cmd.reference.psi),
    ] {
        assert_eq!(real(&m, name), want, "{name}");
    }
    assert!(cmd.surge.tau < 0.0 && cmd.heave.tau < 0.0, "it pushes back and up: {:?}", (cmd.surge.tau, cmd.heave.tau));
    assert_eq!(real(&m, "z_d"), 5.0, "the reference starts at the first way-point");
}

/// A step whose estimates would leave the finite numbers is refused, and
/// every law's whole state (a least-squares gain, a history stack) is
/// kept, not only the estimates.
#[test]
fn a_diverging_step_keeps_the_whole_state_of_every_law() {
    use fmi_export::{Events, FmuModel};
    for law in ["gradient", "composite", "concurrent"] {
        let mut m = MracAutopilotFmu::default();
        m.autopilot.params.set_law(law).unwrap();
        m.autopilot.params.surge.gamma = 1e10;
        m.exit_initialization(0.0).unwrap();
        m.meas.eta[0] = 2.0;
        m.meas.nu[0] = 0.5;
        let mut events = Events::default();
        m.update_outputs(0.0, &mut events).unwrap();
        m.do_step(0.0, 0.01, &mut events).unwrap();
        m.meas.eta[0] = 1e5;
        m.update_outputs(0.01, &mut events).unwrap();
        let before = m.autopilot.clone();
        let e = m.do_step(0.01, 1e300, &mut events).unwrap_err();
        assert!(e.to_string().contains("diverged"), "{law}: {e}");
        assert_eq!(m.autopilot, before, "{law}: the state before the step");
    }
}
