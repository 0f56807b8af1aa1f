//! Way-point strings and parameter checks: errors name the fault.

use fmu_autopilot::params::{AutopilotParams, ParamError};
use fmu_autopilot::waypoints::{parse, PAPER_MISSION};

fn err(text: &str) -> String {
    parse(text).unwrap_err().to_string()
}

#[test]
fn the_paper_mission_parses() {
    let p = parse(PAPER_MISSION).unwrap();
    assert_eq!(p.len(), 9);
    assert_eq!((p[2].x, p[2].y, p[2].z), (50.0, 0.0, 10.0));
    assert_eq!((p[7].y, p[8].z), (-10.0, 15.0));
    assert_eq!(parse("0,0,5; 1,2,3;").unwrap().len(), 2, "trailing ; accepted");
    assert_eq!(parse(" 0 , 0 , 5 ;1e1,2,3").unwrap()[1].x, 10.0);
}

#[test]
fn malformed_strings_name_the_way_point_and_character() {
    assert_eq!(
        err("0,0,5; 0,x,10"),
        "way-point 1 (counted from 0, as waypoint_index), character 10 (counted from 1): `x` is not a number"
    );
    assert_eq!(err("0,0,5; 1,2"), "way-point 1 (counted from 0, as waypoint_index), character 8 (counted from 1): 2 coordinates, expected 3 (x,y,z)");
    assert_eq!(err("0,0,5;1,2,3,4"), "way-point 1 (counted from 0, as waypoint_index), character 7 (counted from 1): 4 coordinates, expected 3 (x,y,z)");
    assert_eq!(
        err("0,,5; 1,2,3"),
        "way-point 0 (counted from 0, as waypoint_index), character 3 (counted from 1): empty coordinate"
    );
    assert_eq!(
        err("0,0,5; nan,0,0"),
        "way-point 1 (counted from 0, as waypoint_index), character 8 (counted from 1): `nan` is not finite"
    );
    assert_eq!(
        err("0,0,5; 1e999,0,0"),
        "way-point 1 (counted from 0, as waypoint_index), character 8 (counted from 1): `1e999` is not finite"
    );
    assert!(err("0,0,5").contains("at least 2"));
    assert!(err("").contains("way-point 0 (counted from 0"));
    assert!(err(";;;").contains("way-point 0 (counted from 0"));
}

/// Each change makes `validate` refuse the configuration, naming the parameter.
type Case = (fn(&mut AutopilotParams), &'static str);

fn refused_naming(cases: &[Case]) {
    for (change, name) in cases {
        let mut c = AutopilotParams::default();
        change(&mut c);
        let e = c.validate().unwrap_err();
        // what the user reads names the parameter, a bound's pair too
        assert!(e.to_string().contains(name), "`{e}` should name {name}");
        assert!(e.to_string().starts_with(&format!("parameter {} = ", e.name)), "{e}");
    }
}

#[test]
fn parameter_checks_name_the_parameter() {
    AutopilotParams::default().validate().unwrap();
    let cases: [Case; 7] = [
        (|c| c.surge.k_d = 0.0, "K_D_X"),
        (|c| c.yaw.lambda = -1.0, "Lambda_N"),
        (|c| c.heave.gamma = -0.1, "Gamma_Z"),
        (|c| c.guidance.speed = 0.0, "speed"),
        (|c| c.guidance.turn_accel = f64::NAN, "turn_accel"),
        (|c| c.guidance.acceptance_radius = 3.0, "acceptance_radius"),
        (|c| c.surge.m_hat0 = f64::INFINITY, "m_x_hat0"),
    ];
    refused_naming(&cases);
    let mut c = AutopilotParams::default();
    c.set_waypoints("0,0,0; 0,0,1.5").unwrap();
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("leg 1") && e.contains("1.5 m"), "{e}");
    let mut c = AutopilotParams::default();
    c.heave.gamma = 0.0;
    c.validate().expect("Γ = 0 (no adaptation) is allowed");
}

#[test]
fn a_refused_string_keeps_the_previous_way_points() {
    let mut c = AutopilotParams::default();
    assert!(c.set_waypoints("1,2").is_err());
    assert_eq!(c.waypoints_text, PAPER_MISSION);
    assert_eq!(c.waypoints.len(), 9);
}

