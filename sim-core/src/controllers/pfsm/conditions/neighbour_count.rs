//! Neighbour count (condition id 3): fires with probability 1 / (1 + exp(eta (xi - n))), n the
//! number of neighbours heard this step.

use crate::controllers::pfsm::rm12::Rm12;
use crate::rng::Rng;

/// The logistic 1 / (1 + exp(eta (xi - n))), with xi - n taken in signed integers (the reference
/// fixed an unsigned underflow there): 0.5 at n = xi, 0.5 for every n when eta = 0, and a step
/// "n > xi" when eta is large.
#[inline]
pub fn logistic(xi: u32, eta: f64, n: u32) -> f64 {
    let diff = i64::from(xi) - i64::from(n);
    1.0 / (1.0 + (eta * diff as f64).exp())
}

/// Fires with probability 1 / (1 + exp(eta (xi - n))) ([`logistic`]); one Bernoulli per check.
///
/// xi is an integer (the reference stores it in 8 bits; the configuration parser truncates it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourCount {
    xi: u32,
    eta: f64,
}

impl NeighbourCount {
    /// The condition with threshold `xi` and steepness `eta`.
    pub fn new(xi: u32, eta: f64) -> Self {
        NeighbourCount { xi, eta }
    }

    /// The success probability of [`Self::verify`] with the current neighbour count.
    #[inline]
    pub fn probability(&self, rm: &Rm12) -> f64 {
        logistic(self.xi, self.eta, rm.neighbour_count())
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
    fn probability_follows_the_logistic() {
        for n in [0, 1, 3, 4, 5, 8] {
            let rm = rm_with_neighbours(n);
            for (xi, eta) in [(4, 0.0), (4, 0.5), (4, 2.0), (1, 1.3), (10, 0.2)] {
                let c = Condition::NeighbourCount(NeighbourCount::new(xi, eta));
                let expected = 1.0 / (1.0 + (eta * (f64::from(xi) - f64::from(n))).exp());
                assert_frequency(&c, &rm, expected);
            }
        }
    }

    #[test]
    fn special_cases() {
        // n = xi -> 0.5; eta = 0 -> 0.5 whatever n; large eta -> step "n > xi".
        assert_eq!(logistic(3, 7.0, 3), 0.5);
        assert_eq!(logistic(3, 0.0, 9), 0.5);
        assert_eq!(logistic(10, 0.0, 0), 0.5);
        assert!(logistic(3, 20.0, 2) < 1e-8 && logistic(3, 20.0, 4) > 1.0 - 1e-8);
        // Signed difference: n > xi does not underflow.
        assert!(logistic(1, 1.0, 200) > 0.999_999);
        let c = Condition::NeighbourCount(NeighbourCount::new(3, 20.0));
        assert_frequency(&c, &rm_with_neighbours(3), 0.5);
        assert_frequency(&c, &rm_with_neighbours(5), logistic(3, 20.0, 5));
        assert_frequency(&c, &rm_with_neighbours(0), logistic(3, 20.0, 0));
    }
}
