//! The sensors of the vehicle: what each measures of the true state, when,
//! and with which error (docs/sensors.md).
//!
//! * pressure depth sensor: z;
//! * AHRS: φ, θ, ψ, and its rate gyros p, q, r (one sample each);
//! * DVL: u, v, w over the ground, with bottom lock within its altitude
//!   range (invalid outside);
//! * USBL: x, y, its error growing with the slant range from the
//!   transceiver.

use crate::noise::{Channel, ChannelSpec, Stream};
use crate::params::SensorsParams;
use crate::sampler::{Sampler, Timing};
use serde::{Deserialize, Serialize};

/// The true state, as the plant gives it: η = (x, y, z, φ, θ, ψ) NED and
/// ν = (u, v, w, p, q, r) body, over the ground.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Truth {
    pub eta: [f64; 6],
    pub nu: [f64; 6],
}

/// The most samples one sensor may take in one communication step (50 s
/// of the fastest rate allowed).
pub const MAX_SAMPLES_PER_STEP: f64 = 1e5;

/// A step too long for a sensor's rate: it would queue more samples than
/// memory should hold.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("a step of {h} s would take {samples:e} samples of the {sensor} at {rate} Hz, more than {MAX_SAMPLES_PER_STEP:e}: take shorter steps")]
pub struct TooManySamples {
    pub sensor: &'static str,
    pub samples: f64,
    pub rate: f64,
    pub h: f64,
}

/// The random stream of each sensor: one stream per sensor, so that
/// changing one sensor's rate leaves the others' numbers as they were.
const DEPTH: u64 = 1;
const AHRS: u64 = 2;
const DVL: u64 = 3;
const USBL: u64 = 4;

/// A sensor of `N` channels: its timing, its channels' specs (scaled) and
/// biases, its sampler, its random stream.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sensor<const N: usize> {
    pub timing: Timing,
    specs: Vec<ChannelSpec>,
    channels: Vec<Channel>,
    pub out: Sampler<N>,
    rng: Stream,
}

impl<const N: usize> Sensor<N> {
    fn new(timing: Timing, specs: [ChannelSpec; N], p: &SensorsParams, stream: u64) -> Self {
        let specs: Vec<ChannelSpec> = specs.iter().map(|s| scaled(s, p.noise_scale)).collect();
        let mut rng = Stream::new(p.seed as u32 as u64, stream);
        let channels = specs.iter().map(|s| Channel::start(s, p.noise, &mut rng)).collect();
        Sensor { timing, specs, channels, out: Sampler::default(), rng }
    }

    /// Take the samples due in [t, t + h) from `truth` (channel i with the
    /// white noise `extra(i)` added to its spec's), `lock`: whether the
    /// sensor can measure at all; then deliver those due by t + h.
    fn step(&mut self, truth: [f64; N], extra: impl Fn(usize) -> f64, lock: bool, noise: bool, when: (f64, f64, f64)) {
        let (t0, t, h) = when;
        let period = 1.0 / self.timing.rate;
        for (j, tj) in self.out.due(&self.timing, t0, t, h) {
            let lost = !lock || (noise && self.rng.chance(self.timing.dropout));
            let mut values = [0.0; N];
            for (i, v) in values.iter_mut().enumerate() {
                let spec = &self.specs[i];
                *v = self.channels[i].measure(spec, spec.white + extra(i), truth[i], period, noise, &mut self.rng);
            }
            self.out.take(&self.timing, j, tj, values, !lost);
        }
        self.out.deliver(t + h);
    }
}

/// `spec` with every σ times `k`.
fn scaled(spec: &ChannelSpec, k: f64) -> ChannelSpec {
    ChannelSpec { white: spec.white * k, bias0: spec.bias0 * k, bias_walk: spec.bias_walk * k, ..*spec }
}

/// An angle in (−π, π], as an AHRS reports its heading.
pub fn wrap(a: f64) -> f64 {
    use std::f64::consts::PI;
    let w = a - 2.0 * PI * libm::floor((a + PI) / (2.0 * PI));
    if w <= -PI {
        w + 2.0 * PI
    } else {
        w
    }
}

