//! The adaptive law on the paper's simplified model m·v̇ + d·|v|·v = τ
//! (eq. 7 plant), in continuous time: RK4 over (position, velocity, m̂, d̂)
//! with the controller and the update law evaluated at every stage.

use fmu_autopilot::control::{DofController, DofError};
use fmu_autopilot::lspb::Lspb;
use fmu_autopilot::params::{AutopilotParams, DofGains};

/// (position, velocity, m̂, d̂)
type X = [f64; 4];

/// The reference: an LSPB leg, or a smooth sinusoid (amplitude, ω).
#[derive(Clone, Copy)]
enum Reference {
    Leg(Lspb),
    Sine(f64, f64),
}

struct Point {
    s: f64,
    ds: f64,
    dds: f64,
}

impl Reference {
    fn at(&self, t: f64) -> Point {
        match self {
            Reference::Leg(p) => {
                let k = p.at(t);
                Point { s: k.s, ds: k.ds, dds: k.dds }
            }
            Reference::Sine(a, w) => {
                Point { s: a * (w * t).sin(), ds: a * w * (w * t).cos(), dds: -a * w * w * (w * t).sin() }
            }
        }
    }
}

struct Loop {
    gains: DofGains,
    m: f64,
    d: f64,
    reference: Reference,
}

impl Loop {
    fn rhs(&self, t: f64, x: &X) -> X {
        let r = self.reference.at(t);
        let c = DofController::with_estimates(self.gains, x[2], x[3]);
        let out = c.command(DofError { e1: x[0] - r.s, v: x[1], v_d: r.ds, a_d: r.dds, upright: 0.0 }, false);
        let g = self.gains.gamma;
        [x[1], (out.tau - self.d * x[1].abs() * x[1]) / self.m, -g * out.y[0] * out.s, -g * out.y[1] * out.s]
    }

    fn step(&self, t: f64, x: &X, h: f64) -> X {
        let add = |a: &X, k: &X, f: f64| [a[0] + f * k[0], a[1] + f * k[1], a[2] + f * k[2], a[3] + f * k[3]];
        let k1 = self.rhs(t, x);
        let k2 = self.rhs(t + h / 2.0, &add(x, &k1, h / 2.0));
        let k3 = self.rhs(t + h / 2.0, &add(x, &k2, h / 2.0));
        let k4 = self.rhs(t + h, &add(x, &k3, h));
        let mut n = *x;
        for i in 0..4 {
            n[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        n
    }

    /// V = ½·m·s² + ½·p̃ᵀΓ⁻¹p̃
    fn lyapunov(&self, t: f64, x: &X) -> f64 {
        let r = self.reference.at(t);
        let l = self.gains.lambda;
        let s = (x[1] - r.ds) + l * (x[0] - r.s);
        let (pm, pd) = (x[2] - self.m, x[3] - self.d);
        0.5 * self.m * s * s + 0.5 * (pm * pm + pd * pd) / self.gains.gamma
    }
}

fn surge_loop(m_hat0: f64, d_hat0: f64, gamma: f64) -> Loop {
    let mut gains = AutopilotParams::default().surge;
    gains.m_hat0 = m_hat0;
    gains.d_hat0 = d_hat0;
    gains.gamma = gamma;
    Loop { gains, m: 49.5, d: 5.92, reference: Reference::Leg(Lspb::new(50.0, 1.0, 0.1)) }
}

/// A smooth reference, so that no RK4 stage straddles a jump of a_d and the
/// only error left is round-off (the closed loop keeps s ≡ 0 exactly).
#[test]
fn with_true_parameters_and_zero_initial_error_tracking_stays_at_round_off() {
    for (gains, m, d) in [
        (AutopilotParams::default().surge, 49.5, 5.92),
        (AutopilotParams::default().heave, 104.0, 2.58),
        (AutopilotParams::default().yaw, 18.9, 10.0),
    ] {
        let lp = Loop { gains, m, d, reference: Reference::Sine(10.0, 0.05) };
        let h = 0.01;
        let r0 = lp.reference.at(0.0);
        let mut x = [r0.s, r0.ds, m, d];
        let mut worst: f64 = 0.0;
        for k in 0..7000 {
            let t = k as f64 * h;
            x = lp.step(t, &x, h);
            let r = lp.reference.at(t + h);
            worst = worst.max((x[0] - r.s).abs()).max((x[1] - r.ds).abs());
        }
        assert!(worst < 1e-9, "tracking error {worst:e} with m = {m}");
        assert!((x[2] - m).abs() < 1e-9 && (x[3] - d).abs() < 1e-9, "estimates stay at the truth");
    }
}

fn max_lyapunov_increase(lp: &Loop, x0: X) -> (f64, f64) {
    let h = 0.01;
    let mut x = x0;
    let mut v = lp.lyapunov(0.0, &x);
    let v0 = v;
    let mut worst = f64::NEG_INFINITY;
    for k in 0..8000 {
        let t = k as f64 * h;
        x = lp.step(t, &x, h);
        let v1 = lp.lyapunov(t + h, &x);
        worst = worst.max(v1 - v);
        v = v1;
    }
    (worst, v0 - v)
}

#[test]
fn lyapunov_function_does_not_increase_along_the_closed_loop() {
    // estimates at half the truth, an initial position error of 2 m
    let lp = surge_loop(0.5 * 49.5, 0.5 * 5.92, 0.01);
    let (worst, decrease) = max_lyapunov_increase(&lp, [-2.0, 0.3, 0.5 * 49.5, 0.5 * 5.92]);
    assert!(worst <= 1e-9, "V increased by {worst:e} in one step");
    assert!(decrease > 1.0, "V decreased by {decrease}");
}

#[test]
fn a_wrong_sign_in_the_update_law_makes_the_lyapunov_function_grow() {
    // Γ < 0 is p̂˙ = +|Γ|·Yᵀ·s: the test above would catch this sign error
    let mut lp = surge_loop(0.5 * 49.5, 0.5 * 5.92, -0.01);
    lp.gains.gamma = -0.01;
    let h = 0.01;
    let mut x = [-2.0, 0.3, 0.5 * 49.5, 0.5 * 5.92];
    let mut grew = false;
    for k in 0..8000 {
        let t = k as f64 * h;
        // V with |Γ| for the wrongly signed law
        let v = |x: &X, t: f64| {
            let mut ok = surge_loop(0.0, 0.0, 0.01);
            ok.reference = lp.reference;
            ok.lyapunov(t, x)
        };
        let before = v(&x, t);
        x = lp.step(t, &x, h);
        if v(&x, t + h) > before + 1e-9 {
            grew = true;
            break;
        }
    }
    assert!(grew);
}

#[test]
fn estimates_move_towards_the_truth() {
    let lp = surge_loop(0.5 * 49.5, 0.5 * 5.92, 0.5);
    let h = 0.01;
    let mut x = [0.0, 0.0, 0.5 * 49.5, 0.5 * 5.92];
    for cycle in 0..20 {
        for k in 0..7000 {
            x = lp.step(k as f64 * h, &x, h);
        }
        x[0] -= 50.0; // run the same leg again
        let _ = cycle;
    }
    let err0 = ((0.5f64 * 49.5).powi(2) + (0.5f64 * 5.92).powi(2)).sqrt();
    let err = ((x[2] - 49.5).powi(2) + (x[3] - 5.92).powi(2)).sqrt();
    assert!(err < err0, "parameter error {err} from {err0}");
}
