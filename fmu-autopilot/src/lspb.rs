//! LSPB: linear segment with parabolic blends (Spong and Vidyasagar; paper
//! eq. 7), from 0 to L with cruise speed V and acceleration A.

use serde::{Deserialize, Serialize};

/// A rest-to-rest profile s(t) on [0, t_f].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Lspb {
    /// Distance L ≥ 0.
    pub length: f64,
    /// Cruise speed actually reached (V, or A·t_m in the triangle case).
    pub cruise: f64,
    pub accel: f64,
    /// Blend time t_m.
    pub t_blend: f64,
    /// Duration t_f.
    pub t_final: f64,
}

/// s, ṡ, s̈ at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    pub s: f64,
    pub ds: f64,
    pub dds: f64,
}

impl Lspb {
    /// t_m = V/A, t_f = L/V + t_m; where A·t_m² > L the cruise speed is never
    /// reached and the profile is a triangle with t_m = √(L/A), V = A·t_m.
    /// `speed` and `accel` must be > 0 (checked by `AutopilotParams::validate`).
    pub fn new(length: f64, speed: f64, accel: f64) -> Self {
        let length = length.max(0.0);
        let t_m = speed / accel;
        if accel * t_m * t_m > length {
            let t_m = (length / accel).sqrt();
            Lspb { length, cruise: accel * t_m, accel, t_blend: t_m, t_final: 2.0 * t_m }
        } else {
            Lspb { length, cruise: speed, accel, t_blend: t_m, t_final: length / speed + t_m }
        }
    }

    pub fn is_triangle(&self) -> bool {
        2.0 * self.t_blend >= self.t_final
    }

    /// s(t), ṡ(t), s̈(t), right-continuous: at a blend boundary (and at
    /// t = 0) it gives the values that hold over the time that follows, which
    /// is what a controller sampled at that instant must feed forward. Held
    /// at 0 before the start and at L from t_f on.
    pub fn at(&self, t: f64) -> ProfilePoint {
        let (a, v, tm, tf, l) = (self.accel, self.cruise, self.t_blend, self.t_final, self.length);
        if t < 0.0 || tf == 0.0 {
            ProfilePoint { s: if t < 0.0 { 0.0 } else { l }, ds: 0.0, dds: 0.0 }
        } else if t < tm {
            ProfilePoint { s: 0.5 * a * t * t, ds: a * t, dds: a }
        } else if t < tf - tm {
            ProfilePoint { s: 0.5 * a * tm * tm + v * (t - tm), ds: v, dds: 0.0 }
        } else if t < tf {
            let r = tf - t;
            ProfilePoint { s: l - 0.5 * a * r * r, ds: a * r, dds: -a }
        } else {
            ProfilePoint { s: l, ds: 0.0, dds: 0.0 }
        }
    }
}
