//! The floor kernels of `bench --floor`: the least computation each phase of the model needs on
//! the recorded data (see the parent module), written plainly, and the data they need extracted
//! once from the recording (which rays hit what, which robots touch).

use coordinator::stats::median;
use glam::DVec2;
use sim_core::arena::Arena;
use sim_core::geometry::{dir, segment_circle, wrap_pi};
use sim_core::params::{
    BODY_RADIUS_M, INERTIA_KG_M2, MASS_KG, MAX_DRIVE_FORCE_N, MAX_DRIVE_TORQUE_N_M,
    PROXIMITY_RANGE_M, PROXIMITY_RING_RADIUS_M, SOLVER_ITERATIONS, SUBSTEP_S, SUBSTEPS,
    WHEEL_DISTANCE_M,
};
use sim_core::rng::Rng;
use sim_core::robot_api::{RabPacket, SENSOR_ANGLES};
use sim_core::sensors::Neighbour;
use sim_core::spatial::Grid;
use sim_core::world::World;
use sim_core::{ModelParams, physics::Physics};
use std::hint::black_box;
use std::time::Instant;

/// A proximity ray that hits something: its index, start, direction and what it hits.
pub struct Hit {
    ray: usize,
    start: DVec2,
    ray_vec: DVec2,
    target: Target,
}

enum Target {
    Robot(DVec2),
    Wall(usize),
}

/// For every step and robot, the rays that hit a robot or a wall (the nearest target each).
pub fn ray_hits(
    worlds: &[World],
    near: &[Vec<Vec<Neighbour>>],
    arena: &Arena,
) -> Vec<Vec<Vec<Hit>>> {
    let reach = sim_core::sensors::proximity::REACH_M;
    worlds
        .iter()
        .zip(near)
        .map(|(w, near)| {
            (0..w.len())
                .map(|i| {
                    let mut hits = Vec::new();
                    for k in 0..8 {
                        let u = dir(w.heading[i] + sim_core::sensors::proximity::ray_angle(k));
                        let start = w.pos[i] + u * PROXIMITY_RING_RADIUS_M;
                        let ray_vec = u * PROXIMITY_RANGE_M;
                        let mut best: Option<(f64, Target)> = None;
                        for n in near[i].iter().filter(|n| n.dist2 < reach * reach) {
                            let c = w.pos[n.index as usize];
                            if let Some(t) = segment_circle(start, ray_vec, c, BODY_RADIUS_M)
                                && best.as_ref().is_none_or(|b| t < b.0)
                            {
                                best = Some((t, Target::Robot(c)));
                            }
                        }
                        for (j, wall) in arena.walls.iter().enumerate() {
                            if let Some(t) = wall.segment_entry(start, ray_vec)
                                && best.as_ref().is_none_or(|b| t < b.0)
                            {
                                best = Some((t, Target::Wall(j)));
                            }
                        }
                        if let Some((_, target)) = best {
                            hits.push(Hit {
                                ray: k,
                                start,
                                ray_vec,
                                target,
                            });
                        }
                    }
                    hits
                })
                .collect()
        })
        .collect()
}

/// The robot-steps with a robot or a wall within proximity reach.
pub fn casting(worlds: &[World], near: &[Vec<Vec<Neighbour>>], arena: &Arena) -> usize {
    let reach = sim_core::sensors::proximity::REACH_M;
    let mut count = 0;
    for (w, near) in worlds.iter().zip(near) {
        for (&p, near) in w.pos.iter().zip(near) {
            let robot = near.iter().any(|n| n.dist2 < reach * reach);
            let wall = arena
                .walls
                .iter()
                .any(|b| (b.closest_point(p) - p).length_squared() < reach * reach);
            count += usize::from(robot || wall);
        }
    }
    count
}

#[inline]
fn noisy(v: f64, level: f64, rng: &mut Rng) -> f64 {
    (v + rng.uniform_range(-level, level)).clamp(0.0, 1.0)
}

/// Proximity: one intersection per hitting ray, then the noise.
pub fn proximity(hits: &[Hit], noise: f64, rng: &mut Rng, arena: &Arena) -> [f64; 8] {
    let mut out = [0.0; 8];
    for h in hits {
        let t = match h.target {
            Target::Robot(c) => segment_circle(h.start, h.ray_vec, c, BODY_RADIUS_M),
            Target::Wall(j) => arena.walls[j].segment_entry(h.start, h.ray_vec),
        };
        if let Some(t) = t {
            let d = t * PROXIMITY_RANGE_M;
            out[h.ray] = (298.701 * d * d - 36.8961 * d + 1.08212).clamp(0.0, 1.0);
        }
    }
    out.map(|v| noisy(v, noise, rng))
}

