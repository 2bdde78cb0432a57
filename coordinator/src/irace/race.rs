//! One race of iterated racing as a step-by-step state machine (irace's elitist race, and the
//! non-elitist race as the special case without protection): each step asks for the alive
//! candidates that lack a result on the next (instance, seed) pair, then applies the
//! statistical test. The race never runs anything itself, so it can be driven by any evaluator
//! and replayed from stored results.

use super::stat_test::{RankingMethod, TestOptions, overall_ranks, race_test};

/// Settings of one race.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RaceSettings {
    /// Pairs before the first test (`firstTest`).
    pub first_test: usize,
    /// Pairs between tests (`eachTest`).
    pub each_test: usize,
    /// The race stops once this many candidates or fewer are alive (`N_min`).
    pub min_survivors: usize,
    /// Experiments this race may use (`B_j`).
    pub max_experiments: u64,
    /// Elitist racing (irace >= 2.0): carried-over elites are protected on their old pairs.
    pub elitist: bool,
    /// Consecutive tests without elimination that stop an elitist race (0 = no limit).
    pub elitist_limit: u32,
    /// The statistical test.
    pub test: TestOptions,
}

/// What the race wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum RaceStep {
    /// Run these candidates (column indices) on the pair at this position of the race.
    Run {
        /// Position of the pair in the race's pair list.
        position: usize,
        /// Columns to evaluate, in increasing order.
        columns: Vec<usize>,
    },
    /// The race is over.
    Finished,
}

/// The state of one race: a results matrix (rows = the race's pairs, columns = candidates,
/// costs to minimise) plus who is alive and who is protected.
#[derive(Debug, Clone, PartialEq)]
pub struct Race {
    settings: RaceSettings,
    results: Vec<Vec<Option<f64>>>,
    alive: Vec<bool>,
    /// Elitist only: old pairs on which the candidate already has a result and that the race
    /// has not yet passed; a protected candidate cannot be eliminated.
    protect: Vec<usize>,
    /// Positions `0..elite_safe` are the new pairs plus the old ones: until the race is past
    /// them, it may not stop (irace's coverage gate).
    elite_safe: usize,
    /// Number of pairs processed so far.
    t: usize,
    used: u64,
    no_elimination: u32,
    pending: Option<(usize, Vec<usize>)>,
    finished: bool,
    /// Number of statistical tests run.
    tests: u32,
}

impl Race {
    /// A race over `pairs` positions and `known[position][column]` known costs (carried-over
    /// elite results; `None` elsewhere). `protect[c]` is the number of old pairs on which
    /// candidate c already has a result; `elite_safe` is the number of leading positions made of
    /// the new pairs and the old pairs (0 for a first or non-elitist race).
    pub fn new(
        settings: RaceSettings,
        known: Vec<Vec<Option<f64>>>,
        protect: Vec<usize>,
        elite_safe: usize,
    ) -> Race {
        let columns = protect.len();
        debug_assert!(known.iter().all(|r| r.len() == columns));
        Race {
            settings,
            results: known,
            alive: vec![true; columns],
            protect,
            elite_safe,
            t: 0,
            used: 0,
            no_elimination: 0,
            pending: None,
            finished: false,
            tests: 0,
        }
    }

    /// Experiments used so far.
    pub fn used(&self) -> u64 {
        self.used
    }

    /// Pairs processed so far.
    pub fn position(&self) -> usize {
        self.t
    }

    /// Whether each candidate is alive.
    pub fn alive(&self) -> &[bool] {
        &self.alive
    }

    /// The results matrix (rows = pair positions, columns = candidates; costs).
    pub fn results(&self) -> &[Vec<Option<f64>>] {
        &self.results
    }

    /// Number of statistical tests run so far.
    pub fn tests(&self) -> u32 {
        self.tests
    }

    fn alive_count(&self) -> usize {
        self.alive.iter().filter(|a| **a).count()
    }

