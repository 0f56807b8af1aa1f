//! The thrusters' parameter checks, each at its boundary, and the model's
//! side of the FMI calls: initialization refuses what it cannot use, a
//! health outside [0, 1] is refused, a step moves the thrust toward the
//! command.

use fmi_export::{Events, FmuModel};
use fmu_thrusters::fmu::GannetThrustersFmu;
use fmu_thrusters::{HealthOutOfRange, ParamError, ThrustersError, ThrustersParams, N};

/// The name of the parameter `change` makes invalid, or `None` if valid.
fn refused(change: impl Fn(&mut ThrustersParams)) -> Option<String> {
    let mut p = ThrustersParams::default();
    change(&mut p);
    match p.validate() {
        Ok(()) => None,
        Err(ParamError { name, .. }) => Some(name),
    }
}

#[test]
fn every_parameter_is_checked_at_its_boundary() {
    assert_eq!(refused(|_| {}), None, "the defaults are valid");
    for i in 0..N {
        let k = i + 1;
        assert_eq!(refused(|p| p.position[i][2] = f64::NAN), Some(format!("r_z_{k}")));
        assert_eq!(refused(|p| p.position[i][0] = f64::INFINITY), Some(format!("r_x_{k}")));
        assert_eq!(refused(|p| p.position[i] = [-3.0, 2.0, 1.0]), None, "any finite position");
        assert_eq!(refused(|p| p.direction[i] = [0.0; 3]), Some(format!("e_x_{k}")));
        assert_eq!(refused(|p| p.direction[i] = [1e-10, 0.0, 0.0]), Some(format!("e_x_{k}")), "below 1e-9");
        assert_eq!(refused(|p| p.direction[i] = [0.0, f64::NAN, 1.0]), Some(format!("e_y_{k}")));
        assert_eq!(refused(|p| p.direction[i] = [0.0, 2e-9, 0.0]), None, "a short direction is normalized");
        for bad in [0.0, -1.0, f64::INFINITY, f64::NAN] {
            assert_eq!(refused(|p| p.t_max[i] = bad), Some(format!("T_max_{k}")), "T_max_{k} = {bad}");
            assert_eq!(refused(|p| p.weight[i] = bad), Some(format!("w_{k}")), "w_{k} = {bad}");
        }
        assert_eq!(refused(|p| p.t_max[i] = 1e-12), None);
        assert_eq!(refused(|p| p.weight[i] = 1e-12), None);
    }
    for bad in [0.0, -0.5, f64::INFINITY, f64::NAN] {
        assert_eq!(refused(|p| p.time_constant = bad), Some("T_thrust".into()), "T_thrust = {bad}");
    }
    assert_eq!(refused(|p| p.time_constant = 1e-12), None);
}

#[test]
fn the_model_refuses_bad_parameters_and_healths_and_steps_toward_the_command() {
    let mut m = GannetThrustersFmu::default();
    m.thrusters.params.time_constant = 0.0;
    assert!(matches!(m.exit_initialization(0.0), Err(ThrustersError::Parameter(_))));

    let mut m = GannetThrustersFmu::default();
    let mut events = Events::default();
    m.exit_initialization(0.0).unwrap();
    m.tau_cmd = [10.0, -6.0, 0.0, 2.0];
    assert_eq!(m.commanded().as_slice(), &[10.0, 0.0, -6.0, 0.0, 0.0, 2.0], "X, Z, M, N in their places");
    m.update_outputs(0.0, &mut events).unwrap();
    for _ in 0..500 {
        m.do_step(0.0, 0.1, &mut events).unwrap();
    }
    m.update_outputs(50.0, &mut events).unwrap();
    for (got, want) in [(m.tau[0], 10.0), (m.tau[2], -6.0), (m.tau[5], 2.0)] {
        assert!((got - want).abs() < 1e-6, "delivered {got} for {want}");
    }
    m.health[2] = 1.5;
    assert!(matches!(m.update_outputs(50.0, &mut events), Err(ThrustersError::Health(HealthOutOfRange { k: 3, .. }))));
    assert!(matches!(m.do_step(50.0, 0.1, &mut events), Err(ThrustersError::Health(HealthOutOfRange { k: 3, .. }))));
}

#[test]
fn a_failed_thruster_holds_exactly_positive_zero() {
    // −0.0 would print as "-0" in a results table and flip signs downstream
    let mut m = GannetThrustersFmu::default();
    m.thrusters.thrust = [-3.0, 2.0, -1.0, 4.0, -5.0];
    m.thrusters.apply_health(&[0.0, 1.0, 0.0, 1.0, 1.0]);
    assert_eq!(m.thrusters.thrust[0].to_bits(), 0.0f64.to_bits());
    assert_eq!(m.thrusters.thrust[2].to_bits(), 0.0f64.to_bits());
    assert_eq!(m.thrusters.thrust[1], 2.0, "a healthy one keeps its thrust");
}
