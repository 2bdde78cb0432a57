//! The RM1.2 reference model of one robot (AutoMoDe's "DAO"): the stored raw readings and their
//! pre-processing into the proximity, light, ground, neighbour-count and attraction readings that
//! the behaviours and conditions use.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::robot_api::{RabPacket, SENSOR_ANGLES};

mod ground;
mod rab_buffer;

pub use ground::GroundHistory;
pub use rab_buffer::{RAB_TIME_TO_LIVE, RabBuffer, RabEntry};

/// Maximum wheel speed of the reference model, cm/s. Every behaviour scales its output to it.
pub const MAX_SPEED_CM_S: f64 = 12.0;

/// Number of past steps of ground readings kept for the majority rule.
pub const GROUND_HISTORY_STEPS: usize = 5;

/// A raw ground sample strictly below this is black. The reference stores the threshold in single
/// precision, so its exact value is `0.03f32` widened to f64.
pub const GROUND_BLACK_SAMPLE: f64 = 0.03_f32 as f64;

/// A raw ground sample strictly above this (and not black) is white; `0.85f32` widened, as above.
pub const GROUND_WHITE_SAMPLE: f64 = 0.85_f32 as f64;

/// Black (or white) needs strictly more than this many samples of the history (so 11 of 15).
pub const GROUND_MAJORITY: u32 = 10;

/// A light reading strictly above this makes the light vector unit-length.
pub const LIGHT_THRESHOLD: f64 = 0.2;

/// A pre-processed reading in polar form, as the reference model returns it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reading {
    /// Length of the vector.
    pub value: f64,
    /// Angle of the vector, radians in [-pi, pi).
    pub angle: f64,
}

/// Angle of `v` by `atan2`, normalised to [-pi, pi) (atan2(0, 0) = 0, as in ARGoS).
#[inline]
pub fn signed_angle(v: DVec2) -> f64 {
    let a = v.y.atan2(v.x);
    if a >= PI { a - TAU } else { a }
}

/// The RM1.2 state and pre-processing of one robot.
///
/// Feed it once per control step, in the reference order: [`Rm12::set_rab_packets`],
/// [`Rm12::push_ground`], [`Rm12::set_light`], [`Rm12::set_proximity`] (or all four at once with
/// [`Rm12::update`]). No method allocates once the buffers have reached their working size.
#[derive(Debug, Clone)]
pub struct Rm12 {
    /// `(cos, sin)` of the 8 [`SENSOR_ANGLES`].
    trig: [DVec2; 8],
    proximity: [f64; 8],
    light: [f64; 8],
    /// The last [`GROUND_HISTORY_STEPS`] steps of ground samples.
    ground_history: GroundHistory,
    /// The ternary ground reading, recomputed at each push.
    ground: f64,
    /// The RAB message buffer and this step's neighbour count.
    rab: RabBuffer,
}

impl Default for Rm12 {
    fn default() -> Self {
        Self::new()
    }
}

impl Rm12 {
    /// A reference model in its start state (empty histories and buffer).
    pub fn new() -> Self {
        Rm12 {
            trig: SENSOR_ANGLES.map(DVec2::from_angle),
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground_history: GroundHistory::default(),
            ground: 0.5,
            rab: RabBuffer::new(),
        }
    }

    /// Back to the start state: clears the ground history, the RAB buffer and its clock, and the
    /// stored readings. Keeps the allocated capacity.
    pub fn reset(&mut self) {
        self.proximity = [0.0; 8];
        self.light = [0.0; 8];
        self.ground_history.reset();
        self.ground = 0.5;
        self.rab.reset();
    }

    /// Feeds one control step's percept, in the reference order (RAB, ground, light, proximity).
    pub fn update(&mut self, percept: &crate::robot_api::Percept<'_>) {
        self.set_rab_packets(percept.rab, percept.id);
        self.push_ground(percept.ground);
        self.set_light(percept.light);
        self.set_proximity(percept.proximity);
    }

    /// Hands this step's RAB packets to the model: dedup, neighbour count, buffering and ageing
    /// (see [`RabBuffer::receive`]: own id dropped; first packet of a sender kept only if its
    /// bearing is not exactly 0, a later one replaces it; entries live 11 steps, duplicates
    /// included).
    #[inline]
    pub fn set_rab_packets(&mut self, packets: &[RabPacket], own_id: u32) {
        self.rab.receive(packets, own_id);
    }

