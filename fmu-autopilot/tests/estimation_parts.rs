//! The estimation laws' parts, one step at a time, against values worked
//! out here from their formulas (docs/model.md, "The laws"): the regressor
//! and its filter, the scales, the eigen decomposition, one step of the composite
//! law (bounded-gain forgetting) and of the concurrent law (the history
//! stack and its implicit step), and the metric projection with bounds
//! away from 0. The missions of `estimation.rs` check that the laws
//! converge; these check that each formula is the one written.

use fmu_autopilot::dof::{DofGains, DofOutput};
use fmu_autopilot::estimation::concurrent::Stack;
use fmu_autopilot::estimation::{
    composite, concurrent, eigenvalues, projection, regressor, symmetric_eigen, upright, EstimationConfig, Estimator,
    Filter, Law, Params, Sample, StepInput,
};
use fmu_autopilot::params::AutopilotParams;

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * (1.0 + b.abs())
}

fn gains() -> DofGains {
    AutopilotParams::default().surge
}

/// An estimator of 2 entries at `p`, no previous sample.
fn estimator(p: [f64; 2], g: &DofGains, cfg: &EstimationConfig) -> Estimator {
    let mut e = Estimator::new(g, cfg, false);
    e.p = [p[0], p[1], 0.0, 0.0];
    e
}

fn output(y: [f64; 2], s: f64) -> DofOutput {
    DofOutput { tau: 0.0, s, y: [y[0], y[1], 0.0, 0.0], v: 0.0, upright: 1.0 }
}

#[test]
fn upright_is_cos_theta_cos_phi() {
    for (phi, theta) in [(0.3, -0.7), (1.2, 0.4), (-2.0, 2.5)] {
        assert!(close(upright(phi, theta), theta.cos() * phi.cos()), "{phi} {theta}");
    }
}

#[test]
fn the_regressor_leaves_the_entries_beyond_n_at_zero() {
    let a = Sample { v: 1.0, tau: 3.0, upright: 0.8, h: 0.5 };
    let b = Sample { v: 2.0, tau: 4.0, upright: 0.6, h: 0.5 };
    let (full, y) = regressor(&a, &b, 4);
    assert_eq!(full, [2.0, 0.5 * (1.0 + 4.0), 1.5, -0.7]);
    assert_eq!(y, 3.0, "τ_k, held over the step");
    assert_eq!(regressor(&a, &b, 2).0, [2.0, 2.5, 0.0, 0.0]);
    assert_eq!(regressor(&a, &b, 3).0, [2.0, 2.5, 1.5, 0.0]);
}

#[test]
fn the_filter_is_the_discrete_low_pass() {
    let (h, tf) = (0.1_f64, 2.0);
    let a = (-h / tf).exp();
    let mut f = Filter::default();
    let x = [1.0, -2.0, 0.5, 4.0];
    f.push(&x, 3.0, h, tf);
    f.push(&x, 3.0, h, tf);
    let gain = 1.0 - a * a; // two pushes from 0 of the same input
    for (fi, xi) in f.phi.iter().zip(x) {
        assert!(close(*fi, gain * xi), "{fi} against {}", gain * xi);
    }
    assert!(close(f.y, gain * 3.0));
    let mut none = Filter::default();
    none.push(&x, 3.0, h, 0.0);
    assert_eq!((none.phi, none.y), (x, 3.0), "T_f = 0: no filter");
}

#[test]
fn each_estimate_is_scaled_by_its_initial_magnitude_or_one() {
    let mut g = gains();
    (g.m_hat0, g.d_hat0, g.d_lin_hat0, g.w_minus_b_hat0) = (-3.0, 0.0, f64::INFINITY, 2.5);
    assert_eq!(Estimator::scale(&g), [3.0, 1.0, 1.0, 2.5]);
}

