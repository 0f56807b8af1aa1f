//! LSPB profile (paper eq. 7).

use fmu_autopilot::lspb::Lspb;

#[test]
fn endpoints_rest_to_rest() {
    for (l, v, a) in [(50.0, 1.0, 0.1), (5.0, 1.0, 0.1), (0.785, 0.1, 0.05), (1e-3, 1.0, 0.1)] {
        let p = Lspb::new(l, v, a);
        let start = p.at(0.0);
        let end = p.at(p.t_final);
        assert_eq!((start.s, start.ds), (0.0, 0.0));
        assert!((end.s - l).abs() < 1e-12 && end.ds.abs() < 1e-12, "L={l}: {end:?}");
        assert_eq!(p.at(p.t_final + 10.0).s, l, "held after t_f");
    }
}

#[test]
fn position_and_velocity_are_continuous() {
    for p in [Lspb::new(50.0, 1.0, 0.1), Lspb::new(5.0, 1.0, 0.1)] {
        let dt = 1e-6;
        let mut t = 0.0;
        while t < p.t_final {
            let (a, b) = (p.at(t), p.at(t + dt));
            assert!((b.s - a.s).abs() <= 1.0001 * p.cruise * dt + 1e-12, "jump in s at {t}");
            assert!((b.ds - a.ds).abs() <= 1.0001 * p.accel * dt + 1e-12, "jump in ṡ at {t}");
            // ṡ is the derivative of s
            assert!(((b.s - a.s) / dt - 0.5 * (a.ds + b.ds)).abs() < 1e-4, "ṡ ≠ ds/dt at {t}");
            t += 0.01;
        }
    }
}

#[test]
fn triangle_case_when_the_cruise_speed_is_not_reached() {
    // V²/A = 10 m > L = 5 m: t_m = √(L/A) = √50, peak speed A·t_m
    let p = Lspb::new(5.0, 1.0, 0.1);
    assert!(p.is_triangle());
    let tm = 50f64.sqrt();
    assert!((p.t_blend - tm).abs() < 1e-12 && (p.t_final - 2.0 * tm).abs() < 1e-12);
    assert!((p.at(tm).ds - 0.1 * tm).abs() < 1e-12 && p.at(tm).ds < 1.0);
    assert!((p.at(tm).s - 2.5).abs() < 1e-12, "half-way at the peak");
    let trapezoid = Lspb::new(50.0, 1.0, 0.1);
    assert!(!trapezoid.is_triangle());
    assert_eq!((trapezoid.t_blend, trapezoid.t_final), (10.0, 60.0));
}

/// Spong and Vidyasagar's closed form (paper eq. 7), q0 = 0, qf = L.
fn eq7(l: f64, v: f64, a: f64, tb: f64, tf: f64, t: f64) -> f64 {
    if t <= tb {
        a / 2.0 * t * t
    } else if t <= tf - tb {
        (l - v * tf) / 2.0 + v * t
    } else {
        l - a * tf * tf / 2.0 + a * tf * t - a / 2.0 * t * t
    }
}

#[test]
fn equals_the_form_of_paper_eq_7() {
    for (l, v, a) in [(50.0, 1.0, 0.1), (36.06, 1.0, 0.1), (5.0, 1.0, 0.1), (std::f64::consts::PI, 0.1, 0.05)] {
        let p = Lspb::new(l, v, a);
        let mut t = 0.0;
        while t <= p.t_final {
            let q = eq7(l, p.cruise, a, p.t_blend, p.t_final, t);
            assert!((p.at(t).s - q).abs() < 1e-9 * l.max(1.0), "L={l} t={t}: {} vs {q}", p.at(t).s);
            t += 0.005;
        }
    }
}

/// At each boundary the profile gives what holds over the time that
/// follows (right-continuous), before the start it holds 0, and a profile
/// of length 0 stays at rest.
#[test]
fn the_profile_is_right_continuous_at_its_boundaries() {
    let p = Lspb::new(50.0, 1.0, 0.1); // trapezoid: t_m = 10 s, t_f = 60 s
    let (tm, tf, a) = (p.t_blend, p.t_final, p.accel);
    assert_eq!((tm, tf), (10.0, 60.0));
    let before = p.at(-1.0);
    assert_eq!((before.s, before.ds, before.dds), (0.0, 0.0, 0.0));
    let start = p.at(0.0);
    assert_eq!(start.dds, a, "accelerating from t = 0");
    let cruise = p.at(tm);
    assert_eq!((cruise.ds, cruise.dds), (1.0, 0.0), "cruising from t_m");
    assert!((cruise.s - 5.0).abs() < 1e-12);
    let braking = p.at(tf - tm);
    assert_eq!((braking.ds, braking.dds), (1.0, -a), "braking from t_f − t_m");
    assert!((braking.s - 45.0).abs() < 1e-12);
    let end = p.at(tf);
    assert_eq!((end.s, end.ds, end.dds), (50.0, 0.0, 0.0), "at rest from t_f");
    let t = Lspb::new(0.5, 1.0, 0.1); // triangle: t_m = √5 s
    assert!(t.is_triangle());
    assert_eq!(t.at(t.t_blend).dds, -t.accel, "the peak starts the braking");
    let zero = Lspb::new(0.0, 1.0, 0.1);
    for time in [-1.0, 0.0, 1.0] {
        let z = zero.at(time);
        assert_eq!((z.s, z.ds, z.dds), (0.0, 0.0, 0.0), "t = {time}");
    }
}
