//! The Wilcoxon signed-rank test on paired differences (exact distribution and normal approximation with tie and continuity correction, R's conventions) and the Hodges–Lehmann pseudo-median.

use statrs::distribution::{ContinuousCDF, Normal};

use super::rank::{average_ranks, median, tie_term};

/// The exact distribution is used only for fewer non-zero differences than this (R's default,
///).
pub const EXACT_LIMIT: usize = 50;

/// How the p-value of a signed-rank test was obtained.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SignedRankMethod {
    /// The exact null distribution of `V`.
    Exact,
    /// The normal approximation with tie and continuity correction.
    NormalApproximation,
}

/// A two-sided Wilcoxon signed-rank test on paired differences.
#[derive(Debug, Clone, PartialEq)]
pub struct SignedRankTest {
    /// Number of non-zero differences (the `n` of the test).
    pub n: usize,
    /// Number of zero differences dropped.
    pub zeros: usize,
    /// Whether the absolute non-zero differences have ties.
    pub has_ties: bool,
    /// `V`, the sum of the ranks of the positive differences (R's statistic).
    pub statistic: f64,
    /// Exact or normal.
    pub method: SignedRankMethod,
    /// The standard deviation `σ` of the normal approximation (`None` when exact).
    pub sigma: Option<f64>,
    /// The continuity-corrected `z'` of the normal approximation (`None` when exact).
    pub z: Option<f64>,
    /// The two-sided p-value; NaN when there is no non-zero difference.
    pub p_value: f64,
}

/// Counts of the subsets of `{1, …, n}` by their sum: entry `v` is the number of sign patterns
/// giving `V = v`, for `v = 0 ..= n(n+1)/2` (a dynamic program; the total is `2^n`).
/// `n` must be below 64.
pub fn signed_rank_counts(n: usize) -> Vec<u64> {
    assert!(n < 64, "signed_rank_counts: n = {n} would overflow");
    let max = n * (n + 1) / 2;
    let mut counts = vec![0u64; max + 1];
    counts[0] = 1;
    for rank in 1..=n {
        for v in (rank..=rank * (rank + 1) / 2).rev() {
            counts[v] += counts[v - rank];
        }
    }
    counts
}

/// Exact two-sided p-value of `V = v` with `n` non-zero, untied differences:
/// `min(1, 2 P(V <= v))` if `v <= n(n+1)/4`, else `min(1, 2 P(V >= v))`.
pub fn signed_rank_exact_p(v: f64, n: usize) -> f64 {
    let counts = signed_rank_counts(n);
    let total = 2f64.powi(n as i32);
    let max = counts.len() - 1;
    let tail: u64 = if v <= (n * (n + 1)) as f64 / 4.0 {
        let upto = (v.floor().max(0.0) as usize).min(max);
        counts[..=upto].iter().sum()
    } else {
        let from = v.ceil() as usize;
        counts.get(from..).map_or(0, |c| c.iter().sum())
    };
    (2.0 * tail as f64 / total).min(1.0)
}

/// `σ = sqrt(n(n+1)(2n+1)/24 - Σ_ties (t³ - t)/48)` of the normal approximation.
pub fn signed_rank_sigma(n: usize, ties: f64) -> f64 {
    let n = n as f64;
    (n * (n + 1.0) * (2.0 * n + 1.0) / 24.0 - ties / 48.0).sqrt()
}

/// Normal approximation with continuity correction: `z = V - n(n+1)/4`,
/// `z' = (z - sign(z)/2)/σ`, `p = 2 min(Φ(z'), 1 - Φ(z'))`. Returns `(z', p)`.
pub fn signed_rank_normal_p(v: f64, n: usize, sigma: f64) -> (f64, f64) {
    let z = v - (n * (n + 1)) as f64 / 4.0;
    let correction = if z > 0.0 {
        0.5
    } else if z < 0.0 {
        -0.5
    } else {
        0.0
    };
    let z = (z - correction) / sigma;
    if z.is_nan() {
        return (z, f64::NAN);
    }
    let phi = Normal::standard();
    (z, 2.0 * phi.cdf(z).min(phi.sf(z)))
}

/// The two-sided signed-rank test of paired `differences` (R's `wilcox.test(x, y, paired =
/// TRUE)` with `correct = TRUE`): zeros dropped, `|d|` ranked with average ties, `V` = the sum
/// of the ranks of positive `d`. The exact distribution is used when `allow_exact` and there
/// are fewer than [`EXACT_LIMIT`] non-zero differences, no ties and no zeros; otherwise the
/// normal approximation.
pub fn signed_rank_test(differences: &[f64], allow_exact: bool) -> SignedRankTest {
    let nonzero: Vec<f64> = differences.iter().copied().filter(|d| *d != 0.0).collect();
    let n = nonzero.len();
    let zeros = differences.len() - n;
    let abs: Vec<f64> = nonzero.iter().map(|d| d.abs()).collect();
    let ranks = average_ranks(&abs);
    let statistic: f64 = nonzero
        .iter()
        .zip(&ranks)
        .filter(|(d, _)| **d > 0.0)
        .map(|(_, r)| r)
        .sum();
    let ties = tie_term(&abs);
    let has_ties = ties > 0.0;
    if allow_exact && n < EXACT_LIMIT && !has_ties && zeros == 0 && n > 0 {
        return SignedRankTest {
            n,
            zeros,
            has_ties,
            statistic,
            method: SignedRankMethod::Exact,
            sigma: None,
            z: None,
            p_value: signed_rank_exact_p(statistic, n),
        };
    }
    let sigma = signed_rank_sigma(n, ties);
    let (z, p_value) = signed_rank_normal_p(statistic, n, sigma);
    SignedRankTest {
        n,
        zeros,
        has_ties,
        statistic,
        method: SignedRankMethod::NormalApproximation,
        sigma: Some(sigma),
        z: Some(z),
        p_value,
    }
}