/// Every sensor of the vehicle.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sensors {
    pub params: SensorsParams,
    pub depth: Sensor<1>,
    /// φ, θ, ψ, p, q, r.
    pub ahrs: Sensor<6>,
    pub dvl: Sensor<3>,
    pub usbl: Sensor<2>,
    /// When the sensors were switched on (s): sample j of each is taken
    /// at t0 + j / rate.
    t0: f64,
}

impl Default for Sensors {
    fn default() -> Self {
        Sensors::new(SensorsParams::default(), 0.0)
    }
}

impl Sensors {
    /// Switched on at `t0`: each channel's turn-on bias drawn.
    pub fn new(p: SensorsParams, t0: f64) -> Sensors {
        let g = &p.grade;
        let (rp, hd, gy) = (g.roll_pitch, g.heading, g.gyro);
        Sensors {
            depth: Sensor::new(g.depth.0, [g.depth.1], &p, DEPTH),
            ahrs: Sensor::new(g.ahrs, [rp, rp, hd, gy, gy, gy], &p, AHRS),
            dvl: Sensor::new(g.dvl.0, [g.dvl.1; 3], &p, DVL),
            usbl: Sensor::new(g.usbl.0, [g.usbl.1; 2], &p, USBL),
            params: p,
            t0,
        }
    }

    /// The DVL's altitude above the seabed (m).
    pub fn altitude(&self, truth: &Truth) -> f64 {
        self.params.seabed_depth - truth.eta[2]
    }

    /// The USBL's slant range (m).
    pub fn slant_range(&self, truth: &Truth) -> f64 {
        let p = self.params.transceiver;
        let d = [truth.eta[0] - p[0], truth.eta[1] - p[1], truth.eta[2] - p[2]];
        libm::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2])
    }

    /// Sample `truth` (held since t) over [t, t + h), deliver what is due
    /// by t + h. A step that would take more than [`MAX_SAMPLES_PER_STEP`]
    /// samples of one sensor is refused, the state unchanged.
    pub fn step(&mut self, truth: &Truth, t: f64, h: f64) -> Result<(), TooManySamples> {
        let (g, k, noise) = (self.params.grade, self.params.noise_scale, self.params.noise);
        let when = (self.t0, t, h);
        let backlogs = [
            ("depth sensor", self.depth.out.backlog(&self.depth.timing, self.t0, t, h), self.depth.timing.rate),
            ("AHRS", self.ahrs.out.backlog(&self.ahrs.timing, self.t0, t, h), self.ahrs.timing.rate),
            ("DVL", self.dvl.out.backlog(&self.dvl.timing, self.t0, t, h), self.dvl.timing.rate),
            ("USBL", self.usbl.out.backlog(&self.usbl.timing, self.t0, t, h), self.usbl.timing.rate),
        ];
        if let Some(&(sensor, samples, rate)) = backlogs.iter().find(|b| b.1.is_nan() || b.1 > MAX_SAMPLES_PER_STEP) {
            return Err(TooManySamples { sensor, samples, rate, h });
        }
        let (e, v) = (truth.eta, truth.nu);
        self.depth.step([e[2]], |_| 0.0, true, noise, when);
        self.ahrs.step([e[3], e[4], e[5], v[3], v[4], v[5]], |_| 0.0, true, noise, when);
        self.ahrs.out.held[2] = wrap(self.ahrs.out.held[2]);
        let altitude = self.altitude(truth);
        let lock = (g.dvl_altitude.0..=g.dvl_altitude.1).contains(&altitude);
        let vel = [v[0], v[1], v[2]];
        self.dvl.step(vel, |i| g.dvl_fraction * k * vel[i].abs(), lock, noise, when);
        let across = g.usbl_fraction * k * self.slant_range(truth);
        self.usbl.step([e[0], e[1]], |_| across, true, noise, when);
        Ok(())
    }
}
