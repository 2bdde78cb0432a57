//! The sequential-impulse solver of one contact group for one control step: Chipmunk 6's step
//! (integrate positions, find contacts, warm start, 10 velocity iterations over contacts and drive
//! motors) repeated over the 10 physics sub-steps, with the e-puck's parameters.
//!
//! The group's bodies are copied into a compact local array for the step. In a sub-step, members
//! that touch nothing are solved on their own (their motor iterations cannot interact with
//! anything), and the iterations stop early once an iteration changes no impulse measurably.

use super::motor::{Body, INV_INERTIA, INV_MASS};
use crate::arena::Arena;
use crate::geometry::cross;
use crate::params::{
    BODY_RADIUS_M, FRICTION_ROBOT_ROBOT, FRICTION_ROBOT_WALL, SOLVER_ITERATIONS, SUBSTEP_S,
    SUBSTEPS,
};
use crate::world::World;
use glam::DVec2;

/// An iteration whose largest impulse change is below this (N s; a velocity change of 2.5e-9
/// m/s) ends the sub-step's iterations: the remaining ones would move nothing measurably.
const GROUP_CONVERGED: f64 = 1e-9;
/// Marks the `other` side of a contact as a wall (static body) rather than a robot.
pub(super) const WALL_BIT: u32 = 1 << 31;
/// Local index standing for a static wall.
const STATIC: u16 = u16::MAX;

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
    key: u64,
    /// Local index of the robot.
    a: u16,
    /// Local index of the other robot, or `STATIC`.
    b: u16,
    /// From `a` towards the other body.
    n: DVec2,
    ra: DVec2,
    rb: DVec2,
    n_mass: f64,
    t_mass: f64,
    friction: f64,
    jn: f64,
    jt: f64,
}

#[inline]
fn perp(v: DVec2) -> DVec2 {
    DVec2::new(-v.y, v.x)
}

/// Reusable buffers of the solver.
#[derive(Debug, Default, Clone)]
pub(super) struct GroupSolver {
    bodies: Vec<Body>,
    touching: Vec<bool>,
    pairs: Vec<(u16, u16)>,
    walls: Vec<(u16, u32)>,
    contacts: Vec<Contact>,
    previous: Vec<CachedImpulse>,
}

