//! The plant against closed-form results of its own equations.

use fmu_plant::{ParamError, Plant, PlantParams, StepError, Vector3, Vector6};

fn tau(x: f64, z: f64, n: f64) -> Vector6 {
    Vector6::new(x, 0.0, z, 0.0, 0.0, n)
}

fn run(plant: &mut Plant, tau: &Vector6, current: &Vector3, h: f64, seconds: f64) {
    let steps = (seconds / h).round() as usize;
    for _ in 0..steps {
        plant.step(h, tau, current).unwrap();
    }
}

/// Positive root of d_lin·v + d_quad·v|v| = f.
fn steady(d_lin: f64, d_quad: f64, f: f64) -> f64 {
    let v = (-d_lin + (d_lin * d_lin + 4.0 * d_quad * f.abs()).sqrt()) / (2.0 * d_quad);
    v * f.signum()
}

/// Long runs to steady state: communication step 0.5 s, RK4 at h_max 0.1 s
/// (the slowest time constant, m/d_lin in surge, is 550 s).
fn slow_plant() -> Plant {
    Plant::new(PlantParams { h_max: 0.1, ..PlantParams::default() })
}

#[test]
fn steady_surge_heave_and_yaw_are_the_roots_of_the_damping_law() {
    let mut p = slow_plant();
    run(&mut p, &tau(10.0, 5.0, 1.0), &Vector3::zeros(), 0.5, 2000.0);
    let u = steady(0.09, 5.92, 10.0);
    // heave: W−B = −1 N, so g_z = +1 N opposes the thrust: 0.19w + 2.58w|w| = τ_Z − 1
    let w = steady(0.19, 2.58, 5.0 - 1.0);
    let r = steady(0.7, 10.0, 1.0);
    assert!((p.nu[0] - u).abs() < 1e-9, "u = {} expected {u}", p.nu[0]);
    assert!((p.nu[2] - w).abs() < 1e-9, "w = {} expected {w}", p.nu[2]);
    assert!((p.nu[5] - r).abs() < 1e-9, "r = {} expected {r}", p.nu[5]);
    assert!((u - 1.2921).abs() < 1e-4, "sanity: u ≈ 1.2921 m/s");
}

#[test]
fn without_thrust_the_buoyant_vehicle_rises() {
    let mut p = slow_plant();
    run(&mut p, &Vector6::zeros(), &Vector3::zeros(), 0.5, 3000.0);
    let w = -steady(0.19, 2.58, 1.0);
    assert!((p.nu[2] - w).abs() < 1e-9, "w = {} expected {w}", p.nu[2]);
    assert!(p.eta[2] < 5.0, "depth decreases");
}

#[test]
fn constant_surge_and_yaw_rate_trace_a_circle_of_radius_u_over_r() {
    let (u, r) = (1.0, 0.1);
    let params = PlantParams { nu0: Vector6::new(u, 0.0, 0.0, 0.0, 0.0, r), ..PlantParams::default() };
    let mut p = Plant::new(params);
    // thrust that holds u and r against damping; heave thrust cancels buoyancy
    let t = tau(0.09 * u + 5.92 * u * u, 1.0, 0.7 * r + 10.0 * r * r);
    let (mut max_err, radius) = (0.0f64, u / r);
    for _ in 0..(2.0 * std::f64::consts::PI / r / 0.01) as usize {
        p.step(0.01, &t, &Vector3::zeros()).unwrap();
        // centre of the circle: starting at the origin heading north, turning to starboard
        let d = ((p.eta[0]).powi(2) + (p.eta[1] - radius).powi(2)).sqrt();
        max_err = max_err.max((d - radius).abs());
    }
    assert!(max_err < 1e-9, "distance from the centre deviates by {max_err} m");
    assert!((p.eta[2] - 5.0).abs() < 1e-9, "depth holds");
}

/// RK4 is fourth order where the right-hand side is smooth. |v|·v is only
/// C¹ at v = 0, so the trajectory keeps every velocity away from zero.
#[test]
fn rk4_error_shrinks_sixteen_fold_when_h_max_halves() {
    let t = Vector6::new(20.0, 5.0, 8.0, 0.05, 0.1, 2.0);
    let final_state = |h_max: f64| {
        let params = PlantParams {
            h_max,
            eta0: Vector6::new(0.0, 0.0, 5.0, 0.1, 0.05, 0.0),
            nu0: Vector6::new(1.0, 0.5, 0.3, 0.1, 0.1, 0.1),
            ..PlantParams::default()
        };
        let mut p = Plant::new(params);
        // 5 s in communication steps of 0.5 s, RK4 at h_max inside
        for _ in 0..10 {
            p.step(0.5, &t, &Vector3::zeros()).unwrap();
            assert!(p.nu.iter().all(|&v| v > 0.0), "velocities stay positive: {}", p.nu);
        }
        let mut x = p.eta.as_slice().to_vec();
        x.extend_from_slice(p.nu.as_slice());
        x
    };
    let reference = final_state(0.25 / 64.0);
    let err = |h: f64| final_state(h).iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let (e1, e2) = (err(0.25), err(0.125));
    let ratio = e1 / e2;
    assert!((14.0..18.5).contains(&ratio), "error ratio {ratio} (errors {e1:e}, {e2:e})");
}

