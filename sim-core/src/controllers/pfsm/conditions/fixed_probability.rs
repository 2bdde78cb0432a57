//! Fixed probability (condition id 5): fires with probability beta per step, whatever it senses.

use crate::controllers::pfsm::rm12::Rm12;
use crate::rng::Rng;

/// Fires with probability `p` (beta) per check; one Bernoulli per check (even for p = 0 or 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedProbability {
    p: f64,
}

impl FixedProbability {
    /// The condition with probability `p` per step.
    pub fn new(p: f64) -> Self {
        FixedProbability { p }
    }

    /// The success probability of [`Self::verify`]: beta.
    #[inline]
    pub fn probability(&self, _rm: &Rm12) -> f64 {
        self.p
    }

    /// One check: a Bernoulli(beta) draw.
    #[inline]
    pub fn verify(&self, _rm: &Rm12, rng: &mut Rng) -> bool {
        rng.bernoulli(self.p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::conditions::Condition;
    use crate::controllers::pfsm::conditions::tests::{assert_frequency, rm_on};

    #[test]
    fn fires_with_beta_anywhere() {
        for g in [0.0, 0.5, 1.0] {
            for p in [0.0, 0.02, 0.5, 0.97, 1.0] {
                assert_frequency(
                    &Condition::FixedProbability(FixedProbability::new(p)),
                    &rm_on(g),
                    p,
                );
            }
        }
    }
}
