//! Pseudo-reality (Ligot and Birattari): a second simulation model used only to assess control
//! software. Besides stronger noise (wheels 0.15, message loss 0.90, light 0.9, see
//! [`ModelParams::PSEUDO_REALITY`]) it distorts, per robot, what the robot's controller reads and
//! commands, as the reference's pseudo-reality controller wrapper does: each proximity reading,
//! the range of each range-and-bearing packet, and each wheel speed pass through a distortion
//! T(x; f, M, alpha) whose shape (f) and strength (alpha) are drawn once per robot per run.
//!
//! T(x; f, M, alpha) with y = x / M: f = 0 gives y' = (1 - alpha) y + alpha y^2 (bends down),
//! f = 1 the inverse y' = (-(1 - alpha) + sqrt((1 - alpha)^2 + 4 alpha y)) / (2 alpha) (bends up);
//! the result is max(0, y' M). Both keep 0 and M fixed. alpha = u^power for u ~ U(0, 1), and 0 when
//! the power is 0 (no distortion). Wheel magnitudes use M = 16 cm/s and keep their sign, with
//! alpha scaled by `wheels_max_alpha`; ranges use M = 100 cm; proximity readings M = 1.
//!
//! The papers' distortion parameters were not published; the values of
//! [`Distortion::PSEUDO_REALITY`] are this project's choice (a moderate distortion of every
//! channel), not the papers'.

use crate::controllers::Controller;
use crate::rng::{Rng, Stream};
use crate::robot_api::{Actuation, Percept, RabPacket};
use serde::{Deserialize, Serialize};

/// The per-robot distortion family of pseudo-reality (all zero: none).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Distortion {
    /// alpha = u^power for each proximity sensor (0: no distortion).
    pub proximity_power: f64,
    /// alpha = u^power for the range of range-and-bearing packets (0: none).
    pub range_power: f64,
    /// alpha = u^power x `wheels_max_alpha` for the wheels (the same u as the range, as in the
    /// reference) (0: none).
    pub wheels_power: f64,
    /// Largest wheel alpha.
    pub wheels_max_alpha: f64,
}

impl Distortion {
    /// No distortion (the design model).
    pub const NONE: Distortion = Distortion {
        proximity_power: 0.0,
        range_power: 0.0,
        wheels_power: 0.0,
        wheels_max_alpha: 0.0,
    };
    /// The project's pseudo-reality distortion (invented values; see the module docs).
    pub const PSEUDO_REALITY: Distortion = Distortion {
        proximity_power: 1.0,
        range_power: 1.0,
        wheels_power: 1.0,
        wheels_max_alpha: 0.5,
    };

    /// Whether it changes anything.
    pub fn is_none(&self) -> bool {
        self.proximity_power == 0.0 && self.range_power == 0.0 && self.wheels_power == 0.0
    }

    /// Checks that every field is finite and non-negative, and the wheel alpha at most 1.
    pub fn validate(&self) -> Result<(), String> {
        for (name, v) in [
            ("proximity_power", self.proximity_power),
            ("range_power", self.range_power),
            ("wheels_power", self.wheels_power),
            ("wheels_max_alpha", self.wheels_max_alpha),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(format!("distortion {name} = {v} must be finite and >= 0"));
            }
        }
        if self.wheels_max_alpha > 1.0 {
            return Err(format!(
                "distortion wheels_max_alpha = {} must be at most 1",
                self.wheels_max_alpha
            ));
        }
        Ok(())
    }
}

/// The distortion T(x; f, M, alpha) (see the module docs).
pub fn distort(x: f64, bends_up: bool, max: f64, alpha: f64) -> f64 {
    if alpha <= 0.0 {
        return x;
    }
    let y = x / max;
    let y2 = if bends_up {
        (-(1.0 - alpha) + ((1.0 - alpha).powi(2) + 4.0 * alpha * y).max(0.0).sqrt()) / (2.0 * alpha)
    } else {
        (1.0 - alpha) * y + alpha * y * y
    };
    (y2 * max).max(0.0)
}

fn alpha(u: f64, power: f64) -> f64 {
    if power == 0.0 { 0.0 } else { u.powf(power) }
}

/// One robot's drawn distortion.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Drawn {
    proximity: [(bool, f64); 8],
    range: (bool, f64),
    wheels: [(bool, f64); 2],
}

