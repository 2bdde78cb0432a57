//! The sequential-impulse solver of one contact group for one control step: Chipmunk 6's step
//! (integrate positions, find contacts, warm start, 10 velocity iterations over contacts and drive
//! motors) repeated over the 10 physics sub-steps, with the e-puck's parameters.

use super::motor;
use crate::arena::Arena;
use crate::geometry::cross;
use crate::params::{
    BODY_RADIUS_M, FRICTION_ROBOT_ROBOT, FRICTION_ROBOT_WALL, INERTIA_KG_M2, MASS_KG,
    SOLVER_ITERATIONS, SUBSTEP_S, SUBSTEPS,
};
use crate::world::World;
use glam::DVec2;

const INV_MASS: f64 = 1.0 / MASS_KG;
const INV_INERTIA: f64 = 1.0 / INERTIA_KG_M2;
/// An iteration whose largest impulse change is below this (N s; a velocity change of 2.5e-9 m/s)
/// ends the sub-step's iterations early: the remaining ones would move nothing measurably.
const GROUP_CONVERGED: f64 = 1e-9;
/// Marks the `other` side of a contact as a wall (static body) rather than a robot.
pub(super) const WALL_BIT: u32 = 1 << 31;

/// Accumulated impulses of a contact, kept between sub-steps (and steps) for warm starting.
#[derive(Debug, Clone, Copy)]
pub(super) struct CachedImpulse {
    /// `robot << 32 | other`, with `other` = robot index or `WALL_BIT | wall index`.
    pub key: u64,
    pub jn: f64,
    pub jt: f64,
}

#[derive(Debug, Clone, Copy)]
struct Contact {
    i: u32,
    other: u32,
    /// From robot `i` towards the other body.
    n: DVec2,
    ri: DVec2,
    ro: DVec2,
    n_mass: f64,
    t_mass: f64,
    friction: f64,
    jn: f64,
    jt: f64,
}

impl Contact {
    fn key(&self) -> u64 {
        (u64::from(self.i) << 32) | u64::from(self.other)
    }
    fn is_wall(&self) -> bool {
        self.other & WALL_BIT != 0
    }
}

#[inline]
fn perp(v: DVec2) -> DVec2 {
    DVec2::new(-v.y, v.x)
}

#[inline]
fn point_velocity(v: DVec2, w: f64, r: DVec2) -> DVec2 {
    v + perp(r) * w
}

/// Reusable buffers of the solver.
#[derive(Debug, Default, Clone)]
pub(super) struct GroupSolver {
    contacts: Vec<Contact>,
    previous: Vec<CachedImpulse>,
}

/// One contact group: its robots, candidate robot pairs and candidate robot-wall pairs.
pub(super) struct Group<'a> {
    pub members: &'a [u32],
    pub pairs: &'a [(u32, u32)],
    pub walls: &'a [(u32, u32)],
}

