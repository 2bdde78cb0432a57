//! Control software: the `Controller` trait and its implementations (Chocolate's PFSM, EvoStick's perceptron).

pub mod arlequin;
pub mod neural;
pub mod pfsm;

use crate::rng::Rng;
use crate::robot_api::{Actuation, Percept};

/// A robot's control software: it sees only a [`Percept`] and returns only an [`Actuation`].
///
/// One instance runs one robot. `rng` is the robot's own controller stream (AutoMoDe's DAO owns a
/// per-robot generator that behaviours and conditions draw from).
pub trait Controller {
    /// Returns the controller to its initial state (start of a run).
    fn reset(&mut self);
    /// One control step: reads the percept, returns the wheel speeds for the next step.
    fn step(&mut self, percept: &Percept<'_>, rng: &mut Rng) -> Actuation;
    /// The index of the active state, for controllers that have states (rendering, diagnostics).
    fn state(&self) -> Option<usize> {
        None
    }
}
