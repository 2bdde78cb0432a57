//! The PFSM runtime: Chocolate's probabilistic finite-state machine running its behaviours and
//! conditions on the RM1.2 reference model, as a [`Controller`].

use super::behaviours::Behaviour;
use super::rm12::Rm12;
use super::spec::FsmSpec;
use super::transitions::{Transition, TransitionRunner};
use crate::controllers::Controller;
use crate::rng::Rng;
use crate::robot_api::{Actuation, Percept};

/// One state: its behaviour and its outgoing transitions in creation order.
#[derive(Debug, Clone, PartialEq)]
struct State {
    behaviour: Behaviour,
    transitions: Vec<Transition>,
}

/// A running Chocolate PFSM for one robot, with its own RM1.2 model.
///
/// Semantics: the transition rule of [`super::transitions`]; on the entry step the state's
/// behaviour is reset before it acts.
#[derive(Debug, Clone)]
pub struct Pfsm {
    states: Vec<State>,
    runner: TransitionRunner,
    rm: Rm12,
}

impl Pfsm {
    /// Builds the machine described by `spec`, in its start state. The spec is assumed valid
    /// (see the separate validator); it must have at least one state.
    ///
    /// # Panics
    /// If `spec` has no state or a transition targets a missing state.
    pub fn new(spec: &FsmSpec) -> Pfsm {
        assert!(!spec.states.is_empty(), "a PFSM needs at least one state");
        let states: Vec<State> = spec
            .states
            .iter()
            .map(|s| State {
                behaviour: Behaviour::from_spec(&s.behaviour),
                transitions: s
                    .transitions
                    .iter()
                    .map(|t| Transition::from_spec(t, spec.states.len()))
                    .collect(),
            })
            .collect();
        let most = states
            .iter()
            .map(|s| s.transitions.len())
            .max()
            .unwrap_or(0);
        let mut pfsm = Pfsm {
            states,
            runner: TransitionRunner::new(most),
            rm: Rm12::new(),
        };
        pfsm.reset();
        pfsm
    }

    /// The robot's RM1.2 model (its pre-processed readings and RAB buffer).
    pub fn rm12(&self) -> &Rm12 {
        &self.rm
    }

    /// The index of the current state.
    pub fn current_state(&self) -> usize {
        self.runner.current()
    }

    /// Whether the next step is the first one spent in the current state.
    pub fn is_entering(&self) -> bool {
        self.runner.is_entering()
    }

    /// The behaviour of state `index` (with its current internal state).
    pub fn behaviour(&self, index: usize) -> &Behaviour {
        &self.states[index].behaviour
    }

    /// Number of states.
    pub fn num_states(&self) -> usize {
        self.states.len()
    }

    /// One FSM step on the model's current readings: returns this step's wheel speeds (cm/s).
    pub fn fsm_step(&mut self, rng: &mut Rng) -> Actuation {
        let state = &mut self.states[self.runner.current()];
        if self.runner.is_entering() {
            state.behaviour.reset();
        }
        let wheels = state.behaviour.step(&self.rm, rng);
        self.runner.step(&state.transitions, &self.rm, rng);
        wheels
    }
}

impl Controller for Pfsm {
    /// Back to the start state: state 0 to be entered, every behaviour reset, the RM1.2 model
    /// cleared (ground history, RAB buffer and its clock).
    fn reset(&mut self) {
        self.runner.reset();
        self.states.iter_mut().for_each(|s| s.behaviour.reset());
        self.rm.reset();
    }

    /// The reference controller step: RAB packets to the model, ground history, light,
    /// proximity, one FSM step, and its wheel speeds.
    fn step(&mut self, percept: &Percept<'_>, rng: &mut Rng) -> Actuation {
        self.rm.update(percept);
        self.fsm_step(rng)
    }