/// Light without occlusion: one `atan2`, one `exp`, 8 angular factors, the noise.
pub fn light(w: &World, i: usize, arena: &Arena, noise: f64, rng: &mut Rng) -> [f64; 8] {
    let mut out = [0.0; 8];
    let l = arena.light;
    if l.intensity > 0.0 {
        let delta = l.position - w.pos[i].extend(0.0);
        let g = sim_core::sensors::light::base_value(delta.length() / l.intensity);
        let phi = delta.y.atan2(delta.x) - w.heading[i];
        for (k, v) in out.iter_mut().enumerate() {
            *v =
                g * sim_core::sensors::light::angular_factor(wrap_pi(phi - SENSOR_ANGLES[k]).abs());
        }
    }
    out.map(|v| noisy(v, noise, rng))
}

/// Ground: three lookups and the noise.
pub fn ground(
    w: &World,
    i: usize,
    floor: &impl Fn(DVec2) -> f64,
    noise: f64,
    rng: &mut Rng,
) -> [f64; 3] {
    let (c, s) = (w.facing[i].x, w.facing[i].y);
    sim_core::params::GROUND_SENSOR_OFFSETS_M.map(|(x, y)| {
        noisy(
            floor(w.pos[i] + DVec2::new(c * x - s * y, s * x + c * y)),
            noise,
            rng,
        )
    })
}

/// Range-and-bearing without line of sight: a loss draw per robot in range, then a packet.
pub fn rab(
    w: &World,
    i: usize,
    near: &[Neighbour],
    p: &ModelParams,
    rng: &mut Rng,
    out: &mut Vec<RabPacket>,
) {
    let range2 = p.rab_range_m * p.rab_range_m;
    for n in near.iter().filter(|n| n.dist2 < range2) {
        if rng.uniform() < p.rab_loss_probability {
            continue;
        }
        out.push(RabPacket {
            sender: n.index,
            range_cm: 100.0 * n.dist2.sqrt() - 7.0,
            bearing: wrap_pi(n.offset.y.atan2(n.offset.x) - w.heading[i]),
        });
    }
}

/// The contacts of one step, as a floor solver needs them.
pub struct StepContacts {
    /// (a, b or `usize::MAX` for a wall, normal from a, arm of a, arm of b).
    pub contacts: Vec<(usize, usize, DVec2, DVec2, DVec2)>,
    /// Whether each robot touches something.
    pub touching: Vec<bool>,
}

/// The pairs closer than two radii (plus 1 mm of travel) and robots within a radius of a wall.
pub fn contacts(worlds: &[World], arena: &Arena) -> Vec<StepContacts> {
    let reach = 2.0 * BODY_RADIUS_M + 1e-3;
    worlds
        .iter()
        .map(|w| {
            let n = w.len();
            let mut c = StepContacts {
                contacts: Vec::new(),
                touching: vec![false; n],
            };
            for a in 0..n {
                for b in a + 1..n {
                    let d = w.pos[b] - w.pos[a];
                    if d.length_squared() < reach * reach {
                        c.contacts
                            .push((a, b, d.normalize_or_zero(), d * 0.5, -d * 0.5));
                        (c.touching[a], c.touching[b]) = (true, true);
                    }
                }
                for wall in &arena.walls {
                    let d = wall.closest_point(w.pos[a]) - w.pos[a];
                    if d.length() < BODY_RADIUS_M + 1e-3 {
                        c.contacts
                            .push((a, usize::MAX, d.normalize_or_zero(), d, DVec2::ZERO));
                        c.touching[a] = true;
                    }
                }
            }
            c
        })
        .collect()
}

#[derive(Clone, Copy, Default)]
struct Body {
    vel: DVec2,
    omega: f64,
    jl: DVec2,
    ja: f64,
    tv: DVec2,
    tw: f64,
}

const INV_MASS: f64 = 1.0 / MASS_KG;
const INV_INERTIA: f64 = 1.0 / INERTIA_KG_M2;

