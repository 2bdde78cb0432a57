//! The Friedman test with Conover's post-hoc comparison against the best, as irace's `aux2_friedman`.

use statrs::distribution::{ChiSquared, ContinuousCDF, StudentsT};

use super::rank::{average_ranks, tie_term};
use super::{StatTestError, alpha_of, check_matrix};

/// Conover's multiple-comparison quantities (computed only when the Friedman p-value is below
/// alpha).
#[derive(Debug, Clone, PartialEq)]
pub struct ConoverPostHoc {
    /// `A = Σ_{i,c} r[i][c]²`, the sum of the squared ranks.
    pub rank_square_sum: f64,
    /// Degrees of freedom of the Student t quantile, `(n - 1)(k - 1)`.
    pub df: f64,
    /// `t_{1 - alpha/2; (n-1)(k-1)}`.
    pub t_quantile: f64,
    /// The critical difference on rank sums, `CD`.
    pub critical_difference: f64,
}

/// Everything the Friedman step computes, for logging, plus its verdict.
#[derive(Debug, Clone, PartialEq)]
pub struct FriedmanOutcome {
    /// Number of rows (blocks, pairs).
    pub n: usize,
    /// Number of candidates (columns).
    pub k: usize,
    /// `R_c`, the rank sum of each candidate (lower is better).
    pub rank_sums: Vec<f64>,
    /// `TIES = Σ_rows Σ_groups (t³ - t)`.
    pub ties: f64,
    /// The statistic `T`; NaN when every row is fully tied.
    pub statistic: f64,
    /// The chi-squared degrees of freedom, `k - 1`.
    pub df: f64,
    /// `P(χ²_{k-1} > T)`; NaN when `T` is NaN.
    pub p_value: f64,
    /// The candidate with the smallest rank sum (the first on ties).
    pub best: usize,
    /// Conover's quantities, present when `p_value < alpha`.
    pub post_hoc: Option<ConoverPostHoc>,
    /// Survivors: `alive[c]` is false for an eliminated candidate.
    pub alive: Vec<bool>,
}

/// Within-row average ranks (1 = lowest cost) of the cost matrix: `r[i][c]`.
pub fn rank_matrix<R: AsRef<[f64]>>(costs: &[R]) -> Vec<Vec<f64>> {
    costs
        .iter()
        .map(|row| average_ranks(row.as_ref()))
        .collect()
}

/// `R_c = Σ_i r[i][c]`.
pub fn rank_sums(ranks: &[Vec<f64>]) -> Vec<f64> {
    let k = ranks.first().map_or(0, Vec::len);
    (0..k)
        .map(|c| ranks.iter().map(|row| row[c]).sum())
        .collect()
}

/// `TIES = Σ_rows Σ_groups (t³ - t)` over groups of equal values within each row
///.
pub fn friedman_ties<R: AsRef<[f64]>>(costs: &[R]) -> f64 {
    costs.iter().map(|row| tie_term(row.as_ref())).sum()
}

/// `T = 12 Σ_c (R_c - n(k+1)/2)² / (n k (k+1) - TIES/(k-1))`; NaN when the
/// denominator is not positive (every row fully tied, giving 0/0).
pub fn friedman_statistic(rank_sums: &[f64], n: usize, ties: f64) -> f64 {
    let k = rank_sums.len() as f64;
    let n = n as f64;
    let centre = n * (k + 1.0) / 2.0;
    let spread: f64 = rank_sums.iter().map(|r| (r - centre) * (r - centre)).sum();
    let denominator = n * k * (k + 1.0) - ties / (k - 1.0);
    if denominator > 0.0 {
        12.0 * spread / denominator
    } else {
        f64::NAN
    }
}

/// `P(χ²_{k-1} > T)`, the upper tail with `k - 1` degrees of freedom; NaN
/// passes through.
pub fn friedman_p_value(statistic: f64, k: usize) -> f64 {
    if statistic.is_nan() || k < 2 {
        return f64::NAN;
    }
    let chi2 = ChiSquared::new((k - 1) as f64).expect("k - 1 >= 1 degrees of freedom");
    chi2.sf(statistic)
}

/// `A = Σ_{i,c} r[i][c]²`.
pub fn rank_square_sum(ranks: &[Vec<f64>]) -> f64 {
    ranks.iter().flatten().map(|r| r * r).sum()
}

