//! ANTI-PHOTOTAXIS, the objective of Arlequin's anti-phototaxis module: F = +Σ over steps and
//! robots of the distance (m) from the robot's centre to the light, in the floor plane,
//! accumulated after every step: exactly [`Phototaxis`]'s sum with the opposite sign.
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light **on**: (0, -1.5, 0.4), intensity 5. 20 robots, 120 s by default.

use super::{Mission, MissionSpec, Phototaxis};
use crate::arena::Arena;
use crate::world::World;
use glam::DVec2;

/// The loop functions of ANTI-PHOTOTAXIS: PHOTOTAXIS's, scored with the opposite sign.
#[derive(Debug, Clone)]
pub struct AntiPhototaxis(Phototaxis);

impl AntiPhototaxis {
    /// The mission for `spec`.
    pub fn new(spec: &MissionSpec) -> Self {
        AntiPhototaxis(Phototaxis::new(spec))
    }

    /// Σ over the steps so far and the robots of the distance to the light, m.
    pub fn summed_distance_m(&self) -> f64 {
        self.0.summed_distance_m()
    }
}

impl Mission for AntiPhototaxis {
    fn arena(&self) -> Arena {
        self.0.arena()
    }

    #[inline]
    fn floor(&self, p: DVec2) -> f64 {
        self.0.floor(p)
    }

    fn post_step(&mut self, world: &World) {
        self.0.post_step(world);
    }

    fn score(&self, _world: &World) -> f64 {
        self.0.summed_distance_m()
    }
}
