//! The RM1.1 reference model as EvoStick and Arlequin's modules see it: the 25-value input vector
//! built from a [`Percept`] and the model's state (5-step ground history, RAB message buffer, this
//! step's neighbour count).
//!
//! # Input vector (indices as in the reference controller)
//! | index | input |
//! |---|---|
//! | 0-7 | the 8 raw proximity readings, unchanged |
//! | 8-15 | the 8 raw light readings, unchanged |
//! | 16-18 | ground (left, centre, right): the 5-step 11-of-15 majority gives 0 (black), 0.5 (gray) or 1 (white) for all three; black stays 0, white stays 1, gray is replaced, per sensor, by a reading of a real e-pucks' table drawn at random (see [`super::gray`]) |
//! | 19 | [`neighbour_input`]`(n) = 1 - 2 / (1 + e^n)`, n = distinct neighbours heard this step |
//! | 20-23 | `max(0, v . u_k)` for unit vectors u_k at 45, 135, 225, 315 degrees, v = [`rab_vector`] |
//! | 24 | bias = 1 |
//!
//! # The RAB vector v
//! The reference code has four versions of v, from 2017 to 2020. This module
//! implements the **2020 one** (ARGoS3-NEAT from 2020-09, "as defined in techrep", also the one of
//! the Nata repertoire trainer): v = A(1) rescaled to length `2 / (1 + e^-|A|) - 1`, where A(1) =
//! Σ polar(1 / (1 + range_cm), bearing) over every entry of the RAB message buffer (each
//! neighbour's packets of the last 11 steps, duplicates included, as in RM1.2). The alternatives,
//! not implemented: the 2017 version (the same formula over a plain 10-step window of messages, the
//! neighbour count also over that window); the 2018-05 to 2019-05 "centre of mass" (the mean of
//! polar(range_cm, bearing) over the buffer, not normalised, in cm: the 2019 Arlequin code); and the
//! 2019-05-28 version (A(1) without the rescaling).

use std::f64::consts::FRAC_1_SQRT_2;

use glam::DVec2;

use super::gray;
use super::network::N_INPUTS;
use crate::controllers::pfsm::rm12::{GroundHistory, RabBuffer};
use crate::rng::Rng;
use crate::robot_api::Percept;

/// First index of the 8 proximity inputs.
pub const PROXIMITY: usize = 0;
/// First index of the 8 light inputs.
pub const LIGHT: usize = 8;
/// First index of the 3 ground inputs (left, centre, right).
pub const GROUND: usize = 16;
/// Index of the neighbour-count input.
pub const NEIGHBOURS: usize = 19;
/// First index of the 4 RAB projections (45, 135, 225, 315 degrees).
pub const RAB: usize = 20;
/// Index of the bias input (always 1).
pub const BIAS: usize = 24;

