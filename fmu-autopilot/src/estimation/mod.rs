//! Parameter estimation, one estimator per DOF: the regressor options, the
//! exact discrete regressor of the sampled plant and its filter, and the
//! three adaptation laws (`adaptation_law`):
//!
//! * `gradient`: the paper's eq. 5, p̂˙ = −Γ·Yᵀ·s (the default);
//! * `composite`: Slotine and Li (1989), the tracking error and the
//!   prediction error of the filtered model together, with a least-squares
//!   gain and bounded-gain forgetting ([`composite`]);
//! * `concurrent`: Chowdhary and Johnson (2010), the tracking error and a
//!   recorded history stack ([`concurrent`]);
//!
//! and, for every law, the projection onto bounds ([`projection`]).
//! The equations, gains and defaults are in `docs/model.md`, "Estimation".
//!
//! The per-DOF model is m·v̇ + d·|v|·v = τ (the paper's model 7) or, with
//! `extended_regressor`, m·v̇ + d·|v|·v + d_l·v − (W−B)·cos θ cos φ = τ,
//! the last term in heave only (the g(η) of eq. 2 and 4): the plant's own
//! structure (diagonal M and D, C = 0). p̂ = [m, d, d_l, W−B], of which the
//! first `n` are estimated (2 with the paper's regressor, 3 in surge and
//! yaw and 4 in heave with the extended one); the others stay 0, the value
//! the model gives them.

pub mod composite;
pub mod concurrent;
pub mod projection;

use crate::dof::{DofGains, DofOutput};
use serde::{Deserialize, Serialize};

pub use crate::dof::{Params, LINEAR, MASS, N, QUADRATIC, RESTORING};

/// The adaptation law, by its FMU name (`adaptation_law`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Law {
    #[default]
    Gradient,
    Composite,
    Concurrent,
}

impl Law {
    pub const ALL: [Law; 3] = [Law::Gradient, Law::Composite, Law::Concurrent];

    pub fn name(self) -> &'static str {
        match self {
            Law::Gradient => "gradient",
            Law::Composite => "composite",
            Law::Concurrent => "concurrent",
        }
    }

    /// The law of an `adaptation_law` string; the error names the parameter.
    pub fn parse(s: &str) -> Result<Law, UnknownLaw> {
        Law::ALL.into_iter().find(|l| l.name() == s).ok_or_else(|| UnknownLaw(s.to_string()))
    }
}

/// A name that is none of the laws'.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter adaptation_law = `{0}` must be one of {names}", names = Law::ALL.map(|l| l.name()).join(", "))]
pub struct UnknownLaw(pub String);

/// Settings shared by the three DOFs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EstimationConfig {
    pub law: Law,
    /// Linear damping in every DOF, and W − B in heave.
    pub extended_regressor: bool,
    /// Keep every estimate within its bounds (`*_min`, `*_max`).
    pub projection: bool,
    /// T_f (s) of the regressor's low-pass filter; 0: no filter.
    pub filter_time_constant: f64,
    /// λ₀ (1/s) of the bounded-gain forgetting (composite).
    pub forgetting_rate: f64,
    /// Points of the history stack (concurrent).
    pub history_size: usize,
}

impl Default for EstimationConfig {
    fn default() -> Self {
        EstimationConfig {
            law: Law::Gradient,
            extended_regressor: false,
            projection: false,
            filter_time_constant: 1.0,
            forgetting_rate: 0.01,
            history_size: 20,
        }
    }
}

impl EstimationConfig {
    /// How many of p̂'s entries the DOF estimates; `restoring` for heave.
    pub fn estimated(&self, restoring: bool) -> usize {
        match (self.extended_regressor, restoring) {
            (false, _) => 2,
            (true, false) => 3,
            (true, true) => 4,
        }
    }
}

/// cos θ·cos φ, the restoring term's regressor in heave (of −(W−B)).
pub fn upright(phi: f64, theta: f64) -> f64 {
    libm::cos(theta) * libm::cos(phi)
}

/// What the autopilot knows of one DOF at a communication point t_k: the
/// measured velocity, its own command τ_k (held by the plant over the
/// step), cos θ·cos φ (heave; 0 in surge and yaw) and the step length.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub v: f64,
    pub tau: f64,
    pub upright: f64,
    pub h: f64,
}

/// The regressor of the step from `a` (at t_k) to `b` (at t_k + a.h), exact
/// by linearity: integrating the model over the step, with τ_k held,
///
///   m·(v_{k+1} − v_k)/h + d·⟨|v|v⟩ + d_l·⟨v⟩ − (W−B)·⟨cos θ cos φ⟩ = τ_k,
///
/// the means ⟨·⟩ over the step by the trapezoid rule (error O(h²) in the
/// mean). No acceleration is measured. Entries beyond `n` are 0.
pub fn regressor(a: &Sample, b: &Sample, n: usize) -> (Params, f64) {
    let full = [
        (b.v - a.v) / a.h,
        0.5 * (a.v.abs() * a.v + b.v.abs() * b.v),
        0.5 * (a.v + b.v),
        -0.5 * (a.upright + b.upright),
    ];
    (std::array::from_fn(|i| if i < n { full[i] } else { 0.0 }), a.tau)
}

/// One stable discrete low-pass, the same on every channel, so that the
/// filtered relation p·φ_f = y_f holds exactly as the unfiltered one:
/// x_f ← a·x_f + (1 − a)·x, a = exp(−h/T_f) (a = 0 without filter).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Filter {
    pub phi: Params,
    pub y: f64,
}

