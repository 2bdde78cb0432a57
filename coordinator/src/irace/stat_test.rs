//! The statistical test of one race step (F-test / two-alive Wilcoxon / t-tests) and the ranking at the end of a race.

use super::friedman::{FriedmanOutcome, friedman_test};
use super::rank::{average_ranks, mean};
use super::ttest::{PAdjust, TTestOutcome, t_test_race};
use super::two_alive::{TwoAliveOutcome, TwoAliveRule, two_alive_test};
use super::{StatTestError, check_matrix};

/// The statistical test of the races (irace's `testType`): the one type of the test everywhere,
/// from the CLI's `--test` (clap names `f-test`, `t-test`, `t-test-bonferroni`, `t-test-holm`)
/// through the wire spec to the stored job options (serde names `FTest`, `TTest`,
/// `TTestBonferroni`, `TTestHolm`, as stores hold them).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Default,
    serde::Serialize,
    serde::Deserialize,
    clap::ValueEnum,
)]
pub enum TestKind {
    /// "F-test": Friedman with Conover post-hoc, the two-alive rule with two candidates (irace's
    /// default).
    #[default]
    #[value(name = "f-test")]
    FTest,
    /// "t-test": paired t-tests against the best, no adjustment.
    #[value(name = "t-test")]
    TTest,
    /// "t-test-bonferroni": paired t-tests with Bonferroni's correction.
    #[value(name = "t-test-bonferroni")]
    TTestBonferroni,
    /// "t-test-holm": paired t-tests with Holm's correction.
    #[value(name = "t-test-holm")]
    TTestHolm,
}

impl TestKind {
    /// Every test, in the order the CLI lists them.
    pub const ALL: [TestKind; 4] = [
        TestKind::FTest,
        TestKind::TTest,
        TestKind::TTestBonferroni,
        TestKind::TTestHolm,
    ];

    /// Parses irace's option value (`F-test`, `t-test`, `t-test-bonferroni`, `t-test-holm`).
    pub fn from_irace_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|t| t.irace_name() == name)
    }

    /// irace's name of the test type.
    pub fn irace_name(self) -> &'static str {
        match self {
            Self::FTest => "F-test",
            Self::TTest => "t-test",
            Self::TTestBonferroni => "t-test-bonferroni",
            Self::TTestHolm => "t-test-holm",
        }
    }

    /// The name the CLI and the wire spec use (`f-test`, `t-test`, ...).
    pub fn name(self) -> &'static str {
        match self {
            Self::FTest => "f-test",
            Self::TTest => "t-test",
            Self::TTestBonferroni => "t-test-bonferroni",
            Self::TTestHolm => "t-test-holm",
        }
    }

    /// The test of CLI/wire name `name`; the error lists every accepted name.
    pub fn from_name(name: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|t| t.name() == name)
            .ok_or_else(|| {
                let all: Vec<&str> = Self::ALL.iter().map(|t| t.name()).collect();
                format!("test `{name}`: allowed {}", all.join(", "))
            })
    }

    /// The p-value adjustment of a t-test type; `None` for the F-test.
    pub fn adjustment(self) -> Option<PAdjust> {
        match self {
            Self::FTest => None,
            Self::TTest => Some(PAdjust::None),
            Self::TTestBonferroni => Some(PAdjust::Bonferroni),
            Self::TTestHolm => Some(PAdjust::Holm),
        }
    }
}

/// Options of the race test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TestOptions {
    /// The test type (default F-test).
    pub test_type: TestKind,
    /// The confidence level; `alpha = 1 - confidence` (default 0.95).
    pub confidence: f64,
    /// The two-alive rule of the F-test (default [`TwoAliveRule::Classic`]).
    pub two_alive: TwoAliveRule,
}

impl Default for TestOptions {
    fn default() -> Self {
        Self {
            test_type: TestKind::FTest,
            confidence: 0.95,
            two_alive: TwoAliveRule::Classic,
        }
    }
}

/// The statistics of the test that ran, for logging.
#[derive(Debug, Clone, PartialEq)]
pub enum TestDetail {
    /// A single candidate: no test.
    Single,
    /// Friedman + Conover (F-test with three or more candidates).
    Friedman(FriedmanOutcome),
    /// The two-alive rule (F-test with two candidates).
    TwoAlive(TwoAliveOutcome),
    /// The t-test step.
    TTest(TTestOutcome),
}