#[test]
fn the_eigen_decomposition_is_of_the_symmetric_part_ascending() {
    let mut m = [[0.0; 4]; 4];
    (m[0][0], m[0][1], m[1][0], m[1][1]) = (2.0, 2.0, 0.0, 2.0); // symmetric part [[2, 1], [1, 2]]
    let e = symmetric_eigen(&m, 2);
    assert_eq!(e.len(), 2);
    assert!(close(e[0].0, 1.0) && close(e[1].0, 3.0), "{e:?}");
    let r = std::f64::consts::FRAC_1_SQRT_2;
    assert!(close(e[0].1[0].abs(), r) && close(e[0].1[0], -e[0].1[1]), "(1, −1)/√2: {:?}", e[0].1);
    assert!(close(e[1].1[0].abs(), r) && close(e[1].1[0], e[1].1[1]), "(1, 1)/√2: {:?}", e[1].1);
    assert_eq!(&e[0].1[2..], &[0.0, 0.0]);
    m[2][2] = 0.25;
    let values = eigenvalues(&m, 3);
    assert!(
        values.len() == 3 && close(values[0], 0.25) && close(values[1], 1.0) && close(values[2], 3.0),
        "{values:?}"
    );
}

/// One step of the composite law from P = diag(0.5, 0.25) (trace below its
/// bound 2: forgetting at λ = λ₀·(1 − tr P/k₀)), with data, worked out.
#[test]
fn one_composite_step_is_the_bounded_gain_least_squares_update() {
    let cfg = EstimationConfig { law: Law::Composite, forgetting_rate: 0.3, ..EstimationConfig::default() };
    let mut g = gains();
    (g.gamma, g.kappa) = (1.0, 4.0);
    let mut e = estimator([2.0, 1.0], &g, &cfg);
    e.gain.p[0][0] = 0.5;
    e.gain.p[1][1] = 0.25;
    assert_eq!(e.gain.bound, 2.0);
    let (phi, y, h) = ([1.0, 2.0, 0.0, 0.0], 3.0, 0.5);
    let out = output([0.4, -0.2], 1.5);
    composite::step(&mut e, StepInput { cfg: &cfg, g: &g, out: &out, data: Some((phi, y)), h });

    let lambda = 0.3 * (1.0 - 0.75 / 2.0);
    let mu = (-h * lambda).exp();
    let w = h * 4.0;
    let p_phi = [0.5, 0.5]; // P·φ
    let denom = mu + w * (1.0 * 0.5 + 2.0 * 0.5);
    let k = w / denom;
    let p_new = |i: usize, j: usize| ([[0.5, 0.0], [0.0, 0.25]][i][j] - k * p_phi[i] * p_phi[j]) / mu;
    for i in 0..2 {
        for j in 0..2 {
            assert!(close(e.gain.p[i][j], p_new(i, j)), "P[{i}][{j}] = {} against {}", e.gain.p[i][j], p_new(i, j));
        }
    }
    let eps = 2.0 * 1.0 + 1.0 * 2.0 - y;
    let mut p = [2.0 - k * p_phi[0] * eps, 1.0 - k * p_phi[1] * eps];
    // then the tracking term with the updated gain: p −= h·P⁺·Y·s
    let ys = [0.4 * 1.5, -0.2 * 1.5];
    for (i, pi) in p.iter_mut().enumerate() {
        *pi -= h * (p_new(i, 0) * ys[0] + p_new(i, 1) * ys[1]);
    }
    assert!(close(e.p[0], p[0]) && close(e.p[1], p[1]), "{:?} against {p:?}", e.p);
}

#[test]
fn the_composite_law_skips_data_it_cannot_weigh() {
    let mut cfg = EstimationConfig { law: Law::Composite, forgetting_rate: 1e6, ..EstimationConfig::default() };
    let g = gains();
    let out = output([0.0, 0.0], 0.0);
    // μ = exp(−h·λ) underflows to 0 and φ = 0: a weight of 0 over 0
    let mut e = estimator([2.0, 1.0], &g, &cfg);
    e.gain.p[0][0] *= 0.5;
    composite::step(&mut e, StepInput { cfg: &cfg, g: &g, out: &out, data: Some(([0.0; 4], 1.0)), h: 0.01 });
    assert!(e.gain.p.iter().flatten().all(|x| x.is_finite()) && e.p.iter().all(|x| x.is_finite()), "{e:?}");
    // φ·P·φ overflows: the step is skipped, P stays finite
    cfg.forgetting_rate = 0.01;
    let mut e = estimator([2.0, 1.0], &g, &cfg);
    let before = e.gain;
    composite::step(
        &mut e,
        StepInput { cfg: &cfg, g: &g, out: &out, data: Some(([1e200, 0.0, 0.0, 0.0], 1.0)), h: 0.01 },
    );
    assert_eq!(e.gain, before);
    assert_eq!(&e.p[..2], &[2.0, 1.0]);
}

