//! Chocolate's six behaviours (low-level modules), their closed-enum dispatch, and the shared
//! vector-to-wheels mapping with its "go straight" fallback.

pub mod anti_phototaxis;
pub mod attraction;
pub mod exploration;
pub mod phototaxis;
pub mod repulsion;
pub mod stop;

use std::f64::consts::PI;

use glam::DVec2;

pub use anti_phototaxis::AntiPhototaxis;
pub use attraction::Attraction;
pub use exploration::Exploration;
pub use phototaxis::Phototaxis;
pub use repulsion::Repulsion;
pub use stop::Stop;

pub use super::rm12::MAX_SPEED_CM_S;
use super::rm12::Rm12;
use super::spec::BehaviourSpec;
use crate::rng::Rng;
use crate::robot_api::Actuation;

/// A resultant vector shorter than this is replaced by polar(1, 0) (go straight at full speed).
pub const FALLBACK_LENGTH: f64 = 0.1;

/// Weight of the proximity vector in phototaxis, anti-phototaxis and repulsion.
pub const OBSTACLE_WEIGHT: f64 = 5.0;

/// Weight of the proximity vector in attraction.
pub const ATTRACTION_OBSTACLE_WEIGHT: f64 = 6.0;

/// The reference's `ComputeWheelsVelocityFromVector`: steers towards `v` (robot frame).
///
/// With theta = angle(v) normalised to [0, 2pi): if theta is strictly inside (0, pi) the robot
/// turns left (right = 1, left = cos theta), otherwise (theta = 0 or theta in [pi, 2pi)) it turns
/// right (left = 1, right = cos theta); both are then scaled by 12 / max(|left|, |right|), so one
/// wheel always runs at [`MAX_SPEED_CM_S`]. A zero vector gives both wheels 0. Examples: 0 ->
/// (12, 12), 90 degrees -> (0, 12), 180 degrees -> (12, -12), -45 degrees -> (12, 8.49).
///
/// Computed without trigonometry: cos theta = x / |v|, and theta is in (0, pi) exactly when
/// y > 0, except when atan2 rounds to pi (x < 0 with y/|x| below ~1e-16), which is tested by
/// calling atan2 only in that corner, so the branch is the reference's bit for bit.
#[inline]
pub fn wheels_from_vector(v: DVec2) -> Actuation {
    if v.x == 0.0 && v.y == 0.0 {
        return Actuation::STOP;
    }
    let cos = v.x / v.length();
    let turn_left = v.y > 0.0 && !(v.x < 0.0 && v.y < -v.x * 1e-12 && v.y.atan2(v.x) >= PI);
    let (left, right) = if turn_left { (cos, 1.0) } else { (1.0, cos) };
    let scale = MAX_SPEED_CM_S / left.abs().max(right.abs());
    Actuation::new(left * scale, right * scale)
}

/// Applies the fallback (a vector shorter than [`FALLBACK_LENGTH`] becomes polar(1, 0)) and then
/// [`wheels_from_vector`]. Used by phototaxis, anti-phototaxis, attraction and repulsion.
#[inline]
pub fn steer(r: DVec2) -> Actuation {
    if r.length() < FALLBACK_LENGTH {
        wheels_from_vector(DVec2::X)
    } else {
        wheels_from_vector(r)
    }
}

/// One behaviour instance with its parameters and state, dispatched by `match`.
#[derive(Debug, Clone, PartialEq)]
pub enum Behaviour {
    /// Id 0.
    Exploration(Exploration),
    /// Id 1.
    Stop(Stop),
    /// Id 2.
    Phototaxis(Phototaxis),
    /// Id 3.
    AntiPhototaxis(AntiPhototaxis),
    /// Id 4.
    Attraction(Attraction),
    /// Id 5.
    Repulsion(Repulsion),
}

impl Behaviour {
    /// Builds the behaviour described by `spec`, in its reset state.
    pub fn from_spec(spec: &BehaviourSpec) -> Self {
        match *spec {
            BehaviourSpec::Exploration { rwm } => Behaviour::Exploration(Exploration::new(rwm)),
            BehaviourSpec::Stop => Behaviour::Stop(Stop),
            BehaviourSpec::Phototaxis => Behaviour::Phototaxis(Phototaxis),
            BehaviourSpec::AntiPhototaxis => Behaviour::AntiPhototaxis(AntiPhototaxis),
            BehaviourSpec::Attraction { att } => Behaviour::Attraction(Attraction::new(att)),
            BehaviourSpec::Repulsion { rep } => Behaviour::Repulsion(Repulsion::new(rep)),
        }
    }

    /// Resets the behaviour's internal state (done by the FSM on every state entry).
    #[inline]
    pub fn reset(&mut self) {
        if let Behaviour::Exploration(e) = self {
            e.reset();
        }
    }

