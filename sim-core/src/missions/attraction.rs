//! ATTRACTION, the objective of Arlequin's attraction module: F = -Σ over steps of Σ over pairs
//! i < j of the distance (m) between the two robots' centres, accumulated after every step.
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light at (0, -1.5, 0.4) switched off. 20 robots, 120 s by default.
//!
//! Cost: N (N - 1) / 2 distances per step (190 for 20 robots).

use super::{Mission, MissionSpec, training_arena};
use crate::arena::Arena;
use crate::sensors::ground::grey;
use crate::world::World;
use glam::DVec2;

/// Σ over pairs i < j of |p_i - p_j|.
pub fn summed_pair_distances(pos: &[DVec2]) -> f64 {
    pos.iter()
        .enumerate()
        .map(|(i, p)| pos[i + 1..].iter().map(|q| (*p - *q).length()).sum::<f64>())
        .sum()
}

/// The loop functions of ATTRACTION: the summed pairwise distances.
#[derive(Debug, Clone)]
pub struct Attraction {
    scale: f64,
    distance_m: f64,
}

impl Attraction {
    /// The mission for `spec`.
    pub fn new(spec: &MissionSpec) -> Self {
        Attraction {
            scale: spec.arena_scale,
            distance_m: 0.0,
        }
    }

    /// Σ over the steps so far of the summed pairwise distances, m.
    pub fn summed_distance_m(&self) -> f64 {
        self.distance_m
    }
}

impl Mission for Attraction {
    fn arena(&self) -> Arena {
        training_arena(self.scale, false)
    }

    #[inline]
    fn floor(&self, _p: DVec2) -> f64 {
        grey::GRAY50
    }

    fn post_step(&mut self, world: &World) {
        self.distance_m += summed_pair_distances(&world.pos);
    }

    fn score(&self, _world: &World) -> f64 {
        -self.distance_m
    }
}