    /// Pushes this step's 3 ground readings (left, centre, right) into the 5-step history and
    /// recomputes the ternary ground reading.
    ///
    /// Majority rule over the (up to 15) stored samples: a sample is black if below 0.03, else
    /// white if above 0.85. More than 10 black samples give 0 (black), else more than 10 white
    /// give 1 (white), else 0.5 (gray). Deciding black or white needs at least 11 samples, so the reading is gray
    /// during the first 3 steps after a reset.
    pub fn push_ground(&mut self, ground: [f64; 3]) {
        self.ground_history.push(ground);
        self.ground = self.ground_history.majority();
    }

    /// Stores this step's 8 light readings.
    #[inline]
    pub fn set_light(&mut self, light: [f64; 8]) {
        self.light = light;
    }

    /// Stores this step's 8 proximity readings.
    #[inline]
    pub fn set_proximity(&mut self, proximity: [f64; 8]) {
        self.proximity = proximity;
    }

    /// The stored raw proximity readings.
    pub fn proximity(&self) -> &[f64; 8] {
        &self.proximity
    }

    /// The stored raw light readings.
    pub fn light(&self) -> &[f64; 8] {
        &self.light
    }

    /// Σ polar(reading_i, angle_i) over the 8 sensors.
    #[inline]
    fn sensor_sum(&self, readings: &[f64; 8]) -> DVec2 {
        readings
            .iter()
            .zip(&self.trig)
            .fold(DVec2::ZERO, |s, (&v, &t)| s + t * v)
    }

    /// The RM1.2 proximity reading: S = Σ polar(value_i, angle_i), value = min(1, |S|) (the
    /// length is clipped to 1), angle = angle(S) in [-pi, pi).
    pub fn proximity_reading(&self) -> Reading {
        self.proximity_reading_from(0.0).unwrap_or_default()
    }

    /// The proximity reading if its value is at least `min_value`, else `None`; the angle (an
    /// atan2) is only computed in the first case.
    #[inline]
    pub fn proximity_reading_from(&self, min_value: f64) -> Option<Reading> {
        let s = self.sensor_sum(&self.proximity);
        let value = s.length().min(1.0);
        (value >= min_value).then(|| Reading {
            value,
            angle: signed_angle(s),
        })
    }

    /// The proximity reading as a Cartesian vector (S with its length clipped to 1).
    #[inline]
    pub fn proximity_vector(&self) -> DVec2 {
        let s = self.sensor_sum(&self.proximity);
        let len = s.length();
        if len > 1.0 { s / len } else { s }
    }

    /// The RM1.2 light reading, binarised: value 1 if any reading is > 0.2, with the angle of
    /// Σ polar(value_i, angle_i); otherwise value 0 and angle 0.
    pub fn light_reading(&self) -> Reading {
        if self.light.iter().any(|&l| l > LIGHT_THRESHOLD) {
            Reading {
                value: 1.0,
                angle: signed_angle(self.sensor_sum(&self.light)),
            }
        } else {
            Reading::default()
        }
    }

    /// The light reading as a Cartesian vector: a unit vector or zero.
    #[inline]
    pub fn light_vector(&self) -> DVec2 {
        if self.light.iter().any(|&l| l > LIGHT_THRESHOLD) {
            let s = self.sensor_sum(&self.light);
            let len = s.length();
            // angle(0) = 0 in the reference, hence +x for a (degenerate) zero sum.
            if len > 0.0 { s / len } else { DVec2::X }
        } else {
            DVec2::ZERO
        }
    }

    /// The ternary ground reading: 0 (black), 0.5 (gray) or 1 (white). See [`Rm12::push_ground`].
    #[inline]
    pub fn ground_reading(&self) -> f64 {
        self.ground
    }

    /// Number of distinct neighbours heard this step (own id excluded, after dedup).
    #[inline]
    pub fn neighbour_count(&self) -> u32 {
        self.rab.neighbour_count()
    }

    /// The RAB message buffer.
    pub fn rab(&self) -> &RabBuffer {
        &self.rab
    }

    /// The attraction vector A(alpha) = Σ over every buffered entry (duplicates included) of
    /// polar(alpha / (1 + range_cm), bearing), in Cartesian form (zero with an empty buffer).
    #[inline]
    pub fn attraction_vector(&self, alpha: f64) -> DVec2 {
        self.rab.attraction_vector(alpha)
    }

