//! Budget arithmetic of irace's outer loop: iterations, survivors, per-iteration budget and configurations per race with the elitist fallbacks.
//!
//! All counts are experiments (one target-runner call each) or configurations, held
//! as `u64`. Formulas that differ between irace generations are given per generation; the
//! default names follow 4.x, which equals 2.2–3.4 when `block_size == 1` and `mu` is replaced
//! by [`effective_mu`]. The checks made around a race (minimum budget, first-test
//! affordability, pair counts) are in [`super::budget_checks`].

/// Cap on the number of configurations of one race (irace ≥ 2.2; 1.07 has none).
pub const MAX_CONFIGURATIONS_PER_RACE: u64 = 1024;

/// `floor(2 + log2(n_param))`, the rule behind both [`nb_iterations`] and [`min_survival`]
///.
///
/// Computed exactly in integers as `2 + ilog2(n_param)`. irace refuses to run without a
/// non-fixed parameter; `n_param == 0` is treated as 1 here (result 2).
pub fn log_rule(n_param: usize) -> u64 {
    2 + u64::from(n_param.max(1).ilog2())
}

/// Planned number of iterations `N_iter`: [`log_rule`] of the number of **non-fixed**
/// parameters when the `nbIterations` option is 0 (the default), else the option.
/// It is only a planned minimum: see [`budget_per_iteration`].
pub fn nb_iterations(n_param: usize, nb_iterations_option: u64) -> u64 {
    if nb_iterations_option == 0 {
        log_rule(n_param)
    } else {
        nb_iterations_option
    }
}

/// Minimum number of survivors of a race `N_min` (also the number of elites): [`log_rule`] of
/// the number of non-fixed parameters when `minNbSurvival` is 0 (the default), else the option
///.
pub fn min_survival(n_param: usize, min_nb_survival_option: u64) -> u64 {
    if min_nb_survival_option == 0 {
        log_rule(n_param)
    } else {
        min_nb_survival_option
    }
}

/// The `mu` actually used: `max(mu, first_test * block_size)` (4.x adjusts mu upwards; 1.07,
/// 2.4 and 3.4 use `max(mu, firstTest)`, which is the same with `block_size = 1`).
pub fn effective_mu(mu: u64, first_test: u64, block_size: u64) -> u64 {
    mu.max(first_test * block_size)
}

/// Budget of iteration `j` (1-based): `B_j = floor(B_remaining / (N_iter - j + 1))`.
///
/// Past the plan (`j > n_iter`) irace sets `N_iter := j`, so the iteration
/// gets the whole remaining budget; this function applies that rule itself.
pub fn budget_per_iteration(remaining: u64, n_iter: u64, j: u64) -> u64 {
    let j = j.max(1);
    remaining / (n_iter.max(j) - j + 1)
}

/// `roundUpToMultiple(x, d) = x + d - 1 - ((x - 1) mod d)`: the smallest multiple of `d` that is
/// `>= x`; 0 for `x = 0`, as R's `%%` gives. `d` must be positive.
pub fn round_up_to_multiple(x: u64, d: u64) -> u64 {
    assert!(d > 0, "round_up_to_multiple: the divisor must be positive");
    if x == 0 { 0 } else { x + d - 1 - ((x - 1) % d) }
}

/// What elitist irace carries from earlier races into a later one; all zero in the
/// first race and in non-elitist irace.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct EliteCarry {
    /// `nElites`: the number of elites carried over.
    pub n_elites: u64,
    /// `nOld`: the number of (instance, seed) pairs seen in all previous races.
    pub n_old: u64,
    /// `newInst = elitistNewInstances * blockSize`: new pairs placed before the old ones.
    pub new_instances: u64,
}

/// Budget saved because elite results on old pairs are reused: `nElites * nOld`.
pub fn elite_saved_budget(carry: EliteCarry) -> u64 {
    carry.n_elites * carry.n_old
}

