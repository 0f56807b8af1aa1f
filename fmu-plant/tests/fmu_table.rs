//! The plant's FMU table: FMI rules, names of the spec, XML and GUID.

use fmu_plant::fmu::GannetPlantFmu;
use model_description::{fmi2, guid, Causality, Interface};

#[test]
fn table_keeps_the_fmi2_rules() {
    model_description::check_table::<GannetPlantFmu>().unwrap();
}

#[test]
fn the_spec_names_are_there() {
    let names = |c: Causality| {
        GannetPlantFmu::VARIABLES.iter().filter(|v| v.causality == c).map(|v| v.name).collect::<Vec<_>>()
    };
    assert_eq!(
        names(Causality::Input),
        ["tau_X", "tau_Y", "tau_Z", "tau_K", "tau_M", "tau_N", "current_N", "current_E", "current_D"]
    );
    assert_eq!(names(Causality::Output), ["x", "y", "z", "phi", "theta", "psi", "u", "v", "w", "p", "q", "r"]);
    assert!(names(Causality::Parameter).contains(&"W_minus_B"));
}

#[test]
fn xml_carries_start_values_exactly_and_none_on_calculated_outputs() {
    let xml = fmi2::model_description_xml::<GannetPlantFmu>(fmi_export::fmi2::CAPABILITIES, "test").unwrap();
    assert!(xml.contains(&format!("guid=\"{}\"", guid::<GannetPlantFmu>())));
    assert!(xml.contains(r#"name="m_x" valueReference="100""#));
    assert!(xml.contains(r#"<Real unit="kg" start="49.5"/>"#));
    assert!(xml.contains(r#"<Real unit="kg/m" start="5.92"/>"#));
    // x is initial="calculated": no start value
    let x = xml.split("name=\"x\"").nth(1).unwrap().split("</ScalarVariable>").next().unwrap();
    assert!(x.contains(r#"initial="calculated""#) && !x.contains("start="), "{x}");
    assert!(xml.contains(r#"canGetAndSetFMUstate="true""#) && xml.contains(r#"canSerializeFMUstate="true""#));
}

/// The Model Exchange hooks and `STATES` agree: state i is the variable
/// STATES[i] names, for reading and for writing.
#[test]
fn continuous_states_follow_the_states_table() {
    use fmi_export::FmuModel;
    use model_description::Access;
    let mut m = GannetPlantFmu::default();
    let x: Vec<f64> = (0..12).map(|i| 0.1 * (i as f64 + 1.0)).collect();
    m.set_continuous_states(&x);
    let mut back = [0.0; 12];
    m.continuous_states(&mut back);
    assert_eq!(back.to_vec(), x);
    assert_eq!(GannetPlantFmu::STATES.len(), 12);
    for (i, s) in GannetPlantFmu::STATES.iter().enumerate() {
        let v = GannetPlantFmu::VARIABLES.iter().find(|v| v.name == s.variable).unwrap();
        let Access::Real { get, .. } = v.access else { panic!("{} is Real", v.name) };
        assert_eq!(get(&m), x[i], "state {i} is `{}`", s.variable);
    }
    let mut dx = [0.0; 12];
    m.derivatives(0.0, &mut dx).unwrap();
    let psi_dot = (x[10] * x[3].sin() + x[11] * x[3].cos()) / x[4].cos();
    assert!((dx[5] - psi_dot).abs() < 1e-12, "psi' = (q sin phi + r cos phi) / cos theta: {} vs {psi_dot}", dx[5]);
}

#[test]
fn the_bulk_blocks_agree_with_the_table() {
    fmi_export::check_real_blocks::<GannetPlantFmu>().unwrap();
}

/// The model's side of the calling sequence, through the trait the FMI
/// layer calls: initialization checks the parameters, the outputs follow
/// the initial state until it ends and the state afterwards, a step moves
/// the vehicle or reports why it cannot.
#[test]
fn initialization_checks_the_parameters_and_a_step_moves_the_vehicle() {
    use fmi_export::{Events, FmuModel};
    use fmu_plant::{ParamError, PlantError, StepError};
    let mut m = GannetPlantFmu::default();
    m.plant.params.mass[0] = -1.0;
    let e = m.exit_initialization(0.0).unwrap_err();
    assert!(matches!(&e, PlantError::Parameter(ParamError { name, .. }) if name == "m_x"), "{e}");

    let mut m = GannetPlantFmu::default();
    let mut events = Events::default();
    m.plant.params.eta0[0] = 7.0;
    m.update_outputs(0.0, &mut events).unwrap();
    assert_eq!(m.plant.eta[0], 7.0, "before initialization ends the outputs show x0");
    m.exit_initialization(0.0).unwrap();
    m.tau[0] = 20.0;
    m.do_step(0.0, 0.5, &mut events).unwrap();
    let x = m.plant.eta[0];
    assert!(x > 7.0 && m.plant.nu[0] > 0.0, "surge thrust moves the vehicle forward: x = {x}");
    m.plant.params.eta0[0] = -3.0;
    m.update_outputs(0.5, &mut events).unwrap();
    assert_eq!(m.plant.eta[0], x, "after initialization the outputs are the state, not x0");

    m.plant.eta[4] = 1.5;
    m.plant.nu[4] = 40.0;
    let e = m.do_step(0.5, 0.5, &mut events).unwrap_err();
    assert!(matches!(e, PlantError::Step(StepError::PitchSingular { .. })), "pitch through 90° is reported: {e}");
}
