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
const MAX_ANGULAR_IMPULSE: f64 = MAX_DRIVE_TORQUE_N_M * SUBSTEP_S;
pub(super) const INV_MASS: f64 = 1.0 / MASS_KG;
pub(super) const INV_INERTIA: f64 = 1.0 / INERTIA_KG_M2;
/// Below this (N s) an iteration has converged for a free body; further iterations change
/// nothing beyond rounding, so the free-body path stops early.
const CONVERGED: f64 = 1e-15;
/// Velocities below this (m/s or rad/s) count as rest for a robot whose wheels are stopped.
const REST: f64 = 1e-9;

/// The dynamic state of one robot during a physics step, with its drive targets.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Body {
    pub vel: DVec2,
    pub omega: f64,
    /// Accumulated impulse of the linear motor (kept between sub-steps and steps).
    pub jl: DVec2,
    /// Accumulated impulse of the angular motor.
    pub ja: f64,
    /// Target linear velocity (the control body's), fixed for the whole step.
    pub tv: DVec2,
    /// Target angular velocity.
    pub tw: f64,
}

impl Body {
    /// Robot `i`'s state with the given targets.
    #[inline]
    pub fn load(world: &World, i: usize, tv: DVec2, tw: f64) -> Body {
        Body {
            vel: world.vel[i],
            omega: world.omega[i],
            jl: world.motor_impulse[i],
            ja: world.motor_angular_impulse[i],
            tv,
            tw,
        }
    }

    /// Writes the state back to robot `i`.
    #[inline]
    pub fn store(&self, world: &mut World, i: usize) {
        world.vel[i] = self.vel;
        world.omega[i] = self.omega;
        world.motor_impulse[i] = self.jl;
        world.motor_angular_impulse[i] = self.ja;
    }

    /// Applies the motors' accumulated impulses of the last sub-step (warm start).
    #[inline]
    pub fn warm_start(&mut self) {
        self.vel += self.jl * INV_MASS;
        self.omega += self.ja * INV_INERTIA;
    }

    /// One solver iteration of both motors; returns the size of the impulse applied.
    #[inline]
    pub fn iterate(&mut self) -> f64 {
        let (linear, angular) = self.iterate_parts();
        linear.max(angular)
    }

    /// [`Body::iterate`] returning the sizes of the linear and angular impulses separately.
    #[inline]
    pub fn iterate_parts(&mut self) -> (f64, f64) {
        let old = self.jl;
        self.jl = (old + (self.tv - self.vel) * MASS_KG).clamp_length_max(MAX_IMPULSE);
        let dj = self.jl - old;
        self.vel += dj * INV_MASS;
        let old_w = self.ja;
        self.ja = (old_w + (self.tw - self.omega) * INERTIA_KG_M2)
            .clamp(-MAX_ANGULAR_IMPULSE, MAX_ANGULAR_IMPULSE);
        self.omega += (self.ja - old_w) * INV_INERTIA;
        (dj.abs().max_element(), (self.ja - old_w).abs())
    }

    /// The solver iterations of a body with no contact: they stop as soon as nothing changes.
    #[inline]
    pub fn converge(&mut self) {
        for _ in 0..SOLVER_ITERATIONS {
            if self.iterate() < CONVERGED {
                break;
            }
        }
    }

    /// A robot with stopped wheels that is not moving stays exactly where it is; the solver would
    /// only produce rounding noise. Its motor impulses are cleared, as they converge to zero.
    #[inline]
    pub fn settle_if_at_rest(&mut self) -> bool {
        let rest = self.tv == DVec2::ZERO
            && self.tw == 0.0
            && self.vel.length_squared() < REST * REST
            && self.omega.abs() < REST;
        if rest {
            *self = Body::default();
        }
        rest
    }

    /// A whole control step of a robot that touches nothing.
    ///
    /// When the velocity change asked of the motors fits within one sub-step's impulse limit
    /// (always, except when a fast robot turns sharply), Chipmunk's ten sub-steps have a closed
    /// form: the first moves at the old velocity and ends at the target with the whole impulse
    /// accumulated; the second's warm start overshoots by that impulse and its iterations take it
    /// back; from then on the body moves at its target with nothing accumulated. Otherwise the
    /// sub-steps are run one by one.
    #[inline]
    pub fn free_step(&mut self, pos: &mut DVec2, heading: &mut f64) {
        let linear = (self.tv - self.vel) * MASS_KG;
        let angular = (self.tw - self.omega) * INERTIA_KG_M2;
        if linear.length_squared() <= MAX_IMPULSE * MAX_IMPULSE
            && angular.abs() <= MAX_ANGULAR_IMPULSE
        {
            let rest = (SUBSTEPS - 1) as f64 * SUBSTEP_S;
            *pos += self.vel * SUBSTEP_S + self.tv * rest;
            *heading += self.omega * SUBSTEP_S + self.tw * rest;
            *self = Body {
                vel: self.tv,
                omega: self.tw,
                tv: self.tv,
                tw: self.tw,
                ..Body::default()
            };
            return;
        }
        for _ in 0..SUBSTEPS {
            *pos += self.vel * SUBSTEP_S;
            *heading += self.omega * SUBSTEP_S;
            self.warm_start();
            self.converge();
        }
    }
}
