//! What the parts of one DOF's controller share, below all of them: the
//! layout of its parameter vector p̂, its gains, and what the controller
//! computes at a sampling instant. `params` sets the gains, `control`
//! computes the output, `estimation` adapts p̂ from both; none of them
//! imports another for these.

use serde::{Deserialize, Serialize};

/// Entries of a DOF's parameter vector p̂.
pub const N: usize = 4;
pub type Params = [f64; N];
/// Index of the inertia m, the quadratic damping d, the linear damping
/// d_l and the weight minus buoyancy W − B in [`Params`].
pub const MASS: usize = 0;
pub const QUADRATIC: usize = 1;
pub const LINEAR: usize = 2;
pub const RESTORING: usize = 3;

/// Gains of one DOF's controller.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DofGains {
    /// K_D: feedback on the sliding variable s.
    pub k_d: f64,
    /// Λ: weighting of the position error in s and u_r.
    pub lambda: f64,
    /// Γ: adaptation gain, for both parameters of the DOF (0 = no adaptation).
    pub gamma: f64,
    /// Initial estimates (m̂, d̂).
    pub m_hat0: f64,
    pub d_hat0: f64,
    /// |τ| ≤ tau_max when actuator limits are on.
    pub tau_max: f64,
    /// Initial estimates of the extended regressor: linear damping d̂_l
    /// and (heave) W − B.
    pub d_lin_hat0: f64,
    pub w_minus_b_hat0: f64,
    /// κ: weight of the prediction error (composite, concurrent).
    pub kappa: f64,
    /// Bounds of p̂ = [m, d, d_l, W−B] under projection.
    pub lower: Params,
    pub upper: Params,
}

impl DofGains {
    /// p̂(0) = [m̂₀, d̂₀, d̂_l₀, (W−B)₀].
    pub fn p_hat0(&self) -> Params {
        [self.m_hat0, self.d_hat0, self.d_lin_hat0, self.w_minus_b_hat0]
    }

    pub fn lower(&self) -> Params {
        self.lower
    }

    pub fn upper(&self) -> Params {
        self.upper
    }
}

/// What one DOF's controller computes at a sampling instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DofOutput {
    pub tau: f64,
    /// Sliding variable s = e₂ + Λe₁.
    pub s: f64,
    /// Regressor Y = (u̇_r, |v|·u_r) (eq. 4), extended by (u_r, −cos θ cos φ);
    /// entries the DOF does not estimate are 0.
    pub y: [f64; N],
    /// The measured velocity and cos θ·cos φ the command was computed from.
    pub v: f64,
    pub upright: f64,
}