/// Hodges–Lehmann pseudo-median: the median of the `n(n+1)/2` Walsh averages
/// `(d_i + d_j)/2, i <= j` of the non-zero entries of `differences`; NaN if none.
pub fn pseudo_median(differences: &[f64]) -> f64 {
    let d: Vec<f64> = differences.iter().copied().filter(|x| *x != 0.0).collect();
    let mut walsh = Vec::with_capacity(d.len() * (d.len() + 1) / 2);
    for i in 0..d.len() {
        for j in i..d.len() {
            walsh.push((d[i] + d[j]) / 2.0);
        }
    }
    median(&walsh)
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::irace::testdata::WILCOXON_CASES;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    /// Paired check samples whose test statistics are asserted below.
    pub(crate) const V1: [f64; 8] = [1.2, 3.4, 2.2, 5.1, 0.7, 4.4, 2.9, 3.8];
    pub(crate) const V2: [f64; 8] = [1.9, 3.1, 3.0, 6.3, 1.6, 5.9, 3.3, 4.25];
    pub(crate) const U1: [f64; 10] = [5.0, 3.0, 4.0, 6.0, 2.0, 7.0, 5.0, 4.0, 3.0, 6.0];
    pub(crate) const U2: [f64; 10] = [6.0, 4.0, 4.0, 8.0, 3.0, 9.0, 6.0, 6.0, 2.0, 7.0];

    pub(crate) fn diff(a: &[f64], b: &[f64]) -> Vec<f64> {
        a.iter().zip(b).map(|(x, y)| x - y).collect()
    }

    #[test]
    fn spec_exact_case() {
        let t = signed_rank_test(&diff(&V1, &V2), true);
        assert_eq!(t.method, SignedRankMethod::Exact);
        assert_eq!((t.n, t.zeros, t.statistic), (8, 0, 1.0));
        assert!(close(t.p_value, 0.015625, 1e-12));
        assert!(close(pseudo_median(&diff(&V1, &V2)), -0.725, 1e-12));
    }

    #[test]
    fn spec_normal_case_with_zero_and_ties() {
        let t = signed_rank_test(&diff(&U1, &U2), true);
        assert_eq!(t.method, SignedRankMethod::NormalApproximation);
        assert_eq!((t.n, t.zeros, t.statistic), (9, 1, 3.5));
        assert!(t.has_ties);
        assert!(close(t.sigma.unwrap(), 8.14709, 1e-5), "{:?}", t.sigma);
        assert!(close(t.p_value, 0.0231621, 1e-5), "{}", t.p_value);
    }

    #[test]
    fn exact_distribution() {
        let c = signed_rank_counts(3);
        assert_eq!(c, vec![1, 1, 1, 2, 1, 1, 1]);
        let c = signed_rank_counts(20);
        assert_eq!(c.iter().sum::<u64>(), 1 << 20);
        // Symmetry and the extreme tails: P(V <= 0) = 2^-n.
        assert!(close(signed_rank_exact_p(0.0, 10), 2.0 / 1024.0, 1e-15));
        assert!(close(signed_rank_exact_p(55.0, 10), 2.0 / 1024.0, 1e-15));
        assert_eq!(signed_rank_exact_p(27.5, 10), 1.0);
        assert_eq!(signed_rank_exact_p(20.0, 10), signed_rank_exact_p(35.0, 10));
    }

    #[test]
    fn scipy_reference_cases() {
        for (i, case) in WILCOXON_CASES.iter().enumerate() {
            let d = diff(case.first, case.second);
            let t = signed_rank_test(&d, true);
            let want = if case.exact {
                SignedRankMethod::Exact
            } else {
                SignedRankMethod::NormalApproximation
            };
            assert_eq!(t.method, want, "case {i}");
            assert_eq!((t.n, t.statistic), (case.n, case.statistic), "case {i}");
            assert!(
                close(t.p_value, case.p_value, 1e-9),
                "case {i}: p {} vs {}",
                t.p_value,
                case.p_value
            );
            assert!(
                close(pseudo_median(&d), case.pseudo_median, 1e-12),
                "case {i}"
            );
            assert!(close(median(&d), case.median, 1e-12), "case {i}");
            if !case.exact {
                let c = signed_rank_test(&d, false);
                assert_eq!(c.p_value, t.p_value, "case {i}");
            }
        }
    }
}
