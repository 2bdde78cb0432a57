//! AutoMoDe-Arlequin's control software: Chocolate's PFSM (same transitions, conditions and
//! semantics) whose states run neural modules instead of hand-coded behaviours. State i runs the
//! module of its behaviour id (0 exploration .. 5 repulsion) of a set of six EvoStick networks.
//!
//! As in the reference, the networks read the RM1.1 inputs (`neural::Rm11`), the conditions read
//! the same ground majority and neighbour count as Chocolate's (kept here by an RM1.2 model), and
//! entering a neural state resets the reference model, which clears the message buffer (this
//! step's packets included); Chocolate's modules have no such side effect.

use super::Controller;
use super::neural::{Network, Rm11};
use super::pfsm::FsmSpec;
use super::pfsm::rm12::Rm12;
use super::pfsm::transitions::{Transition, TransitionRunner};
use crate::rng::Rng;
use crate::robot_api::{Actuation, Percept};
use std::sync::Arc;

/// The six modules, indexed by behaviour id.
pub type Modules = [Network; 6];

/// A running Arlequin PFSM for one robot.
#[derive(Debug, Clone)]
pub struct ArlequinFsm {
    /// Module id and transitions of each state.
    states: Vec<(usize, Vec<Transition>)>,
    modules: Arc<Modules>,
    runner: TransitionRunner,
    inputs: Rm11,
    conditions: Rm12,
}

impl ArlequinFsm {
    /// The machine of `spec` (behaviour ids select modules; parameters are ignored) over
    /// `modules`, in its start state. The spec is assumed valid.
    pub fn new(spec: &FsmSpec, modules: Arc<Modules>) -> ArlequinFsm {
        let states = spec
            .states
            .iter()
            .map(|s| {
                let transitions = s
                    .transitions
                    .iter()
                    .map(|t| Transition::from_spec(t, spec.states.len()))
                    .collect();
                (usize::from(s.behaviour.id()), transitions)
            })
            .collect::<Vec<(usize, Vec<Transition>)>>();
        let most = states.iter().map(|s| s.1.len()).max().unwrap_or(0);
        ArlequinFsm {
            states,
            modules,
            runner: TransitionRunner::new(most),
            inputs: Rm11::new(),
            conditions: Rm12::new(),
        }
    }
}

impl Controller for ArlequinFsm {
    fn reset(&mut self) {
        self.runner.reset();
        self.inputs.reset();
        self.conditions.reset();
    }

    /// Reference models updated, then one FSM step: on entry the model is reset (message buffer
    /// cleared); the module acts; then the transition rule of Chocolate
    /// ([`super::pfsm::transitions`]).
    fn step(&mut self, percept: &Percept<'_>, rng: &mut Rng) -> Actuation {
        self.inputs.observe(percept);
        self.conditions.update(percept);
        let (module, transitions) = &self.states[self.runner.current()];
        if self.runner.is_entering() {
            self.inputs.clear_messages();
        }
        let wheels = self.modules[*module].wheels(&self.inputs.inputs(rng));
        self.runner.step(transitions, &self.conditions, rng);
        wheels
    }

    fn state(&self) -> Option<usize> {
        Some(self.runner.current())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::parse_arlequin_config;
    use crate::rng::Stream;

    fn modules() -> Arc<Modules> {
        // Module k drives both wheels at a speed that identifies it: bias weight (input 24).
        Arc::new(std::array::from_fn(|k| {
            let mut w = [0.0; 50];
            w[24] = k as f64 * 0.1;
            w[25 + 24] = k as f64 * 0.1;
            Network::new(w).unwrap()
        }))
    }

    #[test]
    fn states_run_their_modules_and_transitions_follow_chocolate_semantics() {
        let spec =
            parse_arlequin_config("--nstates 2 --s0 4 --n0 1 --n0x0 0 --c0x0 5 --p0x0 1 --s1 1")
                .unwrap();
        let m = modules();
        let mut fsm = ArlequinFsm::new(&spec, m.clone());
        let mut rng = Rng::stream(1, Stream::Controller, 0);
        let p = Percept {
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground: [0.5; 3],
            rab: &[],
            id: 0,
        };
        let input = |fsm: &ArlequinFsm| {
            fsm.inputs
                .inputs(&mut Rng::stream(9, Stream::Controller, 0))
        };
        // Step 1: entry into state 0 (module 4); no condition checked.
        let a = fsm.step(&p, &mut rng);
        assert_eq!(a, m[4].wheels(&input(&fsm)));
        assert_eq!(fsm.state(), Some(0));
        // Step 2: the fixed-probability-1 transition fires after the module acted.
        fsm.step(&p, &mut rng);
        assert_eq!(fsm.state(), Some(1));
        // Step 3: state 1 runs module 1 and has no transitions.
        let a = fsm.step(&p, &mut rng);
        assert_eq!(a, m[1].wheels(&input(&fsm)));
        assert_eq!(fsm.state(), Some(1));
    }

    #[test]
    fn behaviour_parameters_are_refused_in_arlequin_strings() {
        let e = parse_arlequin_config("--nstates 1 --s0 0 --rwm0 5").unwrap_err();
        assert!(e.to_string().contains("no behaviour parameters"), "{e}");
        let spec = parse_arlequin_config("--nstates 1 --s0 0").unwrap();
        assert_eq!(
            crate::controllers::pfsm::print_arlequin_config(&spec),
            "--nstates 1 --s0 0"
        );
    }
}
