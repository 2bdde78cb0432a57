//! PHOTOTAXIS, the objective of Arlequin's phototaxis module: F = -Σ over steps and robots of the
//! distance (m) from the robot's centre to the light, accumulated after every step as the
//! reference does (not only at the end). The distance is measured in the floor plane, from the
//! point below the light, as in the reference (which drops both z coordinates).
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light **on**: (0, -1.5, 0.4), intensity 5, just outside the wall south of
//! the centre. 20 robots, 120 s by default.

use super::{Mission, MissionSpec, training_arena};
use crate::arena::Arena;
use crate::sensors::ground::grey;
use crate::world::World;
use glam::DVec2;

/// The loop functions of PHOTOTAXIS: the summed distance to the light.
#[derive(Debug, Clone)]
pub struct Phototaxis {
    scale: f64,
    light: DVec2,
    distance_m: f64,
}

impl Phototaxis {
    /// The mission for `spec` (the light's floor position scaled with the arena).
    pub fn new(spec: &MissionSpec) -> Self {
        let arena = training_arena(spec.arena_scale, true);
        Phototaxis {
            scale: spec.arena_scale,
            light: arena.light.position.truncate(),
            distance_m: 0.0,
        }
    }

    /// The point of the floor below the light, m.
    pub fn light_xy(&self) -> DVec2 {
        self.light
    }

    /// Σ over the steps so far and the robots of the distance to the light, m.
    pub fn summed_distance_m(&self) -> f64 {
        self.distance_m
    }
}

impl Mission for Phototaxis {
    fn arena(&self) -> Arena {
        training_arena(self.scale, true)
    }

    #[inline]
    fn floor(&self, _p: DVec2) -> f64 {
        grey::GRAY50
    }

    /// Adds every robot's current distance to the light.
    fn post_step(&mut self, world: &World) {
        self.distance_m += world
            .pos
            .iter()
            .map(|p| (*p - self.light).length())
            .sum::<f64>();
    }

    fn score(&self, _world: &World) -> f64 {
        -self.distance_m
    }
}
