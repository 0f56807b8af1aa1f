//! One adaptive controller per DOF (paper eq. 4 and 5), for the simplified
//! model m·v̇ + d·|v|·v = τ.

use crate::config::DofGains;
use serde::{Deserialize, Serialize};

/// wrap(a) = a − 2π·floor((a + π)/2π), in [−π, π).
pub fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    a - 2.0 * PI * ((a + PI) / (2.0 * PI)).floor()
}

/// What one DOF's controller computes at a sampling instant.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DofOutput {
    pub tau: f64,
    /// Sliding variable s = e₂ + Λe₁.
    pub s: f64,
    /// Regressor Y = (u̇_r, |v|·u_r).
    pub y: [f64; 2],
}

/// Errors and reference of one DOF at t_k (the rows of the spec's table).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DofError {
    /// e₁: position (or heading) error.
    pub e1: f64,
    /// v: measured velocity (u, w or r).
    pub v: f64,
    /// v_d, a_d: reference velocity and acceleration.
    pub v_d: f64,
    pub a_d: f64,
}

/// The adaptive controller of one DOF: gains and the estimates p̂ = (m̂, d̂).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DofController {
    pub gains: DofGains,
    pub m_hat: f64,
    pub d_hat: f64,
}

impl DofController {
    pub fn new(gains: DofGains) -> Self {
        DofController { gains, m_hat: gains.m_hat0, d_hat: gains.d_hat0 }
    }

    /// e₂ = v − v_d, u_r = v_d − Λe₁, u̇_r = a_d − Λe₂, s = e₂ + Λe₁,
    /// τ = m̂·u̇_r + d̂·|v|·u_r − K_D·s (eq. 4), saturated at ±τ_max when
    /// `limit` is set.
    pub fn command(&self, e: DofError, limit: bool) -> DofOutput {
        let l = self.gains.lambda;
        let e2 = e.v - e.v_d;
        let u_r = e.v_d - l * e.e1;
        let du_r = e.a_d - l * e2;
        let s = e2 + l * e.e1;
        let y = [du_r, e.v.abs() * u_r];
        let mut tau = self.m_hat * y[0] + self.d_hat * y[1] - self.gains.k_d * s;
        if limit {
            tau = tau.clamp(-self.gains.tau_max, self.gains.tau_max);
        }
        DofOutput { tau, s, y }
    }

    /// p̂˙ = −Γ·Yᵀ·s (eq. 5), one explicit Euler step of length h.
    pub fn adapt(&mut self, out: &DofOutput, h: f64) {
        let g = self.gains.gamma;
        self.m_hat -= h * g * out.y[0] * out.s;
        self.d_hat -= h * g * out.y[1] * out.s;
    }
}