impl Filter {
    pub fn push(&mut self, phi: &Params, y: f64, h: f64, time_constant: f64) {
        let a = if time_constant > 0.0 { libm::exp(-h / time_constant) } else { 0.0 };
        for (f, x) in self.phi.iter_mut().zip(phi) {
            *f = a * *f + (1.0 - a) * x;
        }
        self.y = a * self.y + (1.0 - a) * y;
    }
}

pub fn dot(a: &Params, b: &Params) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// What a law's step reads: the configuration, the DOF's gains, the
/// command of t_k (s_k, Y_k), the filtered (φ_f, y_f) of the step that
/// ended at t_k if there is one, and the step's length h.
pub struct StepInput<'a> {
    pub cfg: &'a EstimationConfig,
    pub g: &'a DofGains,
    pub out: &'a DofOutput,
    pub data: Option<(Params, f64)>,
    pub h: f64,
}

/// The estimator of one DOF: the estimates and everything a law carries
/// from step to step (all in the FMU state).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Estimator {
    /// Estimated entries of `p` (2, 3 or 4); read through [`Estimator::n`].
    pub n: usize,
    /// p̂ = [m, d, d_l, W−B].
    pub p: Params,
    /// The sample of the previous communication point.
    pub prev: Option<Sample>,
    pub filter: Filter,
    /// The least-squares gain P (composite).
    pub gain: composite::Gain,
    /// The history stack (concurrent).
    pub stack: concurrent::Stack,
}

impl Estimator {
    pub fn new(g: &DofGains, cfg: &EstimationConfig, restoring: bool) -> Self {
        let n = cfg.estimated(restoring);
        let mut p = [0.0; N];
        p[..n].copy_from_slice(&g.p_hat0()[..n]);
        Estimator {
            n,
            p,
            prev: None,
            filter: Filter::default(),
            gain: composite::Gain::new(g.gamma, n),
            stack: concurrent::Stack::default(),
        }
    }

    /// The number of estimated entries, at most [`N`] whatever a restored
    /// FMU state holds.
    pub fn n(&self) -> usize {
        self.n.min(N)
    }

    /// Over [t_k, t_k + h]: the law's update with the command `out` of t_k
    /// (s_k, Y_k) and, for the laws that use it, the prediction error of the
    /// step that ended at t_k (`now` is the sample of t_k); then the
    /// projection.
    #[inline]
    pub fn step(&mut self, cfg: &EstimationConfig, g: &DofGains, out: &DofOutput, now: Sample) {
        let h = now.h;
        match cfg.law {
            Law::Gradient => {
                // p̂˙ = −Γ·Yᵀ·s (eq. 5), explicit Euler; no sample kept
                let n = self.n();
                for i in 0..n {
                    self.p[i] -= h * g.gamma * out.y[i] * out.s;
                }
                if cfg.projection {
                    projection::clamp(&mut self.p, &g.lower(), &g.upper(), n);
                }
                return;
            }
            Law::Composite => {
                let data = self.filtered(cfg, now);
                composite::step(self, StepInput { cfg, g, out, data, h });
            }
            Law::Concurrent => {
                let data = self.filtered(cfg, now);
                concurrent::step(self, StepInput { cfg, g, out, data, h });
            }
        }
        if cfg.projection {
            let (lo, hi, n) = (g.lower(), g.upper(), self.n());
            match cfg.law {
                Law::Composite => projection::metric(&mut self.p, &self.gain, &lo, &hi, n),
                _ => projection::clamp(&mut self.p, &lo, &hi, n),
            }
        }
        self.prev = Some(now);
    }

    /// The filtered regressor and τ of the step that ended at `now`, if a
    /// previous sample exists.
    fn filtered(&mut self, cfg: &EstimationConfig, now: Sample) -> Option<(Params, f64)> {
        let prev = self.prev?;
        let (phi, y) = regressor(&prev, &now, self.n());
        self.filter.push(&phi, y, prev.h, cfg.filter_time_constant);
        Some((self.filter.phi, self.filter.y))
    }

    /// The scale of each estimate, for the laws' relative measures: its
    /// initial value's magnitude, or 1 where that is 0.
    pub fn scale(g: &DofGains) -> Params {
        g.p_hat0().map(|x| if x != 0.0 && x.is_finite() { x.abs() } else { 1.0 })
    }
}

/// The symmetric eigenvalues of the leading n×n block of `m`, ascending.
pub fn eigenvalues(m: &[[f64; N]; N], n: usize) -> Vec<f64> {
    symmetric_eigen(m, n).into_iter().map(|(v, _)| v).collect()
}

/// The eigenvalues of the leading n×n block of `m` (symmetrized), ascending,
/// each with its unit eigenvector (entries beyond n are 0).
pub fn symmetric_eigen(m: &[[f64; N]; N], n: usize) -> Vec<(f64, Params)> {
    let n = n.min(N);
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| 0.5 * (m[i][j] + m[j][i]));
    let e = a.symmetric_eigen();
    let mut out: Vec<(f64, Params)> = (0..n)
        .map(|k| {
            let mut v = [0.0; N];
            for (i, x) in v.iter_mut().enumerate().take(n) {
                *x = e.eigenvectors[(i, k)];
            }
            (e.eigenvalues[k], v)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Solve the n×n system `a`·x = `b` (leading blocks) by LU; `None` if singular.
pub fn solve(a: &[[f64; N]; N], b: &Params, n: usize) -> Option<Params> {
    let n = n.min(N);
    let m = nalgebra::DMatrix::from_fn(n, n, |i, j| a[i][j]);
    let x = m.lu().solve(&nalgebra::DVector::from_fn(n, |i, _| b[i]))?;
    let mut out = [0.0; N];
    out[..n].copy_from_slice(x.as_slice());
    Some(out)
}
