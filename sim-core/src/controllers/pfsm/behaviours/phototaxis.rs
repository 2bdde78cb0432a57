//! Phototaxis (behaviour id 2): towards the light, avoiding obstacles: wheels(L - 5 P).

use glam::DVec2;

use super::{OBSTACLE_WEIGHT, steer};
use crate::controllers::pfsm::rm12::Rm12;
use crate::robot_api::Actuation;

/// Phototaxis: r = L - 5 P, with L the binarised RM1.2 light vector (length 1 or 0) and P the
/// RM1.2 proximity vector (length at most 1); |r| < 0.1 falls back to going straight. With no light
/// and no obstacle the robot therefore goes straight. No parameters and no state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Phototaxis;

impl Phototaxis {
    /// The resultant vector r = L - 5 P, before the fallback.
    #[inline]
    pub fn direction(&self, rm: &Rm12) -> DVec2 {
        rm.light_vector() - OBSTACLE_WEIGHT * rm.proximity_vector()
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
    fn follows_the_light() {
        let mut light = [0.0; 8];
        light[0] = 0.5;
        light[7] = 0.5; // ahead (sensors at +-17 degrees)
        let a = Phototaxis.step(&rm(light, [0.0; 8]));
        assert!((a.left_cm_s - 12.0).abs() < 0.01 && (a.right_cm_s - 12.0).abs() < 0.01);
        let mut light = [0.0; 8];
        light[2] = 0.3; // left
        assert_act(Phototaxis.step(&rm(light, [0.0; 8])), 0.0, 12.0);
        let mut light = [0.0; 8];
        light[3] = 0.9;
        light[4] = 0.9; // behind (150 and 210 degrees): turn in place
        let a = Phototaxis.step(&rm(light, [0.0; 8]));
        assert!((a.left_cm_s - 12.0).abs() < 1e-3 && (a.right_cm_s + 12.0).abs() < 1e-3);
        let mut light = [0.0; 8];
        light[3] = 0.9; // back-left at 150 degrees
        assert_act(
            Phototaxis.step(&rm(light, [0.0; 8])),
            12.0 * SENSOR_ANGLES[3].cos(),
            12.0,
        );
        // Weak light (<= 0.2 everywhere) is no light: straight on.
        assert_act(Phototaxis.step(&rm([0.2; 8], [0.0; 8])), 12.0, 12.0);
    }

    #[test]
    fn avoids_an_obstacle() {
        let mut light = [0.0; 8];
        light[0] = 0.5;
        light[7] = 0.5;
        let mut prox = [0.0; 8];
        prox[1] = 0.5; // front-left, 50 degrees
        let r = rm(light, prox);
        let p = 0.5 * DVec2::from_angle(SENSOR_ANGLES[1]);
        let l =
            (DVec2::from_angle(SENSOR_ANGLES[0]) + DVec2::from_angle(SENSOR_ANGLES[7])).normalize();
        let expected = l - 5.0 * p;
        assert!((Phototaxis.direction(&r) - expected).length() < 1e-12);
        let a = Phototaxis.step(&r);
        let e = wheels_from_vector(expected);
        assert_act(a, e.left_cm_s, e.right_cm_s);
        // It turns right, away from the obstacle on its left.
        assert!(a.left_cm_s == 12.0 && a.right_cm_s < 0.0);
    }

    #[test]
    fn falls_back_to_straight() {
        // r = L - 5 P with |r| ~ 0.05, pointing backwards: straight instead of a spin.
        let mut light = [0.0; 8];
        light[0] = 0.5;
        light[7] = 0.5;
        let v = 1.05 / (10.0 * SENSOR_ANGLES[0].cos());
        let mut prox = [0.0; 8];
        prox[0] = v;
        prox[7] = v;
        let r = rm(light, prox);
        let d = Phototaxis.direction(&r);
        assert!(d.length() < 0.1 && d.x < 0.0);
        assert_act(Phototaxis.step(&r), 12.0, 12.0);
    }
}
