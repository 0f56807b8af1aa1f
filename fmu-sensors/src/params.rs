//! The sensors' parameters (the grade, the seabed, the transceiver, the
//! seed) and their check before the run: each error names the FMU
//! parameter at fault and its value.

use crate::grade::Grade;
use crate::noise::ChannelSpec;
use crate::sampler::Timing;
use serde::{Deserialize, Serialize};

/// What the sensors are given: the grade, the seabed, the transceiver,
/// the seed, and whether they err at all.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorsParams {
    pub grade: Grade,
    /// Every σ (white, turn-on, walk, and the DVL's and USBL's fractions)
    /// multiplied by this: the grade scaled.
    pub noise_scale: f64,
    /// Depth of the seabed below the surface (m): the DVL's altitude is
    /// `seabed_depth − z`.
    pub seabed_depth: f64,
    /// The USBL transceiver (NED, m).
    pub transceiver: [f64; 3],
    /// false: every output is the true value at its sample time (no
    /// noise, bias, quantization or random dropout; the timing and the
    /// DVL's bottom lock stay).
    pub noise: bool,
    pub seed: i32,
}

impl Default for SensorsParams {
    fn default() -> Self {
        SensorsParams {
            grade: Grade::default(),
            noise_scale: 1.0,
            seabed_depth: 30.0,
            transceiver: [0.0, 0.0, 0.0],
            noise: true,
            seed: 1,
        }
    }
}

/// A parameter the sensors cannot use: its name as the FMU names it
/// (`dvl_rate`, `usbl_noise`, ...), its value, the rule it breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter {name} = {value} {rule}")]
pub struct ParamError {
    pub name: String,
    pub value: f64,
    pub rule: String,
}

/// `value` finite and `ok`, or else the error "parameter `name` = `value`
/// must be `rule`".
fn check(name: &str, value: f64, ok: bool, rule: &str) -> Result<(), ParamError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(ParamError { name: name.to_string(), value, rule: format!("must be {rule}") })
    }
}

/// The fastest sample rate (Hz) and the longest latency (s) a sensor may
/// have: beyond every vehicle sensor's (an AHRS's inertial data reach
/// 2 kHz, an acoustic fix over 3 km takes 2 s), and what keeps a step's
/// samples and the samples on their way bounded.
pub const MAX_RATE: f64 = 2000.0;
pub const MAX_LATENCY: f64 = 10.0;

fn timing(sensor: &str, t: &Timing) -> Result<(), ParamError> {
    let rate_ok = t.rate > 0.0 && t.rate <= MAX_RATE;
    check(&format!("{sensor}_rate"), t.rate, rate_ok, "positive and at most 2000 (Hz)")?;
    let latency_ok = (0.0..=MAX_LATENCY).contains(&t.latency);
    check(&format!("{sensor}_latency"), t.latency, latency_ok, "0 or more and at most 10 (s)")?;
    check(&format!("{sensor}_dropout"), t.dropout, (0.0..=1.0).contains(&t.dropout), "a probability in [0, 1]")
}

fn channel(prefix: &str, c: &ChannelSpec) -> Result<(), ParamError> {
    for (what, v) in [("noise", c.white), ("bias0", c.bias0), ("bias_walk", c.bias_walk), ("resolution", c.resolution)]
    {
        check(&format!("{prefix}_{what}"), v, v >= 0.0, "0 or more")?;
    }
    Ok(())
}

impl SensorsParams {
    /// Every rate positive, latencies and σ's not negative, probabilities
    /// within [0, 1], the DVL's altitude range not empty.
    pub fn validate(&self) -> Result<(), ParamError> {
        let g = &self.grade;
        timing("depth", &g.depth.0)?;
        channel("depth", &g.depth.1)?;
        timing("ahrs", &g.ahrs)?;
        channel("roll_pitch", &g.roll_pitch)?;
        channel("heading", &g.heading)?;
        channel("gyro", &g.gyro)?;
        timing("dvl", &g.dvl.0)?;
        channel("dvl", &g.dvl.1)?;
        check("dvl_noise_fraction", g.dvl_fraction, g.dvl_fraction >= 0.0, "0 or more")?;
        let (lo, hi) = g.dvl_altitude;
        check("dvl_altitude_min", lo, lo >= 0.0, "0 or more (m)")?;
        check("dvl_altitude_max", hi, hi > lo, "above dvl_altitude_min (m)")?;
        timing("usbl", &g.usbl.0)?;
        channel("usbl", &g.usbl.1)?;
        check("usbl_noise_fraction", g.usbl_fraction, g.usbl_fraction >= 0.0, "0 or more")?;
        check("noise_scale", self.noise_scale, self.noise_scale >= 0.0, "0 or more")?;
        check("seabed_depth", self.seabed_depth, true, "finite (m)")?;
        for (name, v) in ["transceiver_x", "transceiver_y", "transceiver_z"].iter().zip(self.transceiver) {
            check(name, v, true, "finite (m)")?;
        }
        Ok(())
    }
}
