//! irace's decision when exactly two candidates are alive under the F-test: the 4.x dominance shortcut, the signed-rank test and the location rule that picks the worse one.

use super::rank::median;
use super::wilcoxon::{SignedRankTest, pseudo_median, signed_rank_test};
use super::{StatTestError, alpha_of};

/// Which irace generation's two-alive rule to apply.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TwoAliveRule {
    /// irace 1.07, 2.4 and 3.4: always the normal approximation; the worse candidate is the
    /// first unless `median(V1 - V2) < 0` on the raw differences. The project's default
    /// ("AutoMoDe-compatible" profile).
    #[default]
    Classic,
    /// irace 4.x: a dominance shortcut without test, exact p-value when possible, and the
    /// pseudo-median to decide which one is worse.
    Modern,
}

/// What the two-alive step computed and decided.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoAliveOutcome {
    /// The better candidate: 0 (first) or 1 (second).
    pub best: usize,
    /// irace's ranks of the two candidates: `[1, 2]` or `[2, 1]`.
    pub ranks: Vec<f64>,
    /// `Some` when the [`TwoAliveRule::Modern`] dominance shortcut decided without a test.
    pub dominance: Option<Dominance>,
    /// The signed-rank test, when one was run.
    pub test: Option<SignedRankTest>,
    /// The location that decided the order: `median(V1 - V2)` (classic) or the pseudo-median
    /// (modern); `None` after a dominance shortcut.
    pub location: Option<f64>,
    /// The p-value (0 after a dominance shortcut, as irace).
    pub p_value: f64,
    /// Survivors: `[true, true]` unless one was dropped.
    pub alive: Vec<bool>,
}

/// The dominance shortcut of irace 4.x.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dominance {
    /// `V1 - V2 <= 0` on every row (also when all are 0): the second is dropped.
    FirstDominates,
    /// `V1 - V2 >= 0` on every row, not all 0: the first is dropped.
    SecondDominates,
}

