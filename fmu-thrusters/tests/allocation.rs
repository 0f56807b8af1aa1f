//! Allocation: exact for feasible commands (all healthy, one failed, one
//! that needs redistribution), least squares within the limits for an
//! infeasible one (checked against a search of the box), a failed thruster
//! exactly 0 N, and the first-order thrust response.

use fmu_thrusters::allocation::allocate;
use fmu_thrusters::{Thrusters, ThrustersParams, Vector6, N};

fn delivered(t: &[f64; N]) -> Vector6 {
    ThrustersParams::default().configuration() * nalgebra::SVector::<f64, N>::from(*t)
}

fn command(x: f64, z: f64, m: f64, n: f64) -> Vector6 {
    Vector6::new(x, 0.0, z, 0.0, m, n)
}

fn thrusts(tau: &Vector6, health: [f64; N]) -> [f64; N] {
    Thrusters::new(ThrustersParams::default()).allocate(tau, &health)
}

fn within_limits(t: &[f64; N], health: [f64; N]) {
    let p = ThrustersParams::default();
    for i in 0..N {
        assert!(t[i].abs() <= health[i] * p.t_max[i], "thruster {} at {} N beyond its limit", i + 1, t[i]);
    }
}

#[test]
fn the_geometry_gives_the_columns_of_the_docs() {
    let b = ThrustersParams::default().configuration();
    // stern thrusters push along x; top and bottom pitch, port and starboard yaw
    assert_eq!(b.row(0).iter().copied().collect::<Vec<_>>(), [1.0, 1.0, 1.0, 1.0, 0.0]);
    assert_eq!(b.row(2).iter().copied().collect::<Vec<_>>(), [0.0, 0.0, 0.0, 0.0, 1.0]);
    let m: Vec<f64> = b.row(4).iter().copied().collect();
    let n: Vec<f64> = b.row(5).iter().copied().collect();
    assert!((m[0] + 0.1).abs() < 1e-15 && (m[1] - 0.1).abs() < 1e-15 && m[2] == 0.0);
    assert!((n[2] - 0.1).abs() < 1e-15 && (n[3] + 0.1).abs() < 1e-15 && n[0] == 0.0);
    assert!(b.row(1).iter().all(|v| *v == 0.0) && b.row(3).iter().all(|v| *v == 0.0));
}

#[test]
fn a_feasible_command_is_delivered_exactly_with_all_thrusters() {
    let tau = command(10.9, 12.8, 0.0, 1.12);
    let t = thrusts(&tau, [1.0; N]);
    assert!((delivered(&t) - tau).norm() < 1e-12, "{t:?}");
    within_limits(&t, [1.0; N]);
    // least norm: top and bottom share the surge force equally
    assert!((t[0] - t[1]).abs() < 1e-12);
}

#[test]
fn a_failed_thruster_gives_exactly_zero_and_the_others_deliver() {
    let tau = command(10.9, 12.8, 0.0, 1.12);
    let health = [0.0, 1.0, 1.0, 1.0, 1.0];
    let t = thrusts(&tau, health);
    assert_eq!(t[0], 0.0);
    assert!((delivered(&t) - tau).norm() < 1e-12, "{t:?}");
    // no pitch moment is commanded, and thruster 1 cannot balance thruster 2
    assert!(t[1].abs() < 1e-12);
    within_limits(&t, health);
}

#[test]
fn a_command_that_needs_redistribution_is_still_exact() {
    // the least-norm thrusts put thruster 3 at 22.5 N (> 20 N); thrusters
    // 1-4 at 17.5, 17.5, 20, 5 N deliver it
    let tau = command(60.0, 0.0, 0.0, 1.5);
    let t = thrusts(&tau, [1.0; N]);
    within_limits(&t, [1.0; N]);
    assert!((delivered(&t) - tau).norm() < 1e-9, "{t:?} delivers {:?}", delivered(&t));
}

#[test]
fn a_reduced_health_is_a_reduced_limit() {
    let health = [1.0, 1.0, 0.5, 1.0, 0.25];
    let t = thrusts(&command(0.0, 50.0, 0.0, 5.0), health);
    within_limits(&t, health);
    assert_eq!(t[4], 7.5, "heave thruster at a quarter of 30 N");
}

#[test]
fn a_huge_command_stays_within_the_limits_and_is_least_squares() {
    let b = ThrustersParams::default().configuration();
    let p = ThrustersParams::default();
    for (k, tau) in
        [command(1000.0, -500.0, 30.0, 100.0), command(-70.0, 40.0, -5.0, 3.0), command(85.0, 0.0, 0.0, -2.0)]
            .iter()
            .enumerate()
    {
        let t = thrusts(tau, [1.0; N]);
        within_limits(&t, [1.0; N]);
        let cost = |t: &[f64; N]| (b * nalgebra::SVector::<f64, N>::from(*t) - tau).norm_squared();
        // a search of the box: a grid of 11 levels per thruster (161 051 points)
        let levels: Vec<f64> = (0..=10).map(|j| -1.0 + 0.2 * j as f64).collect();
        let mut best = f64::INFINITY;
        for code in 0..11usize.pow(5) {
            let mut c = code;
            let mut x = [0.0; N];
            for (x, t_max) in x.iter_mut().zip(p.t_max) {
                *x = levels[c % 11] * t_max;
                c /= 11;
            }
            best = best.min(cost(&x));
        }
        assert!(cost(&t) <= best + 1e-9, "command {k}: {} > grid's {best}", cost(&t));
    }
}

#[test]
fn an_absurd_command_saturates_in_its_direction() {
    // far beyond the limits the answer no longer depends on the size: the
    // same thrusts for 1e6 and 1e300 times the same direction
    let unit = command(1.0, -0.5, 0.03, 0.1);
    let a = thrusts(&(unit * 1e6), [1.0; N]);
    let b = thrusts(&(unit * 1e300), [1.0; N]);
    within_limits(&b, [1.0; N]);
    for i in 0..N {
        assert!((a[i] - b[i]).abs() < 1e-6, "thruster {}: {} and {}", i + 1, a[i], b[i]);
    }
    assert_eq!(b[4], -30.0, "heave at its limit, the command's way");
}

#[test]
fn every_thruster_failed_gives_nothing() {
    let t = allocate(&ThrustersParams::default().configuration(), &command(10.0, 1.0, 0.0, 0.0), &[0.0; N], &[1.0; N]);
    assert_eq!(t, [0.0; N]);
}

#[test]
fn the_thrust_follows_its_command_with_the_time_constant() {
    let mut th = Thrusters::new(ThrustersParams::default());
    let tau = command(8.0, 0.0, 0.0, 0.0);
    th.step(0.1, &tau, &[1.0; N]).unwrap();
    let expected = 2.0 * (1.0 - (-1.0f64).exp()); // 2 N each, T_thrust = 0.1 s, one time constant
    assert!((th.thrust[0] - expected).abs() < 1e-14, "{:?}", th.thrust);
    for _ in 0..200 {
        th.step(0.1, &tau, &[1.0; N]).unwrap();
    }
    assert!((th.tau() - tau).norm() < 1e-12);
    th.apply_health(&[0.0, 1.0, 1.0, 1.0, 1.0]);
    assert_eq!(th.thrust[0], 0.0, "a failed thruster stops at once");
    let e = th.step(0.1, &tau, &[1.0, 1.0, 1.5, 1.0, 1.0]).unwrap_err();
    assert!(matches!(e, fmu_thrusters::HealthOutOfRange { k: 3, value, .. } if value == 1.5), "{e}");
    assert_eq!(e.to_string(), "input health_3 = 1.5 is outside [0, 1]");
}
