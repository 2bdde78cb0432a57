//! Chocolate's six conditions (transition guards), their closed-enum dispatch and shared test
//! helpers. Conditions keep no state; each check draws at most one
//! Bernoulli from the robot's generator, and the floor conditions draw only on the right floor.

pub mod black_floor;
pub mod fixed_probability;
pub mod gray_floor;
pub mod inverted_neighbour_count;
pub mod neighbour_count;
pub mod white_floor;

pub use black_floor::BlackFloor;
pub use fixed_probability::FixedProbability;
pub use gray_floor::GrayFloor;
pub use inverted_neighbour_count::InvertedNeighbourCount;
pub use neighbour_count::NeighbourCount;
pub use white_floor::WhiteFloor;

use super::rm12::Rm12;
use super::spec::ConditionSpec;
use crate::rng::Rng;

/// The ternary ground reading is black at or below this.
pub const BLACK_MAX: f64 = 0.1;
/// The ternary ground reading is white at or above this (gray is strictly between the two).
pub const WHITE_MIN: f64 = 0.95;

/// One condition instance with its parameters, dispatched by `match`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Condition {
    /// Id 0.
    BlackFloor(BlackFloor),
    /// Id 1.
    GrayFloor(GrayFloor),
    /// Id 2.
    WhiteFloor(WhiteFloor),
    /// Id 3.
    NeighbourCount(NeighbourCount),
    /// Id 4.
    InvertedNeighbourCount(InvertedNeighbourCount),
    /// Id 5.
    FixedProbability(FixedProbability),
}

impl Condition {
    /// Builds the condition described by `spec`.
    pub fn from_spec(spec: &ConditionSpec) -> Self {
        match *spec {
            ConditionSpec::BlackFloor { p } => Condition::BlackFloor(BlackFloor::new(p)),
            ConditionSpec::GrayFloor { p } => Condition::GrayFloor(GrayFloor::new(p)),
            ConditionSpec::WhiteFloor { p } => Condition::WhiteFloor(WhiteFloor::new(p)),
            ConditionSpec::NeighbourCount { xi, eta } => {
                Condition::NeighbourCount(NeighbourCount::new(xi, eta))
            }
            ConditionSpec::InvertedNeighbourCount { xi, eta } => {
                Condition::InvertedNeighbourCount(InvertedNeighbourCount::new(xi, eta))
            }
            ConditionSpec::FixedProbability { p } => {
                Condition::FixedProbability(FixedProbability::new(p))
            }
        }
    }

    /// The reference's `Verify()`: whether the transition fires this step. Draws at most one
    /// Bernoulli from `rng`.
    #[inline]
    pub fn verify(&self, rm: &Rm12, rng: &mut Rng) -> bool {
        match self {
            Condition::BlackFloor(c) => c.verify(rm, rng),
            Condition::GrayFloor(c) => c.verify(rm, rng),
            Condition::WhiteFloor(c) => c.verify(rm, rng),
            Condition::NeighbourCount(c) => c.verify(rm, rng),
            Condition::InvertedNeighbourCount(c) => c.verify(rm, rng),
            Condition::FixedProbability(c) => c.verify(rm, rng),
        }
    }

    /// The probability that [`Condition::verify`] returns true in the current model state.
    pub fn probability(&self, rm: &Rm12) -> f64 {
        match self {
            Condition::BlackFloor(c) => c.probability(rm),
            Condition::GrayFloor(c) => c.probability(rm),
            Condition::WhiteFloor(c) => c.probability(rm),
            Condition::NeighbourCount(c) => c.probability(rm),
            Condition::InvertedNeighbourCount(c) => c.probability(rm),
            Condition::FixedProbability(c) => c.probability(rm),
        }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::rng::Stream;
    use crate::robot_api::RabPacket;

    /// A model whose ternary ground reading is `g` (0, 0.5 or 1).
    pub(crate) fn rm_on(g: f64) -> Rm12 {
        let mut rm = Rm12::new();
        (0..5).for_each(|_| rm.push_ground([g; 3]));
        assert_eq!(rm.ground_reading(), g);
        rm
    }

    /// A model hearing `n` neighbours this step.
    pub(crate) fn rm_with_neighbours(n: u32) -> Rm12 {
        let mut rm = Rm12::new();
        let packets: Vec<RabPacket> = (1..=n)
            .map(|i| RabPacket {
                sender: i,
                range_cm: 20.0,
                bearing: 1.0,
            })
            .collect();
        rm.set_rab_packets(&packets, 0);
        assert_eq!(rm.neighbour_count(), n);
        rm
    }

    /// Fraction of `n` checks that succeed; also asserts one draw per check (or none).
    pub(crate) fn frequency(c: &Condition, rm: &Rm12, draws_expected: bool) -> f64 {
        let n = 100_000;
        let mut rng = Rng::stream(9, Stream::Controller, 1);
        let mut hits = 0u32;
        for _ in 0..n {
            let mut twin = rng.clone();
            hits += u32::from(c.verify(rm, &mut rng));
            if draws_expected {
                twin.next_u32();
            }
            assert_eq!(twin.next_u64(), rng.clone().next_u64(), "draw count");
        }
        f64::from(hits) / f64::from(n)
    }

    /// Asserts the measured frequency matches the formula within 4 standard errors.
    pub(crate) fn assert_frequency(c: &Condition, rm: &Rm12, expected: f64) {
        let f = frequency(c, rm, true);
        let tol = 4.0 * (expected * (1.0 - expected) / 100_000.0).sqrt() + 1e-9;
        assert!(
            (f - expected).abs() <= tol,
            "{c:?}: measured {f}, expected {expected}"
        );
        assert!((c.probability(rm) - expected).abs() < 1e-12);
    }

    #[test]
    fn dispatch_builds_every_condition() {
        let specs = [
            ConditionSpec::BlackFloor { p: 0.25 },
            ConditionSpec::GrayFloor { p: 0.25 },
            ConditionSpec::WhiteFloor { p: 0.25 },
            ConditionSpec::NeighbourCount { xi: 2, eta: 1.0 },
            ConditionSpec::InvertedNeighbourCount { xi: 2, eta: 1.0 },
            ConditionSpec::FixedProbability { p: 0.25 },
        ];
        let rm = rm_on(0.5);
        let expected = [
            0.0,
            0.25,
            0.0,
            1.0 / (1.0 + 2f64.exp()),
            1.0 - 1.0 / (1.0 + 2f64.exp()),
            0.25,
        ];
        for (s, e) in specs.iter().zip(expected) {
            let c = Condition::from_spec(s);
            assert!((c.probability(&rm) - e).abs() < 1e-12, "{s:?}");
        }
    }
}