    /// The attraction vector in polar form, as the reference returns it: (|A|, angle(A)).
    pub fn attraction_reading(&self, alpha: f64) -> Reading {
        let a = self.attraction_vector(alpha);
        Reading {
            value: a.length(),
            angle: signed_angle(a),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proximity_is_clipped_and_signed() {
        let mut rm = Rm12::new();
        assert_eq!(rm.proximity_reading(), Reading::default());
        let mut prox = [0.0; 8];
        prox[2] = 0.4; // pi/2
        rm.set_proximity(prox);
        let r = rm.proximity_reading();
        assert!((r.value - 0.4).abs() < 1e-12 && (r.angle - PI / 2.0).abs() < 1e-12);
        prox = [0.0; 8];
        prox[5] = 1.0; // 270 degrees -> -90
        prox[6] = 1.0; // ~310 degrees
        rm.set_proximity(prox);
        let r = rm.proximity_reading();
        assert_eq!(r.value, 1.0);
        assert!(r.angle < 0.0 && r.angle > -PI / 2.0 - 0.5);
        assert!((rm.proximity_vector().length() - 1.0).abs() < 1e-12);
        assert!((rm.proximity_vector().y.atan2(rm.proximity_vector().x) - r.angle).abs() < 1e-12);
        // angle pi is reported as -pi.
        assert_eq!(signed_angle(DVec2::new(-1.0, 0.0)), -PI);
    }

    #[test]
    fn light_is_binarised() {
        let mut rm = Rm12::new();
        let mut light = [0.0; 8];
        light[2] = 0.2; // not above the threshold
        rm.set_light(light);
        assert_eq!(
            rm.light_reading(),
            Reading {
                value: 0.0,
                angle: 0.0
            }
        );
        assert_eq!(rm.light_vector(), DVec2::ZERO);
        light[2] = 0.21;
        light[1] = 0.05;
        rm.set_light(light);
        let r = rm.light_reading();
        assert_eq!(r.value, 1.0);
        let expected =
            0.21 * DVec2::from_angle(SENSOR_ANGLES[2]) + 0.05 * DVec2::from_angle(SENSOR_ANGLES[1]);
        assert!((r.angle - signed_angle(expected)).abs() < 1e-12);
        assert!((rm.light_vector().length() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn ground_majority_rule() {
        let mut rm = Rm12::new();
        for step in 0..3 {
            rm.push_ground([0.0; 3]);
            assert_eq!(rm.ground_reading(), 0.5, "step {step}");
        }
        rm.push_ground([0.0; 3]); // 12 black samples
        assert_eq!(rm.ground_reading(), 0.0);
        // 15 samples of which 11 black -> black; 10 black -> gray.
        let mut rm = Rm12::new();
        for g in [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0],
            [0.0, 0.5, 0.5],
        ] {
            rm.push_ground(g);
        }
        rm.push_ground([0.0, 1.0, 1.0]); // 9 + 1 + 1 = 11 black
        assert_eq!(rm.ground_reading(), 0.0);
        let mut rm = Rm12::new();
        for g in [[0.0; 3], [0.0; 3], [0.0; 3], [0.0, 0.5, 0.5], [0.5; 3]] {
            rm.push_ground(g);
        }
        assert_eq!(rm.ground_reading(), 0.5); // 10 black
        // Raw thresholds: 0.03 is not black, 0.85 is not white.
        let mut rm = Rm12::new();
        (0..5).for_each(|_| rm.push_ground([0.03; 3]));
        assert_eq!(rm.ground_reading(), 0.5);
        (0..5).for_each(|_| rm.push_ground([0.85; 3]));
        assert_eq!(rm.ground_reading(), 0.5);
        (0..4).for_each(|_| rm.push_ground([0.86; 3]));
        assert_eq!(rm.ground_reading(), 1.0);
        // The history is 5 steps: old samples drop out.
        (0..2).for_each(|_| rm.push_ground([0.5; 3]));
        assert_eq!(rm.ground_reading(), 0.5);
        rm.reset();
        rm.push_ground([1.0; 3]);
        assert_eq!(rm.ground_reading(), 0.5);
    }

    #[test]
    fn attraction_reading_sums_the_buffer() {
        let mut rm = Rm12::new();
        let p = [RabPacket {
            sender: 1,
            range_cm: 13.0,
            bearing: PI / 2.0,
        }];
        (0..3).for_each(|_| rm.set_rab_packets(&p, 0));
        assert_eq!((rm.rab().len(), rm.neighbour_count()), (3, 1));
        let r = rm.attraction_reading(2.0);
        assert!((r.value - 6.0 / 14.0).abs() < 1e-12 && (r.angle - PI / 2.0).abs() < 1e-12);
        rm.reset();
        assert!(rm.rab().is_empty());
        assert_eq!(rm.attraction_reading(2.0), Reading::default());
    }
}
