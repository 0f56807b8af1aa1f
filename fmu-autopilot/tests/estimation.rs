//! The estimation laws (`adaptation_law`) on the Gannet plant, sampled as a
//! master samples it: the exact discrete regressor, the paper's law
//! unchanged, convergence of the composite and concurrent laws, the
//! projection, and the FMU state holding everything the laws carry.

use fmi_export::instance::{Instance, LogSink, Status};
use fmu_autopilot::control::{DofController, DofError};
use fmu_autopilot::estimation::{composite::Gain, projection, regressor, EstimationConfig, Law, Sample};
use fmu_autopilot::fmu::{MracAutopilotFmu, ESTIMATES};
use fmu_autopilot::params::AutopilotParams;
use fmu_autopilot::{Autopilot, Measurement};
use fmu_plant::{Plant, PlantParams, Vector3, Vector6};
use model_description::{Access, Interface};

/// The plant's true values in the order of `ESTIMATES`.
fn truth(p: &PlantParams) -> [f64; 10] {
    [
        p.mass[0],
        p.d_quad[0],
        p.mass[2],
        p.d_quad[2],
        p.mass[5],
        p.d_quad[5],
        p.d_lin[0],
        p.d_lin[2],
        p.d_lin[5],
        p.w_minus_b,
    ]
}

/// The plant with exactly model 7's structure: no linear damping, W = B.
fn matched() -> PlantParams {
    PlantParams { d_lin: Vector6::zeros(), w_minus_b: 0.0, ..PlantParams::default() }
}

/// A short mission that moves every DOF: down, ahead, a right-angle turn, ahead.
const SHORT: &str = "0,0,5; 0,0,10; 30,0,10; 30,25,10";

struct Run {
    completed: bool,
    estimates: [f64; 10],
    tracking_rms: f64,
}

/// The autopilot and the plant directly, as the master's loop runs them
/// (H = 0.01 s); `current` from `current_at` on.
fn fly(
    plant: PlantParams,
    config: AutopilotParams,
    stop: f64,
    current: (f64, Vector3),
    mut each: impl FnMut(&Autopilot),
) -> Run {
    let h = 0.01;
    let mut plant = Plant::new(plant);
    let mut ap = Autopilot::new(config);
    let mut events = Vec::new();
    let (mut sq, mut n) = (0.0, 0);
    for k in 0..=(stop / h).round() as usize {
        let t = k as f64 * h;
        let c = ap.command(t, &Measurement { eta: plant.eta, nu: plant.nu }, &mut events);
        sq += (Vector3::new(plant.eta[0], plant.eta[1], plant.eta[2]) - c.reference.pos).norm_squared();
        n += 1;
        if ap.mission_complete() {
            break;
        }
        ap.step(&c, h);
        each(&ap);
        let tau = Vector6::new(c.surge.tau, 0.0, c.heave.tau, 0.0, 0.0, c.yaw.tau);
        let v_c = if t >= current.0 { current.1 } else { Vector3::zeros() };
        plant.step(h, &tau, &v_c).unwrap();
    }
    Run { completed: ap.mission_complete(), estimates: ap.estimates(), tracking_rms: (sq / n as f64).sqrt() }
}

fn config(law: Law, extended: bool) -> AutopilotParams {
    let mut c = AutopilotParams::default();
    c.set_waypoints(SHORT).unwrap();
    c.estimation.law = law;
    c.estimation.extended_regressor = extended;
    c
}

const CALM: (f64, Vector3) = (f64::INFINITY, Vector3::new(0.0, 0.0, 0.0));

fn worst_relative_error(est: &[f64], truth: &[f64]) -> (f64, &'static str) {
    est.iter()
        .zip(truth)
        .zip(ESTIMATES)
        .filter(|((_, t), _)| **t != 0.0)
        .map(|((e, t), name)| (((e - t) / t).abs(), name))
        .fold((0.0, ""), |a, b| if b.0 > a.0 { b } else { a })
}