/// The verdict of one race step.
#[derive(Debug, Clone, PartialEq)]
pub struct RaceTestOutcome {
    /// Survivors, per input column.
    pub alive: Vec<bool>,
    /// The best candidate (input column).
    pub best: usize,
    /// irace's ranks of this step (lower is better): Friedman rank sums, `[1, 2]`/`[2, 1]` for
    /// two alive, or the means for t-tests.
    pub ranks: Vec<f64>,
    /// Whether any candidate was eliminated.
    pub dropped_any: bool,
    /// The p-value to log: Friedman's, the two-alive test's (0 after a dominance shortcut), the
    /// smallest adjusted t-test p-value, or NaN without a test.
    pub p_value: f64,
    /// The full statistics.
    pub detail: TestDetail,
}

/// One race step's statistical test on the cost matrix `costs` (rows = pairs 1..t, all
/// complete; columns = the alive candidates; irace minimises).
///
/// F-test: [`friedman_test`] for `k >= 3`, [`two_alive_test`] for `k = 2`. t-tests:
/// [`t_test_race`]. With one candidate nothing is tested.
pub fn race_test<R: AsRef<[f64]>>(
    costs: &[R],
    options: &TestOptions,
) -> Result<RaceTestOutcome, StatTestError> {
    let (_, k) = check_matrix(costs, 1)?;
    super::alpha_of(options.confidence)?;
    if k == 1 {
        return Ok(RaceTestOutcome {
            alive: vec![true],
            best: 0,
            ranks: vec![1.0],
            dropped_any: false,
            p_value: f64::NAN,
            detail: TestDetail::Single,
        });
    }
    let (alive, best, ranks, p_value, detail) = match options.test_type.adjustment() {
        None if k == 2 => {
            let first: Vec<f64> = costs.iter().map(|r| r.as_ref()[0]).collect();
            let second: Vec<f64> = costs.iter().map(|r| r.as_ref()[1]).collect();
            let out = two_alive_test(&first, &second, options.confidence, options.two_alive)?;
            (
                out.alive.clone(),
                out.best,
                out.ranks.clone(),
                out.p_value,
                TestDetail::TwoAlive(out),
            )
        }
        None => {
            let out = friedman_test(costs, options.confidence)?;
            (
                out.alive.clone(),
                out.best,
                out.rank_sums.clone(),
                out.p_value,
                TestDetail::Friedman(out),
            )
        }
        Some(adjust) => {
            let out = t_test_race(costs, options.confidence, adjust)?;
            let p = out.adjusted_p.iter().copied().fold(f64::INFINITY, f64::min);
            (
                out.alive.clone(),
                out.best,
                out.means.clone(),
                p,
                TestDetail::TTest(out),
            )
        }
    };
    Ok(RaceTestOutcome {
        dropped_any: alive.iter().any(|a| !a),
        alive,
        best,
        ranks,
        p_value,
        detail,
    })
}

/// How candidates with the same number of results are ordered at the end of a race.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RankingMethod {
    /// Friedman rank sums over the rows complete for the group (F-test).
    RankSums,
    /// Means over the rows complete for the group (t-tests).
    Means,
}

impl From<TestKind> for RankingMethod {
    fn from(t: TestKind) -> Self {
        match t {
            TestKind::FTest => Self::RankSums,
            _ => Self::Means,
        }
    }
}

/// The end-of-race ranking.
#[derive(Debug, Clone, PartialEq)]
pub struct FinalRanking {
    /// Number of results of each candidate.
    pub counts: Vec<usize>,
    /// Overall rank of each candidate (1 = best; ties averaged within a group).
    pub ranks: Vec<f64>,
    /// Candidates sorted best first (ties in column order).
    pub order: Vec<usize>,
}

