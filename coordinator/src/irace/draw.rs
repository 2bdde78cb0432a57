//! Per-type numerical draws of irace's sampling: uniform first-iteration draws and truncated-normal draws around a parent value, on linear or log scale, for real, integer and ordinal parameters.
//!
//! Conditions, fixed values, categorical draws and the forbidden filter belong to the sampling
//! model; these functions only turn (mean, σ, domain) into a value. Reals are returned
//! unrounded: apply [`round_to_digits`] with the scenario's `digits`.

use super::UniformSource;
use super::tnorm;

/// `U(lower, upper)` for a real parameter.
pub fn uniform_real<U: UniformSource + ?Sized>(lower: f64, upper: f64, src: &mut U) -> f64 {
    lower + (upper - lower) * src.uniform()
}

/// `floor(U(lower, upper + 1))` clamped to `upper`, for an integer parameter.
pub fn uniform_integer<U: UniformSource + ?Sized>(lower: i64, upper: i64, src: &mut U) -> i64 {
    let x = uniform_real(lower as f64, upper as f64 + 1.0, src);
    (x.floor() as i64).clamp(lower, upper)
}

/// A uniform pick among `m` values (categorical or ordinal), as a 0-based index.
pub fn uniform_index<U: UniformSource + ?Sized>(m: usize, src: &mut U) -> usize {
    assert!(m > 0, "uniform_index: no value to pick");
    ((src.uniform() * m as f64) as usize).min(m - 1)
}

/// Log-scale real: `exp(U(ln lower, ln upper))`, clamped to the domain; the domain must be
/// strictly positive.
pub fn uniform_log_real<U: UniformSource + ?Sized>(lower: f64, upper: f64, src: &mut U) -> f64 {
    uniform_real(lower.ln(), upper.ln(), src)
        .exp()
        .clamp(lower, upper)
}

/// Log-scale integer: `floor(exp(U(ln lower, ln(upper + 1))))` clamped to `[lower, upper]`
///.
pub fn uniform_log_integer<U: UniformSource + ?Sized>(lower: i64, upper: i64, src: &mut U) -> i64 {
    let x = uniform_real((lower as f64).ln(), (upper as f64 + 1.0).ln(), src).exp();
    (x.floor() as i64).clamp(lower, upper)
}

/// Real parameter around the parent value: `TN(mean, sd; lower, upper)`.
pub fn tn_real<U: UniformSource + ?Sized>(
    mean: f64,
    sd: f64,
    lower: f64,
    upper: f64,
    src: &mut U,
) -> f64 {
    tnorm::sample(mean, sd, lower, upper, src)
}

/// Integer parameter around the parent value: `floor(TN(mean + 0.5, sd; lower, upper + 1))`
/// clamped to `upper`.
pub fn tn_integer<U: UniformSource + ?Sized>(
    mean: i64,
    sd: f64,
    lower: i64,
    upper: i64,
    src: &mut U,
) -> i64 {
    let x = tnorm::sample(mean as f64 + 0.5, sd, lower as f64, upper as f64 + 1.0, src);
    (x.floor() as i64).clamp(lower, upper)
}

/// Ordinal parameter around the parent's 1-based `index` among `m` levels, irace 3.4's rule:
/// `floor(TN(index + 0.5, sd; 1, m + 1))` clamped to `m`)` is not followed). Returns a 1-based index.
pub fn tn_ordinal<U: UniformSource + ?Sized>(
    index: usize,
    sd: f64,
    m: usize,
    src: &mut U,
) -> usize {
    assert!(m > 0, "tn_ordinal: no level");
    let x = tnorm::sample(index as f64 + 0.5, sd, 1.0, m as f64 + 1.0, src);
    (x.floor() as usize).clamp(1, m)
}

/// Maps `value` to `[0, 1]` on the log scale of `[lower, upper_log]`:
/// `(ln value - ln lower)/(ln upper_log - ln lower)`.
pub fn to_log_unit(value: f64, lower: f64, upper_log: f64) -> f64 {
    let (l, u) = (lower.ln(), upper_log.ln());
    (value.ln() - l) / (u - l)
}

/// Inverse of [`to_log_unit`]: `exp(L + (U - L) t)`.
pub fn from_log_unit(t: f64, lower: f64, upper_log: f64) -> f64 {
    let (l, u) = (lower.ln(), upper_log.ln());
    (l + (u - l) * t).exp()
}

/// Log-scale real around the parent value: the mean mapped by [`to_log_unit`], `TN(·, sd; 0,
/// 1)` with `sd` a fraction of the normalised domain, mapped back and clamped.
pub fn tn_log_real<U: UniformSource + ?Sized>(
    mean: f64,
    sd: f64,
    lower: f64,
    upper: f64,
    src: &mut U,
) -> f64 {
    let t = tnorm::sample(to_log_unit(mean, lower, upper), sd, 0.0, 1.0, src);
    from_log_unit(t, lower, upper).clamp(lower, upper)
}

