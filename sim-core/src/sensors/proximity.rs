//! Proximity sensors: 8 rays of 5 cm from a ring 1 mm outside the body, with the reference's
//! quadratic reading model, its ray-angle/report-angle mismatch and its blindness at contact.

use super::{Neighbour, noisy};
use crate::arena::Arena;
use crate::geometry::{dir, segment_circle};
use crate::params::{BODY_RADIUS_M, PROXIMITY_RANGE_M, PROXIMITY_RING_RADIUS_M};
use crate::rng::Rng;
use crate::world::World;
use glam::DVec2;
use std::f64::consts::PI;

/// Centre-to-centre distance beyond which another robot cannot be seen, m.
pub const REACH_M: f64 = PROXIMITY_RING_RADIUS_M + PROXIMITY_RANGE_M + BODY_RADIUS_M;

/// Direction of ray i in the robot frame: a uniform ring at 11.25 deg + 45 deg * i.
///
/// Reference quirk: argos3-epuck builds the sensor ring uniformly, but the control interface
/// reports the readings at the real e-puck angles (`robot_api::SENSOR_ANGLES`). Controllers see the
/// reported angles while the physics ray points here, as in AutoMoDe's ARGoS set-up, so the
/// pattern is not left-right symmetric.
pub fn ray_angle(i: usize) -> f64 {
    PI / 16.0 + i as f64 * PI / 4.0
}

/// Reading for an obstacle at `d` metres along the ray: 298.701 d^2 - 36.8961 d + 1.08212 for
/// d <= 0.05, clamped to [0, 1] (the code's model; its docstring's "exp(-distance)" is not used).
#[inline]
pub fn reading(d: f64) -> f64 {
    if d > PROXIMITY_RANGE_M {
        return 0.0;
    }
    (298.701 * d * d - 36.8961 * d + 1.08212).clamp(0.0, 1.0)
}

/// Ray directions in the robot frame (cos, sin), from [`ray_angle`].
fn ray_directions() -> [DVec2; 8] {
    std::array::from_fn(|k| dir(ray_angle(k)))
}

/// Reusable state of the proximity sensors: the ray directions (computed once) and the centres
/// and offsets of the robots within reach this step.
#[derive(Debug, Clone)]
pub struct ProximityScratch {
    rays: [DVec2; 8],
    close: Vec<(DVec2, DVec2)>,
}

/// A robot whose centre lies farther than this from a ray's line cannot be hit by the ray, m: the
/// body radius plus a margin far above the rounding of the line distance (about 1e-16 m), so the
/// skipped segment queries are ones that would have found no intersection.
const LINE_MISS_M: f64 = BODY_RADIUS_M + 1e-7;

impl Default for ProximityScratch {
    fn default() -> Self {
        ProximityScratch {
            rays: ray_directions(),
            close: Vec::new(),
        }
    }
}

/// The 8 noisy readings of robot `i`.
///
/// A ray starts 1 mm outside the body; a ray that starts inside an obstacle does not see it
/// (Chipmunk's segment query), so the facing sensor of a robot touching a wall or another robot
/// reads 0 plus noise ("blind when touching"), while the rays at +-45 degrees still see a wall.
pub fn sense(
    i: usize,
    world: &World,
    arena: &Arena,
    near: &[Neighbour],
    noise: f64,
    rng: &mut Rng,
    scratch: &mut ProximityScratch,
) -> [f64; 8] {
    let p = world.pos[i];
    let heading = world.facing[i];
    let reach2 = REACH_M * REACH_M;
    // Walls within reach of any ray (usually none, at most two).
    let mut walls = [0usize; 4];
    let mut n_walls = 0;
    if p.length() + REACH_M > arena.interior_radius {
        for &w in arena.walls_near(p) {
            let w = w as usize;
            if n_walls < walls.len()
                && (arena.walls[w].closest_point(p) - p).length_squared() < reach2
            {
                walls[n_walls] = w;
                n_walls += 1;
            }
        }
    }
    // Robots within reach, in the order of `near` (the order of the `min`s below).
    let close = &mut scratch.close;
    close.clear();
    close.extend(
        near.iter()
            .filter(|n| n.dist2 < reach2)
            .map(|n| (world.pos[n.index as usize], n.offset)),
    );
    let mut out = [0.0; 8];
    if !close.is_empty() || n_walls > 0 {
        for (k, r) in scratch.rays.iter().enumerate() {
            let u = DVec2::new(
                heading.x * r.x - heading.y * r.y,
                heading.y * r.x + heading.x * r.y,
            );
            let start = p + u * PROXIMITY_RING_RADIUS_M;
            let ray = u * PROXIMITY_RANGE_M;
            let mut t_min = f64::INFINITY;
            for &(c, offset) in close.iter() {
                // Exact cull: the ray's line passes farther than a radius from the centre.
                if (u.x * offset.y - u.y * offset.x).abs() > LINE_MISS_M {
                    continue;
                }
                if let Some(t) = segment_circle(start, ray, c, BODY_RADIUS_M) {
                    t_min = t_min.min(t);
                }
            }
            for &w in &walls[..n_walls] {
                if let Some(t) = arena.walls[w].segment_entry(start, ray) {
                    t_min = t_min.min(t);
                }
            }
            if t_min.is_finite() {
                out[k] = reading(t_min * PROXIMITY_RANGE_M);
            }
        }
    }
    for v in &mut out {
        *v = noisy(*v, noise, rng);
    }
    out
}
