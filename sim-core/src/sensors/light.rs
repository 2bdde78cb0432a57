//! Light sensors: 8 readings from the robot origin at the reported angles, with the reference's
//! exponential model, occlusion by robots and walls, and uniform noise.

use super::{Neighbour, noisy};
use crate::arena::{Arena, WALL_QUERY_REACH_M};
use crate::geometry::{WallBox, segment_circle, wrap_pi};
use crate::params::{BODY_HEIGHT_M, BODY_RADIUS_M};
use crate::rng::Rng;
use crate::robot_api::SENSOR_ANGLES;
use crate::world::World;
use glam::DVec2;
use std::f64::consts::FRAC_PI_2;

/// Base value of a light at scaled distance s = |robot -> light| / intensity: exp(-2 s) for
/// s <= 2.5, else 0 (the code's model; the docstring's "(I/x)^2" is not what runs).
#[inline]
pub fn base_value(s: f64) -> f64 {
    if s <= 2.5 { (-2.0 * s).exp() } else { 0.0 }
}

/// Contribution factor of the light to a sensor at angular distance `delta` from it:
/// 1 - 2 delta / pi for delta < pi / 2, else 0.
#[inline]
pub fn angular_factor(delta: f64) -> f64 {
    if delta < FRAC_PI_2 {
        1.0 - delta / FRAC_PI_2
    } else {
        0.0
    }
}

/// How far from the robot (m, horizontally) an object can be and still occlude the light, or
/// `None` when the light is off. The occlusion ray rises from the floor towards the light, so
/// only objects close enough to be crossed below their top (robots 0.076 m) can block it.
pub fn occlusion_reach(p: DVec2, arena: &Arena) -> Option<f64> {
    let l = arena.light;
    if l.intensity <= 0.0 {
        return None;
    }
    let horizontal = (l.position.truncate() - p).length();
    let frac = if l.position.z > BODY_HEIGHT_M {
        BODY_HEIGHT_M / l.position.z
    } else {
        1.0
    };
    Some(horizontal * frac + BODY_RADIUS_M)
}

/// The 8 noisy readings of robot `i`; `near` must hold every robot within `occlusion_reach`.
pub fn sense(
    i: usize,
    world: &World,
    arena: &Arena,
    near: &[Neighbour],
    noise: f64,
    rng: &mut Rng,
) -> [f64; 8] {
    let mut out = [0.0; 8];
    let light = arena.light;
    if light.intensity > 0.0 && !occluded(i, world, arena, near) {
        let p = world.pos[i];
        let delta = light.position - p.extend(0.0);
        let g = base_value(delta.length() / light.intensity);
        if g > 0.0 {
            let phi = delta.y.atan2(delta.x) - world.heading[i];
            for (k, v) in out.iter_mut().enumerate() {
                let d = wrap_pi(phi - SENSOR_ANGLES[k]).abs();
                *v += g * angular_factor(d);
            }
        }
    }
    for v in &mut out {
        *v = noisy(*v, noise, rng);
    }
    out
}

/// Whether any robot other than `i` or any wall cuts the segment from robot `i`'s origin to the
/// light below its top (ARGoS beta48 counts only side hits, at the ray's height there).
///
/// Only a yes/no answer is needed, so objects that cannot block the ray are skipped: a robot can
/// only block it within [`occlusion_reach`] of `p`, and a wall only within `horizontal * wall_frac`
/// (every wall that close to a point of the arena's square is listed by [`Arena::walls_near`]). The bounds carry a small margin, so
/// a skipped object is one whose test would have failed.
fn occluded(i: usize, world: &World, arena: &Arena, near: &[Neighbour]) -> bool {
    let p = world.pos[i];
    let l = arena.light.position;
    let d = l.truncate() - p;
    let horizontal = d.length();
    let robot_frac = if l.z > BODY_HEIGHT_M {
        BODY_HEIGHT_M / l.z
    } else {
        1.0
    };
    let robot_reach = horizontal * robot_frac * (1.0 + MARGIN) + BODY_RADIUS_M + MARGIN;
    let robot_reach2 = robot_reach * robot_reach;
    for n in near {
        if n.dist2 > robot_reach2 {
            continue;
        }
        if segment_circle(p, d, world.pos[n.index as usize], BODY_RADIUS_M)
            .is_some_and(|t| t * l.z <= BODY_HEIGHT_M)
        {
            return true;
        }
    }
    let wall_frac = arena.max_wall_height() / l.z.max(1e-12);
    let wall_reach = horizontal * wall_frac.min(1.0);
    if p.length() + wall_reach < arena.interior_radius {
        return false;
    }
    let blocks = |w: &WallBox| w.segment_entry(p, d).is_some_and(|t| t * l.z <= w.height);
    if wall_reach * (1.0 + MARGIN) + MARGIN < WALL_QUERY_REACH_M
        && p.abs().max_element() < arena.extent
    {
        arena
            .walls_near(p)
            .iter()
            .any(|&w| blocks(&arena.walls[usize::from(w)]))
    } else {
        arena.walls.iter().any(blocks)
    }
}

/// Relative and absolute slack (m) of the reach bounds of [`occluded`], far above rounding.
const MARGIN: f64 = 1e-6;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_values_match_the_spec() {
        // Foraging light (intensity 5) seen from the arena centre: s = 1.458 / 5.
        let s = (1.25f64 * 1.25 + 0.75 * 0.75).sqrt() / 5.0;
        assert!((base_value(s) - 0.558).abs() < 1e-3);
        assert_eq!(base_value(2.6), 0.0);
        assert_eq!(angular_factor(0.0), 1.0);
        assert!((angular_factor(FRAC_PI_2 / 2.0) - 0.5).abs() < 1e-12);
        assert_eq!(angular_factor(FRAC_PI_2), 0.0);
    }
}
