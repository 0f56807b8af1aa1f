//! The allocation against the conditions that define it, checked here
//! without its code (docs/thrusters.md, "Allocation"), with weights that
//! differ from thruster to thruster:
//!
//! * a feasible command: B·t = τ, and t has the least weighted norm among
//!   all solutions, so W·t is orthogonal to the null space of B;
//! * a saturated one: t within its limits and the Karush–Kuhn–Tucker
//!   conditions of min ‖B·t − τ‖² over the box, which are sufficient for
//!   this convex problem: the gradient g = Bᵀ(B·t − τ) is 0 on a free
//!   thrust, ≤ 0 on one at its upper limit, ≥ 0 at its lower limit.

use fmu_thrusters::allocation::allocate;
use fmu_thrusters::{ThrustersParams, Vector6, N};
use nalgebra::{SMatrix, SVector};

const WEIGHTS: [f64; N] = [1.0, 4.0, 0.5, 9.0, 2.0];

fn b() -> SMatrix<f64, 6, N> {
    ThrustersParams::default().configuration()
}

/// The null space of B, from its SVD, independent of the allocation's.
fn null_space() -> Vec<SVector<f64, N>> {
    let svd = b().svd(false, true);
    let v_t = svd.v_t.expect("V asked for");
    let max = svd.singular_values.max();
    (0..N).filter(|&k| svd.singular_values[k] < 1e-9 * max).map(|k| v_t.row(k).transpose()).collect()
}

#[test]
fn a_feasible_command_has_the_least_weighted_norm() {
    let null = null_space();
    assert!(!null.is_empty(), "five thrusters, at most four controlled directions here");
    let limits = [1e6; N];
    for t0 in [[3.0, -1.0, 2.0, 0.5, -4.0], [0.0, 0.0, 5.0, -5.0, 1.0], [-2.0, 2.0, -2.0, 2.0, 0.3]] {
        // a command B·t0 is in B's range by construction
        let tau: Vector6 = b() * SVector::<f64, N>::from(t0);
        let t = SVector::<f64, N>::from(allocate(&b(), &tau, &limits, &WEIGHTS));
        assert!((b() * t - tau).norm() < 1e-9 * (1.0 + tau.norm()), "B·t = τ for {tau:?}");
        let wt = SVector::<f64, N>::from_fn(|i, _| WEIGHTS[i] * t[i]);
        for n in &null {
            assert!(wt.dot(n).abs() < 1e-9 * (1.0 + wt.norm()), "W·t ⟂ null(B): {}", wt.dot(n));
        }
    }
}

#[test]
fn a_saturated_command_meets_the_conditions_of_its_box() {
    let commands = [
        Vector6::new(200.0, 0.0, -150.0, 0.0, 20.0, 35.0),
        Vector6::new(-300.0, 0.0, 40.0, 0.0, -60.0, 5.0),
        Vector6::new(0.0, 0.0, 400.0, 0.0, 0.0, -80.0),
    ];
    let healths = [[1.0; N], [0.0, 1.0, 1.0, 1.0, 1.0], [1.0, 0.5, 1.0, 0.25, 1.0]];
    let t_max = ThrustersParams::default().t_max;
    for tau in &commands {
        for health in &healths {
            let limits: [f64; N] = std::array::from_fn(|i| t_max[i] * health[i]);
            let t = allocate(&b(), tau, &limits, &WEIGHTS);
            let tv = SVector::<f64, N>::from(t);
            let residual = b() * tv - tau;
            let g = b().transpose() * residual;
            let tol = 1e-7 * (1.0 + residual.norm());
            for i in 0..N {
                let l = limits[i];
                assert!(t[i].abs() <= l + 1e-9, "thruster {i} within ±{l}: {}", t[i]);
                if l == 0.0 {
                    continue; // failed: exactly 0, nothing to optimize
                }
                if t[i] >= l - 1e-9 {
                    assert!(g[i] <= tol, "at its upper limit thruster {i} could lower the cost: g = {}", g[i]);
                } else if t[i] <= -l + 1e-9 {
                    assert!(g[i] >= -tol, "at its lower limit thruster {i} could lower the cost: g = {}", g[i]);
                } else {
                    assert!(g[i].abs() <= tol, "free thruster {i}: g = {} for τ = {tau:?}", g[i]);
                }
            }
            assert!(residual.norm() > 1.0, "these commands are beyond the limits: {residual:?}");
        }
    }
}
