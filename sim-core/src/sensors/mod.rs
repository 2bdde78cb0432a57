//! The e-puck's sensors: world state in, raw readings with noise out, each drawn from the robot's
//! own device stream. One file per sensor; this module gathers each robot's neighbours once per
//! step and runs the sensors in a fixed order (range-and-bearing, proximity, light, ground).

pub mod ground;
pub mod light;
pub mod proximity;
pub mod rab;

use crate::arena::Arena;
use crate::params::ModelParams;
use crate::rng::Rng;
use crate::robot_api::RabPacket;
use crate::spatial::Grid;
use crate::world::World;
use glam::DVec2;

/// Another robot near the sensing robot.
#[derive(Debug, Clone, Copy)]
pub struct Neighbour {
    /// Its index.
    pub index: u32,
    /// Its position relative to the sensing robot, m.
    pub offset: DVec2,
    /// Squared length of `offset`.
    pub dist2: f64,
}

/// Raw readings of one robot for one step (the packets go to a separate buffer).
#[derive(Debug, Clone, Copy, Default)]
pub struct Readings {
    /// Proximity readings in [0, 1].
    pub proximity: [f64; 8],
    /// Light readings in [0, 1].
    pub light: [f64; 8],
    /// Ground readings in [0, 1]: left, centre, right.
    pub ground: [f64; 3],
}

/// Reusable buffers for sensing.
#[derive(Debug, Clone, Default)]
pub struct SensorScratch {
    near: Vec<Neighbour>,
    far: Vec<Neighbour>,
    proximity: proximity::ProximityScratch,
}

/// Everything sensing needs to know about the environment.
pub struct Environment<'a, F: Fn(DVec2) -> f64> {
    /// The walls and the light.
    pub arena: &'a Arena,
    /// Grey level of the floor at a point, in [0, 1].
    pub floor: &'a F,
    /// Noise and communication parameters.
    pub params: &'a ModelParams,
    /// The robots, bucketed by position.
    pub grid: &'a Grid,
}

/// Senses robot `i`: appends the packets it receives to `packets` and returns its readings.
pub fn sense<F: Fn(DVec2) -> f64>(
    i: usize,
    world: &World,
    env: &Environment<'_, F>,
    rng: &mut Rng,
    scratch: &mut SensorScratch,
    packets: &mut Vec<RabPacket>,
) -> Readings {
    let p = world.pos[i];
    let reach = env.params.rab_range_m.max(proximity::REACH_M);
    gather(world, env.grid, i, p, reach, &mut scratch.near);
    rab::sense(i, world, env, &scratch.near, rng, packets);
    let mut readings = Readings {
        proximity: proximity::sense(
            i,
            world,
            env.arena,
            &scratch.near,
            env.params.proximity_noise,
            rng,
            &mut scratch.proximity,
        ),
        ..Readings::default()
    };
    let occluders = match light::occlusion_reach(p, env.arena) {
        Some(r) if r > reach => {
            gather(world, env.grid, i, p, r, &mut scratch.far);
            &scratch.far
        }
        _ => &scratch.near,
    };
    readings.light = light::sense(i, world, env.arena, occluders, env.params.light_noise, rng);
    readings.ground = ground::sense(p, world.facing[i], env.floor, env.params.ground_noise, rng);
    readings
}

/// Collects the robots other than `i` whose centres lie within `r` of `p`.
fn gather(world: &World, grid: &Grid, i: usize, p: DVec2, r: f64, out: &mut Vec<Neighbour>) {
    out.clear();
    let r2 = r * r;
    grid.for_each_near(p, r, |j| {
        if j != i {
            let offset = world.pos[j] - p;
            let dist2 = offset.length_squared();
            if dist2 < r2 {
                out.push(Neighbour {
                    index: j as u32,
                    offset,
                    dist2,
                });
            }
        }
    });
}

/// Adds uniform noise in [-level, level] and clamps to [0, 1], as the argos3-epuck sensors do
/// (the noise is drawn even when the reading is 0).
#[inline]
pub(crate) fn noisy(value: f64, level: f64, rng: &mut Rng) -> f64 {
    if level > 0.0 {
        (value + rng.uniform_range(-level, level)).clamp(0.0, 1.0)
    } else {
        value.clamp(0.0, 1.0)
    }
}
