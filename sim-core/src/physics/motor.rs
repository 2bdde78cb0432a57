//! The e-puck's drive: a force-limited 2-D velocity motor (a pivot joint with max force 1.5 N and
//! no position correction) and an angular motor (a gear joint, 1.5 N m) towards the kinematic
//! control body's velocities, with Chipmunk's accumulated, clamped, warm-started impulses.

use crate::params::{
    INERTIA_KG_M2, MASS_KG, MAX_DRIVE_FORCE_N, MAX_DRIVE_TORQUE_N_M, SOLVER_ITERATIONS, SUBSTEP_S,
    SUBSTEPS,
};
use crate::world::World;
use glam::DVec2;

const MAX_IMPULSE: f64 = MAX_DRIVE_FORCE_N * SUBSTEP_S;
const INV_MASS: f64 = 1.0 / MASS_KG;
const INV_INERTIA: f64 = 1.0 / INERTIA_KG_M2;
const MAX_ANGULAR_IMPULSE: f64 = MAX_DRIVE_TORQUE_N_M * SUBSTEP_S;
/// Below this the solver has converged for a free body; further iterations change nothing
/// beyond rounding, so the free-body path stops early.
pub(super) const CONVERGED: f64 = 1e-15;
/// Velocity (m/s, rad/s) and impulse (N s) differences below this are rounding.
const STEADY: f64 = 1e-12;

/// Applies the motors' accumulated impulses of the last sub-step (warm start).
#[inline]
pub(super) fn warm_start(world: &mut World, i: usize) {
    world.vel[i] += world.motor_impulse[i] * INV_MASS;
    world.omega[i] += world.motor_angular_impulse[i] * INV_INERTIA;
}

/// One solver iteration of both motors of robot `i`; returns the size of the impulse applied.
#[inline]
pub(super) fn iterate(world: &mut World, i: usize, target_v: DVec2, target_w: f64) -> f64 {
    let j = (target_v - world.vel[i]) * MASS_KG;
    let old = world.motor_impulse[i];
    let new = (old + j).clamp_length_max(MAX_IMPULSE);
    world.motor_impulse[i] = new;
    let dj = new - old;
    world.vel[i] += dj * INV_MASS;

    let jw = (target_w - world.omega[i]) * INERTIA_KG_M2;
    let old_w = world.motor_angular_impulse[i];
    let new_w = (old_w + jw).clamp(-MAX_ANGULAR_IMPULSE, MAX_ANGULAR_IMPULSE);
    world.motor_angular_impulse[i] = new_w;
    world.omega[i] += (new_w - old_w) * INV_INERTIA;
    dj.abs().max_element().max((new_w - old_w).abs())
}

/// A whole control step of a robot that touches nothing.
///
/// When the velocity change asked of the motors fits within one sub-step's impulse limit (always,
/// except when a fast robot turns sharply), Chipmunk's ten sub-steps have a closed form: the first
/// moves at the old velocity and ends at the target with the whole impulse accumulated; the
/// second's warm start overshoots by that impulse and its iterations take it back; from then on
/// the body moves at its target with nothing accumulated. Otherwise the sub-steps are run one by
/// one until the motors are steady.
#[inline]
pub(super) fn free_step(world: &mut World, i: usize, target_v: DVec2, target_w: f64) {
    let linear = (target_v - world.vel[i]) * MASS_KG;
    let angular = (target_w - world.omega[i]) * INERTIA_KG_M2;
    if linear.length_squared() <= MAX_IMPULSE * MAX_IMPULSE && angular.abs() <= MAX_ANGULAR_IMPULSE
    {
        let rest = (SUBSTEPS - 1) as f64 * SUBSTEP_S;
        world.pos[i] += world.vel[i] * SUBSTEP_S + target_v * rest;
        world.heading[i] += world.omega[i] * SUBSTEP_S + target_w * rest;
        world.vel[i] = target_v;
        world.omega[i] = target_w;
        world.motor_impulse[i] = DVec2::ZERO;
        world.motor_angular_impulse[i] = 0.0;
        return;
    }
    for done in 0..SUBSTEPS {
        if steady(world, i, target_v, target_w) {
            let rest = (SUBSTEPS - done) as f64 * SUBSTEP_S;
            world.pos[i] += target_v * rest;
            world.heading[i] += target_w * rest;
            return;
        }
        world.pos[i] += world.vel[i] * SUBSTEP_S;
        world.heading[i] += world.omega[i] * SUBSTEP_S;
        warm_start(world, i);
        converge(world, i, target_v, target_w);
    }
}

/// Whether the motors hold the body at its targets with nothing left to apply; if so the state
/// is snapped to the exact targets (the difference is rounding).
#[inline]
fn steady(world: &mut World, i: usize, target_v: DVec2, target_w: f64) -> bool {
    let steady = (world.vel[i] - target_v).abs().max_element() < STEADY
        && (world.omega[i] - target_w).abs() < STEADY
        && world.motor_impulse[i].abs().max_element() < STEADY
        && world.motor_angular_impulse[i].abs() < STEADY;
    if steady {
        world.vel[i] = target_v;
        world.omega[i] = target_w;
        world.motor_impulse[i] = DVec2::ZERO;
        world.motor_angular_impulse[i] = 0.0;
    }
    steady
}

/// The solver iterations of a body with no contact: they stop as soon as nothing changes.
#[inline]
pub(super) fn converge(world: &mut World, i: usize, target_v: DVec2, target_w: f64) {
    for _ in 0..SOLVER_ITERATIONS {
        if iterate(world, i, target_v, target_w) < CONVERGED {
            break;
        }
    }
}
