//! FORAGING: two black sources of radius 0.15 m at (+-0.75, 0), a white nest where y < -0.6 m, the
//! light at (0, -1.25, 0.75) with intensity 5 behind the nest; one point each time a robot that
//! has touched a source reaches the nest (counted after every step).

use super::{Mission, MissionSpec};
use crate::arena::{Arena, Light};
use crate::sensors::ground::grey;
use crate::world::World;
use glam::{DVec2, DVec3};

/// Centre x of the two sources, m.
pub const SOURCE_X_M: f64 = 0.75;
/// Radius of the sources, m.
pub const SOURCE_RADIUS_M: f64 = 0.15;
/// The nest is the part of the arena with y below this, m.
pub const NEST_Y_M: f64 = -0.6;

/// The loop functions of FORAGING, with each robot's "carrying" flag and the delivery count.
#[derive(Debug, Clone)]
pub struct Foraging {
    scale: f64,
    sources: [DVec2; 2],
    radius: f64,
    nest_y: f64,
    carrying: Vec<bool>,
    deliveries: u64,
}

impl Foraging {
    /// The mission for `spec` (geometry scaled by its arena scale).
    pub fn new(spec: &MissionSpec) -> Self {
        let s = spec.arena_scale;
        Foraging {
            scale: s,
            sources: [
                DVec2::new(SOURCE_X_M * s, 0.0),
                DVec2::new(-SOURCE_X_M * s, 0.0),
            ],
            radius: SOURCE_RADIUS_M * s,
            nest_y: NEST_Y_M * s,
            carrying: vec![false; spec.robots as usize],
            deliveries: 0,
        }
    }

    /// Deliveries so far.
    pub fn deliveries(&self) -> u64 {
        self.deliveries
    }
}

impl Mission for Foraging {
    fn arena(&self) -> Arena {
        let mut a = Arena::dodecagon(self.scale);
        a.light = Light {
            position: DVec3::new(0.0, -1.25 * self.scale, 0.75),
            intensity: 5.0,
        };
        a
    }

    #[inline]
    fn floor(&self, p: DVec2) -> f64 {
        let r2 = self.radius * self.radius;
        if self.sources.iter().any(|c| (p - *c).length_squared() <= r2) {
            grey::BLACK
        } else if p.y < self.nest_y {
            grey::WHITE
        } else {
            grey::GRAY50
        }
    }

    /// A robot within a source becomes loaded; a loaded robot at y <= -0.6 delivers and unloads.
    fn post_step(&mut self, world: &World) {
        let r2 = self.radius * self.radius;
        for (p, carrying) in world.pos.iter().zip(self.carrying.iter_mut()) {
            if self
                .sources
                .iter()
                .any(|c| (*p - *c).length_squared() <= r2)
            {
                *carrying = true;
            } else if p.y <= self.nest_y {
                if *carrying {
                    self.deliveries += 1;
                }
                *carrying = false;
            }
        }
    }

    fn score(&self, _world: &World) -> f64 {
        self.deliveries as f64
    }
}
