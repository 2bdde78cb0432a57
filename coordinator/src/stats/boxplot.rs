//! Boxplot statistics of a sample: quartiles (R's type 7), notches (median ± 1.58 IQR / √n,
//! McGill, Tukey and Larsen 1978, as R's `boxplot.stats`) and whiskers to the most extreme
//! data within 1.5 IQR of the box, with the points beyond them.

use super::quantile_sorted;
use serde::Serialize;

/// The numbers a notched boxplot draws.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoxStats {
    /// Sample size.
    pub n: usize,
    /// First quartile.
    pub q1: f64,
    /// Median.
    pub median: f64,
    /// Third quartile.
    pub q3: f64,
    /// Lower end of the notch: median - 1.58 IQR / √n.
    pub notch_low: f64,
    /// Upper end of the notch: median + 1.58 IQR / √n.
    pub notch_high: f64,
    /// Smallest datum at or above q1 - 1.5 IQR.
    pub whisker_low: f64,
    /// Largest datum at or below q3 + 1.5 IQR.
    pub whisker_high: f64,
    /// The data beyond the whiskers, ascending.
    pub outliers: Vec<f64>,
}

impl BoxStats {
    /// The statistics of `values`; `None` if empty or not all finite.
    pub fn of(values: &[f64]) -> Option<BoxStats> {
        if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let mut v = values.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let q1 = quantile_sorted(&v, 0.25);
        let median = quantile_sorted(&v, 0.5);
        let q3 = quantile_sorted(&v, 0.75);
        let iqr = q3 - q1;
        let half_notch = 1.58 * iqr / (n as f64).sqrt();
        let (low_fence, high_fence) = (q1 - 1.5 * iqr, q3 + 1.5 * iqr);
        let inside = || {
            v.iter()
                .copied()
                .filter(|x| *x >= low_fence && *x <= high_fence)
        };
        // The quartiles lie within the data, so some datum is always inside the fences.
        let whisker_low = inside().next().unwrap_or(q1);
        let whisker_high = inside().next_back().unwrap_or(q3);
        let outliers = v
            .iter()
            .copied()
            .filter(|x| *x < low_fence || *x > high_fence)
            .collect();
        Some(BoxStats {
            n,
            q1,
            median,
            q3,
            notch_low: median - half_notch,
            notch_high: median + half_notch,
            whisker_low,
            whisker_high,
            outliers,
        })
    }

    /// The lowest and highest value drawn (whiskers, outliers and notches).
    pub fn extent(&self) -> (f64, f64) {
        let lo = self
            .outliers
            .iter()
            .copied()
            .fold(self.whisker_low.min(self.notch_low), f64::min);
        let hi = self
            .outliers
            .iter()
            .copied()
            .fold(self.whisker_high.max(self.notch_high), f64::max);
        (lo, hi)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_vector() {
        // R: x <- c(1:9, 100); quantile(x) -> 1 3.25 5.5 7.75 100 (type 7);
        // IQR 4.5, fences -3.5 and 14.5: whiskers 1 and 9, outlier 100;
        // notches 5.5 -/+ 1.58 * 4.5 / sqrt(10).
        let x = [9.0, 1.0, 2.0, 100.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0];
        let s = BoxStats::of(&x).unwrap();
        assert_eq!(s.n, 10);
        assert_eq!((s.q1, s.median, s.q3), (3.25, 5.5, 7.75));
        let half = 1.58 * 4.5 / 10f64.sqrt();
        assert!((s.notch_low - (5.5 - half)).abs() < 1e-12);
        assert!((s.notch_high - (5.5 + half)).abs() < 1e-12);
        assert!((half - 2.248_379).abs() < 1e-6);
        assert_eq!((s.whisker_low, s.whisker_high), (1.0, 9.0));
        assert_eq!(s.outliers, vec![100.0]);
        assert_eq!(s.extent(), (1.0, 100.0));
    }

    #[test]
    fn low_outlier_and_degenerate_samples() {
        let s = BoxStats::of(&[-50.0, 10.0, 11.0, 12.0, 13.0]).unwrap();
        // q1 10, q3 12, IQR 2: fences 7 and 15.
        assert_eq!((s.q1, s.median, s.q3), (10.0, 11.0, 12.0));
        assert_eq!((s.whisker_low, s.whisker_high), (10.0, 13.0));
        assert_eq!(s.outliers, vec![-50.0]);
        let one = BoxStats::of(&[4.0]).unwrap();
        assert_eq!(
            (one.q1, one.median, one.q3, one.notch_low, one.notch_high),
            (4.0, 4.0, 4.0, 4.0, 4.0)
        );
        assert_eq!((one.whisker_low, one.whisker_high), (4.0, 4.0));
        assert!(BoxStats::of(&[]).is_none());
        assert!(BoxStats::of(&[1.0, f64::NAN]).is_none());
    }
}
