//! Exploration (behaviour id 0): a straight random walk that turns on the spot for a random number
//! of steps when an obstacle is perceived in front.

use std::f64::consts::FRAC_PI_2;

use crate::controllers::pfsm::rm12::{MAX_SPEED_CM_S, Rm12};
use crate::rng::Rng;
use crate::robot_api::Actuation;

/// The proximity value from which exploration sees an obstacle (if it is in front).
pub const OBSTACLE_THRESHOLD: f64 = 0.1;

/// What exploration is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Straight on at full speed, watching for obstacles.
    RandomWalk,
    /// Turning on the spot.
    ObstacleAvoidance,
}

/// Which way exploration turns in [`Mode::ObstacleAvoidance`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Turn {
    /// Counter-clockwise: wheels (-12, +12). Chosen for an obstacle on the right.
    Left,
    /// Clockwise: wheels (+12, -12).
    Right,
}

/// Exploration with parameter `rwm` = tau.
///
/// Random walk: wheels (12, 12); if the RM1.2 proximity value is >= 0.1 and its angle is in
/// [-pi/2, pi/2] (front half-plane), switch to obstacle avoidance with k = `rng.uniform_int(0,
/// tau)` turn steps and a turn to the left if the angle is < 0 (obstacle on the right), else to the
/// right; the wheels stay (12, 12) on that step. Obstacle avoidance: decrement the counter, turn on
/// the spot, and go back to the random walk once the counter is <= 0.
///
/// Reference quirk: the draw maps floor(u * tau), so k is in 0..tau-1 (tau itself is never drawn
/// here, since u < 1), and because the counter is decremented before the test the robot turns for
/// max(k, 1) steps: tau = 1 always turns exactly one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exploration {
    tau: u32,
    mode: Mode,
    turn: Turn,
    turn_steps: i64,
}

impl Exploration {
    /// An exploration behaviour with tau = `rwm`, in its reset state.
    pub fn new(rwm: u32) -> Self {
        Exploration {
            tau: rwm,
            mode: Mode::RandomWalk,
            turn: Turn::Left,
            turn_steps: 0,
        }
    }

    /// Back to the random walk with no pending turn (done on every state entry).
    #[inline]
    pub fn reset(&mut self) {
        self.mode = Mode::RandomWalk;
        self.turn_steps = 0;
    }

    /// tau, the exclusive upper bound of the drawn turn count.
    pub fn tau(&self) -> u32 {
        self.tau
    }

    /// The current mode.
    pub fn mode(&self) -> Mode {
        self.mode
    }

    /// The remaining turn counter (meaningful in obstacle avoidance).
    pub fn turn_steps(&self) -> i64 {
        self.turn_steps
    }

