//! The dynamic state of a run: the robots as a struct of arrays, indexed by robot id.

use crate::robot_api::Actuation;
use glam::DVec2;

/// Index of a robot in the world (also its broadcast id).
pub type RobotId = usize;

/// Plain, cloneable state of every robot. Controllers never see it.
#[derive(Debug, Clone, Default)]
pub struct World {
    /// Completed control steps.
    pub tick: u32,
    /// Centre positions, m.
    pub pos: Vec<DVec2>,
    /// Headings, radians in [-pi, pi).
    pub heading: Vec<f64>,
    /// Unit vectors along the headings (cos, sin), kept in step with `heading`.
    pub facing: Vec<DVec2>,
    /// Linear velocities, m/s.
    pub vel: Vec<DVec2>,
    /// Angular velocities, rad/s.
    pub omega: Vec<f64>,
    /// Last wheel command of each controller (applied during the next step's physics).
    pub command: Vec<Actuation>,
    /// Accumulated impulse of each robot's linear drive motor (warm start, as Chipmunk keeps it).
    pub(crate) motor_impulse: Vec<DVec2>,
    /// Accumulated impulse of each robot's angular drive motor.
    pub(crate) motor_angular_impulse: Vec<f64>,
}

impl World {
    /// A world with robots at rest at the given poses.
    pub fn new(poses: &[(DVec2, f64)]) -> World {
        let n = poses.len();
        World {
            tick: 0,
            pos: poses.iter().map(|p| p.0).collect(),
            heading: poses.iter().map(|p| p.1).collect(),
            facing: poses.iter().map(|p| crate::geometry::dir(p.1)).collect(),
            vel: vec![DVec2::ZERO; n],
            omega: vec![0.0; n],
            command: vec![Actuation::STOP; n],
            motor_impulse: vec![DVec2::ZERO; n],
            motor_angular_impulse: vec![0.0; n],
        }
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// Whether there are no robots.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }
}

const _: () = {
    const fn assert_send_clone<T: Send + Clone>() {}
    assert_send_clone::<World>();
};
