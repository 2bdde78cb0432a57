//! The e-puck's drive: a force-limited 2-D velocity motor (a pivot joint with max force 1.5 N and
//! no position correction) and an angular motor (a gear joint, 1.5 N m) towards the kinematic
//! control body's velocities, with Chipmunk's accumulated, clamped, warm-started impulses.

use crate::params::{
    INERTIA_KG_M2, MASS_KG, MAX_DRIVE_FORCE_N, MAX_DRIVE_TORQUE_N_M, SOLVER_ITERATIONS, SUBSTEP_S,
};
use crate::world::World;
use glam::DVec2;

const MAX_IMPULSE: f64 = MAX_DRIVE_FORCE_N * SUBSTEP_S;
const MAX_ANGULAR_IMPULSE: f64 = MAX_DRIVE_TORQUE_N_M * SUBSTEP_S;
/// Below this the solver has converged for a free body; further iterations change nothing
/// beyond rounding, so the free-body path stops early.
const CONVERGED: f64 = 1e-15;

/// Applies the motors' accumulated impulses of the last sub-step (warm start).
#[inline]
pub(super) fn warm_start(world: &mut World, i: usize) {
    world.vel[i] += world.motor_impulse[i] / MASS_KG;
    world.omega[i] += world.motor_angular_impulse[i] / INERTIA_KG_M2;
}

/// One solver iteration of both motors of robot `i`; returns the size of the impulse applied.
#[inline]
pub(super) fn iterate(world: &mut World, i: usize, target_v: DVec2, target_w: f64) -> f64 {
    let j = (target_v - world.vel[i]) * MASS_KG;
    let old = world.motor_impulse[i];
    let new = (old + j).clamp_length_max(MAX_IMPULSE);
    world.motor_impulse[i] = new;
    let dj = new - old;
    world.vel[i] += dj / MASS_KG;

    let jw = (target_w - world.omega[i]) * INERTIA_KG_M2;
    let old_w = world.motor_angular_impulse[i];
    let new_w = (old_w + jw).clamp(-MAX_ANGULAR_IMPULSE, MAX_ANGULAR_IMPULSE);
    world.motor_angular_impulse[i] = new_w;
    world.omega[i] += (new_w - old_w) / INERTIA_KG_M2;
    dj.abs().max_element().max((new_w - old_w).abs())
}

/// One sub-step of a robot that touches nothing: integrate, warm start, iterate to convergence.
#[inline]
pub(super) fn free_substep(world: &mut World, i: usize, target_v: DVec2, target_w: f64) {
    world.pos[i] += world.vel[i] * SUBSTEP_S;
    world.heading[i] += world.omega[i] * SUBSTEP_S;
    warm_start(world, i);
    for _ in 0..SOLVER_ITERATIONS {
        if iterate(world, i, target_v, target_w) < CONVERGED {
            break;
        }
    }
}
