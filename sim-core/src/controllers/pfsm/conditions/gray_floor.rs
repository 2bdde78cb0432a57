//! Gray floor (condition id 1): fires with probability beta per step while the RM1.2 ground
//! reading is gray.

use super::{BLACK_MAX, WHITE_MIN};
use crate::controllers::pfsm::rm12::Rm12;
use crate::rng::Rng;

/// Fires with probability `p` (beta) per step on the gray floor: the ternary RM1.2 ground
/// reading strictly between 0.1 and 0.95.
///
/// It draws the Bernoulli only on that floor and returns false without drawing elsewhere.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrayFloor {
    p: f64,
}

impl GrayFloor {
    /// The condition with probability `p` per step.
    pub fn new(p: f64) -> Self {
        GrayFloor { p }
    }

    /// Whether the robot is on the gray floor (by the RM1.2 ground reading).
    #[inline]
    pub fn on_floor(rm: &Rm12) -> bool {
        Self::is_gray(rm.ground_reading())
    }

    /// Whether a ternary ground reading `g` counts as gray.
    #[inline]
    pub fn is_gray(g: f64) -> bool {
        g > BLACK_MAX && g < WHITE_MIN
    }

    /// One check: a Bernoulli(beta) draw on the gray floor, false (no draw) elsewhere.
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
    fn fires_with_beta_only_on_gray() {
        for g in [0.0, 0.5, 1.0] {
            let rm = rm_on(g);
            for p in [0.0, 0.3, 0.85, 1.0] {
                let c = Condition::GrayFloor(GrayFloor::new(p));
                if GrayFloor::on_floor(&rm) {
                    assert_frequency(&c, &rm, p);
                } else {
                    assert_eq!(frequency(&c, &rm, false), 0.0);
                }
            }
        }
        assert!(GrayFloor::on_floor(&rm_on(0.5)));
    }

    #[test]
    fn thresholds() {
        assert!(!GrayFloor::is_gray(0.1));
        assert!(GrayFloor::is_gray(0.1000001));
        assert!(GrayFloor::is_gray(0.9499999));
        assert!(!GrayFloor::is_gray(0.95));
    }
}