    /// The next step. Asking again without [`Race::record`] returns the same step.
    pub fn step(&mut self) -> RaceStep {
        if let Some((position, columns)) = &self.pending {
            return RaceStep::Run {
                position: *position,
                columns: columns.clone(),
            };
        }
        let s = self.settings;
        loop {
            if self.finished || self.t >= self.results.len() {
                self.finished = true;
                return RaceStep::Finished;
            }
            let row = &self.results[self.t];
            let to_run: Vec<usize> = (0..self.alive.len())
                .filter(|&c| self.alive[c] && row[c].is_none())
                .collect();
            let any_protected = self.protect.iter().any(|&p| p > 0);
            if s.elitist && any_protected && to_run.is_empty() {
                // Every alive candidate already has this (old) pair: no test on it.
                for p in &mut self.protect {
                    *p = p.saturating_sub(1);
                }
                self.t += 1;
                continue;
            }
            let covered = !s.elitist || self.t >= self.elite_safe;
            if covered {
                let next = self.t + 1;
                let test_point = next > s.first_test && (next - 1).is_multiple_of(s.each_test);
                let budget_short =
                    self.used + (to_run.len() * s.each_test) as u64 > s.max_experiments;
                if self.alive_count() <= s.min_survivors
                    || (test_point && budget_short)
                    || (s.elitist && s.elitist_limit != 0 && self.no_elimination >= s.elitist_limit)
                {
                    self.finished = true;
                    return RaceStep::Finished;
                }
            }
            if to_run.is_empty() {
                self.after_pair(&[]);
                continue;
            }
            self.pending = Some((self.t, to_run.clone()));
            return RaceStep::Run {
                position: self.t,
                columns: to_run,
            };
        }
    }

    /// Records the costs of the pending step's columns (in their order).
    pub fn record(&mut self, costs: &[f64]) {
        let (position, columns) = self.pending.take().expect("a pending step");
        assert_eq!(costs.len(), columns.len(), "one cost per column");
        for (&c, &cost) in columns.iter().zip(costs) {
            self.results[position][c] = Some(cost);
        }
        self.used += columns.len() as u64;
        self.after_pair(&columns);
    }

    /// Protection bookkeeping, the statistical test and the elitist no-elimination count after
    /// pair `t` has been processed; `ran` are the columns evaluated on it.
    fn after_pair(&mut self, ran: &[usize]) {
        let s = self.settings;
        for c in 0..self.protect.len() {
            if self.protect[c] > 0 && !ran.contains(&c) {
                self.protect[c] -= 1;
            }
        }
        let n = self.t + 1;
        let before = self.alive_count();
        let test_point = n >= s.first_test && n.is_multiple_of(s.each_test);
        if test_point && before > 1 {
            let columns: Vec<usize> = (0..self.alive.len()).filter(|&c| self.alive[c]).collect();
            let rows: Vec<Vec<f64>> = self.results[..n]
                .iter()
                .filter_map(|r| columns.iter().map(|&c| r[c]).collect::<Option<Vec<f64>>>())
                .collect();
            if let Ok(outcome) = race_test(&rows, &s.test) {
                self.tests += 1;
                for (k, &c) in columns.iter().enumerate() {
                    self.alive[c] = outcome.alive[k];
                }
            }
        }
        if s.elitist {
            for c in 0..self.alive.len() {
                if self.protect[c] > 0 {
                    self.alive[c] = true;
                }
            }
            let any_protected = self.protect.iter().any(|&p| p > 0);
            if !any_protected && n > s.first_test && n.is_multiple_of(s.each_test) {
                self.no_elimination = if self.alive_count() == before {
                    self.no_elimination + 1
                } else {
                    0
                };
            }
        }
        self.t += 1;
    }