    fn state(&self) -> Option<usize> {
        Some(self.runner.current())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::behaviours::exploration::Mode;
    use crate::controllers::pfsm::spec::{BehaviourSpec, ConditionSpec, StateSpec, TransitionSpec};
    use crate::rng::Stream;
    use crate::robot_api::RabPacket;

    const AHEAD: Actuation = Actuation {
        left_cm_s: 12.0,
        right_cm_s: 12.0,
    };

    fn state(behaviour: BehaviourSpec, transitions: &[(usize, ConditionSpec)]) -> StateSpec {
        let transitions = transitions
            .iter()
            .map(|&(target, condition)| TransitionSpec { target, condition });
        StateSpec {
            behaviour,
            transitions: transitions.collect(),
        }
    }

    fn fixed(p: f64) -> ConditionSpec {
        ConditionSpec::FixedProbability { p }
    }

    fn percept<'a>(proximity: [f64; 8], rab: &'a [RabPacket]) -> Percept<'a> {
        Percept {
            proximity,
            light: [0.0; 8],
            ground: [0.5; 3],
            rab,
            id: 0,
        }
    }

    fn rng(seed: u64) -> Rng {
        Rng::stream(seed, Stream::Controller, 0)
    }

    #[test]
    fn transition_fires_on_the_second_step_and_acts_on_the_third() {
        let spec = FsmSpec {
            states: vec![
                state(BehaviourSpec::Stop, &[(1, fixed(1.0))]),
                state(BehaviourSpec::Phototaxis, &[]),
            ],
        };
        let mut fsm = Pfsm::new(&spec);
        let mut r = rng(1);
        let p = percept([0.0; 8], &[]);
        assert_eq!(fsm.state(), Some(0));
        assert_eq!(fsm.step(&p, &mut r), Actuation::STOP); // entry step: nothing checked
        assert_eq!(fsm.state(), Some(0));
        assert_eq!(fsm.step(&p, &mut r), Actuation::STOP); // fires, but stop acted this step
        assert_eq!(fsm.state(), Some(1));
        assert!(fsm.is_entering());
        for _ in 0..50 {
            assert_eq!(fsm.step(&p, &mut r), AHEAD); // no transitions: stays for ever
            assert_eq!(fsm.state(), Some(1));
        }
    }

    #[test]
    fn random_check_order() {
        let spec = FsmSpec {
            states: vec![
                state(BehaviourSpec::Stop, &[(1, fixed(1.0)), (2, fixed(1.0))]),
                state(BehaviourSpec::Stop, &[]),
                state(BehaviourSpec::Stop, &[]),
            ],
        };
        let mut fsm = Pfsm::new(&spec);
        let mut r = rng(2);
        let p = percept([0.0; 8], &[]);
        let runs = 20_000;
        let mut to_one = 0;
        for _ in 0..runs {
            fsm.reset();
            fsm.step(&p, &mut r);
            fsm.step(&p, &mut r);
            to_one += u32::from(fsm.state() == Some(1));
        }
        let f = f64::from(to_one) / f64::from(runs);
        assert!((f - 0.5).abs() < 0.015, "fraction to state 1: {f}");
    }

    #[test]
    fn no_draw_for_unchecked_transitions() {
        // Two transitions: shuffle (one draw), then the first checked one fires (one Bernoulli);
        // the second is never checked.
        let spec = FsmSpec {
            states: vec![
                state(BehaviourSpec::Stop, &[(1, fixed(1.0)), (1, fixed(0.5))]),
                state(BehaviourSpec::Stop, &[]),
            ],
        };
        for seed in 0..50 {
            let mut fsm = Pfsm::new(&spec);
            let mut r = rng(seed);
            let p = percept([0.0; 8], &[]);
            let mut twin = r.clone();
            fsm.step(&p, &mut r); // entry: no draw at all
            assert_eq!(r.clone().next_u64(), twin.clone().next_u64());
            fsm.step(&p, &mut r);
            let mut order = [0usize, 1];
            twin.shuffle(&mut order);
            let first = twin.bernoulli(if order[0] == 0 { 1.0 } else { 0.5 });
            if !first {
                twin.next_u32(); // the second one was reached
            }
            assert_eq!(fsm.state(), Some(1));
            assert_eq!(r.next_u64(), twin.next_u64(), "seed {seed}");
        }
        // A floor condition on the wrong floor draws nothing (and a single transition is not
        // shuffled by a draw either).
        let spec = FsmSpec {
            states: vec![
                state(
                    BehaviourSpec::Stop,
                    &[(1, ConditionSpec::BlackFloor { p: 1.0 })],
                ),
                state(BehaviourSpec::Stop, &[]),
            ],
        };
        let mut fsm = Pfsm::new(&spec);
        let mut r = rng(3);
        let twin = r.clone();
        for _ in 0..20 {
            fsm.step(&percept([0.0; 8], &[]), &mut r);
        }
        assert_eq!(fsm.state(), Some(0));
        assert_eq!(r.clone().next_u64(), twin.clone().next_u64());
    }

    #[test]
    fn behaviour_is_reset_on_entry() {
        // Exploration turning -> (neighbours heard) stop -> (fixed 1) exploration again.
        let count = ConditionSpec::NeighbourCount { xi: 1, eta: 20.0 };
        let spec = FsmSpec {
            states: vec![
                state(BehaviourSpec::Exploration { rwm: 100 }, &[(1, count)]),
                state(BehaviourSpec::Stop, &[(0, fixed(1.0))]),
            ],
        };
        let mut prox = [0.0; 8];
        prox[7] = 1.0; // front-right: turn left
        let crowd: Vec<RabPacket> = (1..=5)
            .map(|i| RabPacket {
                sender: i,
                range_cm: 30.0,
                bearing: 1.0,
            })
            .collect();
        let left = Actuation::new(-12.0, 12.0);
        let mut seed = 0;
        loop {
            let mut fsm = Pfsm::new(&spec);
            let mut r = rng(seed);
            seed += 1;
            assert_eq!(fsm.step(&percept(prox, &[]), &mut r), AHEAD); // detects, draws k
            assert_eq!(fsm.step(&percept(prox, &crowd), &mut r), left); // turns; leaves
            let Behaviour::Exploration(e) = fsm.behaviour(0) else {
                unreachable!()
            };
            if fsm.state() != Some(1) || e.mode() != Mode::ObstacleAvoidance {
                continue; // want: left while still in the middle of a turn
            }
            assert_eq!(fsm.step(&percept(prox, &[]), &mut r), Actuation::STOP);
            assert_eq!(fsm.step(&percept(prox, &[]), &mut r), Actuation::STOP);
            assert_eq!(fsm.state(), Some(0));
            // Re-entered: random walk again (straight on the detection step), not turning.
            assert_eq!(fsm.step(&percept(prox, &[]), &mut r), AHEAD);
            break;
        }
    }

    #[test]
    fn reset_restores_the_start() {
        let spec = FsmSpec {
            states: vec![
                state(BehaviourSpec::Attraction { att: 3.0 }, &[(1, fixed(1.0))]),
                state(BehaviourSpec::Stop, &[]),
            ],
        };
        let mut fsm = Pfsm::new(&spec);
        let mut r = rng(4);
        let packets = [RabPacket {
            sender: 2,
            range_cm: 10.0,
            bearing: 0.5,
        }];
        let p = Percept {
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground: [0.0; 3],
            rab: &packets,
            id: 1,
        };
        for _ in 0..4 {
            fsm.step(&p, &mut r);
        }
        assert_eq!(fsm.state(), Some(1));
        assert_eq!(fsm.rm12().rab().len(), 4);
        assert_eq!(fsm.rm12().ground_reading(), 0.0);
        fsm.reset();
        assert_eq!((fsm.state(), fsm.is_entering()), (Some(0), true));
        assert!(fsm.rm12().rab().is_empty());
        assert_eq!(fsm.rm12().neighbour_count(), 0);
        // Ground history cleared: gray again for the first 3 steps.
        fsm.step(&p, &mut r);
        assert_eq!(fsm.rm12().ground_reading(), 0.5);
        assert_eq!(fsm.rm12().rab().len(), 1);
    }

    #[test]
    fn controller_step_feeds_the_model_before_the_behaviour() {
        // Attraction sees this step's packet (and drops its own id).
        let spec = FsmSpec {
            states: vec![state(BehaviourSpec::Attraction { att: 1.0 }, &[])],
        };
        let mut fsm = Pfsm::new(&spec);
        let mut r = rng(5);
        let packets = [
            RabPacket {
                sender: 3,
                range_cm: 0.0,
                bearing: std::f64::consts::FRAC_PI_2,
            },
            RabPacket {
                sender: 7,
                range_cm: 0.0,
                bearing: -1.0,
            },
        ];
        let p = Percept {
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground: [0.5; 3],
            rab: &packets,
            id: 7,
        };
        let a = fsm.step(&p, &mut r);
        assert!(a.left_cm_s.abs() < 1e-9 && a.right_cm_s == 12.0);
        assert_eq!(fsm.rm12().neighbour_count(), 1);
        assert_eq!(fsm.num_states(), 1);
    }
}
