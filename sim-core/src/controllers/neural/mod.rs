//! Neural control software: EvoStick's perceptron ([`network`]) on the RM1.1 inputs ([`inputs`]),
//! run as a [`Controller`] by [`NeuralController`]. The same controller is an Arlequin NN module:
//! the Arlequin FSM calls [`NeuralController::enter`] when it enters the module's state.

pub mod gray;
pub mod inputs;
pub mod neat;
pub mod network;
pub mod text;

pub use inputs::Rm11;
pub use neat::{NeatError, NeatErrorKind, read_neat_genome, write_neat_genome};
pub use network::{Network, NetworkError};
pub use text::{parse_network, print_network};

use crate::controllers::Controller;
use crate::rng::Rng;
use crate::robot_api::{Actuation, Percept};

/// One robot running an EvoStick network on its own RM1.1 model.
///
/// Each step ([`Controller::step`]): [`NeuralController::observe`] the percept (RAB packets,
/// ground history, light, proximity), then [`NeuralController::act`]: build the 25 inputs and
/// return the network's wheel speeds. Purely reactive otherwise: no obstacle-avoidance wrapper, no
/// smoothing. The controller's generator is used only for gray ground inputs.
///
/// As an Arlequin module, the FSM splits the step in the reference order: `observe` (the DAO is
/// updated before the FSM step), then `enter` if the state is being entered, then `act`.
#[derive(Debug, Clone)]
pub struct NeuralController {
    network: Network,
    model: Rm11,
}

impl NeuralController {
    /// A controller running `network`, in its start state.
    pub fn new(network: Network) -> Self {
        NeuralController {
            network,
            model: Rm11::new(),
        }
    }

    /// The network.
    pub fn network(&self) -> &Network {
        &self.network
    }

    /// The reference-model state (ground history, RAB buffer, neighbour count).
    pub fn model(&self) -> &Rm11 {
        &self.model
    }

    /// What the reference does when an Arlequin state running this module is entered: the network
    /// is flushed (a no-op for a perceptron, which has no activation state) and the reference
    /// model is `Reset`, which empties the RAB message buffer (the packets observed this step
    /// included) and zeroes the wheel speeds (overwritten by the next [`NeuralController::act`]).
    /// The ground history and this step's neighbour count are kept, as the reference's `Reset`
    /// does not touch them.
    pub fn enter(&mut self) {
        self.model.clear_messages();
    }

    /// Feeds this step's percept to the reference model.
    pub fn observe(&mut self, percept: &Percept<'_>) {
        self.model.observe(percept);
    }

    /// The wheel speeds for the observed step: the network applied to the RM1.1 inputs.
    pub fn act(&mut self, rng: &mut Rng) -> Actuation {
        let x = self.model.inputs(rng);
        self.network.wheels(&x)
    }
}

impl Controller for NeuralController {
    /// Clears the reference-model state: ground history, RAB buffer and its clock, neighbour
    /// count, stored readings.
    fn reset(&mut self) {
        self.model.reset();
    }

    fn step(&mut self, percept: &Percept<'_>, rng: &mut Rng) -> Actuation {
        self.observe(percept);
        self.act(rng)
    }
}

#[cfg(test)]
mod tests {
    use super::inputs::{BIAS, GROUND, LIGHT, NEIGHBOURS, PROXIMITY, RAB};
    use super::network::N_WEIGHTS;
    use super::*;
    use crate::rng::Stream;
    use crate::robot_api::RabPacket;

    /// A network that reads a mix of every input group on both wheels.
    fn mixed() -> Network {
        let mut w = [0.0; N_WEIGHTS];
        w[PROXIMITY + 1] = -2.0;
        w[LIGHT + 7] = 1.5;
        w[GROUND] = 0.8;
        w[25 + GROUND + 2] = -0.7;
        w[25 + NEIGHBOURS] = 1.2;
        w[RAB] = 3.0;
        w[25 + RAB + 3] = -3.0;
        w[BIAS] = 0.1;
        w[25 + BIAS] = -0.2;
        Network::new(w).unwrap()
    }

    fn percepts(steps: usize) -> Vec<(Vec<RabPacket>, [f64; 8], [f64; 3])> {
        let mut r = Rng::stream(9, Stream::Model, 0);
        (0..steps)
            .map(|_| {
                let mut rab = Vec::new();
                for sender in 1..4 {
                    if r.uniform() < 0.4 {
                        rab.push(RabPacket {
                            sender,
                            range_cm: r.uniform_range(0.0, 60.0),
                            bearing: r.uniform_range(-3.0, 3.0),
                        });
                    }
                }
                let light = std::array::from_fn(|_| r.uniform());
                let ground = std::array::from_fn(|_| if r.uniform() < 0.5 { 0.5 } else { 1.0 });
                (rab, light, ground)
            })
            .collect()
    }

    fn run(c: &mut NeuralController, seed: u64) -> Vec<Actuation> {
        let mut rng = Rng::stream(seed, Stream::Controller, 0);
        percepts(60)
            .iter()
            .map(|(rab, light, ground)| {
                let p = Percept {
                    proximity: *light,
                    light: *light,
                    ground: *ground,
                    rab,
                    id: 0,
                };
                c.step(&p, &mut rng)
            })
            .collect()
    }

    #[test]
    fn runs_are_deterministic_and_reset_restores_the_start() {
        let mut a = NeuralController::new(mixed());
        let first = run(&mut a, 4);
        let mut b = NeuralController::new(mixed());
        assert_eq!(run(&mut b, 4), first);
        a.reset();
        assert!(a.model().rab().is_empty());
        assert_eq!(run(&mut a, 4), first, "reset = a fresh controller");
        // Another controller stream changes the gray draws, hence the speeds.
        let mut c = NeuralController::new(mixed());
        assert_ne!(run(&mut c, 5), first);
        assert!(
            first
                .iter()
                .all(|w| w.left_cm_s.abs() <= 12.0 && w.right_cm_s.abs() <= 12.0)
        );
    }

    #[test]
    fn enter_clears_the_message_buffer_only() {
        let mut c = NeuralController::new(mixed());
        let mut rng = Rng::stream(1, Stream::Controller, 0);
        let rab = [RabPacket {
            sender: 2,
            range_cm: 10.0,
            bearing: 0.5,
        }];
        let p = Percept {
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground: [1.0; 3],
            rab: &rab,
            id: 0,
        };
        for _ in 0..5 {
            c.step(&p, &mut rng);
        }
        assert_eq!(
            (c.model().rab().len(), c.model().ground_majority()),
            (5, 1.0)
        );
        c.observe(&p);
        c.enter();
        assert!(c.model().rab().is_empty());
        assert_eq!(c.model().neighbour_count(), 1);
        assert_eq!(c.model().ground_majority(), 1.0, "ground history kept");
        // The step's output sees an empty buffer: no RAB projection on the left wheel.
        let x = c.model().inputs(&mut rng);
        assert_eq!(&x[RAB..RAB + 4], &[0.0; 4]);
        assert_eq!(c.act(&mut rng), c.network().wheels(&x));
    }

    #[test]
    fn zero_network_stops_whatever_it_senses() {
        let mut c = NeuralController::new(Network::new([0.0; N_WEIGHTS]).unwrap());
        assert!(run(&mut c, 2).iter().all(|a| *a == Actuation::STOP));
    }
}