/// Conover's critical difference on rank sums,
/// `CD = t_{1-α/2; (n-1)(k-1)} * sqrt(2 (n A - Σ_c R_c²) / ((n-1)(k-1)))`.
///
/// `None` when `(n-1)(k-1) = 0` (a single row), where the quantile is undefined.
pub fn conover_critical_difference(
    rank_sums: &[f64],
    n: usize,
    rank_square_sum: f64,
    alpha: f64,
) -> Option<ConoverPostHoc> {
    let k = rank_sums.len();
    let df = (n.checked_sub(1)? * k.checked_sub(1)?) as f64;
    if df <= 0.0 {
        return None;
    }
    let t = StudentsT::new(0.0, 1.0, df).expect("positive degrees of freedom");
    let t_quantile = t.inverse_cdf(1.0 - alpha / 2.0);
    let sum_sq: f64 = rank_sums.iter().map(|r| r * r).sum();
    // n A - Σ R² is a sum of exact half-integer products; clamp tiny negatives anyway.
    let inner = (2.0 * (n as f64 * rank_square_sum - sum_sq) / df).max(0.0);
    Some(ConoverPostHoc {
        rank_square_sum,
        df,
        t_quantile,
        critical_difference: t_quantile * inner.sqrt(),
    })
}

/// Survivors of the post-hoc: walk the candidates by increasing rank sum (ties in column
/// order), keep each while `|R_c - R_best| <= CD`, stop at the first that exceeds it and
/// eliminate everything not kept.
pub fn conover_survivors(rank_sums: &[f64], best: usize, critical_difference: f64) -> Vec<bool> {
    let mut order: Vec<usize> = (0..rank_sums.len()).collect();
    order.sort_by(|&a, &b| rank_sums[a].total_cmp(&rank_sums[b]));
    let mut alive = vec![false; rank_sums.len()];
    alive[best] = true;
    for c in order.into_iter().filter(|&c| c != best) {
        if (rank_sums[c] - rank_sums[best]).abs() > critical_difference {
            break;
        }
        alive[c] = true;
    }
    alive
}