/// One contact group: its robots (sorted), candidate robot pairs and candidate robot-wall pairs.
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
        let members = group.members;
        let local = |g: u32| members.binary_search(&g).expect("pair member in group") as u16;
        self.bodies.clear();
        self.bodies.extend(members.iter().map(|&m| {
            let m = m as usize;
            Body::load(world, m, target_v[m], target_w[m])
        }));
        self.pairs.clear();
        self.pairs
            .extend(group.pairs.iter().map(|&(i, j)| (local(i), local(j))));
        self.walls.clear();
        self.walls
            .extend(group.walls.iter().map(|&(i, w)| (local(i), w)));
        self.previous.clear();
        for sub in 0..SUBSTEPS {
            // 1. Integrate positions with the velocities solved in the previous sub-step.
            for (k, &m) in members.iter().enumerate() {
                let m = m as usize;
                world.pos[m] += self.bodies[k].vel * SUBSTEP_S;
                world.heading[m] += self.bodies[k].omega * SUBSTEP_S;
            }
            // 2. Narrow phase, with warm-start impulses from the previous sub-step (or step).
            self.find_contacts(world, arena, members);
            self.touching.clear();
            self.touching.resize(members.len(), false);
            let previous = if sub == 0 { cache } else { &self.previous[..] };
            for c in &mut self.contacts {
                if let Ok(k) = previous.binary_search_by_key(&c.key, |p| p.key) {
                    c.jn = previous[k].jn;
                    c.jt = previous[k].jt;
                }
                self.touching[c.a as usize] = true;
                if c.b != STATIC {
                    self.touching[c.b as usize] = true;
                }
            }
            // 3. Members touching nothing in this sub-step are free.
            for (body, &touching) in self.bodies.iter_mut().zip(&self.touching) {
                if !touching {
                    body.warm_start();
                    body.converge();
                }
            }
            if !self.contacts.is_empty() {
                self.solve_contacts();
            }
            // 5. Keep this sub-step's impulses for the next one.
            self.previous.clear();
            self.previous
                .extend(self.contacts.iter().map(|c| CachedImpulse {
                    key: c.key,
                    jn: c.jn,
                    jt: c.jt,
                }));
            self.previous.sort_unstable_by_key(|c| c.key);
        }
        for (k, &m) in members.iter().enumerate() {
            self.bodies[k].store(world, m as usize);
        }
        out.extend_from_slice(&self.previous);
    }

    /// Warm start (contacts first, then motors, Chipmunk's order) and the velocity iterations
    /// over the contacts and the motors of the touching members.
    fn solve_contacts(&mut self) {
        let bodies = &mut self.bodies;
        for c in &self.contacts {
            apply(bodies, c, c.n * c.jn + perp(c.n) * c.jt);
        }
        for (body, &touching) in bodies.iter_mut().zip(&self.touching) {
            if touching {
                body.warm_start();
            }
        }
        for _ in 0..SOLVER_ITERATIONS {
            let mut change: f64 = 0.0;
            for c in &mut self.contacts {
                let a = bodies[c.a as usize];
                let va = a.vel + perp(c.ra) * a.omega;
                let vb = if c.b == STATIC {
                    DVec2::ZERO
                } else {
                    let b = bodies[c.b as usize];
                    b.vel + perp(c.rb) * b.omega
                };
                let vr = vb - va;
                let t = perp(c.n);
                let jn_old = c.jn;
                c.jn = (jn_old - vr.dot(c.n) * c.n_mass).max(0.0);
                let jt_max = c.friction * c.jn;
                let jt_old = c.jt;
                c.jt = (jt_old - vr.dot(t) * c.t_mass).clamp(-jt_max, jt_max);
                let j = c.n * (c.jn - jn_old) + t * (c.jt - jt_old);
                raise(&mut change, j.abs().max_element());
                apply(bodies, c, j);
            }
            for (body, &touching) in bodies.iter_mut().zip(&self.touching) {
                if touching {
                    // Raising by both parts equals raising by their (NaN-ignoring) max.
                    let (linear, angular) = body.iterate_parts();
                    raise(&mut change, linear);
                    raise(&mut change, angular);
                }
            }
            if change < GROUP_CONVERGED {
                break;
            }
        }
    }

    fn find_contacts(&mut self, world: &World, arena: &Arena, members: &[u32]) {
        self.contacts.clear();
        for &(a, b) in &self.pairs {
            let (ga, gb) = (members[a as usize], members[b as usize]);
            let d = world.pos[gb as usize] - world.pos[ga as usize];
            let dist2 = d.length_squared();
            if dist2 >= (2.0 * BODY_RADIUS_M).powi(2) {
                continue;
            }
            let dist = dist2.sqrt();
            let n = if dist > 0.0 { d / dist } else { DVec2::X };
            let key = (u64::from(ga) << 32) | u64::from(gb);
            self.contacts.push(contact(
                key,
                a,
                b,
                n,
                d * 0.5,
                -d * 0.5,
                FRICTION_ROBOT_ROBOT,
            ));
        }
        for &(a, w) in &self.walls {
            let ga = members[a as usize];
            let p = world.pos[ga as usize];
            let wall = &arena.walls[w as usize];
            let q = wall.closest_point(p);
            let d = q - p;
            let mut dist = d.length();
            if dist >= BODY_RADIUS_M {
                continue;
            }
            let n = if dist > 0.0 {
                d / dist
            } else {
                // The centre is inside the box (a robot placed before the box existed, as in
                // SCA): Chipmunk's circle-polygon query takes the face of least penetration, so
                // the contact only stops motion deeper in, and the robot leaves by that face.
                let (outward, depth) = wall.nearest_face(p);
                dist = -depth;
                -outward
            };
            // Chipmunk puts the contact point midway between the two surfaces.
            let ra = n * (0.5 * (BODY_RADIUS_M + dist));
            let key = (u64::from(ga) << 32) | u64::from(WALL_BIT | w);
            self.contacts.push(contact(
                key,
                a,
                STATIC,
                n,
                ra,
                DVec2::ZERO,
                FRICTION_ROBOT_WALL,
            ));
        }
    }
}

/// `*change = change.max(v)` for a `change` that is never NaN, as one comparison: a NaN `v` is
/// ignored by both, and `change` only feeds the convergence test, so the two agree on it.
#[inline]
fn raise(change: &mut f64, v: f64) {
    if v > *change {
        *change = v;
    }
}

fn contact(key: u64, a: u16, b: u16, n: DVec2, ra: DVec2, rb: DVec2, friction: f64) -> Contact {
    let t = perp(n);
    let (inv_m, inv_i) = if b == STATIC {
        (0.0, 0.0)
    } else {
        (INV_MASS, INV_INERTIA)
    };
    let kn = INV_MASS + inv_m + INV_INERTIA * cross(ra, n).powi(2) + inv_i * cross(rb, n).powi(2);
    let kt = INV_MASS + inv_m + INV_INERTIA * cross(ra, t).powi(2) + inv_i * cross(rb, t).powi(2);
    Contact {
        key,
        a,
        b,
        n,
        ra,
        rb,
        n_mass: 1.0 / kn,
        t_mass: 1.0 / kt,
        friction,
        jn: 0.0,
        jt: 0.0,
    }
}

/// Applies impulse `j` to the other body and `-j` to body `a` at the contact point.
#[inline]
fn apply(bodies: &mut [Body], c: &Contact, j: DVec2) {
    let a = &mut bodies[c.a as usize];
    a.vel -= j * INV_MASS;
    a.omega -= INV_INERTIA * cross(c.ra, j);
    if c.b != STATIC {
        let b = &mut bodies[c.b as usize];
        b.vel += j * INV_MASS;
        b.omega += INV_INERTIA * cross(c.rb, j);
    }
}