#[test]
fn a_gain_starts_at_gamma_times_the_identity_with_its_trace_as_bound() {
    let gain = composite::Gain::new(2.5, 3);
    assert_eq!(gain.trace(), 7.5);
    assert_eq!(gain.bound, 7.5);
    assert_eq!(gain.p[3][3], 0.0);
}

/// Orthogonal points scaled by [2, 3]: Σφ̃φ̃ᵀ = diag(4, 9).
#[test]
fn the_stack_records_new_points_and_its_smallest_eigenvalue_is_of_the_scaled_points() {
    let scale = [2.0, 3.0, 1.0, 1.0];
    let mut s = Stack::default();
    s.consider(&[1.0, 0.0, 0.0, 0.0], 5.0, &scale, 2, 4);
    assert_eq!(s.smallest_eigenvalue(&scale, 2), 0.0, "fewer points than estimates");
    s.consider(&[0.0, 1.0, 0.0, 0.0], 6.0, &scale, 2, 4);
    assert_eq!(s.points.len(), 2);
    assert!(close(s.smallest_eigenvalue(&scale, 2), 4.0), "{}", s.smallest_eigenvalue(&scale, 2));
    s.consider(&[0.0, 2.0, 0.0, 0.0], 7.0, &scale, 2, 4);
    assert!(close(s.smallest_eigenvalue(&scale, 2), 4.0), "diag(4, 9 + 36)");
    assert_eq!(s.last, Some([0.0, 6.0, 0.0, 0.0]), "the last point, scaled");
}

#[test]
fn the_stack_refuses_points_that_are_not_new_or_not_finite() {
    let one = [1.0, 1.0, 1.0, 1.0];
    let mut s = Stack::default();
    s.consider(&[3.0, 0.0, 0.0, 0.0], 1.0, &one, 2, 4);
    s.consider(&[3.0, 0.5, 0.0, 0.0], 1.0, &one, 2, 4);
    assert_eq!(s.points.len(), 1, "‖φ − φ_last‖² = 0.25 < 0.1·9.25");
    s.consider(&[3.0, 1.0, 0.0, 0.0], 1.0, &one, 2, 4);
    assert_eq!(s.points.len(), 2, "‖φ − φ_last‖² = 1 = 0.1·10 is new enough");
    for (phi, y) in [([0.0; 4], 1.0), ([f64::INFINITY, 0.0, 0.0, 0.0], 1.0), ([0.0, -4.0, 0.0, 0.0], f64::NAN)] {
        s.consider(&phi, y, &one, 2, 4);
        assert_eq!(s.points.len(), 2, "{phi:?}, {y}");
    }
}

/// A full stack of two: a candidate replaces the point whose replacement
/// gives the largest smallest eigenvalue, if that is larger than now.
#[test]
fn on_a_full_stack_a_point_replaces_the_one_that_raises_the_smallest_eigenvalue_most() {
    let one = [1.0; 4];
    let mut s = Stack::default();
    s.consider(&[1.0, 0.0, 0.0, 0.0], 1.0, &one, 2, 2);
    s.consider(&[1.0, 1.0, 0.0, 0.0], 2.0, &one, 2, 2);
    s.consider(&[0.0, 3.0, 0.0, 0.0], 3.0, &one, 2, 2);
    assert_eq!(s.points.len(), 2, "no room beyond the capacity");
    // keeping (1,0) with (0,3) gives diag(1, 9), λ_min 1; keeping (1,1): λ_min < 1
    assert_eq!(s.points, vec![([1.0, 0.0, 0.0, 0.0], 1.0), ([0.0, 3.0, 0.0, 0.0], 3.0)]);
    assert_eq!(s.last, Some([0.0, 3.0, 0.0, 0.0]));
    // (0, −3) would give the same diag(1, 9): no replacement
    s.consider(&[0.0, -3.0, 0.0, 0.0], 7.0, &one, 2, 2);
    assert_eq!(s.points, vec![([1.0, 0.0, 0.0, 0.0], 1.0), ([0.0, 3.0, 0.0, 0.0], 3.0)]);
    // (0.1, 0.1): a smaller λ_min either way
    s.consider(&[0.1, 0.1, 0.0, 0.0], 7.0, &one, 2, 2);
    assert_eq!(s.points[1].1, 3.0);
}

