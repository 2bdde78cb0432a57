//! Anti-phototaxis (behaviour id 3): away from the light, avoiding obstacles: wheels(-L - 5 P).

use glam::DVec2;

use super::{OBSTACLE_WEIGHT, steer};
use crate::controllers::pfsm::rm12::Rm12;
use crate::robot_api::Actuation;

/// Anti-phototaxis: r = -L - 5 P (see [`super::Phototaxis`]); |r| < 0.1 falls back to going
/// straight. No parameters and no state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AntiPhototaxis;

impl AntiPhototaxis {
    /// The resultant vector r = -L - 5 P, before the fallback.
    #[inline]
    pub fn direction(&self, rm: &Rm12) -> DVec2 {
        -rm.light_vector() - OBSTACLE_WEIGHT * rm.proximity_vector()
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
    use crate::robot_api::SENSOR_ANGLES;

    fn rm(light: [f64; 8], proximity: [f64; 8]) -> Rm12 {
        let mut rm = Rm12::new();
        rm.set_light(light);
        rm.set_proximity(proximity);
        rm
    }

    #[test]
    fn flees_the_light() {
        let mut light = [0.0; 8];
        light[0] = 0.5;
        light[7] = 0.5; // light ahead: turn around
        let a = AntiPhototaxis.step(&rm(light, [0.0; 8]));
        assert!(
            (a.left_cm_s.abs() - 12.0).abs() < 1e-3 && (a.right_cm_s.abs() - 12.0).abs() < 1e-3
        );
        assert!(a.left_cm_s * a.right_cm_s < 0.0);
        let mut light = [0.0; 8];
        light[2] = 0.3; // light on the left: go right (theta = 270 degrees)
        assert_act(AntiPhototaxis.step(&rm(light, [0.0; 8])), 12.0, 0.0);
        let mut light = [0.0; 8];
        light[3] = 0.9;
        light[4] = 0.9; // light behind: straight on
        let a = AntiPhototaxis.step(&rm(light, [0.0; 8]));
        assert!((a.left_cm_s - 12.0).abs() < 1e-3 && (a.right_cm_s - 12.0).abs() < 1e-3);
    }

    #[test]
    fn avoids_an_obstacle_and_falls_back() {
        let mut light = [0.0; 8];
        light[3] = 0.9;
        let mut prox = [0.0; 8];
        prox[6] = 0.8; // front-right, ~310 degrees
        let r = rm(light, prox);
        let expected = -DVec2::from_angle(SENSOR_ANGLES[3])
            - 5.0 * (0.8 * DVec2::from_angle(SENSOR_ANGLES[6]));
        assert!((AntiPhototaxis.direction(&r) - expected).length() < 1e-12);
        let e = wheels_from_vector(expected);
        let a = AntiPhototaxis.step(&r);
        assert_act(a, e.left_cm_s, e.right_cm_s);
        assert!(a.right_cm_s == 12.0 && a.left_cm_s < 12.0); // turns left, away from it
        // Nothing sensed: r = 0, straight on.
        assert_act(AntiPhototaxis.step(&rm([0.0; 8], [0.0; 8])), 12.0, 12.0);
    }
}