#[test]
fn a_step_that_is_not_a_multiple_of_h_max_integrates_exactly_h() {
    let t = tau(10.0, 3.0, 0.5);
    let mut a = Plant::default();
    let mut b = Plant::default();
    // 0.025 s = 3 internal steps of 0.008333 s; compare with a fine run of the same interval
    for _ in 0..40 {
        a.step(0.025, &t, &Vector3::zeros()).unwrap();
    }
    b.params.h_max = 0.025 / 30.0;
    for _ in 0..40 {
        b.step(0.025, &t, &Vector3::zeros()).unwrap();
    }
    assert_eq!(a.substeps(0.025), 3);
    let diff = (a.eta - b.eta).amax().max((a.nu - b.nu).amax());
    assert!(diff < 1e-9, "1 s of 0.025 s steps differs from a fine run by {diff}");
    // round-off in H / h_max does not add a step
    assert_eq!(Plant::default().substeps(0.07), 7);
    assert_eq!(Plant::default().substeps(0.01), 1);
    assert_eq!(Plant::default().substeps(0.001), 1);
}

#[test]
fn current_drifts_the_vehicle_at_the_current_speed() {
    let mut p = slow_plant();
    let current = Vector3::new(0.2, 0.1, 0.0);
    run(&mut p, &tau(0.0, 1.0, 0.0), &current, 0.5, 10000.0);
    let ned_velocity = fmu_plant::kinematics::eta_dot(&p.eta, &p.nu).unwrap();
    assert!((ned_velocity[0] - 0.2).abs() < 1e-6 && (ned_velocity[1] - 0.1).abs() < 1e-6, "{ned_velocity}");
}

#[test]
fn pitch_at_ninety_degrees_is_an_error_and_the_state_is_kept() {
    let params = PlantParams { nu0: Vector6::new(0.0, 0.0, 0.0, 0.0, 2.0, 0.0), ..PlantParams::default() };
    let mut p = Plant::new(params);
    let pitch_up = Vector6::new(0.0, 0.0, 0.0, 0.0, 50.0, 0.0);
    let mut error = None;
    for _ in 0..10_000 {
        let before = p.clone();
        if let Err(e) = p.step(0.01, &pitch_up, &Vector3::zeros()) {
            assert_eq!(p, before, "a failed step leaves the state as it was");
            error = Some(e);
            break;
        }
    }
    let e = error.expect("pitching up at 2 rad/s reaches 90°");
    assert!(matches!(e, StepError::PitchSingular { .. }), "{e}");
    assert!(e.to_string().contains("±90°"), "{e}");
}

#[test]
fn absurd_commands_give_an_error_not_nan() {
    let mut p = Plant::default();
    let huge = tau(1e300, 1e300, 1e300);
    let r = (0..100).try_for_each(|_| p.step(0.01, &huge, &Vector3::zeros()));
    assert_eq!(r, Err(StepError::NonFinite));
    assert!(p.eta.iter().chain(p.nu.iter()).all(|v| v.is_finite()));
    assert!(matches!(p.step(0.0, &huge, &Vector3::zeros()), Err(StepError::BadStep { .. })));
}

#[test]
fn invalid_parameters_are_named() {
    type Case = (fn(&mut PlantParams), &'static str);
    let cases: [Case; 5] = [
        (|p| p.mass[0] = 0.0, "m_x"),
        (|p| p.mass[5] = -3.0, "m_N"),
        (|p| p.d_lin[2] = -0.1, "d_lin_z"),
        (|p| p.d_quad[4] = -1.0, "d_quad_M"),
        (|p| p.h_max = 0.0, "h_max"),
    ];
    for (change, name) in cases {
        let mut p = PlantParams::default();
        change(&mut p);
        let e = p.validate().unwrap_err();
        assert!(matches!(&e, ParamError { name: n, .. } if n == name), "`{e}` should name {name}");
        assert!(e.to_string().starts_with(&format!("parameter {name} = ")), "{e}");
    }
    PlantParams::default().validate().unwrap();
}

#[test]
fn a_step_of_too_many_substeps_is_refused_and_the_state_kept() {
    let mut p = Plant::new(PlantParams::default());
    let before = (p.eta, p.nu);
    // 1e6 s at h_max = 0.01 s: 1e8 RK4 steps, over the 1e7 allowed
    let e = p.step(1e6, &Vector6::zeros(), &Vector3::zeros()).unwrap_err();
    assert!(matches!(e, StepError::StepTooLong { .. }), "{e}");
    assert_eq!((p.eta, p.nu), before);
    // just under the limit is taken (1e7 · 0.01 s would be 1e5 s: too slow
    // for a test; the check's side is what matters)
    p.step(0.5, &Vector6::zeros(), &Vector3::zeros()).unwrap();
}

#[test]
fn a_non_finite_initial_state_is_refused_naming_its_component() {
    for (eta, nu, name) in [(Some(2), None, "z0"), (None, Some(4), "q0")] {
        let mut p = PlantParams::default();
        if let Some(i) = eta {
            p.eta0[i] = f64::NAN;
        }
        if let Some(i) = nu {
            p.nu0[i] = f64::INFINITY;
        }
        let e = p.validate().unwrap_err();
        assert!(matches!(&e, ParamError { name: n, .. } if n == name), "{e}");
        assert!(
            e.to_string().starts_with(&format!("parameter {name} = ")) && e.to_string().ends_with("must be finite"),
            "{e}"
        );
    }
}