#[test]
fn one_concurrent_step_without_a_stack_is_the_gradient_step() {
    let cfg = EstimationConfig { law: Law::Concurrent, ..EstimationConfig::default() };
    let mut g = gains();
    g.gamma = 0.2;
    let mut e = estimator([2.0, 1.0], &g, &cfg);
    let out = output([0.4, -0.2], 1.5);
    concurrent::step(&mut e, StepInput { cfg: &cfg, g: &g, out: &out, data: None, h: 0.5 });
    assert!(close(e.p[0], 2.0 - 0.5 * 0.2 * 0.4 * 1.5) && close(e.p[1], 1.0 + 0.5 * 0.2 * 0.2 * 1.5), "{:?}", e.p);
}

/// With one recorded point: (I + hΓκ·φφᵀ)·p⁺ = z + hΓκ·φ·y, z the gradient
/// step, solved here by Cramer's rule.
#[test]
fn one_concurrent_step_with_a_stack_is_the_implicit_step() {
    let cfg = EstimationConfig { law: Law::Concurrent, ..EstimationConfig::default() };
    let mut g = gains();
    (g.gamma, g.kappa, g.m_hat0, g.d_hat0) = (0.2, 3.0, 1.0, 1.0);
    let mut e = estimator([2.0, 1.0], &g, &cfg);
    let (phi, y, h) = ([1.0, 2.0, 0.0, 0.0], 3.0, 0.5);
    let out = output([0.4, -0.2], 1.5);
    concurrent::step(&mut e, StepInput { cfg: &cfg, g: &g, out: &out, data: Some((phi, y)), h });
    assert_eq!(e.stack.points.len(), 1);
    let k = h * 0.2 * 3.0;
    let z = [2.0 - h * 0.2 * 0.4 * 1.5, 1.0 + h * 0.2 * 0.2 * 1.5];
    let (a, b) = ([[1.0 + k, 2.0 * k], [2.0 * k, 1.0 + 4.0 * k]], [z[0] + k * y, z[1] + 2.0 * k * y]);
    let det = a[0][0] * a[1][1] - a[0][1] * a[1][0];
    let x = [(b[0] * a[1][1] - a[0][1] * b[1]) / det, (a[0][0] * b[1] - b[0] * a[1][0]) / det];
    assert!(close(e.p[0], x[0]) && close(e.p[1], x[1]), "{:?} against {x:?}", e.p);
}

/// The coupled metric of `estimation.rs`, shifted by 5 so that no bound is
/// 0 (and one is 0 on the other side): the projection is still the nearest
/// point of the box, and it is not the clamp.
#[test]
fn the_metric_projection_holds_with_bounds_away_from_zero() {
    let mut gain = composite::Gain::new(1.0, 3);
    gain.p = [[2.0, 1.6, 0.3, 0.0], [1.6, 2.0, -0.4, 0.0], [0.3, -0.4, 1.0, 0.0], [0.0; 4]];
    let r = nalgebra::Matrix3::from_fn(|i, j| gain.p[i][j]).try_inverse().unwrap();
    for (lo, hi, z) in [
        ([5.0, 5.0, 4.0, 0.0], [6.0, 6.0, 6.0, 0.0], [6.7, 4.5, 5.2, 0.0]),
        ([-3.0, -2.0, -1.0, 0.0], [-1.0, 0.0, 1.0, 0.0], [-0.2, 0.9, -1.6, 0.0]),
        ([5.0, 5.0, 4.0, 0.0], [6.0, 6.0, 6.0, 0.0], [4.0, 4.5, 3.0, 0.0]),
        ([5.0, 5.0, 4.0, 0.0], [6.0, 6.0, 6.0, 0.0], [7.0, 6.5, 8.0, 0.0]),
    ] {
        let mut x: Params = z;
        projection::metric(&mut x, &gain, &lo, &hi, 3);
        let cost = |p: &[f64]| {
            let d = nalgebra::Vector3::new(p[0] - z[0], p[1] - z[1], p[2] - z[2]);
            (d.transpose() * r * d)[(0, 0)]
        };
        assert!((0..3).all(|i| x[i] >= lo[i] && x[i] <= hi[i]), "{x:?} outside the box");
        let best = cost(&x);
        let n = 30;
        let at = |i: usize, k: usize| lo[i] + (hi[i] - lo[i]) * k as f64 / n as f64;
        for a in 0..=n {
            for b in 0..=n {
                for c in 0..=n {
                    let p = [at(0, a), at(1, b), at(2, c)];
                    assert!(cost(&p) >= best - 1e-9, "{p:?} is nearer to {z:?} than {x:?}");
                }
            }
        }
    }
}