/// Ranks the alive candidates at the end of a race, as irace's `overall_ranks` (3.0+).
/// `results` has one row per pair and one column per alive candidate, `None` = not run.
///
/// Candidates with **more** results rank better. Within a group with the same count, the
/// score is the Friedman rank sum (or the mean) over the rows where every member of the group
/// has a result; the group's members get ranks `offset + average_rank(score)`, where `offset`
/// is the number of candidates in better groups. A group with one member, or without a
/// complete row, is ranked in column order with tied ranks.
pub fn overall_ranks<R: AsRef<[Option<f64>]>>(
    results: &[R],
    method: RankingMethod,
) -> FinalRanking {
    let k = results.first().map_or(0, |r| r.as_ref().len());
    let counts: Vec<usize> = (0..k)
        .map(|c| results.iter().filter(|r| r.as_ref()[c].is_some()).count())
        .collect();
    let mut groups: Vec<usize> = counts.clone();
    groups.sort_unstable_by(|a, b| b.cmp(a));
    groups.dedup();
    let mut ranks = vec![0.0; k];
    let mut offset = 0.0;
    for count in groups {
        let members: Vec<usize> = (0..k).filter(|&c| counts[c] == count).collect();
        let complete: Vec<Vec<f64>> = results
            .iter()
            .filter_map(|r| {
                let r = r.as_ref();
                members.iter().map(|&c| r[c]).collect::<Option<Vec<f64>>>()
            })
            .collect();
        let scores: Vec<f64> = if complete.is_empty() {
            vec![0.0; members.len()]
        } else {
            match method {
                RankingMethod::RankSums => {
                    let rows: Vec<Vec<f64>> = complete.iter().map(|r| average_ranks(r)).collect();
                    (0..members.len())
                        .map(|i| rows.iter().map(|r| r[i]).sum())
                        .collect()
                }
                RankingMethod::Means => (0..members.len())
                    .map(|i| mean(&complete.iter().map(|r| r[i]).collect::<Vec<_>>()))
                    .collect(),
            }
        };
        for (&c, r) in members.iter().zip(average_ranks(&scores)) {
            ranks[c] = offset + r;
        }
        offset += members.len() as f64;
    }
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| ranks[a].total_cmp(&ranks[b]));
    FinalRanking {
        counts,
        ranks,
        order,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SPEC_MATRIX: [[f64; 5]; 6] = [
        [10.0, 12.0, 11.0, 15.0, 14.0],
        [9.0, 13.0, 10.0, 16.0, 13.0],
        [11.0, 11.0, 12.0, 14.0, 15.0],
        [10.5, 12.5, 10.0, 17.0, 16.0],
        [9.5, 14.0, 11.5, 15.5, 13.5],
        [10.0, 12.0, 12.0, 18.0, 14.5],
    ];

    #[test]
    fn dispatch_f_test() {
        let out = race_test(&SPEC_MATRIX, &TestOptions::default()).unwrap();
        assert!(matches!(out.detail, TestDetail::Friedman(_)));
        assert_eq!(out.alive, vec![true, false, true, false, false]);
        assert_eq!(out.ranks, vec![7.5, 17.5, 12.5, 29.0, 23.5]);
        assert!(out.dropped_any);
        assert_eq!(out.best, 0);
    }

    #[test]
    fn dispatch_two_alive_and_single() {
        let rows: Vec<[f64; 2]> = SPEC_MATRIX.iter().map(|r| [r[2], r[0]]).collect();
        let options = TestOptions {
            two_alive: TwoAliveRule::Modern,
            ..TestOptions::default()
        };
        let out = race_test(&rows, &options).unwrap();
        assert!(matches!(out.detail, TestDetail::TwoAlive(_)));
        assert_eq!(out.best, 1);
        let single = [[1.0], [2.0]];
        let out = race_test(&single, &options).unwrap();
        assert_eq!((out.alive, out.detail), (vec![true], TestDetail::Single));
    }

    #[test]
    fn dispatch_t_tests() {
        for t in [
            TestKind::TTest,
            TestKind::TTestBonferroni,
            TestKind::TTestHolm,
        ] {
            assert_eq!(TestKind::from_irace_name(t.irace_name()), Some(t));
            let options = TestOptions {
                test_type: t,
                ..TestOptions::default()
            };
            let out = race_test(&SPEC_MATRIX, &options).unwrap();
            let TestDetail::TTest(tt) = &out.detail else {
                panic!("not a t-test")
            };
            assert_eq!(out.ranks, tt.means);
            assert_eq!(out.best, 0);
            assert!(!out.alive[3], "{t:?}: config 4 is far worse");
        }
        assert_eq!(TestKind::from_irace_name("x"), None);
    }

    #[test]
    fn overall_ranking_groups_by_count() {
        let na = None;
        let s = Some;
        // Columns 0 and 2 have 4 results, 1 has 3, 3 has 2.
        let results = [
            [s(3.0), s(1.0), s(2.0), s(0.0)],
            [s(3.0), s(1.0), s(2.0), s(0.0)],
            [s(1.0), s(9.0), s(2.0), na],
            [s(1.0), na, s(2.0), na],
        ];
        let f = overall_ranks(&results, RankingMethod::RankSums);
        assert_eq!(f.counts, vec![4, 3, 4, 2]);
        // Group {0, 2}: rank sums 6 and 6, tied -> 1.5 each, column order kept.
        assert_eq!(f.ranks, vec![1.5, 3.0, 1.5, 4.0]);
        assert_eq!(f.order, vec![0, 2, 1, 3]);
        let f = overall_ranks(&results, RankingMethod::Means);
        // Means 2.0 and 2.0 tie as well.
        assert_eq!(f.order, vec![0, 2, 1, 3]);
        let results = [[s(1.0), s(2.0)], [s(1.0), s(0.5)], [s(1.0), s(0.5)]];
        let f = overall_ranks(&results, RankingMethod::RankSums);
        assert_eq!(f.order, vec![1, 0]);
        let f = overall_ranks(&results, RankingMethod::Means);
        assert_eq!(f.order, vec![0, 1]);
    }
}
