//! The truncated normal law and the rejection sampler (Robert 1995) irace uses for numerical parameters.
//!
//! The sampler standardises to `a = (lower - mean)/sd`, `b = (upper - mean)/sd`, draws a
//! standard truncated normal `z` on `[a, b]` with one of four rejection schemes chosen by
//! [`regime`], and returns `mean + sd*z`. All randomness comes from a [`UniformSource`]; the
//! normal proposal uses inversion of one uniform, the exponential proposal `-ln(1 - u)/rate`.

use statrs::distribution::{Continuous, ContinuousCDF, Normal};

use super::UniformSource;

/// Below this standard deviation the law is degenerate and the sampler returns the mean
///.
pub const SD_EPSILON: f64 = f64::EPSILON;

/// The rejection scheme for a standardised interval `[a, b]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Regime {
    /// `a < 0 < b` and `b - a > sqrt(2π)`: draw standard normals until one falls in `[a, b]`.
    Normal,
    /// `a >= 0` and `b > `[`exponential_threshold`]`(a)`: shifted exponential proposal.
    ExponentialLower,
    /// The mirror image for `b <= 0`: the lower scheme on `[-b, -a]`, negated.
    ExponentialUpper,
    /// Otherwise: uniform proposal on `[a, b]`.
    Uniform,
}

/// Standardised bounds `((lower - mean)/sd, (upper - mean)/sd)`.
pub fn standardise(mean: f64, sd: f64, lower: f64, upper: f64) -> (f64, f64) {
    ((lower - mean) / sd, (upper - mean) / sd)
}

/// Rate of the exponential proposal for a lower bound `a >= 0`: `α = (a + sqrt(a² + 4))/2`.
pub fn exponential_rate(a: f64) -> f64 {
    (a + (a * a + 4.0).sqrt()) / 2.0
}

/// The upper bound above which the exponential proposal is used for `a >= 0`:
/// `a + 2 sqrt(e)/(a + sqrt(a² + 4)) * exp((2a - a sqrt(a² + 4))/4)`.
pub fn exponential_threshold(a: f64) -> f64 {
    let s = (a * a + 4.0).sqrt();
    a + 2.0 * std::f64::consts::E.sqrt() / (a + s) * ((2.0 * a - a * s) / 4.0).exp()
}

/// The scheme [`sample_standard`] uses on `[a, b]` (`a <= b`).
pub fn regime(a: f64, b: f64) -> Regime {
    if a < 0.0 && b > 0.0 && b - a > (2.0 * std::f64::consts::PI).sqrt() {
        Regime::Normal
    } else if a >= 0.0 && b > exponential_threshold(a) {
        Regime::ExponentialLower
    } else if b <= 0.0 && -a > exponential_threshold(-b) {
        Regime::ExponentialUpper
    } else {
        Regime::Uniform
    }
}

/// `K` of the uniform scheme: `a²` if `a > 0`, `b²` if `b < 0`, else 0; a proposal `z` is
/// accepted with probability `exp((K - z²)/2)`.
pub fn uniform_log_bound(a: f64, b: f64) -> f64 {
    if a > 0.0 {
        a * a
    } else if b < 0.0 {
        b * b
    } else {
        0.0
    }
}

/// A standard normal draw by inversion of one uniform (a draw of exactly 0 is redrawn).
pub fn standard_normal<U: UniformSource + ?Sized>(src: &mut U) -> f64 {
    loop {
        let u = src.uniform();
        if u > 0.0 {
            return Normal::standard().inverse_cdf(u);
        }
    }
}

/// An exponential draw with rate `rate`: `-ln(1 - u)/rate`.
pub fn exponential<U: UniformSource + ?Sized>(rate: f64, src: &mut U) -> f64 {
    -(1.0 - src.uniform()).ln() / rate
}

/// A standard normal truncated to `[a, b]` (`a <= b`), by the scheme of [`regime`].
pub fn sample_standard<U: UniformSource + ?Sized>(a: f64, b: f64, src: &mut U) -> f64 {
    match regime(a, b) {
        Regime::Normal => loop {
            let z = standard_normal(src);
            if a <= z && z <= b {
                return z;
            }
        },
        Regime::ExponentialLower => exponential_tail(a, b, src),
        Regime::ExponentialUpper => -exponential_tail(-b, -a, src),
        Regime::Uniform => {
            let k = uniform_log_bound(a, b);
            loop {
                let z = a + (b - a) * src.uniform();
                if src.uniform() <= ((k - z * z) / 2.0).exp() {
                    return z;
                }
            }
        }
    }
}

/// The exponential scheme on `[a, b]`, `a >= 0`: `z = a + Exp(α)`, accepted when
/// `u <= exp(-(z - α)²/2)` and `z <= b`.
fn exponential_tail<U: UniformSource + ?Sized>(a: f64, b: f64, src: &mut U) -> f64 {
    let rate = exponential_rate(a);
    loop {
        let z = a + exponential(rate, src);
        let accept = (-(z - rate) * (z - rate) / 2.0).exp();
        if src.uniform() <= accept && z <= b {
            return z;
        }
    }
}

