//! The vehicle's state and its fixed-step RK4 integration, and why a step
//! can be refused.

use crate::dynamics::nu_dot;
use crate::kinematics::eta_dot;
use crate::{PlantParams, Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// Why a step (or a derivative) could not be taken; the state is then
/// left as it was.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    /// θ reached ±90°, where T(Θ) is singular.
    #[error("pitch reached θ = {:.6}° (±90°), where the Euler-angle kinematics T(Θ) is singular", theta.to_degrees())]
    PitchSingular { theta: f64 },
    /// The state stopped being finite.
    #[error("the state is no longer finite (commands or parameters too large)")]
    NonFinite,
    /// H is not a finite positive number.
    #[error("step size {h} s must be finite and > 0")]
    BadStep { h: f64 },
    /// H would need more than [`MAX_SUBSTEPS`] RK4 steps of h_max.
    #[error(
        "step size {h} s would need more than {MAX_SUBSTEPS:e} RK4 steps of h_max = {h_max} s; take shorter steps"
    )]
    StepTooLong { h: f64, h_max: f64 },
}

/// The most RK4 steps one communication step may take (10 million: about a
/// second of computing); beyond, the step is refused rather than stalling
/// the master.
pub const MAX_SUBSTEPS: f64 = 1e7;

/// η and ν stacked: the 12 states RK4 integrates.
type State = nalgebra::SVector<f64, 12>;

/// The Gannet AUV: parameters and state (η, ν).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Plant {
    pub params: PlantParams,
    /// η = [x y z φ θ ψ], NED metres and radians (ψ is not wrapped).
    pub eta: Vector6,
    /// ν = [u v w p q r], body frame.
    pub nu: Vector6,
}

impl Default for Plant {
    fn default() -> Self {
        Plant::new(PlantParams::default())
    }
}

impl Plant {
    /// A plant at its initial state η₀, ν₀.
    pub fn new(params: PlantParams) -> Self {
        let (eta, nu) = (params.eta0, params.nu0);
        Plant { params, eta, nu }
    }

    /// Return to η₀, ν₀ of the current parameters.
    pub fn reset_state(&mut self) {
        self.eta = self.params.eta0;
        self.nu = self.params.nu0;
    }

    /// (η, ν) stacked: the 12 continuous states in Model Exchange order.
    pub fn state_vector(&self) -> [f64; 12] {
        let mut x = [0.0; 12];
        x[..6].copy_from_slice(self.eta.as_slice());
        x[6..].copy_from_slice(self.nu.as_slice());
        x
    }

    /// Take (η, ν) from a Model Exchange integrator (12 values).
    pub fn set_state_vector(&mut self, x: &[f64]) {
        self.eta = Vector6::from_column_slice(&x[..6]);
        self.nu = Vector6::from_column_slice(&x[6..12]);
    }

    /// ẋ = (η̇, ν̇) at the current state, with τ and the current held: the
    /// right-hand side that [`Plant::step`] integrates (kinematics eq. (2),
    /// dynamics eq. (1) of Appendix A), for a master's own solver.
    pub fn state_derivative(&self, tau: &Vector6, current_ned: &Vector3) -> Result<[f64; 12], StepError> {
        let x = State::from_column_slice(&self.state_vector());
        let dx = self.derivative(&x, tau, current_ned)?;
        let mut out = [0.0; 12];
        out.copy_from_slice(dx.as_slice());
        Ok(out)
    }

    fn derivative(&self, x: &State, tau: &Vector6, current: &Vector3) -> Result<State, StepError> {
        let eta: Vector6 = x.fixed_rows::<6>(0).into();
        let nu: Vector6 = x.fixed_rows::<6>(6).into();
        let deta = eta_dot(&eta, &nu).ok_or(StepError::PitchSingular { theta: eta[4] })?;
        let dnu = nu_dot(&self.params, &eta, &nu, tau, current);
        let mut dx = State::zeros();
        dx.fixed_rows_mut::<6>(0).copy_from(&deta);
        dx.fixed_rows_mut::<6>(6).copy_from(&dnu);
        Ok(dx)
    }

    /// Number of RK4 steps for a communication step `h`:
    /// ceil(H / h_max), with a 1e-9 relative allowance so that e.g.
    /// H = 0.07, h_max = 0.01 gives 7 steps and not 8 from round-off.
    pub fn substeps(&self, h: f64) -> usize {
        ((h / self.params.h_max) * (1.0 - 1e-9)).ceil().max(1.0) as usize
    }

    /// Advance by a communication step `h` with τ and the current held
    /// constant: classical RK4 with h_int = H / ceil(H / h_max). On error
    /// the state is unchanged.
    pub fn step(&mut self, h: f64, tau: &Vector6, current_ned: &Vector3) -> Result<(), StepError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(StepError::BadStep { h });
        }
        if h / self.params.h_max > MAX_SUBSTEPS {
            return Err(StepError::StepTooLong { h, h_max: self.params.h_max });
        }
        let n = self.substeps(h);
        let dt = h / n as f64;
        let mut x = State::zeros();
        x.fixed_rows_mut::<6>(0).copy_from(&self.eta);
        x.fixed_rows_mut::<6>(6).copy_from(&self.nu);
        for _ in 0..n {
            let k1 = self.derivative(&x, tau, current_ned)?;
            let k2 = self.derivative(&(x + k1 * (dt / 2.0)), tau, current_ned)?;
            let k3 = self.derivative(&(x + k2 * (dt / 2.0)), tau, current_ned)?;
            let k4 = self.derivative(&(x + k3 * dt), tau, current_ned)?;
            x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dt / 6.0);
            if !x.iter().all(|v| v.is_finite()) {
                return Err(StepError::NonFinite);
            }
            if !crate::kinematics::pitch_ok(x[4]) {
                return Err(StepError::PitchSingular { theta: x[4] });
            }
        }
        self.eta = x.fixed_rows::<6>(0).into();
        self.nu = x.fixed_rows::<6>(6).into();
        Ok(())
    }
}
