//! Concurrent learning (Chowdhary and Johnson, "Concurrent learning for
//! convergence in adaptive control without persistency of excitation",
//! IEEE CDC 2010), per DOF:
//!
//!   p̂˙ = −Γ·(Yᵀ·s + κ·Σ_j φ_j·ε_j),   ε_j = p̂·φ_j − y_j
//!
//! over a history stack of recorded (φ_j, y_j), the filtered regressor and
//! command of past steps ([`super::regressor`]). With V = ½·m·s² +
//! ½·p̃ᵀΓ⁻¹p̃, V̇ = −(K_D + d|v|)·s² − κ·p̃ᵀ(Σ_j φ_jφ_jᵀ)·p̃: exponential
//! convergence of p̃ once the stack's matrix Σ_j φ_jφ_jᵀ has full rank, with
//! no persistent excitation.
//!
//! Recording (Chowdhary and Johnson, ACC 2011, singular value maximizing):
//! a step's point is a candidate when its scaled regressor φ̃ (each entry
//! times its estimate's scale, so a force) differs from the last recorded
//! one by ‖φ̃ − φ̃_last‖² ≥ 0.1·‖φ̃‖²; it is appended while the stack has
//! room, and then replaces the point whose replacement gives the largest
//! smallest eigenvalue of Σ_j φ̃_jφ̃_jᵀ, if that is larger than now.
//!
//! Discrete, over a step of length h: the tracking term explicitly, then
//! the stack's term implicitly, (I + hΓκ·Σφ_jφ_jᵀ)·p̂⁺ = p̂ − hΓ·Yᵀs +
//! hΓκ·Σφ_j y_j, stable for every κ.

use super::{eigenvalues, solve, Estimator, Params, StepInput, N};
use serde::{Deserialize, Serialize};

/// A candidate must differ from the last recorded point by this much
/// (relative, squared).
pub const NOVELTY: f64 = 0.1;

/// The recorded points (φ_j, y_j) and the scaled regressor of the latest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Stack {
    pub points: Vec<(Params, f64)>,
    pub last: Option<Params>,
}

fn scaled(phi: &Params, scale: &Params) -> Params {
    let mut out = [0.0; N];
    for i in 0..N {
        out[i] = phi[i] * scale[i];
    }
    out
}

/// Σ_j φ̃_jφ̃_jᵀ of the scaled points.
fn information<'a>(points: impl Iterator<Item = &'a Params>, scale: &Params) -> [[f64; N]; N] {
    let mut m = [[0.0; N]; N];
    for phi in points {
        let s = scaled(phi, scale);
        for i in 0..N {
            for j in 0..N {
                m[i][j] += s[i] * s[j];
            }
        }
    }
    m
}

/// The smallest eigenvalue of the leading n×n block (0 for n = 0).
fn smallest(m: &[[f64; N]; N], n: usize) -> f64 {
    eigenvalues(m, n).first().copied().unwrap_or(0.0)
}

impl Stack {
    /// The smallest eigenvalue of the scaled stack's Σφ̃φ̃ᵀ (N²; 0 while
    /// the stack has fewer points than estimates).
    pub fn smallest_eigenvalue(&self, scale: &Params, n: usize) -> f64 {
        if self.points.len() < n {
            return 0.0;
        }
        smallest(&information(self.points.iter().map(|p| &p.0), scale), n)
    }

    /// Record (φ, y) if it is new enough and, on a full stack, if it raises
    /// the smallest eigenvalue.
    pub fn consider(&mut self, phi: &Params, y: f64, scale: &Params, n: usize, capacity: usize) {
        let s = scaled(phi, scale);
        let norm2: f64 = s.iter().map(|x| x * x).sum();
        if !(norm2 > 0.0 && norm2.is_finite() && y.is_finite()) {
            return;
        }
        if let Some(last) = &self.last {
            let d2: f64 = s.iter().zip(last).map(|(a, b)| (a - b) * (a - b)).sum();
            if d2 < NOVELTY * norm2 {
                return;
            }
        }
        if self.points.len() < capacity {
            self.points.push((*phi, y));
            self.last = Some(s);
            return;
        }
        let now = self.smallest_eigenvalue(scale, n);
        let mut best = (now, None);
        for j in 0..self.points.len() {
            let others = self.points.iter().enumerate().filter(|(i, _)| *i != j).map(|(_, p)| &p.0);
            let e = smallest(&information(others.chain(std::iter::once(phi)), scale), n);
            if e > best.0 {
                best = (e, Some(j));
            }
        }
        if let (_, Some(j)) = best {
            self.points[j] = (*phi, y);
            self.last = Some(s);
        }
    }
}

/// One step of the law; `input.data` is the filtered (φ_f, y_f) of the step that
/// ended now.
pub fn step(e: &mut Estimator, input: StepInput<'_>) {
    let StepInput { cfg, g, out, data, h } = input;
    let n = e.n();
    if let Some((phi, y)) = data {
        e.stack.consider(&phi, y, &Estimator::scale(g), n, cfg.history_size);
    }
    let mut z = e.p;
    for (p, y) in z.iter_mut().zip(out.y).take(n) {
        *p -= h * g.gamma * y * out.s;
    }
    if e.stack.points.is_empty() || g.gamma == 0.0 || g.kappa == 0.0 {
        e.p = z;
        return;
    }
    let k = h * g.gamma * g.kappa;
    let mut b = z;
    let mut a = [[0.0; N]; N];
    for (i, row) in a.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    for (phi, y) in &e.stack.points {
        for i in 0..n {
            b[i] += k * phi[i] * y;
            for j in 0..n {
                a[i][j] += k * phi[i] * phi[j];
            }
        }
    }
    if let Some(p) = solve(&a, &b, n) {
        if p.iter().all(|x| x.is_finite()) {
            e.p = p;
            return;
        }
    }
    // (I + positive semi-definite) is never singular; kept for NaN inputs
    e.p = z;
}
