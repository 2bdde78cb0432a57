//! The t-test race step of irace (paired t-tests against the best, with no, Bonferroni or Holm adjustment) and the p-value adjustments.

use statrs::distribution::{ContinuousCDF, StudentsT};

use super::rank::{argmin, mean, sample_variance};
use super::{StatTestError, alpha_of, check_matrix};

/// Multiple-comparison adjustment of the p-values (R's `p.adjust` methods used by irace).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum PAdjust {
    /// No adjustment (testType "t-test").
    #[default]
    None,
    /// Bonferroni, `min(1, m p)` (testType "t-test-bonferroni").
    Bonferroni,
    /// Holm's step-down (testType "t-test-holm").
    Holm,
}

/// Bonferroni adjustment: `min(1, m p_j)` with `m` the number of p-values.
pub fn bonferroni(p: &[f64]) -> Vec<f64> {
    let m = p.len() as f64;
    p.iter().map(|x| (m * x).min(1.0)).collect()
}

/// Holm adjustment: sort ascending, multiply the i-th smallest (1-based) by `m - i + 1`, take
/// the running maximum, cap at 1, and return in the original order. Ties keep their
/// input order.
pub fn holm(p: &[f64]) -> Vec<f64> {
    let m = p.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| p[a].total_cmp(&p[b]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (i, &j) in order.iter().enumerate() {
        running = running.max((m - i) as f64 * p[j]);
        adjusted[j] = running.min(1.0);
    }
    adjusted
}

/// Applies `method` to `p`.
pub fn p_adjust(p: &[f64], method: PAdjust) -> Vec<f64> {
    match method {
        PAdjust::None => p.to_vec(),
        PAdjust::Bonferroni => bonferroni(p),
        PAdjust::Holm => holm(p),
    }
}

/// A paired t-test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedTTest {
    /// `t = mean(d) / (sd(d) / sqrt(n))` with `d = a - b`.
    pub statistic: f64,
    /// `n - 1`.
    pub df: f64,
    /// The two-sided p-value `2 P(T_{n-1} > |t|)`.
    pub p_value: f64,
}

/// The two-sided paired t-test of `a` against `b` (`d = a - b`, df = n − 1).
///
/// With `sd(d) = 0` the statistic is ±∞ (p = 0) or NaN when also `mean(d) = 0`; with fewer than
/// two pairs everything is NaN.
pub fn paired_t_test(a: &[f64], b: &[f64]) -> Result<PairedTTest, StatTestError> {
    if a.len() != b.len() {
        return Err(StatTestError::LengthMismatch {
            first: a.len(),
            second: b.len(),
        });
    }
    let d: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
    let n = d.len();
    if n < 2 {
        return Ok(PairedTTest {
            statistic: f64::NAN,
            df: f64::NAN,
            p_value: f64::NAN,
        });
    }
    let statistic = mean(&d) / (sample_variance(&d).sqrt() / (n as f64).sqrt());
    let df = (n - 1) as f64;
    let p_value = if statistic.is_nan() {
        f64::NAN
    } else {
        let t = StudentsT::new(0.0, 1.0, df).expect("positive degrees of freedom");
        (2.0 * t.sf(statistic.abs())).min(1.0)
    };
    Ok(PairedTTest {
        statistic,
        df,
        p_value,
    })
}

/// R's `all.equal(target, current)` on two numbers with its default tolerance
/// `sqrt(f64::EPSILON)` (≈ 1.5e-8): relative to `|target|` when that exceeds the tolerance,
/// absolute otherwise.
pub fn means_equal(target: f64, current: f64) -> bool {
    let tolerance = f64::EPSILON.sqrt();
    let diff = (target - current).abs();
    let scale = target.abs();
    if scale.is_finite() && scale > tolerance {
        diff / scale <= tolerance
    } else {
        diff <= tolerance
    }
}

