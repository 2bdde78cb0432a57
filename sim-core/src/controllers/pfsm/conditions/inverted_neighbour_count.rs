//! Inverted neighbour count (condition id 4): fires with probability
//! 1 - 1 / (1 + exp(eta (xi - n))), n the number of neighbours heard this step.

use super::neighbour_count::logistic;
use crate::controllers::pfsm::rm12::Rm12;
use crate::rng::Rng;

/// Fires with probability 1 - [`logistic`]`(xi, eta, n)`: 0.5 at n = xi or with eta = 0, a step
/// "n < xi" when eta is large. One Bernoulli per check; xi - n in signed integers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InvertedNeighbourCount {
    xi: u32,
    eta: f64,
}

impl InvertedNeighbourCount {
    /// The condition with threshold `xi` and steepness `eta`.
    pub fn new(xi: u32, eta: f64) -> Self {
        InvertedNeighbourCount { xi, eta }
    }

    /// The success probability of [`Self::verify`] with the current neighbour count.
    #[inline]
    pub fn probability(&self, rm: &Rm12) -> f64 {
        1.0 - logistic(self.xi, self.eta, rm.neighbour_count())
    }

    /// One check: a Bernoulli draw with [`Self::probability`].
    #[inline]
    pub fn verify(&self, rm: &Rm12, rng: &mut Rng) -> bool {
        rng.bernoulli(self.probability(rm))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::conditions::Condition;
    use crate::controllers::pfsm::conditions::tests::{assert_frequency, rm_with_neighbours};

    #[test]
    fn probability_is_one_minus_the_logistic() {
        for n in [0, 2, 4, 6] {
            let rm = rm_with_neighbours(n);
            for (xi, eta) in [(4, 0.0), (4, 0.7), (2, 3.0), (10, 20.0)] {
                let c = Condition::InvertedNeighbourCount(InvertedNeighbourCount::new(xi, eta));
                let expected = 1.0 - 1.0 / (1.0 + (eta * (f64::from(xi) - f64::from(n))).exp());
                assert_frequency(&c, &rm, expected);
            }
        }
    }

    #[test]
    fn special_cases() {
        let c = InvertedNeighbourCount::new(3, 20.0);
        assert_eq!(c.probability(&rm_with_neighbours(3)), 0.5);
        assert!(c.probability(&rm_with_neighbours(2)) > 1.0 - 1e-8); // n < xi
        assert!(c.probability(&rm_with_neighbours(4)) < 1e-8);
        assert_eq!(
            InvertedNeighbourCount::new(7, 0.0).probability(&rm_with_neighbours(1)),
            0.5
        );
        let c = Condition::InvertedNeighbourCount(c);
        assert_frequency(&c, &rm_with_neighbours(3), 0.5);
    }
}
