//! The navigation on the sensors' outputs: each new sample (its count
//! changed) and valid one updates the filter, against the estimate of the
//! time it was taken (its `*_time`): a USBL fix half a second old is
//! compared with where the filter had the vehicle then, and the correction
//! applied now (docs/sensors.md, "Latency": to first order, as the state
//! moved on by the kinematics alone since). Between communication points
//! the filter predicts with the last measured rates.

use crate::filter::{rows, Covariance, Ekf, PitchSingular, State};
use crate::filter::{AHRS_BIAS, ATTITUDE, DEPTH_BIAS, GYRO_BIAS, POSITION, VELOCITY};
use crate::params::NavigationParams;
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// The most communication points the history keeps: 2 s at 1 kHz.
pub const MAX_PAST: usize = 2000;

/// The sensors, in the order of their counts (`fmu_sensors::names::SENSORS`).
pub const DEPTH: usize = 0;
pub const AHRS: usize = 1;
pub const DVL: usize = 2;
pub const USBL: usize = 3;

/// What the navigation reads: the sensors' outputs. Each sensor's samples
/// count as valid until an input says otherwise (a master that feeds
/// values and counts alone gets every sample used).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    pub z: f64,
    /// φ, θ, ψ from the AHRS.
    pub attitude: [f64; 3],
    /// p, q, r from its gyros.
    pub rates: [f64; 3],
    /// u, v, w from the DVL.
    pub velocity: [f64; 3],
    /// x, y from the USBL.
    pub position: [f64; 2],
    /// Per sensor: samples delivered, whether the last was valid, when it
    /// was taken.
    pub count: [i32; 4],
    pub valid: [bool; 4],
    pub time: [f64; 4],
}

impl Default for Measured {
    fn default() -> Self {
        Measured {
            z: 0.0,
            attitude: [0.0; 3],
            rates: [0.0; 3],
            velocity: [0.0; 3],
            position: [0.0; 2],
            count: [0; 4],
            valid: [true; 4],
            time: [0.0; 4],
        }
    }
}

/// The smallest variance a measurement is given (so that noise-free
/// sensors, `noise_scale = 0`, keep the innovation's covariance invertible).
const MIN_VARIANCE: f64 = 1e-12;

/// An angle in [−π, π).
fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    a - 2.0 * PI * libm::floor((a + PI) / (2.0 * PI))
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Navigation {
    pub params: NavigationParams,
    pub ekf: Ekf,
    /// The rates the prediction uses: the last valid gyro sample.
    pub omega: [f64; 3],
    /// The count of each sensor at the last update.
    last: [i32; 4],
    /// (t, x̂(t)) at each communication point of the last `history` seconds.
    past: VecDeque<(f64, State)>,
    /// Measurements used, per sensor.
    pub used: [u64; 4],
}

impl Default for Navigation {
    fn default() -> Self {
        Navigation::new(NavigationParams::default())
    }
}

impl Navigation {
    pub fn new(params: NavigationParams) -> Navigation {
        let (g, k, i) = (&params.grade, params.noise_scale, &params.initial);
        let mut p0 = State::zeros();
        let mut set = |at: usize, n: usize, sigma: f64| (at..at + n).for_each(|j| p0[j] = sigma * sigma);
        set(POSITION, 3, i.position);
        set(VELOCITY, 3, i.velocity);
        set(ATTITUDE, 2, i.roll_pitch);
        set(ATTITUDE + 2, 1, i.heading);
        set(GYRO_BIAS, 3, k * g.gyro.bias0);
        set(AHRS_BIAS, 2, k * g.roll_pitch.bias0);
        set(AHRS_BIAS + 2, 1, k * g.heading.bias0);
        set(DEPTH_BIAS, 1, k * g.depth.1.bias0);
        let mut x0 = State::zeros();
        x0.fixed_rows_mut::<3>(POSITION).copy_from_slice(&params.start[..3]);
        x0[ATTITUDE + 2] = params.start[3];
        let ekf = Ekf { x: x0, p: Covariance::from_diagonal(&p0) };
        Navigation { params, ekf, omega: [0.0; 3], last: [0; 4], past: VecDeque::new(), used: [0; 4] }
    }

    /// The process noise's variance over a step h, per state.
    fn process_noise(&self, h: f64) -> State {
        let (g, k) = (&self.params.grade, self.params.noise_scale);
        let mut q = State::zeros();
        let mut set = |at: usize, n: usize, var: f64| (at..at + n).for_each(|j| q[j] = var * h);
        set(VELOCITY, 3, self.params.velocity_walk.powi(2));
        // the gyro's white noise integrates into the angles: its density
        // squared, σ²/f, per second
        set(ATTITUDE, 3, (k * g.gyro.white).powi(2) / g.ahrs.rate);
        set(GYRO_BIAS, 3, (k * g.gyro.bias_walk).powi(2));
        set(AHRS_BIAS, 2, (k * g.roll_pitch.bias_walk).powi(2));
        set(AHRS_BIAS + 2, 1, (k * g.heading.bias_walk).powi(2));
        set(DEPTH_BIAS, 1, (k * g.depth.1.bias_walk).powi(2));
        q
    }

    /// The estimate at time `t_s` (the latest kept at or before it; the
    /// current one if none is older).
    fn at(&self, t_s: f64) -> State {
        self.past.iter().rev().find(|(t, _)| *t <= t_s + 1e-9).map_or(self.ekf.x, |(_, x)| *x)
    }