/// A draw of `N(mean, sd²)` truncated to `[lower, upper]` (irace's `rtnorm`).
///
/// NaN when `lower > upper`; `mean` itself when `sd < `[`SD_EPSILON`] (even if `mean` lies
/// outside the bounds, as irace); otherwise `mean + sd*z` with `z` from [`sample_standard`].
/// Bounds may be infinite.
pub fn sample<U: UniformSource + ?Sized>(
    mean: f64,
    sd: f64,
    lower: f64,
    upper: f64,
    src: &mut U,
) -> f64 {
    if lower > upper || mean.is_nan() || sd.is_nan() {
        return f64::NAN;
    }
    if sd < SD_EPSILON {
        return mean;
    }
    let (a, b) = standardise(mean, sd, lower, upper);
    (mean + sd * sample_standard(a, b, src)).clamp(lower, upper)
}

/// `Φ(b) - Φ(a)`, computed from the tail nearer the interval to limit cancellation.
pub fn standard_mass(a: f64, b: f64) -> f64 {
    let phi = Normal::standard();
    if a >= 0.0 {
        phi.sf(a) - phi.sf(b)
    } else if b <= 0.0 {
        phi.cdf(b) - phi.cdf(a)
    } else {
        1.0 - phi.cdf(a) - phi.sf(b)
    }
}

/// `x φ(x)`, 0 at ±∞.
fn x_phi(x: f64) -> f64 {
    if x.is_infinite() {
        0.0
    } else {
        x * Normal::standard().pdf(x)
    }
}

/// Density of the truncated normal at `x` (0 outside `[lower, upper]`).
pub fn pdf(x: f64, mean: f64, sd: f64, lower: f64, upper: f64) -> f64 {
    if x < lower || x > upper {
        return 0.0;
    }
    let (a, b) = standardise(mean, sd, lower, upper);
    Normal::standard().pdf((x - mean) / sd) / (sd * standard_mass(a, b))
}

/// Distribution function of the truncated normal at `x`.
pub fn cdf(x: f64, mean: f64, sd: f64, lower: f64, upper: f64) -> f64 {
    if x <= lower {
        return 0.0;
    }
    if x >= upper {
        return 1.0;
    }
    let (a, b) = standardise(mean, sd, lower, upper);
    standard_mass(a, (x - mean) / sd) / standard_mass(a, b)
}

/// Mean of the truncated normal: `mean + sd (φ(a) - φ(b))/Z` with `Z = Φ(b) - Φ(a)`.
pub fn law_mean(mean: f64, sd: f64, lower: f64, upper: f64) -> f64 {
    let (a, b) = standardise(mean, sd, lower, upper);
    let phi = Normal::standard();
    mean + sd * (phi.pdf(a) - phi.pdf(b)) / standard_mass(a, b)
}