    /// The alive candidates, best first, by irace's end-of-race ranking (more results first,
    /// then rank sums or means within a group of equal counts).
    pub fn ranking(&self) -> Vec<usize> {
        let columns: Vec<usize> = (0..self.alive.len()).filter(|&c| self.alive[c]).collect();
        let rows: Vec<Vec<Option<f64>>> = self.results[..self.t]
            .iter()
            .map(|r| columns.iter().map(|&c| r[c]).collect())
            .collect();
        if rows.is_empty() {
            return columns;
        }
        let method = RankingMethod::from(self.settings.test.test_type);
        overall_ranks(&rows, method)
            .order
            .into_iter()
            .map(|k| columns[k])
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(max: u64) -> RaceSettings {
        RaceSettings {
            first_test: 5,
            each_test: 1,
            min_survivors: 2,
            max_experiments: max,
            elitist: false,
            elitist_limit: 2,
            test: TestOptions::default(),
        }
    }

    /// Drives a race where candidate c's cost on pair p is `cost(c, p)`.
    fn drive(race: &mut Race, cost: impl Fn(usize, usize) -> f64) -> Vec<RaceStep> {
        let mut steps = Vec::new();
        loop {
            let step = race.step();
            steps.push(step.clone());
            match step {
                RaceStep::Finished => return steps,
                RaceStep::Run { position, columns } => {
                    let costs: Vec<f64> = columns.iter().map(|&c| cost(c, position)).collect();
                    race.record(&costs);
                }
            }
        }
    }

    #[test]
    fn bad_candidates_are_eliminated_after_the_first_test() {
        let mut race = Race::new(settings(1000), vec![vec![None; 6]; 40], vec![0; 6], 0);
        // Candidate c costs c, with a little pair-dependent noise that never reorders them.
        drive(&mut race, |c, p| {
            c as f64 + 0.01 * ((p * 7 + c * 3) % 5) as f64
        });
        let alive: Vec<usize> = (0..6).filter(|&c| race.alive()[c]).collect();
        assert!(alive.contains(&0), "the best survives: {alive:?}");
        assert!(alive.len() <= 2);
        assert_eq!(race.ranking()[0], 0);
        // The first test happens after 5 pairs, with all 6 run on each of them.
        assert!(race.used() >= 30);
    }

    #[test]
    fn the_race_stops_when_the_next_test_is_unaffordable() {
        let mut race = Race::new(settings(32), vec![vec![None; 6]; 40], vec![0; 6], 0);
        // Identical candidates: nothing is ever eliminated, so the budget stops the race.
        let steps = drive(&mut race, |_, p| p as f64);
        assert_eq!(race.used(), 30, "5 pairs x 6, then 6 more would exceed 32");
        assert_eq!(steps.last(), Some(&RaceStep::Finished));
        assert!(race.alive().iter().all(|a| *a));
    }

    #[test]
    fn asking_twice_returns_the_same_step() {
        let mut race = Race::new(settings(100), vec![vec![None; 3]; 10], vec![0; 3], 0);
        let a = race.step();
        assert_eq!(a, race.step());
        assert_eq!(
            a,
            RaceStep::Run {
                position: 0,
                columns: vec![0, 1, 2]
            }
        );
    }

    #[test]
    fn protected_elites_reuse_their_results_and_survive_their_old_pairs() {
        let mut s = settings(1000);
        s.elitist = true;
        // Column 0 is an elite with results on the 4 old pairs at positions 1..5; position 0 is
        // the new pair; positions 5.. are unused pairs.
        let mut known = vec![vec![None; 4]; 30];
        for row in known.iter_mut().take(5).skip(1) {
            row[0] = Some(100.0); // terrible, but protected
        }
        let mut race = Race::new(s, known, vec![4, 0, 0, 0], 5);
        let first = race.step();
        assert_eq!(
            first,
            RaceStep::Run {
                position: 0,
                columns: vec![0, 1, 2, 3]
            }
        );
        race.record(&[100.0, 1.0, 2.0, 3.0]);
        // On the old pairs only the new candidates run.
        for p in 1..5 {
            match race.step() {
                RaceStep::Run { position, columns } => {
                    assert_eq!((position, columns.clone()), (p, vec![1, 2, 3]));
                    race.record(&[1.0, 2.0, 3.0]);
                }
                RaceStep::Finished => panic!("stopped inside the old pairs"),
            }
            if p < 4 {
                assert!(race.alive()[0], "protected on its old pairs");
            }
        }
        // Past its old pairs the elite is no longer protected and is dropped at the next test.
        drive(&mut race, |c, _| if c == 0 { 100.0 } else { c as f64 });
        assert!(!race.alive()[0]);
        assert!(race.used() >= 16, "4 on the new pair, 3 on each old pair");
    }
}
