//! Composite adaptation (Slotine and Li, "Composite adaptive control of
//! robot manipulators", Automatica 25(4), 1989), per DOF:
//!
//!   p̂˙ = −P·(Yᵀ·s + κ·φ_f·ε),        ε = p̂·φ_f − y_f
//!   d/dt P⁻¹ = −λ(t)·P⁻¹ + κ·φ_f·φ_fᵀ,  λ(t) = λ₀·(1 − tr P / k₀)
//!
//! Y and s are the paper's (eq. 4, 5), φ_f and y_f the filtered regressor
//! and command of the step ([`super::regressor`], [`super::Filter`]), ε the
//! prediction error (N). P(0) = Γ·I, so the law starts as the paper's
//! eq. 5 plus the prediction term; k₀ = tr P(0) bounds the gain (the
//! bounded-gain forgetting: forgetting only while P is below its bound).
//! With V = ½·m·s² + ½·p̃ᵀP⁻¹p̃,
//! V̇ = −(K_D + d|v|)·s² − ½κ·(φ_fᵀp̃)² − ½λ·p̃ᵀP⁻¹p̃ ≤ 0, and p̃ → 0 once
//! ∫φ_f φ_fᵀ has full rank (the information matrix).
//!
//! Discrete, over a step of length h: P⁻¹ ← μ·P⁻¹ + hκ·φφᵀ with
//! μ = exp(−hλ), by Sherman–Morrison on P; p̂ ← p̂ − P⁺·hκ·φ·ε with the new
//! P⁺ (the a-posteriori least-squares update, a contraction for every κ);
//! then p̂ ← p̂ − h·P⁺·Yᵀ·s.

use super::{dot, Estimator, Params, StepInput, N};
use serde::{Deserialize, Serialize};

/// The least-squares gain P (symmetric, positive semi-definite) and its
/// bound k₀.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Gain {
    pub p: [[f64; N]; N],
    pub bound: f64,
}

impl Gain {
    /// P(0) = Γ·I on the n estimated entries, k₀ = tr P(0).
    pub fn new(gamma: f64, n: usize) -> Self {
        let mut p = [[0.0; N]; N];
        for (i, row) in p.iter_mut().enumerate().take(n) {
            row[i] = gamma;
        }
        Gain { p, bound: gamma * n as f64 }
    }

    pub fn trace(&self) -> f64 {
        (0..N).map(|i| self.p[i][i]).sum()
    }

    /// P·x.
    pub fn times(&self, x: &Params) -> Params {
        let mut y = [0.0; N];
        for (yi, row) in y.iter_mut().zip(&self.p) {
            *yi = dot(row, x);
        }
        y
    }
}

/// One step of the law; `input.data` is the filtered (φ_f, y_f) of the step that
/// ended now, with that step's length.
pub fn step(e: &mut Estimator, input: StepInput<'_>) {
    let StepInput { cfg, g, out, data, h } = input;
    let n = e.n();
    if let Some((phi, y)) = data {
        let h_data = e.prev.map_or(h, |p| p.h);
        let eps = dot(&e.p, &phi) - y;
        let gain = &mut e.gain;
        let lambda =
            if gain.bound > 0.0 { cfg.forgetting_rate * (1.0 - gain.trace() / gain.bound).max(0.0) } else { 0.0 };
        let mu = libm::exp(-h_data * lambda);
        let w = h_data * g.kappa;
        let p_phi = gain.times(&phi);
        let denom = mu + w * dot(&phi, &p_phi);
        if denom > 0.0 && denom.is_finite() {
            let k = w / denom;
            for i in 0..N {
                for j in 0..N {
                    gain.p[i][j] = (gain.p[i][j] - k * p_phi[i] * p_phi[j]) / mu;
                }
            }
            for i in 0..N {
                for j in 0..i {
                    let m = 0.5 * (gain.p[i][j] + gain.p[j][i]);
                    gain.p[i][j] = m;
                    gain.p[j][i] = m;
                }
            }
            // P⁺·hκ·φ·ε = P·φ·(hκ/denom)·ε
            for (p, q) in e.p.iter_mut().zip(p_phi).take(n) {
                *p -= k * q * eps;
            }
        }
    }
    let ys = out.y.map(|y| y * out.s); // entries beyond n are 0
    let step = e.gain.times(&ys);
    for (p, q) in e.p.iter_mut().zip(step).take(n) {
        *p -= h * q;
    }
}