/// Variance of the truncated normal:
/// `sd² (1 + (a φ(a) - b φ(b))/Z - ((φ(a) - φ(b))/Z)²)`.
pub fn law_variance(mean: f64, sd: f64, lower: f64, upper: f64) -> f64 {
    let (a, b) = standardise(mean, sd, lower, upper);
    let phi = Normal::standard();
    let z = standard_mass(a, b);
    let shift = (phi.pdf(a) - phi.pdf(b)) / z;
    sd * sd * (1.0 + (x_phi(a) - x_phi(b)) / z - shift * shift)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::irace::testdata::TNORM_CASES;

    /// SplitMix64 as a deterministic uniform source for the tests.
    pub(crate) struct SplitMix(pub u64);

    impl UniformSource for SplitMix {
        fn uniform(&mut self) -> f64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^= z >> 31;
            (z >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
        }
    }

    /// Samples `n` draws and checks bounds, mean, variance and the Kolmogorov distance.
    fn check_law(mean: f64, sd: f64, lower: f64, upper: f64, seed: u64) {
        let n = 100_000;
        let mut src = SplitMix(seed);
        let mut xs: Vec<f64> = (0..n)
            .map(|_| sample(mean, sd, lower, upper, &mut src))
            .collect();
        assert!(xs.iter().all(|x| lower <= *x && *x <= upper));
        let nf = n as f64;
        let m = xs.iter().sum::<f64>() / nf;
        let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (nf - 1.0);
        let m4 = xs.iter().map(|x| (x - m).powi(4)).sum::<f64>() / nf;
        let (lm, lv) = (
            law_mean(mean, sd, lower, upper),
            law_variance(mean, sd, lower, upper),
        );
        let case = format!("TN({mean}, {sd}; {lower}, {upper})");
        assert!(
            (m - lm).abs() < 5.0 * (lv / nf).sqrt(),
            "{case}: mean {m} vs {lm}"
        );
        let v_se = ((m4 - v * v) / nf).sqrt();
        assert!((v - lv).abs() < 5.0 * v_se, "{case}: var {v} vs {lv}");
        xs.sort_by(f64::total_cmp);
        let ks = xs
            .iter()
            .enumerate()
            .map(|(i, x)| {
                let f = cdf(*x, mean, sd, lower, upper);
                (f - i as f64 / nf)
                    .abs()
                    .max(((i + 1) as f64 / nf - f).abs())
            })
            .fold(0.0, f64::max);
        assert!(ks < 1.95 / nf.sqrt(), "{case}: Kolmogorov distance {ks}");
    }

    #[test]
    fn regimes() {
        assert_eq!(regime(-3.0, 3.0), Regime::Normal);
        assert_eq!(regime(f64::NEG_INFINITY, f64::INFINITY), Regime::Normal);
        assert_eq!(regime(-1.0, 1.0), Regime::Uniform);
        assert_eq!(regime(0.5, 6.0), Regime::ExponentialLower);
        assert_eq!(regime(2.0, f64::INFINITY), Regime::ExponentialLower);
        assert_eq!(regime(f64::NEG_INFINITY, -2.0), Regime::ExponentialUpper);
        assert_eq!(regime(0.2, 0.9), Regime::Uniform);
        assert_eq!(regime(-0.9, -0.2), Regime::Uniform);
        // threshold(0) = sqrt(e).
        assert!((exponential_threshold(0.0) - std::f64::consts::E.sqrt()).abs() < 1e-15);
        assert_eq!(exponential_rate(0.0), 1.0);
        assert_eq!(uniform_log_bound(0.2, 0.9), 0.04000000000000001);
        assert_eq!(uniform_log_bound(-0.9, -0.5), 0.25);
        assert_eq!(uniform_log_bound(-0.9, 0.5), 0.0);
    }

    #[test]
    fn sampled_laws_match_closed_forms() {
        let cases = [
            (0.0, 1.0, -1.0, 1.0),
            (0.0, 1.0, -3.0, 3.0),
            (0.0, 1.0, 0.5, 6.0),
            (0.0, 1.0, 2.0, f64::INFINITY),
            (0.0, 1.0, f64::NEG_INFINITY, -2.0),
            (0.0, 1.0, 0.2, 0.9),
            (0.0, 1.0, -0.9, -0.2),
            (0.0, 1.0, f64::NEG_INFINITY, f64::INFINITY),
            (3.0, 0.5, 1.0, 4.0),
            (50.5, 49.5, 1.0, 101.0),
            (0.3, 0.05, 0.0, 1.0),
            (9.0, 0.5, 0.0, 5.0),
        ];
        for (i, (m, s, l, u)) in cases.into_iter().enumerate() {
            check_law(m, s, l, u, 1000 + i as u64);
        }
    }

    #[test]
    fn degenerate_cases() {
        let mut src = SplitMix(1);
        assert!(sample(0.0, 1.0, 2.0, 1.0, &mut src).is_nan());
        assert_eq!(sample(7.0, 0.0, 0.0, 1.0, &mut src), 7.0);
        assert_eq!(sample(0.5, 1e-17, 0.0, 1.0, &mut src), 0.5);
        assert_eq!(sample(0.5, 1.0, 0.25, 0.25, &mut src), 0.25);
        // A closure is a uniform source.
        let mut k = 0u32;
        let mut counter = || {
            k = k.wrapping_add(1);
            f64::from(k % 97) / 97.0
        };
        let x = sample(0.0, 1.0, -1.0, 1.0, &mut counter);
        assert!((-1.0..=1.0).contains(&x));
    }

    #[test]
    fn closed_forms_match_scipy() {
        for (i, c) in TNORM_CASES.iter().enumerate() {
            let m = law_mean(c.mean, c.sd, c.lower, c.upper);
            let v = law_variance(c.mean, c.sd, c.lower, c.upper);
            assert!(
                (m - c.law_mean).abs() < 1e-9 * c.law_mean.abs().max(1.0),
                "case {i}: {m}"
            );
            assert!(
                (v - c.law_variance).abs() < 1e-8 * c.law_variance,
                "case {i}: {v}"
            );
            for (x, f) in c.cdf_at.iter().zip(c.cdf) {
                let got = cdf(*x, c.mean, c.sd, c.lower, c.upper);
                assert!((got - f).abs() < 1e-10, "case {i}: cdf({x}) = {got} vs {f}");
            }
            check_law(c.mean, c.sd, c.lower, c.upper, 77 + i as u64);
        }
    }

    #[test]
    fn pdf_integrates_to_one() {
        let (m, s, l, u) = (1.0, 0.7, 0.0, 2.5);
        let steps = 20_000;
        let h = (u - l) / steps as f64;
        let total: f64 = (0..steps)
            .map(|i| pdf(l + (i as f64 + 0.5) * h, m, s, l, u) * h)
            .sum();
        assert!((total - 1.0).abs() < 1e-8);
        assert_eq!(pdf(-0.1, m, s, l, u), 0.0);
    }
}