#[test]
fn estimation_parameters_are_checked_and_named() {
    use fmu_autopilot::estimation::Law;
    let cases: [Case; 8] = [
        (|c| c.surge.kappa = -1.0, "kappa_X"),
        (|c| c.estimation.forgetting_rate = f64::NAN, "forgetting_rate"),
        (|c| c.estimation.filter_time_constant = -0.1, "filter_time_constant"),
        (
            |c| {
                c.estimation.law = Law::Concurrent;
                c.estimation.extended_regressor = true;
                c.estimation.history_size = 3;
            },
            "history_size",
        ),
        (|c| c.heave.w_minus_b_hat0 = f64::INFINITY, "W_minus_B_hat0"),
        (
            |c| {
                c.estimation.projection = true;
                c.yaw.lower[0] = 0.0;
            },
            "m_N_hat_min",
        ),
        (
            |c| {
                c.estimation.projection = true;
                c.surge.upper[1] = -1.0;
            },
            "d_x_hat_max",
        ),
        (
            |c| {
                c.estimation.projection = true;
                c.heave.m_hat0 = 2000.0;
            },
            "m_z_hat0",
        ),
    ];
    refused_naming(&cases);
    // bounds are not checked while projection is off, and W − B's only exist in heave
    let mut c = AutopilotParams::default();
    c.yaw.lower[0] = 0.0;
    c.validate().expect("no projection: the bounds are not used");
    c.estimation.law = Law::Concurrent;
    c.estimation.history_size = 4;
    c.validate().expect("a stack of 4 holds the estimates of any DOF");
    let mut c = AutopilotParams::default();
    let e = c.set_law("least-squares").unwrap_err().to_string();
    assert_eq!(e, "parameter adaptation_law = `least-squares` must be one of gradient, composite, concurrent");
    assert_eq!(c.estimation.law, Law::Gradient, "a refused name keeps the law");
    c.set_law("concurrent").unwrap();
    assert_eq!(c.estimation.law, Law::Concurrent);
}

/// The parameter a refusal names.
fn refused(c: &AutopilotParams) -> String {
    match c.validate() {
        Err(ParamError { name, .. }) => name,
        other => panic!("not refused by a parameter: {other:?}"),
    }
}

#[test]
fn the_extended_estimates_start_at_half_the_plants_values() {
    // docs/model.md, "The autopilot's parameters": half of 0.09, 0.19, 0.7, −1
    let c = AutopilotParams::default();
    assert_eq!([c.surge.d_lin_hat0, c.heave.d_lin_hat0, c.yaw.d_lin_hat0], [0.045, 0.095, 0.35]);
    assert_eq!(c.heave.w_minus_b_hat0, -0.5, "the vehicle is buoyant: W − B < 0");
    assert_eq!(0.5 * fmu_plant::PlantParams::default().w_minus_b, c.heave.w_minus_b_hat0);
}

#[test]
fn a_refused_initial_estimate_is_named_by_its_dof() {
    for (dof, name) in [(0, "m_x_hat0"), (1, "m_z_hat0"), (2, "m_N_hat0")] {
        let mut c = AutopilotParams::default();
        [&mut c.surge, &mut c.heave, &mut c.yaw][dof].m_hat0 = f64::NAN;
        assert_eq!(refused(&c), name);
    }
}

#[test]
fn the_acceptance_spheres_of_the_shortest_leg_may_not_overlap() {
    let mut c = AutopilotParams::default();
    c.set_waypoints("0,0,5; 0,0,10; 10,0,10; 10,5,10").unwrap(); // legs 5, 10, 5 m
    c.guidance.acceptance_radius = 2.4;
    assert!(c.validate().is_ok());
    c.guidance.acceptance_radius = 2.6; // 2·2.6 > 5 (while 2 + 2.6 < 5)
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("leg 1, from way-point 1 to 2, is 5 m"), "the first of the two shortest legs: {e}");
    c.guidance.acceptance_radius = 2.5;
    assert_eq!(refused(&c), "acceptance_radius", "touching spheres overlap");
}

#[test]
fn projection_bounds_are_finite_and_ordered_and_hold_the_estimated_entries_only() {
    let base = || {
        let mut c = AutopilotParams::default();
        c.estimation.projection = true;
        c
    };
    assert!(base().validate().is_ok());
    for (lo, hi) in [(f64::NAN, 10.0), (1.0, f64::INFINITY), (2.0, 2.0)] {
        let mut c = base();
        (c.surge.lower[1], c.surge.upper[1]) = (lo, hi);
        assert_eq!(refused(&c), "d_x_hat_min", "[{lo}, {hi}]");
        let e = c.validate().unwrap_err().to_string();
        assert!(e.contains(&format!("below d_x_hat_max = {hi}")), "the pair is named: {e}");
    }
    // the paper's regressor estimates m and d only: d_lin_x_hat0 outside its bounds is not used
    let mut c = base();
    c.surge.d_lin_hat0 = 1e3;
    assert!(c.validate().is_ok());
    c.estimation.extended_regressor = true;
    assert_eq!(refused(&c), "d_lin_x_hat0");
    // with the extended regressor heave estimates W − B too (surge and yaw do not)
    let mut c = base();
    c.estimation.extended_regressor = true;
    c.heave.w_minus_b_hat0 = -1e3;
    assert_eq!(refused(&c), "W_minus_B_hat0");
}