/// Why a candidate got its raw p-value in the t-test step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TTestVerdict {
    /// Its mean equals the best's (it is the best, or tied with it): `p = 1`.
    EqualMean,
    /// `min(var(best), var(j)) < 10 ε`: `p = 0` without a test.
    NearConstant,
    /// The best is `<=` it on every row: `p = 0` without a test.
    Dominated,
    /// `p` is the paired t-test p-value.
    Tested,
}

/// Everything the t-test step computes, for logging, plus its verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct TTestOutcome {
    /// Mean cost of each candidate (irace's ranks for this test).
    pub means: Vec<f64>,
    /// The candidate with the smallest mean (the first on ties).
    pub best: usize,
    /// Why each candidate got its raw p-value.
    pub verdicts: Vec<TTestVerdict>,
    /// The paired t-test of best versus each candidate, where one was run.
    pub tests: Vec<Option<PairedTTest>>,
    /// Raw p-values (before adjustment).
    pub raw_p: Vec<f64>,
    /// Adjusted p-values.
    pub adjusted_p: Vec<f64>,
    /// Survivors: eliminated where the adjusted p-value is below alpha.
    pub alive: Vec<bool>,
}

/// irace's t-test race step on a cost matrix (rows = pairs, columns = alive
/// candidates): best = smallest mean; each other candidate `j` gets `p_j = 1` if its mean
/// equals the best's, else `0` if `min(var(best), var(j)) < 10 ε` or the best is `<= j` on
/// every row, else the two-sided paired t-test p-value of best versus `j`. The vector (best
/// included, with p = 1) is adjusted by `adjust` and every `j` with adjusted `p_j < alpha` is
/// eliminated.
///
/// With a single row the variances are undefined (irace would fail); here nothing is then
/// eliminated.
pub fn t_test_race<R: AsRef<[f64]>>(
    costs: &[R],
    confidence: f64,
    adjust: PAdjust,
) -> Result<TTestOutcome, StatTestError> {
    let (n, k) = check_matrix(costs, 1)?;
    let alpha = alpha_of(confidence)?;
    let columns: Vec<Vec<f64>> = (0..k)
        .map(|c| costs.iter().map(|r| r.as_ref()[c]).collect())
        .collect();
    let means: Vec<f64> = columns.iter().map(|c| mean(c)).collect();
    let best = argmin(&means).expect("k >= 1");
    let var_best = sample_variance(&columns[best]);
    let mut verdicts = Vec::with_capacity(k);
    let mut tests = vec![None; k];
    let mut raw_p = Vec::with_capacity(k);
    for (j, col) in columns.iter().enumerate() {
        let (verdict, p) = if means_equal(means[best], means[j]) || n < 2 {
            (TTestVerdict::EqualMean, 1.0)
        } else if var_best.min(sample_variance(col)) < 10.0 * f64::EPSILON {
            (TTestVerdict::NearConstant, 0.0)
        } else if columns[best].iter().zip(col).all(|(b, c)| b <= c) {
            (TTestVerdict::Dominated, 0.0)
        } else {
            let t = paired_t_test(&columns[best], col)?;
            tests[j] = Some(t);
            (TTestVerdict::Tested, t.p_value)
        };
        verdicts.push(verdict);
        raw_p.push(p);
    }
    let adjusted_p = p_adjust(&raw_p, adjust);
    let alive = adjusted_p
        .iter()
        .map(|p| p.is_nan() || *p >= alpha)
        .collect();
    Ok(TTestOutcome {
        means,
        best,
        verdicts,
        tests,
        raw_p,
        adjusted_p,
        alive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::irace::testdata::TTEST_CASES;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    const V1: [f64; 8] = [1.2, 3.4, 2.2, 5.1, 0.7, 4.4, 2.9, 3.8];
    const V2: [f64; 8] = [1.9, 3.1, 3.0, 6.3, 1.6, 5.9, 3.3, 4.25];

    #[test]
    fn spec_paired_t_test() {
        let t = paired_t_test(&V1, &V2).unwrap();
        assert!(close(t.statistic, -3.65386, 1e-5), "{}", t.statistic);
        assert!(close(t.p_value, 0.0081362, 1e-4), "{}", t.p_value);
        assert_eq!(t.df, 7.0);
    }

    #[test]
    fn spec_holm() {
        let adj = holm(&[1.0, 0.01, 0.04, 0.03, 0.20]);
        let want = [1.0, 0.05, 0.12, 0.12, 0.40];
        for (a, w) in adj.iter().zip(want) {
            assert!(close(*a, w, 1e-12), "{adj:?}");
        }
    }

    #[test]
    fn bonferroni_and_none() {
        assert_eq!(
            bonferroni(&[0.01, 0.5, 0.2]),
            vec![0.03, 1.0, 0.6000000000000001]
        );
        assert_eq!(p_adjust(&[0.3, 0.1], PAdjust::None), vec![0.3, 0.1]);
    }

    #[test]
    fn race_step_on_spec_pair() {
        let rows: Vec<[f64; 2]> = V1.iter().zip(V2).map(|(a, b)| [*a, b]).collect();
        let out = t_test_race(&rows, 0.95, PAdjust::None).unwrap();
        assert_eq!(out.best, 0);
        assert_eq!(
            out.verdicts,
            vec![TTestVerdict::EqualMean, TTestVerdict::Tested]
        );
        assert!(close(out.raw_p[1], 0.0081362, 1e-4));
        assert_eq!(out.alive, vec![true, false]);
        // Bonferroni with m = 2 doubles it: still below 0.05.
        let out = t_test_race(&rows, 0.95, PAdjust::Bonferroni).unwrap();
        assert!(close(out.adjusted_p[1], 2.0 * 0.0081362, 1e-4));
        assert_eq!(out.alive, vec![true, false]);
        // At confidence 0.99 it survives Bonferroni (0.0163 > 0.01).
        let out = t_test_race(&rows, 0.99, PAdjust::Bonferroni).unwrap();
        assert_eq!(out.alive, vec![true, true]);
    }

    #[test]
    fn shortcuts() {
        let rows = [
            [1.0, 2.0, 5.0, 1.0 + 1e-12],
            [2.0, 3.0, 5.0, 2.0],
            [3.0, 3.5, 5.0, 3.0],
            [4.0, 3.9, 5.0, 4.0],
        ];
        let out = t_test_race(&rows, 0.95, PAdjust::Holm).unwrap();
        assert_eq!(out.best, 0);
        assert_eq!(
            out.verdicts,
            vec![
                TTestVerdict::EqualMean,
                TTestVerdict::Tested,
                TTestVerdict::NearConstant,
                TTestVerdict::EqualMean,
            ]
        );
        assert_eq!(out.raw_p[2], 0.0);
        assert_eq!(out.alive, vec![true, true, false, true]);
        let dominated = [[1.0, 1.5], [2.0, 2.0], [3.0, 4.0]];
        let out = t_test_race(&dominated, 0.95, PAdjust::None).unwrap();
        assert_eq!(out.verdicts[1], TTestVerdict::Dominated);
        assert_eq!(out.alive, vec![true, false]);
    }

    #[test]
    fn single_row_eliminates_nothing() {
        let out = t_test_race(&[[1.0, 2.0, 3.0]], 0.95, PAdjust::None).unwrap();
        assert_eq!(out.alive, vec![true; 3]);
    }

    #[test]
    fn all_equal_means() {
        assert!(means_equal(1.0, 1.0 + 1e-9));
        assert!(!means_equal(1.0, 1.0 + 1e-7));
        assert!(means_equal(0.0, 1e-9));
        assert!(!means_equal(0.0, 1e-7));
    }

    #[test]
    fn scipy_reference_cases() {
        for (i, case) in TTEST_CASES.iter().enumerate() {
            let t = paired_t_test(case.first, case.second).unwrap();
            assert!(close(t.statistic, case.statistic, 1e-10), "case {i}");
            assert!(
                close(t.p_value, case.p_value, 1e-8),
                "case {i}: p {} vs {}",
                t.p_value,
                case.p_value
            );
        }
    }
}
