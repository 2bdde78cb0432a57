//! The robot API: the only things a controller sees (a `Percept`) and writes (an `Actuation`).
//!
//! This mirrors the e-puck control interface of argos3-epuck: raw readings in the units and order
//! of the reference, before any reference-model pre-processing (which belongs to the controller,
//! as AutoMoDe's DAO does on the real robot too).

use std::f64::consts::PI;

/// Angles at which the proximity and light readings are *reported* (robot frame, radians,
/// counter-clockwise from the front), as hard-coded in the e-puck control interface: pi/10.5884,
/// pi/3.5999, pi/2, pi/1.2, pi/0.8571, pi/0.6667, pi/0.5806, pi/0.5247.
///
/// The simulated proximity rays point elsewhere (see `sensors::proximity`); controllers only ever
/// see these angles, as in the reference.
pub const SENSOR_ANGLES: [f64; 8] = [
    PI / 10.5884,
    PI / 3.5999,
    PI / 2.0,
    PI / 1.2,
    PI / 0.8571,
    PI / 0.6667,
    PI / 0.5806,
    PI / 0.5247,
];

/// One range-and-bearing packet received this control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RabPacket {
    /// The sender's robot id, the first payload byte in the reference (AutoMoDe sends
    /// `[id, 0, 0, 0]`). Carried as a full integer here: the reference's one-byte field would alias
    /// ids beyond 255, which no reference set-up reaches.
    pub sender: u32,
    /// Surface-to-surface range in cm: `100 * centre_distance_m - 7`.
    pub range_cm: f64,
    /// Bearing of the sender in the receiver's frame, radians in [-pi, pi], positive to the left.
    pub bearing: f64,
}

/// Everything a robot senses in one control step.
#[derive(Debug, Clone, Copy)]
pub struct Percept<'a> {
    /// Proximity readings in [0, 1], reported at [`SENSOR_ANGLES`].
    pub proximity: [f64; 8],
    /// Light readings in [0, 1], at [`SENSOR_ANGLES`].
    pub light: [f64; 8],
    /// Ground readings in [0, 1] in the control interface's order: left, centre, right.
    pub ground: [f64; 3],
    /// Packets received this step, at most one per sender.
    pub rab: &'a [RabPacket],
    /// This robot's own id (what it broadcasts).
    pub id: u32,
}

/// What a controller commands for the next step: wheel speeds in cm/s (positive = forward).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Actuation {
    /// Left wheel linear speed, cm/s.
    pub left_cm_s: f64,
    /// Right wheel linear speed, cm/s.
    pub right_cm_s: f64,
}

impl Actuation {
    /// Both wheels stopped.
    pub const STOP: Actuation = Actuation {
        left_cm_s: 0.0,
        right_cm_s: 0.0,
    };

    /// Builds an actuation from two wheel speeds in cm/s.
    pub const fn new(left_cm_s: f64, right_cm_s: f64) -> Self {
        Actuation {
            left_cm_s,
            right_cm_s,
        }
    }
}