/// Experiments planned per configuration in iteration `j`:
/// `n_j = max(mu + E*min(5, j), roundUpToMultiple(nOld + newInst, E))` with
/// `E = eachTest * blockSize`.
pub fn experiments_per_configuration(mu: u64, each: u64, j: u64, carry: EliteCarry) -> u64 {
    let by_iteration = mu + each * j.min(5);
    let by_coverage = round_up_to_multiple(carry.n_old + carry.new_instances, each);
    by_iteration.max(by_coverage)
}

/// Number of configurations raced in iteration `j` (4.x, and 2.2–3.4 with `block_size = 1`):
/// `N_j = min(floor((B_j + nElites*nOld) / n_j), cap)` with `n_j` from
/// [`experiments_per_configuration`]. `cap` is normally
/// `Some(MAX_CONFIGURATIONS_PER_RACE)`; `None` disables it. `mu` is the [`effective_mu`].
///
/// With `carry = EliteCarry::default()` (first race, or non-elitist) this is the paper's
/// `N_j = floor(B_j / (mu + T_each*min(5, j)))`, capped.
pub fn nb_configurations(
    budget_j: u64,
    mu: u64,
    each: u64,
    j: u64,
    carry: EliteCarry,
    cap: Option<u64>,
) -> u64 {
    let n_j = experiments_per_configuration(mu, each, j, carry);
    let n = (budget_j + elite_saved_budget(carry)) / n_j;
    cap.map_or(n, |c| n.min(c))
}

/// irace 1.07's count, with no cap and no eachTest:
/// `N_j = floor(B_j / (max(mu, firstTest) + min(5, j)))`.
pub fn nb_configurations_1_07(budget_j: u64, mu: u64, first_test: u64, j: u64) -> u64 {
    budget_j / (mu.max(first_test) + j.min(5))
}

/// The race-shape options that [`plan_nb_configurations`] needs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RaceSizing {
    /// The [`effective_mu`].
    pub mu: u64,
    /// `E = eachTest * blockSize`.
    pub each: u64,
    /// `N_min` ([`min_survival`]).
    pub n_min: u64,
    /// The cap on configurations per race (`Some(1024)` from 2.2 on).
    pub cap: Option<u64>,
}

/// The outcome of [`plan_nb_configurations`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ConfigurationPlan {
    /// `N_j`, the number of configurations of the race (elites included).
    pub n_configurations: u64,
    /// Fallback 1 fired: the caller must set `elitistNewInstances := 0` **permanently** and race
    /// with no new pairs in front.
    pub new_instances_disabled: bool,
    /// Fallback 2 fired: `N_j` was recomputed with `j := 1`, `mu := 1` and no new pairs ("try
    /// to do at least one test").
    pub minimal_fallback: bool,
}

/// `N_j` with 4.x's elitist fallbacks.
///
/// `carry` is `None` for the first race and for non-elitist irace (no carry, no fallback), and
/// `Some` for later elitist races. When the count is `<= N_min` in a later elitist race:
/// 1. recompute with `newInst = 0`, reporting [`ConfigurationPlan::new_instances_disabled`];
/// 2. if still `<= N_min`, recompute with `j := 1`, `mu := 1`, `newInst = 0` (elites and old
///    pairs unchanged), reporting [`ConfigurationPlan::minimal_fallback`].
///
/// The result may still be `<= N_min`; then the caller stops.
pub fn plan_nb_configurations(
    budget_j: u64,
    j: u64,
    sizing: RaceSizing,
    carry: Option<EliteCarry>,
) -> ConfigurationPlan {
    let RaceSizing {
        mu,
        each,
        n_min,
        cap,
    } = sizing;
    let mut plan = ConfigurationPlan {
        n_configurations: nb_configurations(budget_j, mu, each, j, carry.unwrap_or_default(), cap),
        new_instances_disabled: false,
        minimal_fallback: false,
    };
    let Some(carry) = carry else {
        return plan;
    };
    if plan.n_configurations <= n_min {
        let no_new = EliteCarry {
            new_instances: 0,
            ..carry
        };
        plan.new_instances_disabled = true;
        plan.n_configurations = nb_configurations(budget_j, mu, each, j, no_new, cap);
        if plan.n_configurations <= n_min {
            plan.minimal_fallback = true;
            plan.n_configurations = nb_configurations(budget_j, 1, each, 1, no_new, cap);
        }
    }
    plan
}