#[test]
fn the_composite_law_is_projected_in_its_metric_and_the_others_are_clamped() {
    let mut g = gains();
    (g.lower, g.upper) = ([5.0, 5.0, 0.0, 0.0], [6.0, 6.0, 0.0, 0.0]);
    let out = output([0.0, 0.0], 0.0);
    let now = Sample { v: 0.0, tau: 0.0, upright: 1.0, h: 0.01 };
    for law in Law::ALL {
        let cfg = EstimationConfig { law, projection: true, ..EstimationConfig::default() };
        let mut e = estimator([6.7, 5.5], &g, &cfg);
        e.gain.p[0] = [2.0, 1.6, 0.0, 0.0];
        e.gain.p[1] = [1.6, 2.0, 0.0, 0.0];
        let gain = e.gain;
        e.step(&cfg, &g, &out, now);
        let mut expected = [6.7, 5.5, 0.0, 0.0];
        match law {
            Law::Composite => projection::metric(&mut expected, &gain, &g.lower, &g.upper, 2),
            _ => projection::clamp(&mut expected, &g.lower, &g.upper, 2),
        }
        assert_eq!(&e.p[..2], &expected[..2], "{law:?}");
        let kept = if law == Law::Gradient { None } else { Some(now) };
        assert_eq!(e.prev, kept, "{law:?}: the laws with data keep the sample for the next step");
    }
    let mut clamped = [6.7, 5.5, 0.0, 0.0];
    projection::clamp(&mut clamped, &g.lower, &g.upper, 2);
    let mut metric = [6.7, 5.5, 0.0, 0.0];
    let mut gain = composite::Gain::new(1.0, 2);
    gain.p[0] = [2.0, 1.6, 0.0, 0.0];
    gain.p[1] = [1.6, 2.0, 0.0, 0.0];
    projection::metric(&mut metric, &gain, &g.lower, &g.upper, 2);
    assert_ne!(clamped, metric, "the two projections differ here");
}

#[test]
fn novelty_is_the_distance_to_the_last_point_against_the_candidates_norm() {
    let one = [1.0; 4];
    let mut s = Stack::default();
    s.consider(&[-3.0, 0.0, 0.0, 0.0], 1.0, &one, 2, 4);
    assert_eq!(s.points.len(), 1, "a negative regressor is a point too");
    let mut s = Stack::default();
    s.consider(&[3.0, 1.0, 0.0, 0.0], 1.0, &one, 2, 4);
    s.consider(&[3.0, -1.0, 0.0, 0.0], 1.0, &one, 2, 4);
    assert_eq!(s.points.len(), 2, "‖φ − φ_last‖² = 4 ≥ 0.1·10, though ‖φ‖ = ‖φ_last‖");
}

/// z above an upper bound of 0, in a coupled metric: the projection moves
/// the other entry too (the clamp would not), whatever the bound's size.
#[test]
fn the_metric_projection_onto_a_bound_of_zero() {
    let mut gain = composite::Gain::new(1.0, 2);
    gain.p[0] = [2.0, 1.6, 0.0, 0.0];
    gain.p[1] = [1.6, 2.0, 0.0, 0.0];
    let (lo, hi) = ([-1.0, -1.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0]);
    let mut x = [0.5, 0.0, 0.0, 0.0];
    projection::metric(&mut x, &gain, &lo, &hi, 2);
    // x₀ at its bound 0; then R₁₁·x₁ = −R₁₀·(0 − 0.5) with R = P⁻¹ ∝ [[2, −1.6], [−1.6, 2]]
    assert_eq!(x[0], 0.0);
    assert!(close(x[1], -0.4), "{x:?}");
}
