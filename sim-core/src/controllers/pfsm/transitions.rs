//! The transition rule of AutoMoDe's finite-state machines, shared by Chocolate's PFSM
//! ([`super::Pfsm`]) and Arlequin's ([`crate::controllers::arlequin::ArlequinFsm`]): the one place
//! that decides when a state is entered, which transitions are checked, in which order, and which
//! fires.
//!
//! Semantics (reference `AutoMoDeFiniteStateMachine`): the start state is 0, entered at
//! construction and at reset. Each step the current state acts first (its wheels are the step's
//! output even if a transition fires); then, on the entry step, the state's transitions are
//! collected in creation order and none is checked; on later steps that list is shuffled in place
//! with the robot's generator ([`Rng::shuffle`]), checked in that order, and the first success
//! fires: the new state is entered at the next step, and the remaining transitions are not checked
//! and draw nothing. A state without transitions keeps acting for ever.

use super::conditions::Condition;
use super::rm12::Rm12;
use super::spec::TransitionSpec;
use crate::rng::Rng;

/// One outgoing transition, ready to run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Transition {
    /// The state it leads to.
    pub target: usize,
    /// When it fires.
    pub condition: Condition,
}

impl Transition {
    /// The transition of `spec` in a machine of `states` states.
    ///
    /// # Panics
    /// If the target is not one of the `states` states.
    pub fn from_spec(spec: &TransitionSpec, states: usize) -> Transition {
        assert!(spec.target < states, "transition to a missing state");
        Transition {
            target: spec.target,
            condition: Condition::from_spec(&spec.condition),
        }
    }
}

/// Where a machine stands: its current state, whether that state is being entered, and the
/// current state's transitions in their present (shuffled) order.
#[derive(Debug, Clone)]
pub struct TransitionRunner {
    current: usize,
    entering: bool,
    active: Vec<Transition>,
}

impl TransitionRunner {
    /// At the start state, to be entered; room for `most` transitions per state.
    pub fn new(most: usize) -> TransitionRunner {
        TransitionRunner {
            current: 0,
            entering: true,
            active: Vec::with_capacity(most),
        }
    }

    /// Back to the start state, to be entered.
    pub fn reset(&mut self) {
        self.current = 0;
        self.entering = true;
        self.active.clear();
    }

    /// The index of the current state.
    pub fn current(&self) -> usize {
        self.current
    }

    /// Whether this step is the first one spent in the current state (the state resets what it
    /// must before acting).
    pub fn is_entering(&self) -> bool {
        self.entering
    }

    /// The transition step, after the current state has acted: `transitions` are the current
    /// state's, in creation order; `rm` is what the conditions read.
    #[inline]
    pub fn step(&mut self, transitions: &[Transition], rm: &Rm12, rng: &mut Rng) {
        if self.entering {
            self.active.clear();
            self.active.extend_from_slice(transitions);
            self.entering = false;
        } else {
            rng.shuffle(&mut self.active);
            if let Some(t) = self.active.iter().find(|t| t.condition.verify(rm, rng)) {
                self.current = t.target;
                self.entering = true;
            }
        }
    }
}
