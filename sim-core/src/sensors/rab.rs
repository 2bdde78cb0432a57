//! Range-and-bearing: who hears whom (range, line of sight through robots and walls), packet
//! loss, and the range (cm, surface to surface) and bearing (receiver frame) of each packet.

use super::{Environment, Neighbour};
use crate::geometry::{segment_circle, wrap_pi};
use crate::params::BODY_RADIUS_M;
use crate::rng::Rng;
use crate::robot_api::RabPacket;
use crate::world::World;
use glam::DVec2;

/// Appends to `packets` what robot `i` receives this step.
///
/// A sender within range (centre to centre, strictly less) is heard if the segment between the
/// two emitters (both at 0.052 m, below every top) first enters the sender and no third robot or
/// wall before it; then the packet survives the loss with probability 1 - `rab_loss_probability`.
/// The loss is drawn first, so the occlusion test runs only for surviving packets: the outcome is
/// the same as testing first, at a fraction of the cost (85 % of packets are lost).
///
/// Differences from the reference that cannot change a result: the reference shuffles the
/// received packets; here they come in a deterministic order, one per sender, which only changes
/// the order of floating-point sums downstream. The reference's misspelt noise attribute means no
/// range/bearing noise is applied, and none is applied here.
pub fn sense<F: Fn(DVec2) -> f64>(
    i: usize,
    world: &World,
    env: &Environment<'_, F>,
    near: &[Neighbour],
    rng: &mut Rng,
    packets: &mut Vec<RabPacket>,
) {
    let range2 = env.params.rab_range_m * env.params.rab_range_m;
    let loss = env.params.rab_loss_probability;
    let p = world.pos[i];
    for s in near {
        if s.dist2 >= range2 {
            continue;
        }
        if loss > 0.0 && rng.uniform() < loss {
            continue;
        }
        if !line_of_sight(p, s, world, env, near) {
            continue;
        }
        let dist = s.dist2.sqrt();
        packets.push(RabPacket {
            sender: s.index,
            range_cm: 100.0 * dist - 2.0 * 100.0 * BODY_RADIUS_M,
            bearing: wrap_pi(s.offset.y.atan2(s.offset.x) - world.heading[i]),
        });
    }
}

fn line_of_sight<F: Fn(DVec2) -> f64>(
    p: DVec2,
    sender: &Neighbour,
    world: &World,
    env: &Environment<'_, F>,
    near: &[Neighbour],
) -> bool {
    let d = sender.offset;
    let dist = sender.dist2.sqrt();
    let t_sender = (dist - BODY_RADIUS_M) / dist;
    // |cross(d, offset)| / dist is the distance from a centre to the segment's line; beyond a
    // radius (plus a margin far above its rounding) the segment query cannot find a hit.
    let line_miss = (BODY_RADIUS_M + 1e-7) * dist;
    for k in near {
        if k.index == sender.index || k.dist2 > sender.dist2 + 4.0 * BODY_RADIUS_M * dist {
            continue;
        }
        if (d.x * k.offset.y - d.y * k.offset.x).abs() > line_miss {
            continue;
        }
        if segment_circle(p, d, world.pos[k.index as usize], BODY_RADIUS_M)
            .is_some_and(|t| t < t_sender)
        {
            return false;
        }
    }
    if env.arena.convex {
        // Both emitters are inside a convex arena, so no wall can cut the segment.
        return true;
    }
    !env.arena
        .walls
        .iter()
        .any(|w| w.segment_entry(p, d).is_some_and(|t| t < t_sender))
}