#[test]
fn the_discrete_regressor_is_exact_on_the_sampled_plant() {
    // the full plant, τ held over each step as a master holds it
    let params = PlantParams::default();
    let mut plant = Plant::new(params.clone());
    let h = 0.01;
    let theta = [
        [params.mass[0], params.d_quad[0], params.d_lin[0], 0.0],
        [params.mass[2], params.d_quad[2], params.d_lin[2], params.w_minus_b],
        [params.mass[5], params.d_quad[5], params.d_lin[5], 0.0],
    ];
    let mut worst: f64 = 0.0;
    let mut prev: Option<[Sample; 3]> = None;
    for k in 0..3000 {
        let t = k as f64 * h;
        let tau = [20.0 * (0.3 * t).sin(), 15.0 * (0.2 * t).cos(), 2.0 * (0.5 * t).sin()];
        let c = libm::cos(plant.eta[4]) * libm::cos(plant.eta[3]);
        let now = [
            Sample { v: plant.nu[0], tau: tau[0], upright: 0.0, h },
            Sample { v: plant.nu[2], tau: tau[1], upright: c, h },
            Sample { v: plant.nu[5], tau: tau[2], upright: 0.0, h },
        ];
        if let Some(prev) = prev {
            for dof in 0..3 {
                let (phi, y) = regressor(&prev[dof], &now[dof], 4);
                let model: f64 = phi.iter().zip(&theta[dof]).map(|(a, b)| a * b).sum();
                worst = worst.max((model - y).abs() / 20.0);
            }
        }
        prev = Some(now);
        plant.step(h, &Vector6::new(tau[0], 0.0, tau[1], 0.0, 0.0, tau[2]), &Vector3::zeros()).unwrap();
    }
    // the trapezoid rule's error, relative to the largest command
    assert!(worst < 1e-6, "the model misses τ by {worst:e} of 20 N");
    assert!(worst > 0.0, "a regressor that is exact to the bit would be suspicious here");
}

#[test]
fn the_paper_law_is_eq_5_bit_for_bit() {
    let gains = AutopilotParams::default().surge;
    let mut c = DofController::with_estimates(gains, 30.0, 4.0);
    let out = c.command(DofError { e1: 0.3, v: 0.7, v_d: 0.9, a_d: 0.1, upright: 1.0 }, false);
    let (m, d) = (c.m_hat(), c.d_hat());
    c.adapt(&out, &EstimationConfig::default(), 0.01);
    let g = gains.gamma;
    assert_eq!(c.m_hat().to_bits(), (m - 0.01 * g * out.y[0] * out.s).to_bits());
    assert_eq!(c.d_hat().to_bits(), (d - 0.01 * g * out.y[1] * out.s).to_bits());
    assert_eq!(out.tau.to_bits(), (m * out.y[0] + d * out.y[1] - gains.k_d * out.s).to_bits(), "eq. 4");
    assert_eq!((out.y[2], out.y[3]), (0.0, 0.0), "the paper's regressor has two entries");
}

#[test]
fn composite_and_concurrent_converge_on_the_matched_plant_and_the_paper_law_does_not() {
    let plant = matched();
    let want = truth(&plant);
    let paper = fly(plant.clone(), config(Law::Gradient, false), 400.0, CALM, |_| {});
    assert!(paper.completed);
    let (e, name) = worst_relative_error(&paper.estimates[..6], &want[..6]);
    assert!(e > 0.4, "the paper's law leaves {name} {e} from the truth");
    for law in [Law::Composite, Law::Concurrent] {
        let r = fly(plant.clone(), config(law, false), 400.0, CALM, |_| {});
        assert!(r.completed, "{law:?}");
        let (e, name) = worst_relative_error(&r.estimates[..6], &want[..6]);
        assert!(e < 1e-3, "{law:?}: {name} is {e} from the truth");
        assert!(r.tracking_rms < paper.tracking_rms, "{law:?} tracks worse: {} m", r.tracking_rms);
        assert_eq!(&r.estimates[6..], &[0.0; 4], "the paper's regressor leaves the other four at 0");
    }
}