    /// Use every new sample of `m`.
    pub fn update(&mut self, m: &Measured) {
        for s in [AHRS, DEPTH, DVL, USBL] {
            if m.count[s] == self.last[s] {
                continue;
            }
            self.last[s] = m.count[s];
            if !m.valid[s] {
                continue;
            }
            let then = self.at(m.time[s]);
            let used = match s {
                AHRS => self.ahrs(m, &then),
                DEPTH => self.depth(m, &then),
                DVL => self.dvl(m, &then),
                _ => self.usbl(m, &then),
            };
            self.used[s] += used as u64;
        }
    }

    fn ahrs(&mut self, m: &Measured, then: &State) -> bool {
        let (g, k) = (self.params.grade, self.params.noise_scale);
        self.omega = m.rates;
        let h = rows([&[ATTITUDE, AHRS_BIAS], &[ATTITUDE + 1, AHRS_BIAS + 1], &[ATTITUDE + 2, AHRS_BIAS + 2]]);
        let predicted = h * then;
        let mut nu = SVector::<f64, 3>::from_fn(|i, _| m.attitude[i] - predicted[i]);
        nu[2] = wrap(nu[2]);
        let var = |s: f64| (k * s).powi(2).max(MIN_VARIANCE);
        let r = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::new(
            var(g.roll_pitch.white),
            var(g.roll_pitch.white),
            var(g.heading.white),
        ));
        self.ekf.update(&h, &nu, &r)
    }

    fn depth(&mut self, m: &Measured, then: &State) -> bool {
        let (spec, k) = (self.params.grade.depth.1, self.params.noise_scale);
        let h = rows([&[POSITION + 2, DEPTH_BIAS]]);
        let nu = SVector::<f64, 1>::new(m.z - (h * then)[0]);
        let var = ((k * spec.white).powi(2) + spec.resolution.powi(2) / 12.0).max(MIN_VARIANCE);
        self.ekf.update(&h, &nu, &SMatrix::<f64, 1, 1>::new(var))
    }

    fn dvl(&mut self, m: &Measured, then: &State) -> bool {
        let (g, k) = (self.params.grade, self.params.noise_scale);
        let h = rows([&[VELOCITY], &[VELOCITY + 1], &[VELOCITY + 2]]);
        let predicted = h * then;
        let nu = SVector::<f64, 3>::from_fn(|i, _| m.velocity[i] - predicted[i]);
        let sigma = |i: usize| k * (g.dvl.1.white + g.dvl_fraction * predicted[i].abs());
        let var = |i: usize| (sigma(i).powi(2) + g.dvl.1.resolution.powi(2) / 12.0).max(MIN_VARIANCE);
        let r = SMatrix::<f64, 3, 3>::from_diagonal(&SVector::<f64, 3>::from_fn(|i, _| var(i)));
        self.ekf.update(&h, &nu, &r)
    }

    fn usbl(&mut self, m: &Measured, then: &State) -> bool {
        let (g, k, c) = (self.params.grade, self.params.noise_scale, self.params.transceiver);
        let h = rows([&[POSITION], &[POSITION + 1]]);
        let predicted = h * then;
        let nu = SVector::<f64, 2>::from_fn(|i, _| m.position[i] - predicted[i]);
        // the slant range of the fix itself (its depth the estimate's): the
        // estimate may still be far off, and its range with it
        let fix = [m.position[0], m.position[1], then[POSITION + 2]];
        let range = libm::sqrt((0..3).map(|i| (fix[i] - c[i]).powi(2)).sum());
        let var = (k * (g.usbl.1.white + g.usbl_fraction * range)).powi(2).max(MIN_VARIANCE);
        self.ekf.update(&h, &nu, &SMatrix::<f64, 2, 2>::from_diagonal_element(var))
    }

    /// From t to t + h: keep x̂(t), then predict with the last rates.
    pub fn predict(&mut self, t: f64, h: f64) -> Result<(), PitchSingular> {
        self.past.push_back((t, self.ekf.x));
        // the last `history` seconds, and never more than MAX_PAST points
        // (a master stepping by microseconds would otherwise grow it, and
        // every saved FMU state with it)
        while self.past.front().is_some_and(|(old, _)| *old < t - self.params.history) || self.past.len() > MAX_PAST {
            self.past.pop_front();
        }
        let q = self.process_noise(h);
        self.ekf.predict(&self.omega, h, &q)
    }

    /// The estimated η = (x, y, z, φ, θ, ψ) and ν = (u, v, w, p, q, r), the
    /// rates being the measured ones less the estimated gyro biases.
    pub fn eta_nu(&self) -> ([f64; 6], [f64; 6]) {
        let x = &self.ekf.x;
        let eta = std::array::from_fn(|i| if i < 3 { x[POSITION + i] } else { x[ATTITUDE + i - 3] });
        let nu =
            std::array::from_fn(|i| if i < 3 { x[VELOCITY + i] } else { self.omega[i - 3] - x[GYRO_BIAS + i - 3] });
        (eta, nu)
    }

    /// The standard deviation of state `i` (`crate::filter`'s indices).
    pub fn sigma(&self, i: usize) -> f64 {
        self.ekf.sigma(i)
    }

    /// √(σ_x² + σ_y² + σ_z²): the position's uncertainty (m).
    pub fn position_sigma(&self) -> f64 {
        libm::sqrt((0..3).map(|i| self.ekf.p[(POSITION + i, POSITION + i)].max(0.0)).sum())
    }
}