/// Log-scale integer around the parent value: as [`tn_log_real`] on `[lower, upper + 1]` with
/// the mean `mean + 0.5`, then floored and clamped to `[lower, upper]`.
pub fn tn_log_integer<U: UniformSource + ?Sized>(
    mean: i64,
    sd: f64,
    lower: i64,
    upper: i64,
    src: &mut U,
) -> i64 {
    let (l, u) = (lower as f64, upper as f64 + 1.0);
    let t = tnorm::sample(to_log_unit(mean as f64 + 0.5, l, u), sd, 0.0, 1.0, src);
    (from_log_unit(t, l, u).floor() as i64).clamp(lower, upper)
}

/// σ of a dependent-domain parameter: `(upper - lower) * fraction`, or `None` when it is below
/// machine ε, in which case the value is `lower`.
pub fn dependent_domain_sd(lower: f64, upper: f64, fraction: f64) -> Option<f64> {
    let sd = (upper - lower) * fraction;
    (sd >= f64::EPSILON).then_some(sd)
}

/// `round(x, digits)`: to `digits` decimal places, exact halves to even as R's IEC 60559
/// rounding. R ≥ 4 picks the closest representable candidate and can differ on exact decimal
/// halves; negligible for continuous draws.
pub fn round_to_digits(x: f64, digits: u32) -> f64 {
    let scale = 10f64.powi(digits as i32);
    (x * scale).round_ties_even() / scale
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::irace::tnorm::tests::SplitMix;

    #[test]
    fn uniform_draws_cover_the_domain_evenly() {
        let mut src = SplitMix(5);
        let mut counts = [0usize; 4];
        for _ in 0..40_000 {
            let v = uniform_integer(1, 4, &mut src);
            counts[(v - 1) as usize] += 1;
        }
        assert!(
            counts.iter().all(|c| (9_500..10_500).contains(c)),
            "{counts:?}"
        );
        let mut idx = [0usize; 6];
        for _ in 0..60_000 {
            idx[uniform_index(6, &mut src)] += 1;
        }
        assert!(idx.iter().all(|c| (9_500..10_500).contains(c)), "{idx:?}");
        for _ in 0..1000 {
            let x = uniform_log_real(0.01, 100.0, &mut src);
            assert!((0.01..=100.0).contains(&x));
            let k = uniform_log_integer(1, 1000, &mut src);
            assert!((1..=1000).contains(&k));
        }
        // Log-uniform: the median of exp(U(ln 0.01, ln 100)) is 1.
        let mut xs: Vec<f64> = (0..20_001)
            .map(|_| uniform_log_real(0.01, 100.0, &mut src))
            .collect();
        xs.sort_by(f64::total_cmp);
        assert!((xs[10_000] - 1.0).abs() < 0.1, "{}", xs[10_000]);
    }

    #[test]
    fn integer_draws_centre_on_the_parent() {
        let mut src = SplitMix(9);
        let n = 100_000;
        let mut hits = 0;
        let mut sum = 0i64;
        for _ in 0..n {
            let v = tn_integer(50, 0.5, 1, 100, &mut src);
            assert!((1..=100).contains(&v));
            hits += usize::from(v == 50);
            sum += v;
        }
        // P(50 <= X < 51) for X ~ N(50.5, 0.5²) is 2Φ(1) - 1 = 0.6827.
        let p = hits as f64 / n as f64;
        assert!((p - 0.6827).abs() < 0.01, "{p}");
        assert!((sum as f64 / n as f64 - 50.0).abs() < 0.02);
        // At the upper bound, mass above upper + 1 is truncated, never clamped from outside.
        for _ in 0..1000 {
            assert!(tn_integer(100, 30.0, 1, 100, &mut src) <= 100);
        }
    }

    #[test]
    fn ordinal_draws_reach_every_level() {
        let mut src = SplitMix(3);
        let mut counts = [0usize; 4];
        for _ in 0..20_000 {
            counts[tn_ordinal(4, 1.5, 4, &mut src) - 1] += 1;
        }
        assert!(counts.iter().all(|c| *c > 0), "{counts:?}");
        assert!(counts[3] > counts[0]);
    }

    #[test]
    fn log_scale_round_trip_and_draws() {
        let t = to_log_unit(10.0, 1.0, 100.0);
        assert!((t - 0.5).abs() < 1e-15);
        assert!((from_log_unit(t, 1.0, 100.0) - 10.0).abs() < 1e-12);
        let mut src = SplitMix(11);
        for _ in 0..2000 {
            let x = tn_log_real(10.0, 0.1, 1.0, 100.0, &mut src);
            assert!((1.0..=100.0).contains(&x));
            let k = tn_log_integer(10, 0.1, 1, 100, &mut src);
            assert!((1..=100).contains(&k));
        }
        // σ ≈ 0 returns the mapped mean exactly.
        assert_eq!(tn_log_integer(10, 0.0, 1, 100, &mut src), 10);
    }

    #[test]
    fn dependent_sd_and_rounding() {
        assert_eq!(dependent_domain_sd(0.0, 2.0, 0.5), Some(1.0));
        assert_eq!(dependent_domain_sd(2.0, 2.0, 0.5), None);
        assert_eq!(round_to_digits(1.23456, 2), 1.23);
        assert_eq!(round_to_digits(2.5, 0), 2.0);
        assert_eq!(round_to_digits(-0.126, 2), -0.13);
        let mut src = SplitMix(2);
        let x = tn_real(0.5, 0.1, 0.0, 1.0, &mut src);
        assert!((0.0..=1.0).contains(&x));
    }
}
