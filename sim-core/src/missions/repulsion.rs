//! REPULSION, the objective of Arlequin's repulsion module: F = +Σ over steps of Σ over robots of
//! the distance (m) from the robot's centre to its nearest neighbour's, accumulated after every
//! step.
//!
//! Arena: the module-training arena (see [`super::training_arena`]): the dodecagon, an all-gray
//! (GRAY50) floor, the light at (0, -1.5, 0.4) switched off. 20 robots, 120 s by default.
//!
//! Deviation: the reference's loop stops one robot early (i < N - 1), so the last robot's
//! nearest-neighbour distance is never added; here every robot counts. A robot alone (N = 1)
//! adds 0. Cost: N (N - 1) distances per step.

use super::{Mission, MissionSpec, training_arena};
use crate::arena::Arena;
use crate::sensors::ground::grey;
use crate::world::World;
use glam::DVec2;

/// Σ over robots of the distance to the nearest other robot (0 with fewer than 2 robots).
pub fn summed_nearest_distances(pos: &[DVec2]) -> f64 {
    if pos.len() < 2 {
        return 0.0;
    }
    pos.iter()
        .enumerate()
        .map(|(i, p)| {
            pos.iter()
                .enumerate()
                .filter(|&(j, _)| j != i)
                .map(|(_, q)| (*p - *q).length_squared())
                .fold(f64::INFINITY, f64::min)
                .sqrt()
        })
        .sum()
}

/// The loop functions of REPULSION: the summed nearest-neighbour distances.
#[derive(Debug, Clone)]
pub struct Repulsion {
    scale: f64,
    distance_m: f64,
}

impl Repulsion {
    /// The mission for `spec`.
    pub fn new(spec: &MissionSpec) -> Self {
        Repulsion {
            scale: spec.arena_scale,
            distance_m: 0.0,
        }
    }

    /// Σ over the steps so far of the summed nearest-neighbour distances, m.
    pub fn summed_distance_m(&self) -> f64 {
        self.distance_m
    }
}

impl Mission for Repulsion {
    fn arena(&self) -> Arena {
        training_arena(self.scale, false)
    }

    #[inline]
    fn floor(&self, _p: DVec2) -> f64 {
        grey::GRAY50
    }

    fn post_step(&mut self, world: &World) {
        self.distance_m += summed_nearest_distances(&world.pos);
    }

    fn score(&self, _world: &World) -> f64 {
        self.distance_m
    }
}
