//! Guidance: turn then translate, line of sight, switching, the mission.

use fmu_autopilot::control::wrap;
use fmu_autopilot::guidance::Guidance;
use fmu_autopilot::params::AutopilotParams;
use fmu_autopilot::{waypoints, Autopilot, Measurement, Vector3, Vector6};
use std::f64::consts::PI;

fn guidance(points: &str, psi0: f64) -> Guidance {
    let c = AutopilotParams::default();
    Guidance::new(c.guidance, waypoints::parse(points).unwrap(), 0.0, psi0)
}

#[test]
fn wrap_is_in_minus_pi_to_pi() {
    for a in [-10.0, -PI, -1.0, 0.0, 1.0, PI, 7.5] {
        let w = wrap(a);
        assert!((-PI..PI).contains(&w), "{a} -> {w}");
        assert!(((a - w) / (2.0 * PI)).fract().abs() < 1e-12 || ((a - w) / (2.0 * PI)).fract().abs() > 1.0 - 1e-12);
    }
    assert_eq!(wrap(PI), -PI, "a half turn is −π");
}

#[test]
fn a_segment_turns_in_place_then_translates() {
    let g = guidance("0,0,5; 0,10,5", 0.0); // course east: +90°
    let seg = &g.segment;
    assert!((seg.course - PI / 2.0).abs() < 1e-12);
    let mid_turn = seg.turn.t_final / 2.0;
    let r = g.reference(mid_turn, &Vector3::new(0.0, 0.0, 5.0));
    assert_eq!(r.pos, Vector3::new(0.0, 0.0, 5.0), "position holds P_i while turning");
    assert!(r.r > 0.0 && (r.psi - PI / 4.0).abs() < 1e-9, "half-way through the turn: {r:?}");
    let t = seg.turn.t_final + 1.0;
    let r = g.reference(t, &Vector3::new(0.0, 0.05, 5.0));
    assert!(r.pos.y > 0.0 && r.vel.y > 0.0 && r.r == 0.0);
    assert!(!g.arrived(seg.duration() - 0.01) && g.arrived(seg.duration()));
}

#[test]
fn half_turn_goes_through_minus_pi() {
    let g = guidance("0,0,5; -10,0,5", 0.0);
    assert!((g.segment.course + PI).abs() < 1e-12 && g.segment.turn_sign < 0.0);
}

#[test]
fn vertical_leg_keeps_the_heading() {
    let g = guidance("0,0,5; 0,0,10", 0.3);
    assert_eq!(g.segment.turn.t_final, 0.0);
    let r = g.reference(5.0, &Vector3::new(0.0, 0.0, 6.0));
    assert_eq!(r.psi, 0.3);
    assert!(r.vel.z > 0.0 && r.vel.x == 0.0);
}

#[test]
fn line_of_sight_steers_back_to_the_track() {
    let g = guidance("0,0,5; 50,0,5", 0.0); // northward track, no turn
    let t = 20.0;
    let starboard = g.reference(t, &Vector3::new(10.0, 2.0, 5.0));
    let port = g.reference(t, &Vector3::new(10.0, -2.0, 5.0));
    assert!((starboard.psi - (-2.0f64).atan2(5.0)).abs() < 1e-12, "east of a north track: head left");
    assert!(port.psi > 0.0);
}

#[test]
fn switching_happens_only_inside_the_acceptance_sphere() {
    let mut g = guidance("0,0,5; 0,0,10; 20,0,10", 0.0);
    let t_arrive = g.segment.duration();
    let target = Vector3::new(0.0, 0.0, 10.0);
    // reference arrived, vehicle 1.5 m away: no switch
    assert_eq!(g.update(t_arrive + 5.0, &(target + Vector3::new(0.0, 1.5, 0.0))), None);
    // inside, but the reference has not arrived: no switch
    assert_eq!(g.update(t_arrive - 1.0, &target), None);
    assert_eq!(g.target_index(), 1);
    // both: switch, and the next segment starts now from P_1
    let e = g.update(t_arrive + 6.0, &(target + Vector3::new(0.0, 0.9, 0.0))).unwrap();
    assert!(e.contains("way-point 1 reached"), "{e}");
    assert_eq!((g.target_index(), g.segment.t_start, g.segment.from), (2, t_arrive + 6.0, target));
}

/// The paper mission, the real 6-DOF plant, the Rust crates directly.
#[test]
fn the_paper_mission_completes_with_every_waypoint_in_order() {
    let mut plant = fmu_plant::Plant::default();
    let mut ap = Autopilot::new(AutopilotParams::default());
    let points = waypoints::parse(waypoints::PAPER_MISSION).unwrap();
    let h = 0.01;
    let mut reached = Vec::new();
    let mut t_done = None;
    for k in 0..150_000 {
        let t = k as f64 * h;
        let m = Measurement { eta: plant.eta, nu: plant.nu };
        let before = ap.waypoint_index();
        let mut events = Vec::new();
        let c = ap.command(t, &m, &mut events);
        if ap.waypoint_index() != before || ap.mission_complete() {
            let dist = (m.position() - points[before]).norm();
            assert!(dist <= 1.0, "switched {dist} m from way-point {before}");
            reached.push(before);
        }
        if ap.mission_complete() {
            t_done = Some(t);
            break;
        }
        ap.step(&c, h);
        let tau = Vector6::new(c.surge.tau, 0.0, c.heave.tau, 0.0, 0.0, c.yaw.tau);
        plant.step(h, &tau, &fmu_plant::Vector3::zeros()).unwrap();
    }
    assert_eq!(reached, (1..points.len()).collect::<Vec<_>>());
    let t_done = t_done.expect("mission completes before 1500 s");
    assert!(t_done < 1500.0);
}