/// Unit vectors of the four RAB projections: 45, 135, 225 and 315 degrees (robot frame).
pub const RAB_DIRECTIONS: [DVec2; 4] = [
    DVec2::new(FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    DVec2::new(-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    DVec2::new(-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    DVec2::new(FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
];

/// The neighbour-count input `z(n) = 1 - 2 / (1 + e^n)`: 0 for n = 0, about 0.46 for 1, 0.76 for
/// 2, tending to 1.
#[inline]
pub fn neighbour_input(n: u32) -> f64 {
    1.0 - 2.0 / (1.0 + f64::from(n).exp())
}

/// The 2020 RAB vector: `a` (the attraction vector A(1)) rescaled to length
/// `2 / (1 + e^-|a|) - 1`, i.e. tanh(|a| / 2), below 1. Zero for a zero `a`.
#[inline]
pub fn rab_vector(a: DVec2) -> DVec2 {
    let len = a.length();
    if len > 0.0 {
        a * ((2.0 / (1.0 + (-len).exp()) - 1.0) / len)
    } else {
        DVec2::ZERO
    }
}

/// The four projections `max(0, v . u_k)` of `v` on [`RAB_DIRECTIONS`].
#[inline]
pub fn rab_projections(v: DVec2) -> [f64; 4] {
    RAB_DIRECTIONS.map(|u| v.dot(u).max(0.0))
}

/// The RM1.1 state behind the inputs: the ground history, the RAB message buffer and this step's
/// neighbour count.
///
/// Feed it once per step with [`Rm11::observe`], then read [`Rm11::inputs`]. The reference's
/// order is: RAB packets (dedup, count, buffer), ground, light, proximity.
#[derive(Debug, Clone)]
pub struct Rm11 {
    proximity: [f64; 8],
    light: [f64; 8],
    /// The last 5 steps of ground samples (shared with RM1.2).
    ground: GroundHistory,
    rab: RabBuffer,
    neighbours: u32,
}

impl Default for Rm11 {
    fn default() -> Self {
        Self::new()
    }
}

impl Rm11 {
    /// The start state: empty ground history and RAB buffer, no neighbours.
    pub fn new() -> Self {
        Rm11 {
            proximity: [0.0; 8],
            light: [0.0; 8],
            ground: GroundHistory::default(),
            rab: RabBuffer::new(),
            neighbours: 0,
        }
    }

    /// Back to the start state (start of a run): clears everything, keeping the buffer's capacity.
    pub fn reset(&mut self) {
        self.proximity = [0.0; 8];
        self.light = [0.0; 8];
        self.ground.reset();
        self.rab.reset();
        self.neighbours = 0;
    }

    /// What the reference model's `Reset` does when an Arlequin NN state is entered: the RAB
    /// message buffer is emptied (packets received this step included). The ground history, the
    /// stored readings and this step's neighbour count are kept, as in the reference (whose
    /// `Reset` only zeroes the wheel speeds and clears the buffer).
    pub fn clear_messages(&mut self) {
        self.rab.reset();
    }

    /// Feeds this step's percept, in the reference order (RAB, ground, light, proximity).
    ///
    /// RAB handling is RM1.2's ([`RabBuffer::receive`]: own id dropped, one packet per sender,
    /// entries live 11 steps). Ground: the 11-of-15 majority over the last 5 steps of the 3
    /// readings, with RM1.2's thresholds (black < 0.03, white > 0.85).
    pub fn observe(&mut self, percept: &Percept<'_>) {
        self.rab.receive(percept.rab, percept.id);
        self.neighbours = self.rab.neighbour_count();
        self.ground.push(percept.ground);
        self.light = percept.light;
        self.proximity = percept.proximity;
    }

    /// The majority ground value shared by the three sensors: 0 (more than 10 of the last 15
    /// samples black), else 1 (more than 10 white), else 0.5. Gray for the first 3 steps.
    pub fn ground_majority(&self) -> f64 {
        self.ground.majority()
    }

    /// Number of distinct neighbours heard in the last observed step.
    pub fn neighbour_count(&self) -> u32 {
        self.neighbours
    }

    /// The RAB message buffer.
    pub fn rab(&self) -> &RabBuffer {
        &self.rab
    }

    /// The 2020 RAB vector v ([`rab_vector`] of the buffer's A(1)).
    pub fn rab_vector(&self) -> DVec2 {
        rab_vector(self.rab.attraction_vector(1.0))
    }

    /// The 25 network inputs (table in the module doc). Draws from `rng` only when the ground is
    /// gray: three [`gray::ground_input`] draws (real gray readings), left, centre, right.
    pub fn inputs(&self, rng: &mut Rng) -> [f64; N_INPUTS] {
        let mut x = [0.0; N_INPUTS];
        x[PROXIMITY..PROXIMITY + 8].copy_from_slice(&self.proximity);
        x[LIGHT..LIGHT + 8].copy_from_slice(&self.light);
        let g = self.ground_majority();
        for (sensor, v) in x[GROUND..GROUND + 3].iter_mut().enumerate() {
            *v = gray::ground_input(g, sensor, rng);
        }
        x[NEIGHBOURS] = neighbour_input(self.neighbours);
        x[RAB..RAB + 4].copy_from_slice(&rab_projections(self.rab_vector()));
        x[BIAS] = 1.0;
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;
    use crate::robot_api::RabPacket;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

    fn percept(rab: &[RabPacket], ground: [f64; 3]) -> Percept<'_> {
        Percept {
            proximity: std::array::from_fn(|i| 0.1 * i as f64),
            light: std::array::from_fn(|i| 0.05 + 0.1 * i as f64),
            ground,
            rab,
            id: 3,
        }
    }

    fn rng() -> Rng {
        Rng::stream(5, Stream::Controller, 0)
    }

    #[test]
    fn raw_inputs_bias_and_empty_rab() {
        let mut m = Rm11::new();
        m.observe(&percept(&[], [1.0; 3]));
        let x = m.inputs(&mut rng());
        for i in 0..8 {
            assert_eq!(x[PROXIMITY + i], 0.1 * i as f64, "proximity {i}");
            assert_eq!(x[LIGHT + i], 0.05 + 0.1 * i as f64, "light {i}");
        }
        assert_eq!(x[NEIGHBOURS], 0.0);
        assert_eq!(&x[RAB..RAB + 4], &[0.0; 4]);
        assert_eq!(x[BIAS], 1.0);
        assert_eq!((BIAS, N_INPUTS), (24, 25));
    }

    #[test]
    fn ground_inputs_follow_the_majority() {
        let mut m = Rm11::new();
        let mut r = rng();
        let mut draws = Vec::new();
        // The first 3 steps are gray whatever the floor: a table reading, per sensor.
        for _ in 0..3 {
            m.observe(&percept(&[], [1.0; 3]));
            assert_eq!(m.ground_majority(), 0.5);
            let x = m.inputs(&mut r);
            for (sensor, v) in x[GROUND..GROUND + 3].iter().enumerate() {
                assert!(gray::gray_tables()[sensor].contains(v), "{v}");
                draws.push(*v);
            }
        }
        assert!(draws.iter().any(|v| *v != draws[0]), "fresh draws");
        m.observe(&percept(&[], [1.0; 3])); // 12 white samples
        assert_eq!(&m.inputs(&mut r)[GROUND..GROUND + 3], &[1.0; 3]);
        // Black needs 11 of the last 15 samples.
        for _ in 0..3 {
            m.observe(&percept(&[], [0.0; 3]));
        }
        assert_eq!(m.ground_majority(), 0.5); // 9 black, 6 white
        m.observe(&percept(&[], [0.0, 0.0, 0.5])); // 11 black
        let before = r.clone().next_u64();
        assert_eq!(&m.inputs(&mut r)[GROUND..GROUND + 3], &[0.0; 3]);
        assert_eq!(r.next_u64(), before, "no draw off gray");
        // Reset empties the history: gray again.
        m.reset();
        m.observe(&percept(&[], [0.0; 3]));
        assert_eq!(m.ground_majority(), 0.5);
    }

    #[test]
    fn gray_floor_inputs_have_the_tables_statistics() {
        // A robot on GRAY50 (readings near 0.5): every step's three ground inputs are real gray
        // readings; over 100 000 steps their mean and s.d. per sensor match the table's.
        let mut m = Rm11::new();
        let mut r = rng();
        let steps = 100_000;
        let mut sums = [[0.0f64; 2]; 3];
        for i in 0..steps {
            let wobble = 0.01 * ((i % 7) as f64 - 3.0);
            m.observe(&percept(&[], [0.5 + wobble; 3]));
            let x = m.inputs(&mut r);
            for (s, v) in x[GROUND..GROUND + 3].iter().enumerate() {
                sums[s][0] += v;
                sums[s][1] += v * v;
            }
        }
        for (s, [sum, sq]) in sums.iter().enumerate() {
            let n = steps as f64;
            let (mean, sd) = (sum / n, (sq / n - (sum / n).powi(2)).sqrt());
            let t = &gray::gray_tables()[s];
            let tm = t.iter().sum::<f64>() / t.len() as f64;
            let tsd = (t.iter().map(|v| (v - tm).powi(2)).sum::<f64>() / t.len() as f64).sqrt();
            assert!(
                (mean - tm).abs() < 4.0 * tsd / n.sqrt(),
                "sensor {s}: {mean} vs {tm}"
            );
            assert!((sd - tsd).abs() < 0.003, "sensor {s}: sd {sd} vs {tsd}");
        }
    }

    #[test]
    fn neighbour_count_and_rab_projections() {
        assert_eq!(neighbour_input(0), 0.0);
        assert!((neighbour_input(1) - 0.462_117).abs() < 1e-6);
        assert!((neighbour_input(3) - 0.905_148).abs() < 1e-6);
        let packets = [
            // Neighbour 1 at 45 degrees, 13 cm: A += (1/14) polar(45 deg).
            RabPacket {
                sender: 1,
                range_cm: 13.0,
                bearing: FRAC_PI_4,
            },
            // Own id: ignored.
            RabPacket {
                sender: 3,
                range_cm: 1.0,
                bearing: PI / 3.0,
            },
            // Neighbour 2 at -45 degrees (315), 6 cm: A += (1/7) polar(-45 deg).
            RabPacket {
                sender: 2,
                range_cm: 6.0,
                bearing: -FRAC_PI_4,
            },
        ];
        let mut m = Rm11::new();
        m.observe(&percept(&packets, [0.5; 3]));
        assert_eq!(m.neighbour_count(), 2);
        let x = m.inputs(&mut rng());
        assert!((x[NEIGHBOURS] - neighbour_input(2)).abs() < 1e-15);
        // A = (1/14) u_45 + (1/7) u_315 (orthogonal), |A| = sqrt(1/14^2 + 1/7^2).
        let a_len = (1.0f64 / 196.0 + 1.0 / 49.0).sqrt();
        let scale = (2.0 / (1.0 + (-a_len).exp()) - 1.0) / a_len;
        assert!((x[RAB] - scale / 14.0).abs() < 1e-12, "{}", x[RAB]);
        assert!(x[RAB + 1].abs() < 1e-12 && x[RAB + 2].abs() < 1e-12);
        assert!((x[RAB + 3] - scale / 7.0).abs() < 1e-12, "{}", x[RAB + 3]);
        // Next step without packets: the count drops to 0, the buffer still holds both.
        m.observe(&percept(&[], [0.5; 3]));
        let y = m.inputs(&mut rng());
        assert_eq!(y[NEIGHBOURS], 0.0);
        assert_eq!(&y[RAB..RAB + 4], &x[RAB..RAB + 4]);
        // The same packets again: two copies of each entry, A doubles.
        m.observe(&percept(&packets, [0.5; 3]));
        let a2 = 2.0 * a_len;
        let s2 = (2.0 / (1.0 + (-a2).exp()) - 1.0) / a2;
        assert!((m.inputs(&mut rng())[RAB] - 2.0 * s2 / 14.0).abs() < 1e-12);
        // Entering a state clears the buffer but keeps the count of this step.
        m.observe(&percept(&packets, [0.5; 3]));
        m.clear_messages();
        assert!(m.rab().is_empty());
        let z = m.inputs(&mut rng());
        assert_eq!(&z[RAB..RAB + 4], &[0.0; 4]);
        assert!((z[NEIGHBOURS] - neighbour_input(2)).abs() < 1e-15);
    }

    #[test]
    fn rab_vector_is_squashed_and_projected() {
        assert_eq!(rab_vector(DVec2::ZERO), DVec2::ZERO);
        let v = rab_vector(DVec2::new(0.0, 3.0));
        assert!(v.x.abs() < 1e-15 && (v.y - (1.5f64).tanh()).abs() < 1e-12);
        assert!(rab_vector(DVec2::new(1e3, 0.0)).length() <= 1.0);
        // Straight ahead: the two front projections share it equally.
        let p = rab_projections(DVec2::X);
        assert!((p[0] - FRAC_1_SQRT_2).abs() < 1e-15 && (p[3] - FRAC_1_SQRT_2).abs() < 1e-15);
        assert_eq!((p[1], p[2]), (0.0, 0.0));
        // To the left: 45 and 135 degrees.
        let p = rab_projections(DVec2::from_angle(FRAC_PI_2));
        assert!((p[0] - p[1]).abs() < 1e-15 && p[0] > 0.7 && p[3] == 0.0);
        // Exactly along 225 degrees: only one non-zero.
        let p = rab_projections(DVec2::from_angle(5.0 * FRAC_PI_4) * 0.5);
        assert!((p[2] - 0.5).abs() < 1e-15 && p[0] == 0.0 && p[1] < 1e-15 && p[3] < 1e-15);
    }
}
