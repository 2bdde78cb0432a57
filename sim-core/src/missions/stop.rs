//! STOP, the objective of Arlequin's stop module: F = -Σ over steps and robots of the distance
//! each robot's centre moved during the step, in **cm** (as the reference, which multiplies by 100;
//! so standing robots score 0, and 1 m driven costs 100).
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light at (0, -1.5, 0.4) switched off. 20 robots, 120 s by default.
//!
//! The positions are compared between consecutive `post_step`s; the loop functions first see the
//! world after the first step, so that step's motion is not counted. It is zero in every run
//! started by [`crate::Simulation::new`], whose robots start at rest with their wheels stopped
//! (the controllers' first commands act in the second step). The reference stores the positions
//! at placement instead, which gives the same total.

use super::{Mission, MissionSpec, training_arena};
use crate::arena::Arena;
use crate::sensors::ground::grey;
use crate::world::World;
use glam::DVec2;

/// The loop functions of STOP: each robot's last position and the summed displacement.
#[derive(Debug, Clone)]
pub struct Stop {
    scale: f64,
    previous: Vec<DVec2>,
    travelled_cm: f64,
}

impl Stop {
    /// The mission for `spec`.
    pub fn new(spec: &MissionSpec) -> Self {
        Stop {
            scale: spec.arena_scale,
            previous: Vec::with_capacity(spec.robots as usize),
            travelled_cm: 0.0,
        }
    }

    /// Distance moved so far, summed over robots, cm.
    pub fn travelled_cm(&self) -> f64 {
        self.travelled_cm
    }
}

impl Mission for Stop {
    fn arena(&self) -> Arena {
        training_arena(self.scale, false)
    }

    #[inline]
    fn floor(&self, _p: DVec2) -> f64 {
        grey::GRAY50
    }

    /// Adds each robot's displacement since the last step (nothing at the first step seen).
    fn post_step(&mut self, world: &World) {
        if self.previous.len() != world.len() {
            self.previous.clear();
            self.previous.extend_from_slice(&world.pos);
            return;
        }
        for (prev, p) in self.previous.iter_mut().zip(&world.pos) {
            self.travelled_cm += (*p - *prev).length() * 100.0;
            *prev = *p;
        }
    }

    fn score(&self, _world: &World) -> f64 {
        -self.travelled_cm
    }
}