#[test]
fn actuator_limits_saturate_the_commands_when_switched_on() {
    let run = |limits: bool| {
        let mut config = AutopilotParams { actuator_limits: limits, ..Default::default() };
        config.surge.tau_max = 3.0;
        config.heave.tau_max = 2.0;
        config.yaw.tau_max = 0.5;
        config.validate().unwrap();
        let mut ap = Autopilot::new(config);
        let mut plant = fmu_plant::Plant::default();
        let mut peak = [0.0f64; 3];
        for k in 0..20_000 {
            let t = k as f64 * 0.01;
            let c = ap.command(t, &Measurement { eta: plant.eta, nu: plant.nu }, &mut Vec::new());
            for (p, tau) in peak.iter_mut().zip(c.tau()) {
                *p = p.max(tau.abs());
            }
            ap.step(&c, 0.01);
            let tau = Vector6::new(c.surge.tau, 0.0, c.heave.tau, 0.0, 0.0, c.yaw.tau);
            plant.step(0.01, &tau, &fmu_plant::Vector3::zeros()).unwrap();
        }
        peak
    };
    let free = run(false);
    let limited = run(true);
    assert!(free[0] > 3.0 && free[1] > 2.0 && free[2] > 0.5, "the limits bind: {free:?}");
    assert!(limited[0] <= 3.0 && limited[1] <= 2.0 && limited[2] <= 0.5, "{limited:?}");
    let mut c = AutopilotParams { actuator_limits: true, ..Default::default() };
    c.yaw.tau_max = 0.0;
    assert!(c.validate().unwrap_err().to_string().contains("tau_max_N"));
}

/// The turn's rate and its derivative are the turn profile's, signed by
/// the turn's side; at the turn's end the translation starts (its
/// acceleration, right-continuous).
#[test]
fn the_turn_reference_carries_the_profiles_rate_and_acceleration() {
    for (to, sign) in [("0,10,5", 1.0), ("0,-10,5", -1.0)] {
        let g = guidance(&format!("0,0,5; {to}"), 0.0);
        let seg = &g.segment;
        assert_eq!(seg.turn_sign, sign);
        let pos = Vector3::new(0.0, 0.0, 5.0);
        for tau in [0.3 * seg.turn.t_final, 0.5 * seg.turn.t_final, 0.9 * seg.turn.t_final] {
            let (r, k) = (g.reference(tau, &pos), seg.turn.at(tau));
            assert_eq!((r.r, r.dr), (sign * k.ds, sign * k.dds), "at {tau} s of the turn to {to}");
        }
        let r = g.reference(seg.turn.t_final, &pos);
        assert_eq!((r.r, r.dr), (0.0, 0.0));
        assert_eq!(r.acc, Vector3::new(0.0, sign * seg.translate.accel, 0.0), "the translation accelerates");
    }
}

#[test]
fn a_vertical_leg_has_a_finite_reference() {
    let g = guidance("0,0,5; 0,0,10", 0.0);
    let r = g.reference(g.segment.turn.t_final + 3.0, &Vector3::new(0.0, 0.0, 6.0));
    assert!(r.pos.iter().chain(r.vel.iter()).chain(r.acc.iter()).all(|x| x.is_finite()), "{r:?}");
    assert!(r.vel.z > 0.0, "down");
}

#[test]
fn a_segment_of_length_zero_holds_its_point() {
    let c = AutopilotParams::default();
    let p = Vector3::new(1.0, 2.0, 5.0);
    let g = Guidance::new(c.guidance, vec![p, p], 0.0, 0.0);
    let r = g.reference(g.segment.duration() + 1.0, &p);
    assert_eq!((r.pos, r.vel, r.acc), (p, Vector3::zeros(), Vector3::zeros()));
}

#[test]
fn the_acceptance_sphere_includes_its_surface() {
    let mut g = guidance("0,0,5; 0,0,10; 10,0,10", 0.0);
    let radius = g.params.acceptance_radius;
    assert_eq!(radius, 1.0);
    let t = g.segment.t_start + g.segment.duration();
    assert!(g.update(t, &Vector3::new(0.0, 0.0, 10.0 + 1.5 * radius)).is_none(), "outside");
    assert!(g.update(t, &Vector3::new(0.0, 0.0, 10.0 + radius)).is_some(), "on the sphere: reached");
}

/// Until the autopilot's first step, every command restarts the guidance
/// from its time and the measured heading (the master may call it more
/// than once while initializing).
#[test]
fn the_guidance_starts_from_the_heading_of_the_last_command_before_the_first_step() {
    let mut ap = Autopilot::new(AutopilotParams::default());
    let mut events = Vec::new();
    let at = |psi: f64| Measurement { eta: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, psi), nu: Vector6::zeros() };
    ap.command(0.0, &at(0.0), &mut events);
    let c = ap.command(0.0, &at(1.0), &mut events);
    assert_eq!(c.reference.psi, 1.0, "the turn starts at the heading measured last");
    ap.step(&c, 0.01);
    let c = ap.command(0.01, &at(2.0), &mut events);
    assert!(
        (c.reference.psi - 1.0).abs() < 1e-3,
        "after the first step the guidance keeps its start: {}",
        c.reference.psi
    );
}
