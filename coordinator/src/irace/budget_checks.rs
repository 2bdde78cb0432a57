//! Budget checks around the races: the minimum total budget, whether a race can afford its first tests, budget accounting and the number of (instance, seed) pairs.

/// irace's sixth check before a race (`irace_run`): can the race afford every configuration up
/// to the first `mu` pairs?
///
/// Elitist (`elitist_new_instances = Some(T_new)`): stop when
/// `(N_j - nElites)*mu + nElites*min(T_new, mu) > B_j`. Non-elitist (`None`): stop when
/// `N_j*mu > B_j`. Returns `true` when the race can go ahead.
pub fn first_tests_affordable(
    n_configurations: u64,
    n_elites: u64,
    mu: u64,
    elitist_new_instances: Option<u64>,
    budget_j: u64,
) -> bool {
    let needed = match elitist_new_instances {
        Some(t_new) => n_configurations.saturating_sub(n_elites) * mu + n_elites * t_new.min(mu),
        None => n_configurations * mu,
    };
    needed <= budget_j
}

/// Minimum total budget checked once at the start (4.x `computeMinimumBudget`).
///
/// Non-elitist (`elitist_new_instances = None`): `(N_min + 1)*N_iter*(mu + 5E)`. Elitist with
/// `T_new`: for `N_iter > 5`, `(N_min + 1)*N_iter*(mu + E + (N_iter - 5)*T_new + 5*max(E,T_new))`;
/// for `N_iter <= 5`, `(N_min + 1)*N_iter*(mu + E + (N_iter - 1)*max(E, T_new))`.
pub fn minimum_budget(
    n_min: u64,
    n_iter: u64,
    mu: u64,
    each: u64,
    elitist_new_instances: Option<u64>,
) -> u64 {
    let per_configuration = match elitist_new_instances {
        None => mu + 5 * each,
        Some(t_new) if n_iter > 5 => mu + each + (n_iter - 5) * t_new + 5 * each.max(t_new),
        Some(t_new) => mu + each + n_iter.saturating_sub(1) * each.max(t_new),
    };
    (n_min + 1) * n_iter * per_configuration
}

/// irace 1.07's minimum budget: `(N_min + 1)*N_iter*(max(mu, firstTest) + 5)`.
pub fn minimum_budget_1_07(n_min: u64, n_iter: u64, mu: u64, first_test: u64) -> u64 {
    (n_min + 1) * n_iter * (mu.max(first_test) + 5)
}

/// Remaining budget after a race that used `used` experiments; never below 0.
pub fn remaining_after_race(remaining: u64, used: u64) -> u64 {
    remaining.saturating_sub(used)
}

/// `ceil(a / b)` for positive `b`.
fn div_ceil(a: u64, b: u64) -> u64 {
    assert!(b > 0, "division by zero");
    a.div_ceil(b)
}

/// Number of (instance, seed) pairs generated at the start: `ceiling(maxExperiments / N_min)`
///.
pub fn initial_pair_count(max_experiments: u64, n_min: u64) -> u64 {
    div_ceil(max_experiments, n_min)
}

/// Unused pairs wanted before a race: `ceiling(B_remaining / N_min)`; when fewer remain, more
/// passes are appended.
pub fn pairs_wanted(remaining: u64, n_min: u64) -> u64 {
    div_ceil(remaining, n_min)
}

/// Passes over the instance list needed for `n_pairs` pairs: `ceiling(n / #instances)`, or 1
/// when `deterministic`.
pub fn instance_passes(n_pairs: u64, n_instances: u64, deterministic: bool) -> u64 {
    if deterministic {
        1
    } else {
        div_ceil(n_pairs, n_instances)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn automode_minimum_budget() {
        // The Chocolate grammar (133 parameters): elitist 10*9*(5+1+4*1+5*1) = 1350; non-elitist
        // 10*9*(5+5) = 900.
        assert_eq!(minimum_budget(9, 9, 5, 1, Some(1)), 1350);
        assert_eq!(minimum_budget(9, 9, 5, 1, None), 900);
        // N_iter <= 5: (3+1)*4*(5+1+3*max(1,1)) = 144.
        assert_eq!(minimum_budget(3, 4, 5, 1, Some(1)), 144);
        assert_eq!(minimum_budget_1_07(9, 9, 5, 5), 900);
    }

    #[test]
    fn first_tests_check() {
        // Non-elitist: 20 * 5 = 100.
        assert!(first_tests_affordable(20, 0, 5, None, 100));
        assert!(!first_tests_affordable(20, 0, 5, None, 99));
        // Elitist: (20 - 9) * 5 + 9 * min(1, 5) = 64.
        assert!(first_tests_affordable(20, 9, 5, Some(1), 64));
        assert!(!first_tests_affordable(20, 9, 5, Some(1), 63));
    }

    #[test]
    fn pair_counts_and_accounting() {
        assert_eq!(initial_pair_count(200_000, 9), 22_223);
        assert_eq!(pairs_wanted(100, 9), 12);
        assert_eq!(instance_passes(22_223, 1, false), 22_223);
        assert_eq!(instance_passes(10, 4, false), 3);
        assert_eq!(instance_passes(10, 4, true), 1);
        assert_eq!(remaining_after_race(100, 30), 70);
        assert_eq!(remaining_after_race(10, 30), 0);
    }
}