#[test]
fn with_the_extended_regressor_the_full_plant_is_identified() {
    let plant = PlantParams::default();
    let want = truth(&plant);
    let r = fly(plant.clone(), config(Law::Composite, true), 400.0, CALM, |_| {});
    assert!(r.completed);
    let (e, name) = worst_relative_error(&r.estimates, &want);
    assert!(e < 0.05, "{name} is {e} from the truth");
    // without the extended terms the same law fits model 7 to a plant it
    // does not describe: W − B and the linear damping go into m and d
    let basic = fly(plant, config(Law::Composite, false), 400.0, CALM, |_| {});
    let (e, _) = worst_relative_error(&basic.estimates[..6], &want[..6]);
    assert!(e > 0.05, "model 7 on the full plant: worst {e}");
}

#[test]
fn projection_keeps_every_estimate_within_its_bounds_in_a_current() {
    for law in Law::ALL {
        let mut c = config(law, true);
        c.estimation.projection = true;
        // bounds the current pushes against: ±20 % around the truth
        let t = truth(&PlantParams::default());
        for (g, idx) in [(&mut c.surge, [0, 1, 6, 0]), (&mut c.heave, [2, 3, 7, 9]), (&mut c.yaw, [4, 5, 8, 0])] {
            for (entry, &i) in idx.iter().enumerate() {
                let (a, b) = (0.8 * t[i], 1.2 * t[i]);
                g.lower[entry] = a.min(b);
                g.upper[entry] = a.max(b);
            }
            g.m_hat0 = g.lower[0];
            g.d_hat0 = g.lower[1];
            g.d_lin_hat0 = g.lower[2];
            g.w_minus_b_hat0 = if idx[3] == 9 { g.upper[3] } else { 0.0 };
        }
        c.validate().unwrap();
        let (lo, hi) = ([c.surge.lower, c.heave.lower, c.yaw.lower], [c.surge.upper, c.heave.upper, c.yaw.upper]);
        let mut touched = 0usize;
        let r = fly(PlantParams::default(), c, 600.0, (60.0, Vector3::new(0.15, 0.05, 0.0)), |ap| {
            for (k, dof) in [&ap.surge, &ap.heave, &ap.yaw].into_iter().enumerate() {
                for i in 0..dof.est.n {
                    let p = dof.est.p[i];
                    assert!(
                        p >= lo[k][i] && p <= hi[k][i],
                        "{law:?}: DOF {k} entry {i} = {p} left [{}, {}]",
                        lo[k][i],
                        hi[k][i]
                    );
                    touched += usize::from(p == lo[k][i] || p == hi[k][i]);
                }
            }
        });
        assert!(r.estimates[0] > 0.0 && r.estimates[2] > 0.0 && r.estimates[4] > 0.0);
        assert!(touched > 0, "{law:?}: the test should press an estimate onto a bound");
    }
}

#[test]
fn the_metric_projection_is_the_nearest_point_of_the_box() {
    // P⁻¹ with strong coupling; z outside in two entries
    let mut gain = Gain::new(1.0, 3);
    gain.p = [[2.0, 1.6, 0.3, 0.0], [1.6, 2.0, -0.4, 0.0], [0.3, -0.4, 1.0, 0.0], [0.0; 4]];
    let (lo, hi) = ([0.0, 0.0, -1.0, 0.0], [1.0, 1.0, 1.0, 0.0]);
    let z = [1.7, -0.5, 0.2, 0.0];
    let mut x = z;
    projection::metric(&mut x, &gain, &lo, &hi, 3);
    let r = nalgebra::Matrix3::from_fn(|i, j| gain.p[i][j]).try_inverse().unwrap();
    let cost = |p: &[f64]| {
        let d = nalgebra::Vector3::new(p[0] - z[0], p[1] - z[1], p[2] - z[2]);
        (d.transpose() * r * d)[(0, 0)]
    };
    assert!((0..3).all(|i| x[i] >= lo[i] && x[i] <= hi[i]), "{x:?}");
    let best = cost(&x);
    let n = 40;
    for a in 0..=n {
        for b in 0..=n {
            for c in 0..=n {
                let p = [a as f64 / n as f64, b as f64 / n as f64, -1.0 + 2.0 * c as f64 / n as f64];
                assert!(cost(&p) >= best - 1e-12, "{p:?} is nearer than {x:?}");
            }
        }
    }
    let mut clamped = z;
    projection::clamp(&mut clamped, &lo, &hi, 3);
    assert!(cost(&clamped) > best + 1e-3, "the clamp is not the metric projection here");
}

