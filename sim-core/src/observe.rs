//! Watching a run without changing it: [`evaluate_observed`] runs exactly what
//! [`crate::evaluate`] runs (the same set-up, controllers, distortions and steps) and shows an
//! [`Observer`] the simulation after placement and after every control step. Pictures and replays
//! are made this way, so they can never drift from the evaluation they show.

use crate::arena::Arena;
use crate::controllers::Controller;
use crate::evaluate::{EvalError, EvalKey, Evaluation};
use crate::missions::MissionKind;
use crate::simulation::Simulation;
use crate::world::World;

/// What an observer may read of a running simulation.
pub trait RunView {
    /// The arena.
    fn arena(&self) -> &Arena;
    /// The mission's loop functions (floor colour, score so far).
    fn mission(&self) -> &MissionKind;
    /// The robots' state.
    fn world(&self) -> &World;
    /// The current state of robot `i`'s controller, when it has states.
    fn controller_state(&self, i: usize) -> Option<usize>;
}

impl<C: Controller> RunView for Simulation<MissionKind, C> {
    fn arena(&self) -> &Arena {
        Simulation::arena(self)
    }
    fn mission(&self) -> &MissionKind {
        Simulation::mission(self)
    }
    fn world(&self) -> &World {
        Simulation::world(self)
    }
    fn controller_state(&self, i: usize) -> Option<usize> {
        self.controllers()[i].state()
    }
}

/// Sees a run: `step` 0 after placement, then `step` k after the k-th control step.
pub trait Observer {
    /// Called once per step with the simulation as it stands.
    fn observe(&mut self, step: u32, run: &dyn RunView);
}

/// The observer that sees nothing ([`crate::evaluate`] runs with it; it costs nothing).
impl Observer for () {
    #[inline(always)]
    fn observe(&mut self, _step: u32, _run: &dyn RunView) {}
}

/// [`crate::evaluate`], showing `observer` the run step by step.
pub fn evaluate_observed<O: Observer>(
    key: &EvalKey,
    observer: &mut O,
) -> Result<Evaluation, EvalError> {
    crate::evaluate::evaluate_with(key, observer)
}