/// What the user option `nbConfigurations` does to a computed `N_j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum UserConfigurations {
    /// Race this many configurations.
    Use(u64),
    /// The budget of this iteration does not allow the user's count, but later ones may: skip.
    SkipIteration,
    /// Even the whole remaining budget does not allow it: stop.
    Stop,
}

/// Applies the `nbConfigurations` option (`0` = automatic) to the computed `N_j`: the user's
/// value replaces it when `user <= computed`; otherwise skip the iteration if
/// `B_j < B_remaining`, else stop.
pub fn apply_user_nb_configurations(
    computed: u64,
    user_option: u64,
    budget_j: u64,
    remaining: u64,
) -> UserConfigurations {
    if user_option == 0 {
        UserConfigurations::Use(computed)
    } else if user_option <= computed {
        UserConfigurations::Use(user_option)
    } else if budget_j < remaining {
        UserConfigurations::SkipIteration
    } else {
        UserConfigurations::Stop
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// AutoMoDe's Chocolate grammar: 133 non-fixed parameters, budget 200 000.
    const AUTOMODE_PARAMS: usize = 133;
    const AUTOMODE_BUDGET: u64 = 200_000;

    #[test]
    fn log_rule_values() {
        assert_eq!(log_rule(1), 2);
        assert_eq!(log_rule(2), 3);
        assert_eq!(log_rule(3), 3);
        assert_eq!(log_rule(4), 4);
        assert_eq!(log_rule(127), 8);
        assert_eq!(log_rule(128), 9);
        assert_eq!(log_rule(0), 2);
        for n in 1..5000usize {
            assert_eq!(
                log_rule(n),
                (2.0 + (n as f64).log2()).floor() as u64,
                "n = {n}"
            );
        }
    }

    #[test]
    fn automode_iterations_and_survivors() {
        // The Chocolate grammar (133 parameters): N_iter = floor(2 + log2(133)) = floor(2 + 7.055)
        // = 9, N_min = 9.
        assert_eq!(nb_iterations(AUTOMODE_PARAMS, 0), 9);
        assert_eq!(min_survival(AUTOMODE_PARAMS, 0), 9);
        assert_eq!(nb_iterations(AUTOMODE_PARAMS, 2), 2);
        assert_eq!(min_survival(AUTOMODE_PARAMS, 3), 3);
    }

    #[test]
    fn effective_mu_rules() {
        assert_eq!(effective_mu(5, 5, 1), 5);
        assert_eq!(effective_mu(3, 5, 1), 5);
        assert_eq!(effective_mu(5, 5, 2), 10);
        assert_eq!(effective_mu(12, 5, 2), 12);
    }

    #[test]
    fn automode_first_iteration() {
        let n_iter = nb_iterations(AUTOMODE_PARAMS, 0);
        let b1 = budget_per_iteration(AUTOMODE_BUDGET, n_iter, 1);
        assert_eq!(b1, 22_222);
        let mu = effective_mu(5, 5, 1);
        let first = EliteCarry::default();
        // 2.2 and later: min(floor(22222/6), 1024) = 1024.
        let cap = Some(MAX_CONFIGURATIONS_PER_RACE);
        assert_eq!(nb_configurations(b1, mu, 1, 1, first, cap), 1024);
        assert_eq!(nb_configurations(b1, mu, 1, 1, first, None), 3703);
        // 1.07: floor(22222/6) = 3703, no cap.
        assert_eq!(nb_configurations_1_07(b1, 5, 5, 1), 3703);
    }

    #[test]
    fn budget_per_iteration_past_the_plan() {
        assert_eq!(budget_per_iteration(1000, 4, 4), 1000);
        assert_eq!(budget_per_iteration(1000, 4, 7), 1000);
        assert_eq!(budget_per_iteration(1000, 4, 2), 333);
    }

    #[test]
    fn round_up_to_multiple_values() {
        assert_eq!(round_up_to_multiple(0, 3), 0);
        assert_eq!(round_up_to_multiple(1, 3), 3);
        assert_eq!(round_up_to_multiple(3, 3), 3);
        assert_eq!(round_up_to_multiple(4, 3), 6);
        assert_eq!(round_up_to_multiple(31, 1), 31);
    }

    #[test]
    fn paper_formula_is_the_first_race_case() {
        for j in 1..10u64 {
            let b = 10_000u64;
            let paper = b / (5 + j.min(5));
            assert_eq!(
                nb_configurations(b, 5, 1, j, EliteCarry::default(), None),
                paper
            );
        }
    }

    #[test]
    fn later_elitist_race() {
        // j = 2, 9 elites, 30 old pairs, one new pair in front: n_j = max(7, 31) = 31.
        let carry = EliteCarry {
            n_elites: 9,
            n_old: 30,
            new_instances: 1,
        };
        assert_eq!(elite_saved_budget(carry), 270);
        assert_eq!(experiments_per_configuration(5, 1, 2, carry), 31);
        assert_eq!(nb_configurations(20_000, 5, 1, 2, carry, Some(1024)), 653);
        // With E = 4 the coverage term rounds 31 up to 32; the iteration term is 5 + 8 = 13.
        assert_eq!(experiments_per_configuration(5, 4, 2, carry), 32);
    }

    #[test]
    fn elitist_fallbacks() {
        let sizing = RaceSizing {
            mu: 5,
            each: 1,
            n_min: 9,
            cap: Some(1024),
        };
        let carry = EliteCarry {
            n_elites: 9,
            n_old: 40,
            new_instances: 1,
        };
        // Enough budget: no fallback. (2000 + 360) / 41 = 57.
        let p = plan_nb_configurations(2000, 3, sizing, Some(carry));
        assert_eq!((p.n_configurations, p.new_instances_disabled), (57, false));
        // (40 + 360) / 41 = 9 <= 9, then (40 + 360) / 40 = 10 > 9: fallback 1 only.
        let p = plan_nb_configurations(40, 3, sizing, Some(carry));
        assert_eq!(p.n_configurations, 10);
        assert!(p.new_instances_disabled && !p.minimal_fallback);
        // Fallback 2: n_old = 0, n_elites = 9: (30)/(5+3) = 3, (30)/(5+3) = 3, (30)/(1+1) = 15.
        let carry = EliteCarry {
            n_elites: 9,
            n_old: 0,
            new_instances: 1,
        };
        let p = plan_nb_configurations(30, 3, sizing, Some(carry));
        assert_eq!(p.n_configurations, 15);
        assert!(p.new_instances_disabled && p.minimal_fallback);
        // No fallback in the first race or without elitism.
        let p = plan_nb_configurations(30, 1, sizing, None);
        assert_eq!(p.n_configurations, 5);
        assert!(!p.new_instances_disabled && !p.minimal_fallback);
    }

    #[test]
    fn user_nb_configurations() {
        use UserConfigurations::*;
        assert_eq!(apply_user_nb_configurations(50, 0, 100, 500), Use(50));
        assert_eq!(apply_user_nb_configurations(50, 20, 100, 500), Use(20));
        assert_eq!(
            apply_user_nb_configurations(50, 60, 100, 500),
            SkipIteration
        );
        assert_eq!(apply_user_nb_configurations(50, 60, 500, 500), Stop);
    }
}