#[derive(Clone, Default)]
struct Quiet;
impl LogSink for Quiet {
    fn log(&self, _: Status, _: &str, _: &str) {}
}

fn vr(name: &str) -> u32 {
    MracAutopilotFmu::VARIABLES.iter().find(|v| v.name == name).unwrap().value_reference
}

/// The FMU, a law set through its parameters, stepped against the plant.
struct Loop {
    fmu: Instance<MracAutopilotFmu>,
    plant: Plant,
    t: f64,
}

impl Loop {
    fn new(law: &str) -> Loop {
        let mut fmu = Instance::new("ap", model_description::guid::<MracAutopilotFmu>(), Box::new(Quiet), false, None);
        fmu.setup_experiment(0.0, None).unwrap();
        fmu.enter_initialization_mode().unwrap();
        fmu.set_string(&[vr("adaptation_law"), vr("waypoints")], &[law, SHORT]).unwrap();
        fmu.set_boolean(&[vr("extended_regressor"), vr("projection")], &[true, true]).unwrap();
        fmu.set_integer(&[vr("history_size")], &[8]).unwrap();
        fmu.exit_initialization_mode().unwrap();
        Loop { fmu, plant: Plant::new(PlantParams::default()), t: 0.0 }
    }

    /// One communication step; the outputs of t_k, every Real output.
    fn step(&mut self) -> Vec<u64> {
        let inputs: Vec<u32> = (1..=12).collect();
        let values: Vec<f64> = self.plant.eta.iter().chain(self.plant.nu.iter()).copied().collect();
        self.fmu.set_real(&inputs, &values).unwrap();
        let outputs: Vec<u32> = MracAutopilotFmu::VARIABLES
            .iter()
            .filter(|v| v.causality == model_description::Causality::Output && matches!(v.access, Access::Real { .. }))
            .map(|v| v.value_reference)
            .collect();
        let mut out = vec![0.0; outputs.len()];
        self.fmu.get_real(&outputs, &mut out).unwrap();
        let mut tau = [0.0; 3];
        self.fmu.get_real(&[vr("tau_X"), vr("tau_Z"), vr("tau_N")], &mut tau).unwrap();
        self.fmu.do_step(self.t, 0.01).unwrap();
        self.plant.step(0.01, &Vector6::new(tau[0], 0.0, tau[1], 0.0, 0.0, tau[2]), &Vector3::zeros()).unwrap();
        self.t += 0.01;
        out.iter().map(|x| x.to_bits()).collect()
    }
}

