//! Physics of one control step: differential-drive targets from the wheel speeds, a broad phase
//! that splits the swarm into robots that touch nothing (solved alone, cheaply) and contact groups
//! (solved with the sequential-impulse solver), following ARGoS's dynamics2d engine (Chipmunk 6
//! with 10 sub-steps of 0.01 s, 10 iterations, collision slop 0.1 m, no position correction).
//!
//! What this reproduces: a robot driving into a wall stops with a
//! sub-millimetre overlap; at an angle it slides along the wall minus a small friction loss; a
//! head-on pair stops; a robot at full speed pushes a stopped one at about half speed (both motors
//! saturate against each other); a chain of three stops; rotation is never blocked; translation
//! follows the heading at the start of the step (the control body's velocity is set once per step).

mod motor;
mod solver;

use crate::arena::Arena;
use crate::geometry::{dir, wrap_pi};
use crate::params::{BODY_RADIUS_M, TICK_S, WHEEL_DISTANCE_M};
use crate::spatial::Grid;
use crate::world::World;
use glam::DVec2;
use motor::Body;
use solver::{CachedImpulse, Group, GroupSolver};

/// Scratch memory of the physics step. Holds no state that changes results except the contact
/// impulse cache (the warm start Chipmunk keeps between steps).
#[derive(Debug, Default, Clone)]
pub struct Physics {
    target_v: Vec<DVec2>,
    target_w: Vec<f64>,
    pairs: Vec<(u32, u32)>,
    walls: Vec<(u32, u32)>,
    parent: Vec<u32>,
    touched: Vec<bool>,
    members: Vec<u32>,
    cache: Vec<CachedImpulse>,
    next_cache: Vec<CachedImpulse>,
    solver: GroupSolver,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

impl Physics {
    /// Advances the world by one control step. `wheels[i]` holds robot i's (left, right) wheel
    /// speeds in m/s, noise already applied; `grid` holds the positions at the start of the step.
    pub fn step(&mut self, world: &mut World, arena: &Arena, grid: &Grid, wheels: &[(f64, f64)]) {
        let n = world.len();
        self.target_v.clear();
        self.target_w.clear();
        let mut vmax: f64 = 0.0;
        for (i, &(l, r)) in wheels.iter().enumerate() {
            let v = 0.5 * (l + r);
            let tv = world.facing[i] * v;
            self.target_v.push(tv);
            self.target_w.push((r - l) / WHEEL_DISTANCE_M);
            vmax = vmax.max(tv.length()).max(world.vel[i].length());
        }
        // Broad phase: a pair can touch during this step only if it is closer than two radii plus
        // what both can travel; velocities never exceed the largest target or current speed.
        let travel = vmax * TICK_S * 1.5 + 1e-3;
        let pair_reach = 2.0 * BODY_RADIUS_M + 2.0 * travel;
        let wall_reach = BODY_RADIUS_M + travel;
        self.pairs.clear();
        self.walls.clear();
        self.parent.clear();
        self.parent.extend(0..n as u32);
        self.touched.clear();
        self.touched.resize(n, false);
        for i in 0..n {
            let p = world.pos[i];
            grid.for_each_near(p, pair_reach, |j| {
                if j > i && (world.pos[j] - p).length_squared() < pair_reach * pair_reach {
                    self.pairs.push((i as u32, j as u32));
                }
            });
            if p.length() + wall_reach > arena.interior_radius {
                for &w in arena.walls_near(p) {
                    if (arena.walls[w as usize].closest_point(p) - p).length_squared()
                        < wall_reach * wall_reach
                    {
                        self.walls.push((i as u32, u32::from(w)));
                    }
                }
            }
        }
        for &(i, j) in &self.pairs {
            let (a, b) = (find(&mut self.parent, i), find(&mut self.parent, j));
            if a != b {
                self.parent[a.max(b) as usize] = a.min(b);
            }
            self.touched[i as usize] = true;
            self.touched[j as usize] = true;
        }
        for &(i, _) in &self.walls {
            self.touched[i as usize] = true;
        }
        // Robots that cannot touch anything: integrate alone.
        for i in 0..n {
            if self.touched[i] {
                continue;
            }
            let mut body = Body::load(world, i, self.target_v[i], self.target_w[i]);
            if !body.settle_if_at_rest() {
                body.free_step(&mut world.pos[i], &mut world.heading[i]);
            }
            body.store(world, i);
        }
        // Contact groups, each solved on its own, in order of their smallest robot index.
        self.members.clear();
        for i in 0..n as u32 {
            if self.touched[i as usize] {
                let root = find(&mut self.parent, i);
                self.parent[i as usize] = root;
                self.members.push(i);
            }
        }
        let parent = &self.parent;
        self.members.sort_by_key(|&i| parent[i as usize]);
        self.pairs.sort_by_key(|&(i, _)| parent[i as usize]);
        self.walls.sort_by_key(|&(i, _)| parent[i as usize]);
        self.next_cache.clear();
        let (mut m0, mut p0, mut w0) = (0, 0, 0);
        while m0 < self.members.len() {
            let root = parent[self.members[m0] as usize];
            let m1 = m0
                + self.members[m0..]
                    .iter()
                    .take_while(|&&i| parent[i as usize] == root)
                    .count();
            let p1 = p0
                + self.pairs[p0..]
                    .iter()
                    .take_while(|&&(i, _)| parent[i as usize] == root)
                    .count();
            let w1 = w0
                + self.walls[w0..]
                    .iter()
                    .take_while(|&&(i, _)| parent[i as usize] == root)
                    .count();
            let members = &self.members[m0..m1];
            let resting = members.iter().all(|&m| {
                let m = m as usize;
                let mut body = Body::load(world, m, self.target_v[m], self.target_w[m]);
                body.settle_if_at_rest()
            });
            if resting {
                for &m in members {
                    Body::default().store(world, m as usize);
                }
            }
            if !resting {
                let group = Group {
                    members,
                    pairs: &self.pairs[p0..p1],
                    walls: &self.walls[w0..w1],
                };
                self.solver.solve(
                    world,
                    arena,
                    &group,
                    &self.target_v,
                    &self.target_w,
                    &self.cache,
                    &mut self.next_cache,
                );
            }
            (m0, p0, w0) = (m1, p1, w1);
        }
        self.next_cache.sort_unstable_by_key(|c| c.key);
        std::mem::swap(&mut self.cache, &mut self.next_cache);
        for i in 0..n {
            if world.omega[i] != 0.0 {
                world.heading[i] = wrap_pi(world.heading[i]);
                world.facing[i] = dir(world.heading[i]);
            }
        }
    }
}
