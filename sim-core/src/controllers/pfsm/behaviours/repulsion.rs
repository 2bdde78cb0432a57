//! Repulsion (behaviour id 5): away from the neighbours, avoiding obstacles:
//! wheels(-alpha A(alpha) - 5 P).

use glam::DVec2;

use super::attraction::truncate_alpha;
use super::{OBSTACLE_WEIGHT, steer};
use crate::controllers::pfsm::rm12::Rm12;
use crate::robot_api::Actuation;

/// Repulsion: r = -alpha A(alpha) - 5 P (A the RM1.2 attraction vector over the whole RAB buffer,
/// P the proximity vector); |r| < 0.1 falls back to going straight.
///
/// Reference quirks: alpha is truncated to an integer (see [`truncate_alpha`]: 3.25 -> 3), and
/// alpha enters twice, once inside A(alpha) and once as the outer factor, so the repulsive
/// magnitude scales as alpha squared.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repulsion {
    alpha: u8,
}

impl Repulsion {
    /// A repulsion behaviour with parameter `rep` (truncated to an integer).
    pub fn new(rep: f64) -> Self {
        Repulsion {
            alpha: truncate_alpha(rep),
        }
    }

    /// The effective (truncated) alpha.
    pub fn alpha(&self) -> u8 {
        self.alpha
    }

    /// The resultant vector r = -alpha A(alpha) - 5 P, before the fallback.
    #[inline]
    pub fn direction(&self, rm: &Rm12) -> DVec2 {
        let alpha = f64::from(self.alpha);
        -alpha * rm.attraction_vector(alpha) - OBSTACLE_WEIGHT * rm.proximity_vector()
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
    fn alpha_is_truncated_and_squared() {
        let rm = rm_with(
            &[RabPacket {
                sender: 5,
                range_cm: 20.0,
                bearing: FRAC_PI_2,
            }],
            [0.0; 8],
        );
        let b = Repulsion::new(3.25);
        assert_eq!(b.alpha(), 3);
        let d = b.direction(&rm);
        // -3 * (3 / 21) = -9 / 21 along y (not -3.25^2 / 21, nor -3 / 21).
        assert!(d.x.abs() < 1e-15 && (d.y + 9.0 / 21.0).abs() < 1e-15, "{d}");
        // alpha 2 gives 4/21: the magnitude grows as alpha squared.
        let d2 = Repulsion::new(2.0).direction(&rm);
        assert!((d.length() / d2.length() - 9.0 / 4.0).abs() < 1e-12);
        // Neighbour on the left -> theta = 270 degrees -> turn right: (12, ~0).
        assert_act(Repulsion::new(3.25).step(&rm), 12.0, 0.0);
    }

    #[test]
    fn away_from_neighbours_with_obstacle_weight_5() {
        let packets = [RabPacket {
            sender: 9,
            range_cm: 5.0,
            bearing: 0.2,
        }];
        let mut prox = [0.0; 8];
        prox[2] = 0.3;
        let rm = rm_with(&packets, prox);
        let expected = -4.0 * (4.0 / 6.0 * DVec2::from_angle(0.2))
            - 5.0 * (0.3 * DVec2::from_angle(SENSOR_ANGLES[2]));
        let b = Repulsion::new(4.5);
        assert!((b.direction(&rm) - expected).length() < 1e-12);
        let e = wheels_from_vector(expected);
        assert_act(Repulsion::new(4.5).step(&rm), e.left_cm_s, e.right_cm_s);
    }

    #[test]
    fn goes_straight_without_neighbours() {
        assert_act(
            Repulsion::new(5.0).step(&rm_with(&[], [0.0; 8])),
            12.0,
            12.0,
        );
    }
}