#[test]
fn the_fmu_state_holds_everything_the_laws_carry() {
    for law in ["composite", "concurrent"] {
        let mut l = Loop::new(law);
        for _ in 0..2500 {
            l.step(); // into the first horizontal leg: the gain, the filter and the stack are full
        }
        let m = l.fmu.model();
        assert!(m.autopilot.surge.est.prev.is_some());
        if law == "concurrent" {
            assert!(m.autopilot.heave.est.stack.points.len() >= 4, "the stack has filled");
        }
        let snap = l.fmu.snapshot();
        let bytes = l.fmu.serialize_state(&snap).unwrap();
        let (plant, t) = (l.plant.clone(), l.t);
        let first: Vec<Vec<u64>> = (0..600).map(|_| l.step()).collect();
        assert_ne!(first[0], first[599], "{law}: the run moves on");
        for restored in [snap.clone(), l.fmu.deserialize_state(&bytes).unwrap()] {
            l.fmu.restore(&restored).unwrap();
            (l.plant, l.t) = (plant.clone(), t);
            let again: Vec<Vec<u64>> = (0..600).map(|_| l.step()).collect();
            assert!(first == again, "{law}: a restored state does not reproduce the run");
        }
        // and a fresh FMU from the same state reproduces it too
        let mut other = Loop::new("gradient");
        let state = other.fmu.deserialize_state(&bytes).unwrap();
        other.fmu.restore(&state).unwrap();
        (other.plant, other.t) = (plant.clone(), t);
        let again: Vec<Vec<u64>> = (0..600).map(|_| other.step()).collect();
        assert!(first == again, "{law}: the state carries the law");
    }
}

#[test]
fn the_extended_regressor_adds_linear_damping_and_the_restoring_term_to_the_command() {
    // heave, where the extended regressor has all four entries: against
    // τ = m̂·u̇_r + d̂·|v|·u_r + d̂_l·u_r − (W−B̂)·cos θ cos φ − K_D·s
    // (docs/model.md, "The per-DOF model and the regressor options"), written out
    let gains = AutopilotParams::default().heave;
    let cfg = EstimationConfig { extended_regressor: true, ..Default::default() };
    let mut c = DofController::new(gains, &cfg, true);
    let (m, d, d_l, wb) = (70.0, 3.0, 11.0, -4.0);
    c.est.p[0] = m;
    c.est.p[1] = d;
    c.est.p[2] = d_l;
    c.est.p[3] = wb;
    for (e1, v, v_d, a_d, cos_tilt) in
        [(0.3, -0.7, 0.9, 0.1, 0.8), (-1.2, 0.4, -0.2, -0.3, 0.95), (0.0, 0.0, 0.5, 0.0, 1.0)]
    {
        let out = c.command(DofError { e1, v, v_d, a_d, upright: cos_tilt }, false);
        let l = gains.lambda;
        let (e2, u_r) = (v - v_d, v_d - l * e1);
        let (du_r, s) = (a_d - l * e2, e2 + l * e1);
        let want = m * du_r + d * v.abs() * u_r + d_l * u_r - wb * cos_tilt - gains.k_d * s;
        assert!((out.tau - want).abs() <= 1e-12 * want.abs().max(1.0), "τ = {} for {want}", out.tau);
        assert_eq!(out.y, [du_r, v.abs() * u_r, u_r, -cos_tilt], "the regressor Y");
    }
    // and without the extension the last two estimates do not act
    let mut paper = DofController::new(gains, &EstimationConfig::default(), true);
    paper.est.p[2] = d_l;
    paper.est.p[3] = wb;
    let out = paper.command(DofError { e1: 0.3, v: -0.7, v_d: 0.9, a_d: 0.1, upright: 0.8 }, false);
    assert_eq!((out.y[2], out.y[3]), (0.0, 0.0));
}

#[test]
fn actuator_limits_saturate_both_ways_and_leave_a_small_command_alone() {
    let mut gains = AutopilotParams::default().surge;
    gains.tau_max = 5.0;
    let c = DofController::with_estimates(gains, 30.0, 4.0);
    let small = DofError { e1: 0.01, v: 0.0, v_d: 0.0, a_d: 0.0, upright: 0.0 };
    let free = c.command(small, false).tau;
    assert!(free.abs() < 5.0, "{free}");
    assert_eq!(c.command(small, true).tau, free, "inside the limit nothing changes");
    for (e1, want) in [(10.0, -5.0), (-10.0, 5.0)] {
        let e = DofError { e1, v: 0.0, v_d: 0.0, a_d: 0.0, upright: 0.0 };
        assert!(c.command(e, false).tau.abs() > 5.0);
        assert_eq!(c.command(e, true).tau, want, "e1 = {e1}: held at ±τ_max");
    }
}
