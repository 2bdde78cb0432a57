//! AGGREGATION-XOR (the "vanilla" loop function): two black disks of radius 0.3 m at (+-0.55, 0)
//! on a gray floor, light off; score max(N_left, N_right) / N at the end, N_j counting robot
//! centres within 0.3 m of disk j.

use super::{Mission, MissionSpec};
use crate::arena::{Arena, Light};
use crate::sensors::ground::grey;
use crate::world::World;
use glam::{DVec2, DVec3};

/// Centre x of the two disks, m (the 2019+ code; the 2018 code used 0.5).
pub const SPOT_X_M: f64 = 0.55;
/// Radius of the two disks, m.
pub const SPOT_RADIUS_M: f64 = 0.3;

/// The loop functions of AGGREGATION-XOR.
#[derive(Debug, Clone)]
pub struct AggregationXor {
    scale: f64,
    centres: [DVec2; 2],
    radius: f64,
}

impl AggregationXor {
    /// The mission for `spec` (geometry scaled by its arena scale).
    pub fn new(spec: &MissionSpec) -> Self {
        let s = spec.arena_scale;
        AggregationXor {
            scale: s,
            centres: [
                DVec2::new(SPOT_X_M * s, 0.0),
                DVec2::new(-SPOT_X_M * s, 0.0),
            ],
            radius: SPOT_RADIUS_M * s,
        }
    }

    /// Robots on each disk (centre within the radius, boundary included).
    pub fn counts(&self, world: &World) -> [usize; 2] {
        let r2 = self.radius * self.radius;
        self.centres.map(|c| {
            world
                .pos
                .iter()
                .filter(|p| (**p - c).length_squared() <= r2)
                .count()
        })
    }
}

impl Mission for AggregationXor {
    fn arena(&self) -> Arena {
        let mut a = Arena::dodecagon(self.scale);
        // ARGoS needs a light for the light sensor: present but off.
        a.light = Light {
            position: DVec3::new(0.0, -5.0 * self.scale, 0.4),
            intensity: 0.0,
        };
        a
    }

    #[inline]
    fn floor(&self, p: DVec2) -> f64 {
        let r2 = self.radius * self.radius;
        if self.centres.iter().any(|c| (p - *c).length_squared() <= r2) {
            grey::BLACK
        } else {
            grey::GRAY50
        }
    }

    fn score(&self, world: &World) -> f64 {
        let [a, b] = self.counts(world);
        a.max(b) as f64 / world.len() as f64
    }
}