    /// One control step: the wheel speeds (cm/s) for this tick.
    #[inline]
    pub fn step(&mut self, rm: &Rm12, rng: &mut Rng) -> Actuation {
        match self {
            Behaviour::Exploration(b) => b.step(rm, rng),
            Behaviour::Stop(b) => b.step(rm),
            Behaviour::Phototaxis(b) => b.step(rm),
            Behaviour::AntiPhototaxis(b) => b.step(rm),
            Behaviour::Attraction(b) => b.step(rm),
            Behaviour::Repulsion(b) => b.step(rm),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng::Stream;

    /// Asserts two actuations agree to 1e-9 cm/s.
    pub(crate) fn assert_act(a: Actuation, left: f64, right: f64) {
        assert!(
            (a.left_cm_s - left).abs() < 1e-9 && (a.right_cm_s - right).abs() < 1e-9,
            "got ({}, {}), expected ({left}, {right})",
            a.left_cm_s,
            a.right_cm_s
        );
    }

    /// The mapping written with explicit angles, as the reference does.
    fn reference_mapping(v: DVec2) -> Actuation {
        if v == DVec2::ZERO {
            return Actuation::STOP;
        }
        let mut theta = v.y.atan2(v.x);
        if theta < 0.0 {
            theta += 2.0 * PI;
        }
        let (l, r) = if theta > 0.0 && theta < PI {
            (theta.cos(), 1.0)
        } else {
            (1.0, theta.cos())
        };
        let s = MAX_SPEED_CM_S / l.abs().max(r.abs());
        Actuation::new(l * s, r * s)
    }

    #[test]
    fn wheel_mapping_examples() {
        let deg = |d: f64| DVec2::from_angle(d.to_radians()) * 0.7;
        assert_act(wheels_from_vector(deg(0.0)), 12.0, 12.0);
        assert_act(wheels_from_vector(deg(90.0)), 0.0, 12.0);
        assert_act(wheels_from_vector(DVec2::new(-2.0, 0.0)), 12.0, -12.0);
        assert_act(wheels_from_vector(deg(-45.0)), 12.0, 12.0 * 0.5f64.sqrt());
        assert!((wheels_from_vector(deg(-45.0)).right_cm_s - 8.49).abs() < 0.01);
        assert_act(wheels_from_vector(deg(-90.0)), 12.0, 0.0);
        assert_act(wheels_from_vector(deg(135.0)), -12.0 * 0.5f64.sqrt(), 12.0);
        assert_eq!(wheels_from_vector(DVec2::ZERO), Actuation::STOP);
        // theta rounding to pi (tiny positive y, negative x) is not strictly inside (0, pi).
        assert_act(wheels_from_vector(DVec2::new(-1.0, 1e-17)), 12.0, -12.0);
        assert_act(wheels_from_vector(DVec2::new(-1.0, 1e-10)), -12.0, 12.0);
    }

    #[test]
    fn wheel_mapping_matches_the_angle_form() {
        let mut rng = Rng::stream(5, Stream::Model, 0);
        for i in 0..20_000 {
            let scale = 10f64.powi(i % 7 - 3);
            let v = DVec2::new(rng.uniform_range(-1.0, 1.0), rng.uniform_range(-1.0, 1.0)) * scale;
            let (a, b) = (wheels_from_vector(v), reference_mapping(v));
            assert!((a.left_cm_s - b.left_cm_s).abs() < 1e-9, "{v}");
            assert!((a.right_cm_s - b.right_cm_s).abs() < 1e-9, "{v}");
            assert!(a.left_cm_s.abs().max(a.right_cm_s.abs()) == MAX_SPEED_CM_S);
        }
        for v in [
            DVec2::new(-1.0, 1e-16),
            DVec2::new(-1.0, 3e-16),
            DVec2::new(1.0, 1e-300),
        ] {
            let (a, b) = (wheels_from_vector(v), reference_mapping(v));
            assert_eq!(
                (a.left_cm_s, a.right_cm_s),
                (b.left_cm_s, b.right_cm_s),
                "{v}"
            );
        }
    }

    #[test]
    fn fallback_goes_straight() {
        assert_act(steer(DVec2::new(-0.099, 0.0)), 12.0, 12.0);
        assert_act(steer(DVec2::ZERO), 12.0, 12.0);
        assert_act(steer(DVec2::new(-0.1, 0.0)), 12.0, -12.0);
    }

    #[test]
    fn dispatch_builds_every_behaviour() {
        let specs = [
            BehaviourSpec::Exploration { rwm: 3 },
            BehaviourSpec::Stop,
            BehaviourSpec::Phototaxis,
            BehaviourSpec::AntiPhototaxis,
            BehaviourSpec::Attraction { att: 2.5 },
            BehaviourSpec::Repulsion { rep: 2.5 },
        ];
        let rm = Rm12::new();
        let mut rng = Rng::stream(1, Stream::Controller, 0);
        // Nothing sensed: everything goes straight (directly or by the fallback) but stop.
        for spec in &specs {
            let mut b = Behaviour::from_spec(spec);
            b.reset();
            let expected = if *spec == BehaviourSpec::Stop {
                0.0
            } else {
                12.0
            };
            assert_act(b.step(&rm, &mut rng), expected, expected);
        }
    }
}
