//! Stop (behaviour id 1): both wheels stopped, every step.

use crate::controllers::pfsm::rm12::Rm12;
use crate::robot_api::Actuation;

/// Stop: (0, 0) every step. No parameters and no state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stop;

impl Stop {
    /// One control step: both wheels at 0.
    #[inline]
    pub fn step(&mut self, _rm: &Rm12) -> Actuation {
        Actuation::STOP
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stops_whatever_it_senses() {
        let mut rm = Rm12::new();
        rm.set_proximity([1.0; 8]);
        rm.set_light([1.0; 8]);
        assert_eq!(Stop.step(&rm), Actuation::STOP);
    }
}