/// irace's decision with exactly two alive candidates under the F-test: `first` and
/// `second` are their costs on the same rows.
///
/// * [`TwoAliveRule::Modern`]: if all `d = V1 - V2 <= 0` drop the second, else if all `d >= 0`
///   drop the first, without a test. Otherwise a signed-rank test (exact when possible); if
///   `p < alpha` drop the worse, the first being better when the pseudo-median is `<= 0`.
/// * [`TwoAliveRule::Classic`]: the normal-approximation test always; if `p < alpha` (and not
///   NaN) drop the worse, the first being better when `median(d) < 0`.
pub fn two_alive_test(
    first: &[f64],
    second: &[f64],
    confidence: f64,
    rule: TwoAliveRule,
) -> Result<TwoAliveOutcome, StatTestError> {
    if first.len() != second.len() {
        return Err(StatTestError::LengthMismatch {
            first: first.len(),
            second: second.len(),
        });
    }
    if first.is_empty() {
        return Err(StatTestError::NoRows);
    }
    for (row, (a, b)) in first.iter().zip(second).enumerate() {
        if !a.is_finite() {
            return Err(StatTestError::NonFinite { row, col: 0 });
        }
        if !b.is_finite() {
            return Err(StatTestError::NonFinite { row, col: 1 });
        }
    }
    let alpha = alpha_of(confidence)?;
    let d: Vec<f64> = first.iter().zip(second).map(|(a, b)| a - b).collect();
    let decided = |best: usize, drop: bool| {
        let mut alive = vec![true; 2];
        if drop {
            alive[1 - best] = false;
        }
        let ranks = if best == 0 {
            vec![1.0, 2.0]
        } else {
            vec![2.0, 1.0]
        };
        (ranks, alive)
    };
    if rule == TwoAliveRule::Modern {
        let dominance = if d.iter().all(|x| *x <= 0.0) {
            Some((Dominance::FirstDominates, 0))
        } else if d.iter().all(|x| *x >= 0.0) {
            Some((Dominance::SecondDominates, 1))
        } else {
            None
        };
        if let Some((dom, best)) = dominance {
            let (ranks, alive) = decided(best, true);
            return Ok(TwoAliveOutcome {
                best,
                ranks,
                dominance: Some(dom),
                test: None,
                location: None,
                p_value: 0.0,
                alive,
            });
        }
    }
    let (test, location, best) = match rule {
        TwoAliveRule::Modern => {
            let test = signed_rank_test(&d, true);
            let location = pseudo_median(&d);
            (test, location, if location <= 0.0 { 0 } else { 1 })
        }
        TwoAliveRule::Classic => {
            let test = signed_rank_test(&d, false);
            let location = median(&d);
            (test, location, if location < 0.0 { 0 } else { 1 })
        }
    };
    let p_value = test.p_value;
    let (ranks, alive) = decided(best, !p_value.is_nan() && p_value < alpha);
    Ok(TwoAliveOutcome {
        best,
        ranks,
        dominance: None,
        test: Some(test),
        location: Some(location),
        p_value,
        alive,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::irace::wilcoxon::SignedRankMethod;
    use crate::irace::wilcoxon::tests::{U1, U2, V1, V2};

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-300)
    }

    #[test]
    fn spec_pairs() {
        // Modern: exact p = 0.015625, pseudo-median -0.725 <= 0: the second is dropped.
        let out = two_alive_test(&V1, &V2, 0.95, TwoAliveRule::Modern).unwrap();
        assert_eq!(out.test.as_ref().unwrap().method, SignedRankMethod::Exact);
        assert!(close(out.p_value, 0.015625, 1e-12));
        assert_eq!((out.best, out.alive.clone()), (0, vec![true, false]));
        assert!(close(out.location.unwrap(), -0.725, 1e-12));
        // Classic on u1/u2: p = 0.0231621 (normal), median(d) = -1 < 0: the second is dropped.
        let out = two_alive_test(&U1, &U2, 0.95, TwoAliveRule::Classic).unwrap();
        assert!(close(out.p_value, 0.0231621, 1e-5));
        assert_eq!((out.best, out.alive.clone()), (0, vec![true, false]));
        assert_eq!(out.location, Some(-1.0));
        // Modern on u1/u2: zero and ties force the normal approximation, same p.
        let out = two_alive_test(&U1, &U2, 0.95, TwoAliveRule::Modern).unwrap();
        let t = out.test.unwrap();
        assert_eq!(t.method, SignedRankMethod::NormalApproximation);
        assert!(close(out.p_value, 0.0231621, 1e-5));
        assert_eq!(out.alive, vec![true, false]);
    }

    #[test]
    fn classic_rule_uses_normal_approximation_even_when_exact_is_possible() {
        let out = two_alive_test(&V1, &V2, 0.95, TwoAliveRule::Classic).unwrap();
        let t = out.test.unwrap();
        assert_eq!(t.method, SignedRankMethod::NormalApproximation);
        // z = 1 - 18 = -17, z' = -16.5 / sqrt(51); p = 2 Φ(z') = 0.0208626 (scipy, approx with
        // correction=True).
        assert!(close(t.z.unwrap(), -16.5 / 51f64.sqrt(), 1e-12));
        assert!(close(t.p_value, 0.020862582332766, 1e-9), "{}", t.p_value);
    }

    #[test]
    fn modern_dominance_shortcut() {
        let a = [1.0, 2.0, 3.0];
        let b = [1.0, 2.5, 3.0];
        let out = two_alive_test(&a, &b, 0.95, TwoAliveRule::Modern).unwrap();
        assert_eq!(out.dominance, Some(Dominance::FirstDominates));
        assert_eq!(
            (out.best, out.alive.clone(), out.p_value),
            (0, vec![true, false], 0.0)
        );
        let out = two_alive_test(&b, &a, 0.95, TwoAliveRule::Modern).unwrap();
        assert_eq!(out.dominance, Some(Dominance::SecondDominates));
        assert_eq!(out.alive, vec![false, true]);
        // All equal: "all d <= 0" is checked first, so the second is dropped.
        let out = two_alive_test(&a, &a, 0.95, TwoAliveRule::Modern).unwrap();
        assert_eq!(out.dominance, Some(Dominance::FirstDominates));
        assert_eq!(out.alive, vec![true, false]);
    }

    #[test]
    fn classic_all_equal_keeps_both() {
        let a = [1.0, 2.0, 3.0];
        let out = two_alive_test(&a, &a, 0.95, TwoAliveRule::Classic).unwrap();
        assert!(out.p_value.is_nan());
        assert_eq!(out.alive, vec![true, true]);
        // median(d) = 0 is not < 0, so the second one ranks first.
        assert_eq!(out.best, 1);
    }

    #[test]
    fn not_significant_keeps_both() {
        let a = [1.0, 2.0, 3.0, 4.0, 5.0];
        let b = [1.5, 1.0, 3.5, 3.0, 5.5];
        let out = two_alive_test(&a, &b, 0.95, TwoAliveRule::Modern).unwrap();
        assert!(out.p_value >= 0.05);
        assert_eq!(out.alive, vec![true, true]);
    }

    #[test]
    fn input_errors() {
        assert!(matches!(
            two_alive_test(&[1.0], &[1.0, 2.0], 0.95, TwoAliveRule::Modern),
            Err(StatTestError::LengthMismatch { .. })
        ));
        assert_eq!(
            two_alive_test(&[], &[], 0.95, TwoAliveRule::Modern),
            Err(StatTestError::NoRows)
        );
        assert!(matches!(
            two_alive_test(&[1.0], &[f64::INFINITY], 0.95, TwoAliveRule::Modern),
            Err(StatTestError::NonFinite { row: 0, col: 1 })
        ));
    }
}
