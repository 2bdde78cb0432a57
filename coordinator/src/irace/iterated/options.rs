//! The options of iterated racing (the AutoMoDe-compatible irace 3.x profile by default) and the
//! smallest budget irace accepts with them.

use crate::irace::budget::{
    MAX_CONFIGURATIONS_PER_RACE, effective_mu, min_survival, nb_iterations,
};
use crate::irace::budget_checks::{minimum_budget, minimum_budget_1_07};
use crate::irace::stat_test::{TestKind, TestOptions};
use crate::irace::two_alive::TwoAliveRule;

/// Options of iterated racing; the default is the AutoMoDe-compatible profile (irace 3.x).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RacingOptions {
    /// Elitist racing (irace >= 2.0); `false` gives irace 1.x behaviour.
    pub elitist: bool,
    /// New pairs placed before the old ones in elitist races.
    pub elitist_new_instances: u64,
    /// Tests without elimination that stop an elitist race (0 = no limit).
    pub elitist_limit: u32,
    /// Pairs before the first test.
    pub first_test: u64,
    /// Pairs between tests.
    pub each_test: u64,
    /// irace's mu.
    pub mu: u64,
    /// Confidence level of the tests.
    pub confidence: f64,
    /// Statistical test: "F-test", "t-test", "t-test-bonferroni" or "t-test-holm".
    pub test: TestKind,
    /// Soft restart when configurations become too similar.
    pub soft_restart: bool,
    /// Cap on configurations per race (1024 in irace >= 2.2); `None` = no cap.
    pub max_configurations: Option<u64>,
}

impl Default for RacingOptions {
    fn default() -> Self {
        RacingOptions {
            elitist: true,
            elitist_new_instances: 1,
            elitist_limit: 2,
            first_test: 5,
            each_test: 1,
            mu: 5,
            confidence: 0.95,
            test: TestKind::FTest,
            soft_restart: true,
            max_configurations: Some(MAX_CONFIGURATIONS_PER_RACE),
        }
    }
}

impl RacingOptions {
    pub(super) fn test_options(&self) -> TestOptions {
        TestOptions {
            test_type: self.test,
            confidence: self.confidence,
            two_alive: TwoAliveRule::Classic,
        }
    }

    /// The smallest budget irace accepts for a space with `n_param` non-fixed parameters.
    pub fn minimum_budget(&self, n_param: usize) -> u64 {
        let n_min = min_survival(n_param, 0);
        let n_iter = nb_iterations(n_param, 0);
        let mu = effective_mu(self.mu, self.first_test, 1);
        if self.elitist {
            minimum_budget(
                n_min,
                n_iter,
                mu,
                self.each_test,
                Some(self.elitist_new_instances),
            )
        } else {
            minimum_budget_1_07(n_min, n_iter, mu, self.first_test).max(minimum_budget(
                n_min,
                n_iter,
                mu,
                self.each_test,
                None,
            ))
        }
    }
}
