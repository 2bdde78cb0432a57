//! White floor (condition id 2): fires with probability beta per step while the RM1.2 ground
//! reading is white.

use super::WHITE_MIN;
use crate::controllers::pfsm::rm12::Rm12;
use crate::rng::Rng;

/// Fires with probability `p` (beta) per step on the white floor: the ternary RM1.2 ground
/// reading at or above 0.95.
///
/// It draws the Bernoulli only on that floor and returns false without drawing elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WhiteFloor {
    p: f64,
}

impl WhiteFloor {
    /// The condition with probability `p` per step.
    pub fn new(p: f64) -> Self {
        WhiteFloor { p }
    }

    /// Whether the robot is on the white floor (by the RM1.2 ground reading).
    #[inline]
    pub fn on_floor(rm: &Rm12) -> bool {
        Self::is_white(rm.ground_reading())
    }

    /// Whether a ternary ground reading `g` counts as white.
    #[inline]
    pub fn is_white(g: f64) -> bool {
        g >= WHITE_MIN
    }

    /// One check: a Bernoulli(beta) draw on the white floor, false (no draw) elsewhere.
    #[inline]
    pub fn verify(&self, rm: &Rm12, rng: &mut Rng) -> bool {
        Self::on_floor(rm) && rng.bernoulli(self.p)
    }

    /// The success probability of [`Self::verify`].
    pub fn probability(&self, rm: &Rm12) -> f64 {
        if Self::on_floor(rm) { self.p } else { 0.0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controllers::pfsm::conditions::Condition;
    use crate::controllers::pfsm::conditions::tests::{assert_frequency, frequency, rm_on};

    #[test]
    fn fires_with_beta_only_on_white() {
        for g in [0.0, 0.5, 1.0] {
            let rm = rm_on(g);
            for p in [0.0, 0.3, 0.85, 1.0] {
                let c = Condition::WhiteFloor(WhiteFloor::new(p));
                if WhiteFloor::on_floor(&rm) {
                    assert_frequency(&c, &rm, p);
                } else {
                    assert_eq!(frequency(&c, &rm, false), 0.0);
                }
            }
        }
        assert!(WhiteFloor::on_floor(&rm_on(1.0)));
    }

    #[test]
    fn thresholds() {
        assert!(WhiteFloor::is_white(0.95));
        assert!(!WhiteFloor::is_white(0.9499999));
        assert!(WhiteFloor::is_white(1.0));
    }
}
