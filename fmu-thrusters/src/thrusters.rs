//! The thrusters' state: the thrust each delivers. Over a communication
//! step [t, t + h] the commanded τ and the healths are held; the allocated
//! thrusts T_c are reached with the first-order response
//! Ṫ = (T_c − T) / T_thrust, integrated exactly:
//! T(t + h) = T_c + (T(t) − T_c) e^(−h / T_thrust).
//! A failed thruster (health 0) gives 0 N at once; a thruster whose health
//! drops is held within its new limit at once. A health outside [0, 1] is
//! refused.

use crate::allocation::allocate;
use crate::names::HEALTH_INPUTS;
use crate::{Configuration, ThrustersParams, Vector6, N};
use serde::{Deserialize, Serialize};

/// A health input outside [0, 1], named as the FMU names it (`health_3`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("input {name} = {value} is outside [0, 1]")]
pub struct HealthOutOfRange {
    pub name: &'static str,
    /// The thruster, from 1.
    pub k: usize,
    pub value: f64,
}

#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Thrusters {
    pub params: ThrustersParams,
    /// The configuration matrix of `params`, set by [`Thrusters::reset`].
    pub b: Configuration,
    /// The thrust each thruster delivers (N).
    pub thrust: [f64; N],
}

impl Thrusters {
    pub fn new(params: ThrustersParams) -> Self {
        let mut t = Thrusters { params, ..Default::default() };
        t.reset();
        t
    }

    /// At rest: no thrust, B from the parameters.
    pub fn reset(&mut self) {
        self.b = self.params.configuration();
        self.thrust = [0.0; N];
    }

    /// Each thruster's limit at these healths (N).
    pub fn limits(&self, health: &[f64; N]) -> [f64; N] {
        std::array::from_fn(|i| health[i] * self.params.t_max[i])
    }

    /// The thrusts that deliver `tau_cmd` at these healths.
    pub fn allocate(&self, tau_cmd: &Vector6, health: &[f64; N]) -> [f64; N] {
        allocate(&self.b, tau_cmd, &self.limits(health), &self.params.weight)
    }

    /// The generalized force of the thrusts delivered now.
    pub fn tau(&self) -> Vector6 {
        self.b * nalgebra::SVector::<f64, N>::from(self.thrust)
    }

    /// Advance over a step of `h` seconds with `tau_cmd` and `health` held.
    pub fn step(&mut self, h: f64, tau_cmd: &Vector6, health: &[f64; N]) -> Result<(), HealthOutOfRange> {
        check_health(health)?;
        let target = self.allocate(tau_cmd, health);
        let decay = (-h / self.params.time_constant).exp();
        let limits = self.limits(health);
        for i in 0..N {
            let t = target[i] + (self.thrust[i] - target[i]) * decay;
            self.thrust[i] = held(t, limits[i]);
        }
        Ok(())
    }

    /// A change of health takes effect at once: a failed thruster stops, a
    /// weakened one is held within its new limit.
    pub fn apply_health(&mut self, health: &[f64; N]) {
        let limits = self.limits(health);
        for (thrust, limit) in self.thrust.iter_mut().zip(limits) {
            *thrust = held(*thrust, limit);
        }
    }
}

/// `t` within ±`limit`; exactly 0 N for a failed thruster (limit 0).
fn held(t: f64, limit: f64) -> f64 {
    if limit > 0.0 {
        t.clamp(-limit, limit)
    } else {
        0.0
    }
}

/// Healths are fractions of full thrust: within [0, 1].
pub fn check_health(health: &[f64; N]) -> Result<(), HealthOutOfRange> {
    match health.iter().position(|h| !(0.0..=1.0).contains(h)) {
        Some(i) => Err(HealthOutOfRange { name: HEALTH_INPUTS[i], k: i + 1, value: health[i] }),
        None => Ok(()),
    }
}