impl Drawn {
    fn draw(d: &Distortion, rng: &mut Rng) -> Drawn {
        let shared = rng.uniform();
        let range = (rng.uniform() < 0.5, alpha(shared, d.range_power));
        let wheel_alpha = alpha(shared, d.wheels_power) * d.wheels_max_alpha;
        let wheels = [
            (rng.uniform() < 0.5, wheel_alpha),
            (rng.uniform() < 0.5, wheel_alpha),
        ];
        let proximity = std::array::from_fn(|_| {
            let f = rng.uniform() < 0.5;
            (f, alpha(rng.uniform(), d.proximity_power))
        });
        Drawn {
            proximity,
            range,
            wheels,
        }
    }
}

/// A controller seen through one robot's pseudo-reality distortion.
#[derive(Debug, Clone)]
pub struct Distorted<C> {
    inner: C,
    drawn: Drawn,
    packets: Vec<RabPacket>,
}

/// Largest wheel speed of the wheel distortion, cm/s (the reference's M).
const WHEEL_M_CM_S: f64 = 16.0;
/// Largest range of the range distortion, cm.
const RANGE_M_CM: f64 = 100.0;

impl<C: Controller> Distorted<C> {
    /// Wraps robot `robot`'s controller; its distortion is drawn from the run's model stream.
    pub fn new(inner: C, distortion: &Distortion, seed: u64, robot: u64) -> Distorted<C> {
        let mut rng = Rng::stream(seed, Stream::Model, robot);
        Distorted {
            inner,
            drawn: Drawn::draw(distortion, &mut rng),
            packets: Vec::new(),
        }
    }

    /// The wrapped controller.
    pub fn inner(&self) -> &C {
        &self.inner
    }
}

impl<C: Controller> Controller for Distorted<C> {
    fn reset(&mut self) {
        self.inner.reset();
    }

    fn step(&mut self, percept: &Percept<'_>, rng: &mut Rng) -> Actuation {
        let d = self.drawn;
        let mut proximity = percept.proximity;
        for (v, (f, a)) in proximity.iter_mut().zip(d.proximity) {
            *v = distort(*v, f, 1.0, a);
        }
        self.packets.clear();
        self.packets.extend(percept.rab.iter().map(|p| RabPacket {
            range_cm: distort(p.range_cm.max(0.0), d.range.0, RANGE_M_CM, d.range.1),
            ..*p
        }));
        let seen = Percept {
            proximity,
            rab: &self.packets,
            ..*percept
        };
        let a = self.inner.step(&seen, rng);
        let wheel =
            |v: f64, (f, alpha): (bool, f64)| v.signum() * distort(v.abs(), f, WHEEL_M_CM_S, alpha);
        Actuation::new(
            wheel(a.left_cm_s, d.wheels[0]),
            wheel(a.right_cm_s, d.wheels[1]),
        )
    }

    fn state(&self) -> Option<usize> {
        self.inner.state()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_distortion_keeps_its_ends_and_bends_as_documented() {
        for bends_up in [false, true] {
            for a in [0.1, 0.5, 1.0] {
                assert!((distort(0.0, bends_up, 16.0, a)).abs() < 1e-12);
                assert!((distort(16.0, bends_up, 16.0, a) - 16.0).abs() < 1e-9);
                let mid = distort(8.0, bends_up, 16.0, a);
                if bends_up {
                    assert!(mid > 8.0, "{mid}")
                } else {
                    assert!(mid < 8.0, "{mid}")
                }
                // The two shapes are inverses of each other.
                let back = distort(distort(5.0, false, 16.0, a), true, 16.0, a);
                assert!((back - 5.0).abs() < 1e-9, "{back}");
            }
        }
        assert_eq!(distort(3.0, true, 16.0, 0.0), 3.0);
        assert!(Distortion::NONE.is_none() && !Distortion::PSEUDO_REALITY.is_none());
        assert!(
            Distortion {
                wheels_max_alpha: 2.0,
                ..Distortion::NONE
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn draws_are_per_robot_and_reproducible() {
        let d = Distortion::PSEUDO_REALITY;
        let a = Drawn::draw(&d, &mut Rng::stream(1, Stream::Model, 3));
        let b = Drawn::draw(&d, &mut Rng::stream(1, Stream::Model, 3));
        let c = Drawn::draw(&d, &mut Rng::stream(1, Stream::Model, 4));
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a.wheels[0].1 <= 0.5 && a.wheels[0].1 == a.wheels[1].1);
    }
}
