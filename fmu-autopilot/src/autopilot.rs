//! Guidance and the three adaptive controllers, sampled at the
//! communication points t_k (docs/model.md, "The autopilot").

use crate::control::{wrap, DofController, DofError, DofOutput};
use crate::guidance::{Guidance, Reference};
use crate::names::{DOF_ESTIMATES, ESTIMATES};
use crate::params::AutopilotParams;
use crate::{Vector3, Vector6};
use serde::{Deserialize, Serialize};

/// What the autopilot reads: η = [x y z φ θ ψ] and ν = [u v w p q r].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Measurement {
    pub eta: Vector6,
    pub nu: Vector6,
}

impl Measurement {
    pub fn position(&self) -> Vector3 {
        Vector3::new(self.eta[0], self.eta[1], self.eta[2])
    }
}

/// The autopilot's answer at t_k: τ_X, τ_Z, τ_N with the reference and, per
/// DOF (surge, heave, yaw), s and Y for the adaptation step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Command {
    pub t: f64,
    pub reference: Reference,
    pub surge: DofOutput,
    pub heave: DofOutput,
    pub yaw: DofOutput,
}

impl Command {
    /// τ = [X, Z, N]; τ_Y = τ_K = τ_M = 0.
    pub fn tau(&self) -> [f64; 3] {
        [self.surge.tau, self.heave.tau, self.yaw.tau]
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    pub params: AutopilotParams,
    /// `None` until the first command, which starts the mission at its time
    /// with the measured heading ψ(0).
    pub guidance: Option<Guidance>,
    pub surge: DofController,
    pub heave: DofController,
    pub yaw: DofController,
    /// The guidance keeps following ψ(0) and t_0 of the latest command until
    /// the first step is taken.
    pub started: bool,
}

impl Autopilot {
    /// A fresh autopilot; `params` must have passed `validate`.
    pub fn new(params: AutopilotParams) -> Self {
        Autopilot {
            surge: DofController::new(params.surge, &params.estimation, false),
            heave: DofController::new(params.heave, &params.estimation, true),
            yaw: DofController::new(params.yaw, &params.estimation, false),
            params,
            guidance: None,
            started: false,
        }
    }

    /// At a communication point t_k: the switching rule, the reference at
    /// t_k, then τ_k (eq. 4). `events` receives way-point switches.
    pub fn command(&mut self, t: f64, m: &Measurement, events: &mut Vec<String>) -> Command {
        let pos = m.position();
        let psi = m.eta[5];
        if !self.started || self.guidance.is_none() {
            let c = &self.params;
            self.guidance = Some(Guidance::new(c.guidance, c.waypoints.clone(), t, psi));
        }
        let guidance = self.guidance.as_mut().expect("set above");
        if let Some(e) = guidance.update(t, &pos) {
            events.push(e);
        }
        let r = guidance.reference(t, &pos);
        let (s, c) = libm::sincos(psi);
        let along = |v: &Vector3| c * v.x + s * v.y;
        let limit = self.params.actuator_limits;
        let surge = self.surge.command(
            DofError { e1: along(&(pos - r.pos)), v: m.nu[0], v_d: along(&r.vel), a_d: along(&r.acc), upright: 0.0 },
            limit,
        );
        // cos θ·cos φ, only the extended regressor's heave uses it (0 otherwise)
        let upright = if self.params.estimation.extended_regressor {
            crate::estimation::upright(m.eta[3], m.eta[4])
        } else {
            0.0
        };
        let heave = self
            .heave
            .command(DofError { e1: pos.z - r.pos.z, v: m.nu[2], v_d: r.vel.z, a_d: r.acc.z, upright }, limit);
        let yaw =
            self.yaw.command(DofError { e1: wrap(psi - r.psi), v: m.nu[5], v_d: r.r, a_d: r.dr, upright: 0.0 }, limit);
        Command { t, reference: r, surge, heave, yaw }
    }

    /// Over [t_k, t_k + h]: each DOF's law with s_k, Y_k of `cmd` (for the
    /// paper's, p̂ += h·(−Γ·Yᵀ·s), eq. 5, explicit Euler) and the samples of
    /// t_{k−1} and t_k.
    pub fn step(&mut self, cmd: &Command, h: f64) {
        let cfg = &self.params.estimation;
        self.surge.adapt(&cmd.surge, cfg, h);
        self.heave.adapt(&cmd.heave, cfg, h);
        self.yaw.adapt(&cmd.yaw, cfg, h);
        self.started = true;
    }

    pub fn mission_complete(&self) -> bool {
        self.guidance.as_ref().is_some_and(|g| g.complete)
    }

    /// Index of the way-point being approached (1 at the start).
    pub fn waypoint_index(&self) -> usize {
        self.guidance.as_ref().map_or(1, Guidance::target_index)
    }

    /// The estimates in the order of `fmu::ESTIMATES`: [m_x d_x m_z d_z m_N
    /// d_N d_lin_x d_lin_z d_lin_N W−B] (0 where the regressor leaves a
    /// term out).
    pub fn estimates(&self) -> [f64; ESTIMATES.len()] {
        let mut out = [0.0; ESTIMATES.len()];
        for (dof, c) in [&self.surge, &self.heave, &self.yaw].into_iter().enumerate() {
            for (entry, at) in DOF_ESTIMATES[dof].iter().enumerate() {
                if let Some(at) = at {
                    out[*at] = c.est.p[entry];
                }
            }
        }
        out
    }
}