fn cross(a: DVec2, b: DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The floor of one step's physics: free robots in closed form, the touching ones through 10
/// sub-steps of 10 iterations over the contacts and the motors.
fn physics_floor(
    w: &World,
    c: &StepContacts,
    bodies: &mut Vec<Body>,
    jn: &mut Vec<(f64, f64)>,
    pos: &mut [DVec2],
) {
    bodies.clear();
    bodies.extend((0..w.len()).map(|i| {
        let (l, r) = (
            w.command[i].left_cm_s * 0.01,
            w.command[i].right_cm_s * 0.01,
        );
        Body {
            vel: w.vel[i],
            omega: w.omega[i],
            tv: w.facing[i] * (0.5 * (l + r)),
            tw: (r - l) / WHEEL_DISTANCE_M,
            ..Body::default()
        }
    }));
    let rest = (SUBSTEPS - 1) as f64 * SUBSTEP_S;
    for (i, b) in bodies.iter().enumerate() {
        if !c.touching[i] {
            pos[i] = w.pos[i] + b.vel * SUBSTEP_S + b.tv * rest;
        }
    }
    jn.clear();
    jn.resize(c.contacts.len(), (0.0, 0.0));
    for _ in 0..SUBSTEPS {
        for _ in 0..SOLVER_ITERATIONS {
            for (k, &(a, b, n, ra, rb)) in c.contacts.iter().enumerate() {
                let va = bodies[a].vel + DVec2::new(-ra.y, ra.x) * bodies[a].omega;
                let vb = if b == usize::MAX {
                    DVec2::ZERO
                } else {
                    bodies[b].vel + DVec2::new(-rb.y, rb.x) * bodies[b].omega
                };
                let (vr, t) = (vb - va, DVec2::new(-n.y, n.x));
                let (old_n, old_t) = jn[k];
                let n_new = (old_n - vr.dot(n) * (0.5 * MASS_KG)).max(0.0);
                let lim = 0.49 * n_new;
                let t_new = (old_t - vr.dot(t) * (0.25 * MASS_KG)).clamp(-lim, lim);
                jn[k] = (n_new, t_new);
                let j = n * (n_new - old_n) + t * (t_new - old_t);
                bodies[a].vel -= j * INV_MASS;
                bodies[a].omega -= INV_INERTIA * cross(ra, j);
                if b != usize::MAX {
                    bodies[b].vel += j * INV_MASS;
                    bodies[b].omega += INV_INERTIA * cross(rb, j);
                }
            }
            for (body, _) in bodies.iter_mut().zip(&c.touching).filter(|(_, t)| **t) {
                let old = body.jl;
                body.jl = (old + (body.tv - body.vel) * MASS_KG)
                    .clamp_length_max(MAX_DRIVE_FORCE_N * SUBSTEP_S);
                body.vel += (body.jl - old) * INV_MASS;
                let old_w = body.ja;
                let lim = MAX_DRIVE_TORQUE_N_M * SUBSTEP_S;
                body.ja = (old_w + (body.tw - body.omega) * INERTIA_KG_M2).clamp(-lim, lim);
                body.omega += (body.ja - old_w) * INV_INERTIA;
            }
        }
        for (i, b) in bodies.iter().enumerate() {
            if c.touching[i] {
                pos[i] += b.vel * SUBSTEP_S;
            }
        }
    }
}

/// The physics of every recorded step: (this code, floor), ns per robot-step, medians of
/// `reps` passes. The simulator's step runs on a copy of each recorded world; the copying is
/// timed apart and taken off.
pub fn physics(
    worlds: &[World],
    grids: &[Grid],
    arena: &Arena,
    contacts: &[StepContacts],
    reps: u32,
) -> (f64, f64) {
    let n = worlds[0].len();
    let robot_steps = (worlds.len() * n) as f64;
    let wheels: Vec<Vec<(f64, f64)>> = worlds
        .iter()
        .map(|w| {
            w.command
                .iter()
                .map(|c| (c.left_cm_s * 0.01, c.right_cm_s * 0.01))
                .collect()
        })
        .collect();
    let mut this = Vec::new();
    let mut floor = Vec::new();
    let mut physics = Physics::default();
    let mut world = worlds[0].clone();
    let mut bodies = Vec::new();
    let mut impulses = Vec::new();
    let mut pos = vec![DVec2::ZERO; n];
    for _ in 0..reps {
        let t = Instant::now();
        for w in worlds {
            world.clone_from(w);
            black_box(&world);
        }
        let copying = t.elapsed().as_secs_f64();
        let t = Instant::now();
        for (k, w) in worlds.iter().enumerate() {
            world.clone_from(w);
            physics.step(&mut world, arena, &grids[k], &wheels[k]);
            black_box(&world);
        }
        this.push((t.elapsed().as_secs_f64() - copying) * 1e9 / robot_steps);
        let t = Instant::now();
        for (w, c) in worlds.iter().zip(contacts) {
            physics_floor(w, c, &mut bodies, &mut impulses, &mut pos);
            black_box(&pos);
        }
        floor.push(t.elapsed().as_secs_f64() * 1e9 / robot_steps);
    }
    (median(&this), median(&floor))
}