impl GroupSolver {
    /// Advances the group by one control step. `cache` holds the impulses of the contacts alive at
    /// the end of the previous step (sorted by key); the contacts alive at the end of this step are
    /// appended to `out`.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        world: &mut World,
        arena: &Arena,
        group: &Group<'_>,
        target_v: &[DVec2],
        target_w: &[f64],
        cache: &[CachedImpulse],
        out: &mut Vec<CachedImpulse>,
    ) {
        self.previous.clear();
        let lookup_tick = |key: u64| -> Option<(f64, f64)> {
            cache
                .binary_search_by_key(&key, |c| c.key)
                .ok()
                .map(|k| (cache[k].jn, cache[k].jt))
        };
        for sub in 0..SUBSTEPS {
            // 1. Integrate positions with the velocities solved in the previous sub-step.
            for &m in group.members {
                let m = m as usize;
                world.pos[m] += world.vel[m] * SUBSTEP_S;
                world.heading[m] += world.omega[m] * SUBSTEP_S;
            }
            // 2. Narrow phase, with warm-start impulses from the previous sub-step (or step).
            self.contacts.clear();
            for &(i, j) in group.pairs {
                let d = world.pos[j as usize] - world.pos[i as usize];
                let dist2 = d.length_squared();
                if dist2 >= (2.0 * BODY_RADIUS_M).powi(2) {
                    continue;
                }
                let dist = dist2.sqrt();
                let n = if dist > 0.0 { d / dist } else { DVec2::X };
                self.push_contact(i, j, n, d * 0.5, -d * 0.5, FRICTION_ROBOT_ROBOT);
            }
            for &(i, w) in group.walls {
                let p = world.pos[i as usize];
                let q = arena.walls[w as usize].closest_point(p);
                let d = q - p;
                let dist = d.length();
                if dist >= BODY_RADIUS_M || dist == 0.0 {
                    continue;
                }
                let n = d / dist;
                let ri = n * (0.5 * (BODY_RADIUS_M + dist));
                self.push_contact(i, WALL_BIT | w, n, ri, DVec2::ZERO, FRICTION_ROBOT_WALL);
            }
            for c in &mut self.contacts {
                let key = c.key();
                let cached = if sub == 0 {
                    lookup_tick(key)
                } else {
                    self.previous
                        .binary_search_by_key(&key, |p| p.key)
                        .ok()
                        .map(|k| (self.previous[k].jn, self.previous[k].jt))
                };
                if let Some((jn, jt)) = cached {
                    c.jn = jn;
                    c.jt = jt;
                }
            }
            if self.contacts.is_empty() {
                // Nothing touches in this sub-step: the bodies are free (same result, less work).
                for &m in group.members {
                    let m = m as usize;
                    motor::warm_start(world, m);
                    motor::converge(world, m, target_v[m], target_w[m]);
                }
                self.previous.clear();
                continue;
            }
            // 3. Warm start: contacts first, then the drive motors (Chipmunk's order).
            for k in 0..self.contacts.len() {
                let c = self.contacts[k];
                apply(world, &c, c.n * c.jn + perp(c.n) * c.jt);
            }
            for &m in group.members {
                motor::warm_start(world, m as usize);
            }
            // 4. Velocity iterations.
            // Once an iteration changes nothing, the remaining ones would not either.
            for _ in 0..SOLVER_ITERATIONS {
                let mut change: f64 = 0.0;
                for k in 0..self.contacts.len() {
                    let c = &mut self.contacts[k];
                    let vi =
                        point_velocity(world.vel[c.i as usize], world.omega[c.i as usize], c.ri);
                    let vo = if c.is_wall() {
                        DVec2::ZERO
                    } else {
                        point_velocity(
                            world.vel[c.other as usize],
                            world.omega[c.other as usize],
                            c.ro,
                        )
                    };
                    let vr = vo - vi;
                    let t = perp(c.n);
                    let jn_old = c.jn;
                    c.jn = (jn_old - vr.dot(c.n) * c.n_mass).max(0.0);
                    let jt_max = c.friction * c.jn;
                    let jt_old = c.jt;
                    c.jt = (jt_old - vr.dot(t) * c.t_mass).clamp(-jt_max, jt_max);
                    let j = c.n * (c.jn - jn_old) + t * (c.jt - jt_old);
                    change = change.max(j.abs().max_element());
                    let c = *c;
                    apply(world, &c, j);
                }
                for &m in group.members {
                    let m = m as usize;
                    change = change.max(motor::iterate(world, m, target_v[m], target_w[m]));
                }
                if change < GROUP_CONVERGED {
                    break;
                }
            }

            // 5. Keep this sub-step's impulses for the next one.
            self.previous.clear();
            self.previous
                .extend(self.contacts.iter().map(|c| CachedImpulse {
                    key: c.key(),
                    jn: c.jn,
                    jt: c.jt,
                }));
            self.previous.sort_unstable_by_key(|c| c.key);
        }
        out.extend_from_slice(&self.previous);
    }

    fn push_contact(&mut self, i: u32, other: u32, n: DVec2, ri: DVec2, ro: DVec2, friction: f64) {
        let t = perp(n);
        let wall = other & WALL_BIT != 0;
        let inv_other = if wall { 0.0 } else { INV_MASS };
        let rot_other = if wall { 0.0 } else { INV_INERTIA };
        let kn = INV_MASS
            + inv_other
            + INV_INERTIA * cross(ri, n).powi(2)
            + rot_other * cross(ro, n).powi(2);
        let kt = INV_MASS
            + inv_other
            + INV_INERTIA * cross(ri, t).powi(2)
            + rot_other * cross(ro, t).powi(2);
        self.contacts.push(Contact {
            i,
            other,
            n,
            ri,
            ro,
            n_mass: 1.0 / kn,
            t_mass: 1.0 / kt,
            friction,
            jn: 0.0,
            jt: 0.0,
        });
    }
}

/// Applies impulse `j` to the other body and `-j` to robot `i` at the contact point.
#[inline]
fn apply(world: &mut World, c: &Contact, j: DVec2) {
    let i = c.i as usize;
    world.vel[i] -= j * INV_MASS;
    world.omega[i] -= INV_INERTIA * cross(c.ri, j);
    if !c.is_wall() {
        let o = c.other as usize;
        world.vel[o] += j * INV_MASS;
        world.omega[o] += INV_INERTIA * cross(c.ro, j);
    }
}
