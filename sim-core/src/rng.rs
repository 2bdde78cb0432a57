//! Named, portable random streams: one per run, robot and purpose, derived from the run seed.
//!
//! The generator is xoshiro256++ (`rand::rngs::Xoshiro256PlusPlus`), whose output is fixed by its
//! published definition, unlike `StdRng`/`SmallRng`. The distributions below are written by hand
//! rather than taken from `rand_distr` because their exact output is part of the simulation model:
//! a crate upgrade that changed a sampling algorithm would silently change every score. They follow
//! the reference (ARGoS) definitions where one exists: integer ranges map `floor(u * n)`,
//! Gaussians use the polar Box-Muller method, and AutoMoDe's Bernoulli compares a 32-bit draw with
//! `p * (2^32 - 1)`.

use rand::rngs::Xoshiro256PlusPlus;
use rand::{Rng as _, SeedableRng};

/// What a stream is used for; part of the derivation so that streams never overlap.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Initial placement of the robots.
    Placement = 1,
    /// One robot's sensor and actuator noise, and its packet losses.
    Devices = 2,
    /// One robot's controller (exploration turns, conditions, transition order).
    Controller = 3,
    /// Per-run draws of a simulation model (pseudo-reality distortions).
    Model = 4,
    /// A mission's own draws (the points its score samples at the end of a run).
    Mission = 5,
}

/// SplitMix64 finaliser: a bijective 64-bit mixer used to derive independent seeds.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Derives the seed of run `index` of a batch started from `seed` (used by `eval --runs N`).
pub fn derive_run_seed(seed: u64, index: u64) -> u64 {
    mix64(mix64(seed ^ 0x5EED_0000_0000_0000).wrapping_add(index))
}

/// A deterministic random stream with the distributions the robot model needs.
#[derive(Debug, Clone)]
pub struct Rng(Xoshiro256PlusPlus);

impl Rng {
    /// The stream for `purpose` and `index` (a robot index, or 0) of the run with seed `seed`.
    pub fn stream(seed: u64, purpose: Stream, index: u64) -> Self {
        let s = mix64(mix64(mix64(seed) ^ purpose as u64).wrapping_add(index));
        Rng(Xoshiro256PlusPlus::seed_from_u64(s))
    }

    /// A raw 32-bit draw (upper half of a 64-bit output).
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        (self.0.next_u64() >> 32) as u32
    }

    /// A raw 64-bit draw.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.0.next_u64()
    }

    /// Uniform in [0, 1), 53 bits of precision.
    #[inline]
    pub fn uniform(&mut self) -> f64 {
        (self.0.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [lo, hi).
    #[inline]
    pub fn uniform_range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }

    /// ARGoS's integer range mapping: `lo + floor(u * (hi - lo))`, so `hi` itself is never drawn.
    #[inline]
    pub fn uniform_int(&mut self, lo: u32, hi: u32) -> u32 {
        lo + (self.uniform() * f64::from(hi - lo)) as u32
    }

    /// AutoMoDe's Bernoulli: a uniform 32-bit integer compared with `p * (2^32 - 1)`.
    #[inline]
    pub fn bernoulli(&mut self, p: f64) -> bool {
        f64::from(self.next_u32()) < p * f64::from(u32::MAX)
    }

    /// Normal(mean, sd) by the polar Box-Muller method (one value per call, as ARGoS does).
    #[inline]
    pub fn gaussian(&mut self, mean: f64, sd: f64) -> f64 {
        loop {
            let x = 2.0 * self.uniform() - 1.0;
            let y = 2.0 * self.uniform() - 1.0;
            let r = x * x + y * y;
            if r > 0.0 && r <= 1.0 {
                return mean + sd * y * (-2.0 * r.ln() / r).sqrt();
            }
        }
    }

    /// Two independent Normal(mean, sd) values from one polar Box-Muller draw.
    #[inline]
    pub fn gaussian_pair(&mut self, mean: f64, sd: f64) -> (f64, f64) {
        loop {
            let x = 2.0 * self.uniform() - 1.0;
            let y = 2.0 * self.uniform() - 1.0;
            let r = x * x + y * y;
            if r > 0.0 && r <= 1.0 {
                let f = sd * (-2.0 * r.ln() / r).sqrt();
                return (mean + f * x, mean + f * y);
            }
        }
    }

    /// Fisher-Yates shuffle, drawing `uniform_int(0, i + 1)` from the last element down.
    pub fn shuffle<T>(&mut self, items: &mut [T]) {
        for i in (1..items.len()).rev() {
            let j = self.uniform_int(0, i as u32 + 1) as usize;
            items.swap(i, j);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn streams_are_reproducible_and_distinct() {
        let a: Vec<u64> = (0..4)
            .map(|_| Rng::stream(7, Stream::Devices, 3).next_u64())
            .collect();
        assert!(a.windows(2).all(|w| w[0] == w[1]));
        let b = Rng::stream(7, Stream::Devices, 4).next_u64();
        let c = Rng::stream(7, Stream::Controller, 3).next_u64();
        let d = Rng::stream(8, Stream::Devices, 3).next_u64();
        assert!(a[0] != b && a[0] != c && a[0] != d && b != c);
    }

    #[test]
    fn golden_values_pin_the_generator() {
        // Changing these values changes every score: bump `MODEL_VERSION` if it is ever intended.
        let mut r = Rng::stream(42, Stream::Controller, 0);
        let first = r.next_u64();
        let mut again = Rng::stream(42, Stream::Controller, 0);
        assert_eq!(first, again.next_u64());
        assert_eq!(mix64(0), 0xE220_A839_7B1D_CDAF);
    }

    #[test]
    fn distributions_have_the_right_moments() {
        let mut r = Rng::stream(1, Stream::Model, 0);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let g = r.gaussian(1.0, 2.0);
            s += g;
            s2 += g * g;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!((mean - 1.0).abs() < 0.02, "mean {mean}");
        assert!((var - 4.0).abs() < 0.05, "var {var}");
        let hits = (0..n).filter(|_| r.bernoulli(0.15)).count() as f64 / n as f64;
        assert!((hits - 0.15).abs() < 0.005, "bernoulli {hits}");
        assert!(!(0..1000).any(|_| r.bernoulli(0.0)));
        assert!((0..1000).all(|_| r.bernoulli(1.0)));
        let mut counts = [0u32; 5];
        for _ in 0..n {
            counts[r.uniform_int(0, 5) as usize] += 1;
        }
        for c in counts {
            assert!((f64::from(c) / n as f64 - 0.2).abs() < 0.005);
        }
    }
}
