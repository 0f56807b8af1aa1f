//! Way-point guidance (paper section III, eq. 6–7, made precise by
//! docs/model.md, "Guidance"): each segment turns, then translates along an LSPB; a
//! line-of-sight term corrects the heading; a segment ends when its
//! reference has arrived and the vehicle is inside the acceptance sphere.

use crate::control::wrap;
use crate::lspb::Lspb;
use crate::params::GuidanceParams;
use crate::Vector3;
use serde::{Deserialize, Serialize};

/// Segments shorter than this horizontally have no turn and no course of
/// their own (purely vertical legs keep the previous course).
pub const MIN_HORIZONTAL_LEG: f64 = 0.1;

/// The reference at one instant: position, velocity, acceleration (NED) and
/// heading, yaw rate and yaw acceleration.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Reference {
    pub pos: Vector3,
    pub vel: Vector3,
    pub acc: Vector3,
    pub psi: f64,
    pub r: f64,
    pub dr: f64,
}

/// One leg from way-point `index` to `index + 1`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Segment {
    pub index: usize,
    pub t_start: f64,
    pub from: Vector3,
    pub to: Vector3,
    /// Heading at the start: the previous segment's course (ψ(0) first).
    pub psi0: f64,
    /// This segment's course χ, as ψ0 + wrap(χ − ψ0) so that it continues ψ0.
    pub course: f64,
    /// Unit horizontal track direction, `None` for a vertical leg.
    pub track: Option<[f64; 2]>,
    pub turn: Lspb,
    pub turn_sign: f64,
    pub translate: Lspb,
}

impl Segment {
    fn new(index: usize, from: Vector3, to: Vector3, psi0: f64, t_start: f64, p: &GuidanceParams) -> Self {
        let d = to - from;
        let horizontal = (d.x * d.x + d.y * d.y).sqrt();
        let (track, delta) = if horizontal > MIN_HORIZONTAL_LEG {
            let chi = libm::atan2(d.y, d.x);
            (Some([d.x / horizontal, d.y / horizontal]), wrap(chi - psi0))
        } else {
            (None, 0.0)
        };
        Segment {
            index,
            t_start,
            from,
            to,
            psi0,
            course: psi0 + delta,
            track,
            turn: Lspb::new(delta.abs(), p.turn_rate, p.turn_accel),
            turn_sign: if delta < 0.0 { -1.0 } else { 1.0 },
            translate: Lspb::new(d.norm(), p.speed, p.accel),
        }
    }

    /// Duration of both phases.
    pub fn duration(&self) -> f64 {
        self.turn.t_final + self.translate.t_final
    }

    /// Cross-track error e_ct = (p − P_i)·n, n = (−t_y, t_x): > 0 starboard.
    pub fn cross_track(&self, pos: &Vector3) -> f64 {
        match self.track {
            Some([tx, ty]) => (pos.x - self.from.x) * -ty + (pos.y - self.from.y) * tx,
            None => 0.0,
        }
    }

    pub fn reference(&self, t: f64, pos: &Vector3, lookahead: f64) -> Reference {
        let tau = t - self.t_start;
        if tau < self.turn.t_final {
            let k = self.turn.at(tau);
            return Reference {
                pos: self.from,
                vel: Vector3::zeros(),
                acc: Vector3::zeros(),
                psi: self.psi0 + self.turn_sign * k.s,
                r: self.turn_sign * k.ds,
                dr: self.turn_sign * k.dds,
            };
        }
        let k = self.translate.at(tau - self.turn.t_final);
        let length = self.translate.length;
        let dir = if length > 0.0 { (self.to - self.from) / length } else { Vector3::zeros() };
        let psi = match self.track {
            Some(_) => self.course + libm::atan2(-self.cross_track(pos), lookahead),
            None => self.course,
        };
        Reference { pos: self.from + dir * k.s, vel: dir * k.ds, acc: dir * k.dds, psi, r: 0.0, dr: 0.0 }
    }
}

/// The guidance state: the way-points, the current segment, completion.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Guidance {
    pub params: GuidanceParams,
    pub waypoints: Vec<Vector3>,
    pub segment: Segment,
    pub complete: bool,
}

impl Guidance {
    /// Start the first segment at `t0` with the vehicle's heading `psi_initial`.
    pub fn new(params: GuidanceParams, waypoints: Vec<Vector3>, t0: f64, psi_initial: f64) -> Self {
        let segment = Segment::new(0, waypoints[0], waypoints[1], psi_initial, t0, &params);
        Guidance { params, waypoints, segment, complete: false }
    }

    /// Index (0-based) of the way-point being approached; the last one once
    /// the mission is complete.
    pub fn target_index(&self) -> usize {
        self.segment.index + 1
    }

    pub fn target(&self) -> Vector3 {
        self.waypoints[self.target_index()]
    }

    /// Has the reference of the current segment arrived at its end?
    pub fn arrived(&self, t: f64) -> bool {
        t - self.segment.t_start >= self.segment.duration()
    }

    /// The switching rule, at a communication point before the reference
    /// is computed: the segment ends when its reference has arrived and the
    /// vehicle is inside the acceptance sphere around its target. Returns a
    /// description of the switch, if one happened.
    pub fn update(&mut self, t: f64, pos: &Vector3) -> Option<String> {
        if self.complete || !self.arrived(t) {
            return None;
        }
        let distance = (pos - self.target()).norm();
        if distance > self.params.acceptance_radius {
            return None;
        }
        let reached = self.target_index();
        if reached + 1 == self.waypoints.len() {
            self.complete = true;
            return Some(format!("way-point {reached} reached at t = {t} s ({distance:.3} m): mission complete"));
        }
        let next = Segment::new(
            reached,
            self.waypoints[reached],
            self.waypoints[reached + 1],
            self.segment.course,
            t,
            &self.params,
        );
        self.segment = next;
        Some(format!(
            "way-point {reached} reached at t = {t} s ({distance:.3} m); heading for way-point {}",
            reached + 1
        ))
    }

    /// The reference at `t` for a vehicle at `pos`. After the last way-point
    /// the reference holds it, with the last course.
    pub fn reference(&self, t: f64, pos: &Vector3) -> Reference {
        if self.complete {
            return Reference {
                pos: self.segment.to,
                vel: Vector3::zeros(),
                acc: Vector3::zeros(),
                psi: self.segment.course,
                r: 0.0,
                dr: 0.0,
            };
        }
        self.segment.reference(t, pos, self.params.lookahead)
    }
}