/// The Friedman test with Conover post-hoc on a cost matrix (rows = pairs, columns = alive
/// candidates; irace minimises), as irace's `aux2_friedman`.
///
/// irace uses it with `k >= 3`; it is defined here for `k >= 2`. When the p-value is NaN or
/// `>= alpha`, or there is a single row, nothing is eliminated.
pub fn friedman_test<R: AsRef<[f64]>>(
    costs: &[R],
    confidence: f64,
) -> Result<FriedmanOutcome, StatTestError> {
    let (n, k) = check_matrix(costs, 2)?;
    let alpha = alpha_of(confidence)?;
    let ranks = rank_matrix(costs);
    let sums = rank_sums(&ranks);
    let best = super::rank::argmin(&sums).expect("k >= 2");
    let ties = friedman_ties(costs);
    let statistic = friedman_statistic(&sums, n, ties);
    let p_value = friedman_p_value(statistic, k);
    let mut alive = vec![true; k];
    let mut post_hoc = None;
    if !p_value.is_nan() && p_value < alpha {
        post_hoc = conover_critical_difference(&sums, n, rank_square_sum(&ranks), alpha);
        if let Some(ph) = &post_hoc {
            alive = conover_survivors(&sums, best, ph.critical_difference);
        }
    }
    Ok(FriedmanOutcome {
        n,
        k,
        rank_sums: sums,
        ties,
        statistic,
        df: (k - 1) as f64,
        p_value,
        best,
        post_hoc,
        alive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::irace::testdata::FRIEDMAN_CASES;

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    /// A check matrix, 6 instances x 5 configurations with ties in three rows; its statistics
    /// are asserted below.
    const SPEC_MATRIX: [[f64; 5]; 6] = [
        [10.0, 12.0, 11.0, 15.0, 14.0],
        [9.0, 13.0, 10.0, 16.0, 13.0],
        [11.0, 11.0, 12.0, 14.0, 15.0],
        [10.5, 12.5, 10.0, 17.0, 16.0],
        [9.5, 14.0, 11.5, 15.5, 13.5],
        [10.0, 12.0, 12.0, 18.0, 14.5],
    ];

    #[test]
    fn spec_check_values() {
        let out = friedman_test(&SPEC_MATRIX, 0.95).unwrap();
        assert_eq!(out.rank_sums, vec![7.5, 17.5, 12.5, 29.0, 23.5]);
        // Rows 2, 3 and 6 each hold one pair of equal costs: TIES = 3 * (8 - 2).
        assert_eq!(out.ties, 18.0);
        assert!(close(out.statistic, 19.9658, 1e-5), "T = {}", out.statistic);
        assert!(close(out.p_value, 5.0722e-4, 1e-4), "p = {}", out.p_value);
        assert_eq!(out.best, 0);
        let ph = out.post_hoc.unwrap();
        assert_eq!(ph.rank_square_sum, 328.5);
        assert_eq!(ph.df, 20.0);
        assert!(close(ph.t_quantile, 2.08596, 1e-5), "t = {}", ph.t_quantile);
        assert!(close(ph.critical_difference, 5.06679, 1e-5));
        // Configurations 1 and 3 survive.
        assert_eq!(out.alive, vec![true, false, true, false, false]);
    }

    #[test]
    fn no_elimination_when_not_significant() {
        let costs = [[1.0, 2.0, 3.0], [3.0, 1.0, 2.0], [2.0, 3.0, 1.0]];
        let out = friedman_test(&costs, 0.95).unwrap();
        assert_eq!(out.statistic, 0.0);
        assert!(close(out.p_value, 1.0, 1e-12));
        assert!(out.post_hoc.is_none());
        assert_eq!(out.alive, vec![true; 3]);
    }

    #[test]
    fn fully_tied_rows_give_nan_and_keep_everyone() {
        let costs = [[1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        let out = friedman_test(&costs, 0.95).unwrap();
        assert!(out.statistic.is_nan() && out.p_value.is_nan());
        assert_eq!(out.alive, vec![true; 3]);
    }

    #[test]
    fn identical_orderings_give_zero_cd() {
        // Every row ranks the candidates the same way: n A = Σ R², so CD = 0 and only the
        // best (and anything tied with it on rank sum) survives.
        let costs: Vec<[f64; 4]> = (0..8).map(|i| [1.0, 2.0, 3.0, 4.0 + i as f64]).collect();
        let out = friedman_test(&costs, 0.95).unwrap();
        assert_eq!(out.post_hoc.unwrap().critical_difference, 0.0);
        assert_eq!(out.alive, vec![true, false, false, false]);
    }

    #[test]
    fn best_is_first_on_ties_and_survivor_walk_stops() {
        assert_eq!(
            conover_survivors(&[5.0, 5.0, 9.0, 6.0], 0, 1.0),
            vec![true, true, false, true]
        );
        assert_eq!(
            conover_survivors(&[5.0, 5.0, 9.0, 6.0], 0, 0.5),
            vec![true, true, false, false]
        );
    }

    #[test]
    fn input_errors() {
        let empty: [[f64; 3]; 0] = [];
        assert_eq!(friedman_test(&empty, 0.95), Err(StatTestError::NoRows));
        let ragged: Vec<Vec<f64>> = vec![vec![1.0, 2.0, 3.0], vec![1.0, 2.0]];
        assert!(matches!(
            friedman_test(&ragged, 0.95),
            Err(StatTestError::RaggedRow { row: 1, .. })
        ));
        let nan = [[1.0, f64::NAN, 3.0]];
        assert!(matches!(
            friedman_test(&nan, 0.95),
            Err(StatTestError::NonFinite { row: 0, col: 1 })
        ));
        assert!(matches!(
            friedman_test(&[[1.0, 2.0, 3.0]], 1.0),
            Err(StatTestError::InvalidConfidence(_))
        ));
        assert!(matches!(
            friedman_test(&[[1.0]], 0.95),
            Err(StatTestError::TooFewCandidates { got: 1, min: 2 })
        ));
    }

    #[test]
    fn single_row_never_eliminates() {
        let out = friedman_test(&[[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]], 0.5).unwrap();
        assert_eq!(out.alive, vec![true; 6]);
    }

    #[test]
    fn scipy_reference_cases() {
        for (i, case) in FRIEDMAN_CASES.iter().enumerate() {
            let out = friedman_test(case.costs, case.confidence).unwrap();
            assert!(
                close(out.statistic, case.statistic, 1e-10),
                "case {i}: T {} vs {}",
                out.statistic,
                case.statistic
            );
            assert!(
                close(out.p_value, case.p_value, 1e-8),
                "case {i}: p {} vs {}",
                out.p_value,
                case.p_value
            );
            assert_eq!(out.rank_sums, case.rank_sums, "case {i}");
            match (&out.post_hoc, case.critical_difference) {
                (Some(ph), Some(cd)) => assert!(close(ph.critical_difference, cd, 1e-8)),
                (None, None) => {}
                (got, want) => panic!("case {i}: post-hoc {got:?} vs {want:?}"),
            }
            assert_eq!(out.alive, case.alive, "case {i}");
        }
    }
}
