//! Attraction (behaviour id 4): towards the neighbours, avoiding obstacles: wheels(A(alpha) - 6 P).

use glam::DVec2;

use super::{ATTRACTION_OBSTACLE_WEIGHT, steer};
use crate::controllers::pfsm::rm12::Rm12;
use crate::robot_api::Actuation;

/// Truncates a real alpha to the reference's 8-bit unsigned integer (3.25 -> 3, 4.99 -> 4).
///
/// Reference quirk: the behaviours store alpha in a `UInt8`, so the real parameter in [1, 5] is
/// truncated and the effective alpha is 1, 2, 3, 4, or 5 only for exactly 5.00. Values outside
/// [0, 255] saturate (the grammar never produces them).
#[inline]
pub fn truncate_alpha(alpha: f64) -> u8 {
    alpha as u8
}

/// Attraction: r = A(alpha) - 6 P, with A the RM1.2 attraction vector summed over the whole RAB
/// buffer (duplicates included) and P the proximity vector; |r| < 0.1 falls back to going straight
/// (so with no neighbour heard in the last 11 steps the robot goes straight).
///
/// Reference quirk: alpha is truncated to an integer ([`truncate_alpha`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Attraction {
    alpha: u8,
}

impl Attraction {
    /// An attraction behaviour with parameter `att` (truncated to an integer).
    pub fn new(att: f64) -> Self {
        Attraction {
            alpha: truncate_alpha(att),
        }
    }

    /// The effective (truncated) alpha.
    pub fn alpha(&self) -> u8 {
        self.alpha
    }

    /// The resultant vector r = A(alpha) - 6 P, before the fallback.
    #[inline]
    pub fn direction(&self, rm: &Rm12) -> DVec2 {
        rm.attraction_vector(f64::from(self.alpha))
            - ATTRACTION_OBSTACLE_WEIGHT * rm.proximity_vector()
    }

    /// One control step.
    #[inline]
    pub fn step(&mut self, rm: &Rm12) -> Actuation {
        steer(self.direction(rm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::behaviours::tests::assert_act;
    use crate::controllers::pfsm::behaviours::wheels_from_vector;
    use crate::robot_api::{RabPacket, SENSOR_ANGLES};
    use std::f64::consts::FRAC_PI_2;

    fn rm_with(packets: &[RabPacket], proximity: [f64; 8]) -> Rm12 {
        let mut rm = Rm12::new();
        rm.set_rab_packets(packets, 0);
        rm.set_proximity(proximity);
        rm
    }

    #[test]
    fn alpha_is_truncated() {
        assert_eq!(Attraction::new(3.25).alpha(), 3);
        assert_eq!(Attraction::new(4.99).alpha(), 4);
        assert_eq!(Attraction::new(5.0).alpha(), 5);
        assert_eq!(Attraction::new(1.0).alpha(), 1);
        // One neighbour 20 cm away on the left: A = 3 / 21 along +y, not 3.25 / 21.
        let rm = rm_with(
            &[RabPacket {
                sender: 5,
                range_cm: 20.0,
                bearing: FRAC_PI_2,
            }],
            [0.0; 8],
        );
        let d = Attraction::new(3.25).direction(&rm);
        assert!(d.x.abs() < 1e-15 && (d.y - 3.0 / 21.0).abs() < 1e-15, "{d}");
        assert_act(Attraction::new(3.25).step(&rm), 0.0, 12.0);
    }

    #[test]
    fn towards_neighbours_with_obstacle_weight_6() {
        let packets = [
            RabPacket {
                sender: 1,
                range_cm: 10.0,
                bearing: 0.3,
            },
            RabPacket {
                sender: 2,
                range_cm: 40.0,
                bearing: -2.0,
            },
        ];
        let mut prox = [0.0; 8];
        prox[0] = 0.05;
        let rm = rm_with(&packets, prox);
        let a = 2.0 / 11.0 * DVec2::from_angle(0.3) + 2.0 / 41.0 * DVec2::from_angle(-2.0);
        let expected = a - 6.0 * (0.05 * DVec2::from_angle(SENSOR_ANGLES[0]));
        let b = Attraction::new(2.7);
        assert!((b.direction(&rm) - expected).length() < 1e-12);
        let e = wheels_from_vector(expected);
        assert_act(Attraction::new(2.7).step(&rm), e.left_cm_s, e.right_cm_s);
    }

    #[test]
    fn goes_straight_without_neighbours() {
        let rm = rm_with(&[], [0.0; 8]);
        assert_act(Attraction::new(5.0).step(&rm), 12.0, 12.0);
        // A far neighbour gives |r| < 0.1: still straight (fallback), not a turn.
        let far = [RabPacket {
            sender: 1,
            range_cm: 60.0,
            bearing: 2.5,
        }];
        let rm = rm_with(&far, [0.0; 8]);
        assert!(Attraction::new(5.0).direction(&rm).length() < 0.1);
        assert_act(Attraction::new(5.0).step(&rm), 12.0, 12.0);
    }
}
