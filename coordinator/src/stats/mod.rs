//! The statistics of samples of scores, in one place: the mean, R's median, quantiles by R's
//! default rule (type 7), the summary the reports print ([`Summary`]) and the numbers of a
//! notched boxplot ([`boxplot::BoxStats`]). The race tests' rank statistics are in
//! `crate::irace` and use these.

pub mod boxplot;

pub use boxplot::BoxStats;
use serde::Serialize;

/// Arithmetic mean; NaN for an empty slice.
pub fn mean(values: &[f64]) -> f64 {
    values.iter().sum::<f64>() / values.len() as f64
}

/// Median as R's `median`: the middle value, or the mean of the two middle values for an even
/// count; NaN for an empty slice. (The quartiles of [`Summary`] and [`BoxStats`] are R's
/// `quantile` type 7, whose 0.5 quantile is the same number up to the last bit.)
pub fn median(values: &[f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    // A stable sort that takes -0 and +0 as equal (they keep their order), as the race tests
    // have always sorted.
    let mut sorted = values.to_vec();
    sorted.sort_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal));
    let n = sorted.len();
    if n % 2 == 1 {
        sorted[n / 2]
    } else {
        (sorted[n / 2 - 1] + sorted[n / 2]) / 2.0
    }
}

/// Five numbers and the moments of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (n - 1 in the denominator; 0 for one value).
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Largest value.
    pub max: f64,
}

/// The quantile of sorted `v` at `p` by linear interpolation between order statistics (R's
/// default type 7, also numpy's default): h = (n - 1) p.
pub fn quantile_sorted(v: &[f64], p: f64) -> f64 {
    let h = (v.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(v.len() - 1);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

impl Summary {
    /// Summarises `values`; `None` if there are none.
    pub fn of(values: &[f64]) -> Option<Summary> {
        if values.is_empty() {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let var = if n > 1 {
            v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64
        } else {
            0.0
        };
        Some(Summary {
            n,
            mean,
            sd: var.sqrt(),
            min: v[0],
            q1: quantile_sorted(&v, 0.25),
            median: quantile_sorted(&v, 0.5),
            q3: quantile_sorted(&v, 0.75),
            max: v[n - 1],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_r_type_7() {
        // R: quantile(c(1, 2, 3, 4, 10)) -> 1 2 3 4 10; sd = 3.535534.
        let s = Summary::of(&[10.0, 2.0, 3.0, 1.0, 4.0]).unwrap();
        assert_eq!(
            (s.min, s.q1, s.median, s.q3, s.max),
            (1.0, 2.0, 3.0, 4.0, 10.0)
        );
        assert!((s.sd - 3.535_534).abs() < 1e-6);
        assert_eq!(s.mean, 4.0);
        // R: quantile(c(1, 2, 3, 4)) -> 1.00 1.75 2.50 3.25 4.00
        let s = Summary::of(&[4.0, 3.0, 2.0, 1.0]).unwrap();
        assert_eq!((s.q1, s.median, s.q3), (1.75, 2.5, 3.25));
        let s = Summary::of(&[7.0]).unwrap();
        assert_eq!((s.sd, s.q1, s.q3), (0.0, 7.0, 7.0));
        assert!(Summary::of(&[]).is_none());
    }
}
