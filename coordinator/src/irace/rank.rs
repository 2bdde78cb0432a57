//! Ranking helpers shared by the tests: average-tie ranks as R's `rank(ties.method = "average")`, tie terms, means, variances and medians.

use std::cmp::Ordering;

/// Total order on finite floats (NaN sorts last; callers reject NaN before ranking).
fn cmp_f64(a: &f64, b: &f64) -> Ordering {
    a.partial_cmp(b).unwrap_or(Ordering::Equal)
}

/// Ranks 1..=n of `values`, lowest first, with ties given the **average** rank of their group,
/// values compared exactly (R's `rank(x)` with its default `ties.method = "average"`).
pub fn average_ranks(values: &[f64]) -> Vec<f64> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&i, &j| cmp_f64(&values[i], &values[j]));
    let mut ranks = vec![0.0; values.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && values[order[end]] == values[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) hold ranks start+1..=end; their average:
        let average = (start + 1 + end) as f64 / 2.0;
        for &i in &order[start..end] {
            ranks[i] = average;
        }
        start = end;
    }
    ranks
}

/// Sizes of the groups of equal values in `values` (groups of size 1 included), in increasing
/// value order.
pub fn tie_group_sizes(values: &[f64]) -> Vec<usize> {
    let mut sorted = values.to_vec();
    sorted.sort_by(cmp_f64);
    let mut sizes = Vec::new();
    let mut start = 0;
    while start < sorted.len() {
        let mut end = start + 1;
        while end < sorted.len() && sorted[end] == sorted[start] {
            end += 1;
        }
        sizes.push(end - start);
        start = end;
    }
    sizes
}

/// The tie term `Σ (t³ - t)` over the groups of `t` equal values of `values` (0 without ties).
pub fn tie_term(values: &[f64]) -> f64 {
    tie_group_sizes(values)
        .into_iter()
        .map(|t| {
            let t = t as f64;
            t * t * t - t
        })
        .sum()
}

pub use crate::stats::{mean, median};

/// Sample variance with denominator `n - 1` (R's `var`); NaN when `n < 2`.
pub fn sample_variance(values: &[f64]) -> f64 {
    let n = values.len();
    if n < 2 {
        return f64::NAN;
    }
    let m = mean(values);
    values.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64
}

/// Index of the minimum of `values`, the first one on ties (R's `which.min`); `None` if empty.
pub fn argmin(values: &[f64]) -> Option<usize> {
    let mut best: Option<usize> = None;
    for (i, v) in values.iter().enumerate() {
        match best {
            Some(b) if values[b] <= *v => {}
            _ => best = Some(i),
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranks_with_ties() {
        assert_eq!(average_ranks(&[10.0, 12.0, 11.0]), vec![1.0, 3.0, 2.0]);
        assert_eq!(
            average_ranks(&[10.0, 12.0, 12.0, 18.0, 14.5]),
            vec![1.0, 2.5, 2.5, 5.0, 4.0]
        );
        assert_eq!(average_ranks(&[3.0, 3.0, 3.0]), vec![2.0, 2.0, 2.0]);
        assert_eq!(
            average_ranks(&[1.0, 1.0, 2.0, 1.0, 2.0, 1.0]),
            vec![2.5, 2.5, 5.5, 2.5, 5.5, 2.5]
        );
        assert!(average_ranks(&[]).is_empty());
    }

    #[test]
    fn tie_terms() {
        assert_eq!(tie_term(&[1.0, 2.0, 3.0]), 0.0);
        assert_eq!(tie_group_sizes(&[2.0, 1.0, 2.0]), vec![1, 2]);
        // Six 1s and three 2s: (216 - 6) + (27 - 3) = 234.
        let v = [1.0, 1.0, 2.0, 1.0, 2.0, 1.0, 2.0, 1.0, 1.0];
        assert_eq!(tie_term(&v), 234.0);
    }

    #[test]
    fn summaries() {
        assert_eq!(mean(&[1.0, 2.0, 6.0]), 3.0);
        assert_eq!(sample_variance(&[1.0, 2.0, 6.0]), 7.0);
        assert!(sample_variance(&[1.0]).is_nan());
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(argmin(&[2.0, 1.0, 1.0]), Some(1));
        assert_eq!(argmin(&[]), None);
    }
}