    /// One control step. Draws from `rng` only when an obstacle is detected.
    pub fn step(&mut self, rm: &Rm12, rng: &mut Rng) -> Actuation {
        match self.mode {
            Mode::RandomWalk => {
                let obstacle = rm.proximity_reading_from(OBSTACLE_THRESHOLD);
                if let Some(p) = obstacle.filter(|p| (-FRAC_PI_2..=FRAC_PI_2).contains(&p.angle)) {
                    self.mode = Mode::ObstacleAvoidance;
                    self.turn_steps = i64::from(rng.uniform_int(0, self.tau));
                    self.turn = if p.angle < 0.0 {
                        Turn::Left
                    } else {
                        Turn::Right
                    };
                }
                Actuation::new(MAX_SPEED_CM_S, MAX_SPEED_CM_S)
            }
            Mode::ObstacleAvoidance => {
                self.turn_steps -= 1;
                let out = match self.turn {
                    Turn::Left => Actuation::new(-MAX_SPEED_CM_S, MAX_SPEED_CM_S),
                    Turn::Right => Actuation::new(MAX_SPEED_CM_S, -MAX_SPEED_CM_S),
                };
                if self.turn_steps <= 0 {
                    self.mode = Mode::RandomWalk;
                }
                out
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    const LEFT: Actuation = Actuation {
        left_cm_s: -12.0,
        right_cm_s: 12.0,
    };
    const RIGHT: Actuation = Actuation {
        left_cm_s: 12.0,
        right_cm_s: -12.0,
    };
    const AHEAD: Actuation = Actuation {
        left_cm_s: 12.0,
        right_cm_s: 12.0,
    };

    fn rm_with(sensor: usize, value: f64) -> Rm12 {
        let mut rm = Rm12::new();
        let mut prox = [0.0; 8];
        prox[sensor] = value;
        rm.set_proximity(prox);
        rm
    }

    /// Number of turning steps after a detection, and their direction.
    fn count_turns(e: &mut Exploration, rng: &mut Rng, expected: Actuation) -> u32 {
        let clear = Rm12::new();
        let mut n = 0;
        while e.mode() == Mode::ObstacleAvoidance {
            assert_eq!(e.step(&clear, rng), expected);
            n += 1;
        }
        n
    }

    #[test]
    fn obstacle_front_right_turns_left_for_max_k_1_steps() {
        let obstacle = rm_with(7, 0.5); // ~343 degrees = -17 degrees
        let mut seen = [false; 5];
        for seed in 0..200 {
            let mut rng = Rng::stream(seed, Stream::Controller, 0);
            let mut e = Exploration::new(5);
            let k = rng.clone().uniform_int(0, 5);
            seen[k as usize] = true;
            assert_eq!(e.step(&obstacle, &mut rng), AHEAD); // detection step still goes straight
            assert_eq!(e.mode(), Mode::ObstacleAvoidance);
            assert_eq!(count_turns(&mut e, &mut rng, LEFT), k.max(1));
            assert_eq!(e.step(&Rm12::new(), &mut rng), AHEAD);
        }
        assert!(
            seen.iter().all(|&s| s),
            "every k in 0..tau-1 drawn: {seen:?}"
        );
    }

    #[test]
    fn obstacle_front_left_turns_right() {
        let mut rng = Rng::stream(3, Stream::Controller, 0);
        let mut e = Exploration::new(10);
        assert_eq!(e.step(&rm_with(1, 0.3), &mut rng), AHEAD);
        assert!(count_turns(&mut e, &mut rng, RIGHT) >= 1);
    }

    #[test]
    fn tau_one_always_turns_exactly_one_step() {
        let obstacle = rm_with(0, 1.0);
        let mut rng = Rng::stream(11, Stream::Controller, 0);
        let mut e = Exploration::new(1);
        for _ in 0..1000 {
            assert_eq!(e.step(&obstacle, &mut rng), AHEAD);
            assert_eq!(e.step(&obstacle, &mut rng), RIGHT);
        }
    }

    #[test]
    fn ignores_weak_and_rear_obstacles_without_drawing() {
        let mut rng = Rng::stream(1, Stream::Controller, 0);
        let before = rng.clone().next_u64();
        let mut e = Exploration::new(50);
        for rm in [
            rm_with(0, 0.099),
            rm_with(3, 1.0),
            rm_with(4, 1.0),
            Rm12::new(),
        ] {
            assert_eq!(e.step(&rm, &mut rng), AHEAD);
            assert_eq!(e.mode(), Mode::RandomWalk);
        }
        assert_eq!(rng.next_u64(), before);
        // The side sensor at exactly pi/2 is inside [-pi/2, pi/2].
        e.step(&rm_with(2, 0.5), &mut rng);
        assert_eq!(e.mode(), Mode::ObstacleAvoidance);
    }

    #[test]
    fn reset_returns_to_random_walk() {
        let mut rng = Rng::stream(2, Stream::Controller, 0);
        let mut e = Exploration::new(100);
        let obstacle = rm_with(7, 1.0);
        while e.mode() == Mode::RandomWalk || e.turn_steps() < 2 {
            e.reset();
            e.step(&obstacle, &mut rng);
        }
        e.reset();
        assert_eq!((e.mode(), e.turn_steps()), (Mode::RandomWalk, 0));
        assert_eq!(e.step(&Rm12::new(), &mut rng), AHEAD);
    }
}
