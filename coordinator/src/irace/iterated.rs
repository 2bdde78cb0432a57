//! Iterated racing (irace's outer loop) as a deterministic ask/tell [`Optimizer`]: per
//! iteration, the budget and number of configurations, sampling (uniform first, then from the
//! elites' models, with the soft restart), one elitist race over (instance, seed) pairs, elite
//! selection. Every random draw comes from one stream seeded by the job seed, so the same seed and
//! the same scores give the same batches in the same order.

use super::budget::{
    EliteCarry, RaceSizing, budget_per_iteration, effective_mu, min_survival, nb_iterations,
    plan_nb_configurations,
};
use super::budget_checks::first_tests_affordable;
use super::model::Model;
use super::race::{Race, RaceSettings, RaceStep};
pub use super::stat_test::TestKind;
use crate::optimizer::{Ask, Candidate, DesignResult, Elite, Optimizer, Progress, Task};
use crate::space::{Configuration, ParamSpace};
use sim_core::ControlSoftware;
use sim_core::rng::Rng;
use std::collections::BTreeMap;

mod options;
mod sampling;

pub use options::RacingOptions;

/// Turns a sampled configuration into the control software a robot runs.
pub type Decoder =
    Box<dyn Fn(&ParamSpace, &Configuration) -> Result<(ControlSoftware, String), String> + Send>;

#[derive(Debug, Clone)]
struct Known {
    config: Configuration,
    candidate: Candidate,
    parent: Option<u64>,
}

#[derive(Debug, Clone)]
struct Racing {
    race: Race,
    /// Candidate id of each column.
    columns: Vec<u64>,
    /// Pair index (into `seeds`) of each race position.
    pairs: Vec<usize>,
}

/// The iterated racing optimizer.
pub struct IteratedRacing {
    space: ParamSpace,
    decode: Decoder,
    options: RacingOptions,
    rng: Rng,
    budget: u64,
    remaining: u64,
    n_iter: u64,
    n_min: u64,
    mu: u64,
    new_instances: u64,
    j: u64,
    seeds: Vec<u64>,
    seen: usize,
    known: Vec<Known>,
    announced: usize,
    /// Costs (negated scores) by (pair index, candidate id).
    costs: BTreeMap<(usize, u64), f64>,
    /// Sum of scores and number of runs by candidate id.
    totals: BTreeMap<u64, (f64, u64)>,
    elites: Vec<u64>,
    models: BTreeMap<u64, Model>,
    racing: Option<Racing>,
    done: Option<DesignResult>,
}

impl IteratedRacing {
    /// A design over `space` with `budget` runs, seeded by `seed`. Fails, naming the minimum,
    /// when the budget is below irace's minimum for this space.
    pub fn new(
        space: ParamSpace,
        decode: impl Fn(&ParamSpace, &Configuration) -> Result<(ControlSoftware, String), String>
        + Send
        + 'static,
        options: RacingOptions,
        budget: u64,
        seed: u64,
    ) -> Result<Self, String> {
        let n_param = space.non_fixed_count().max(1);
        let minimum = options.minimum_budget(n_param);
        if budget < minimum {
            return Err(format!(
                "budget {budget} is below irace's minimum of {minimum} runs for {n_param} parameters"
            ));
        }
        let n_min = min_survival(n_param, 0);
        let mut rng = crate::seeds::optimizer_rng(crate::seeds::Purpose::Racing, seed);
        let pairs = budget.div_ceil(n_min) as usize;
        let seeds = (0..pairs).map(|_| draw_seed(&mut rng)).collect();
        Ok(IteratedRacing {
            decode: Box::new(decode),
            n_iter: nb_iterations(n_param, 0),
            mu: effective_mu(options.mu, options.first_test, 1),
            new_instances: options.elitist_new_instances,
            options,
            rng,
            budget,
            remaining: budget,
            n_min,
            j: 0,
            seeds,
            seen: 0,
            known: Vec::new(),
            announced: 0,
            costs: BTreeMap::new(),
            totals: BTreeMap::new(),
            elites: Vec::new(),
            models: BTreeMap::new(),
            racing: None,
            done: None,
            space,
        })
    }

    /// Starts the next iteration; `false` when irace's stop rules end the design.
    fn start_iteration(&mut self) -> Result<bool, String> {
        if self.remaining == 0 {
            return Ok(false);
        }
        self.j += 1;
        let j = self.j;
        if j > self.n_iter {
            self.n_iter = j;
        }
        let budget_j = budget_per_iteration(self.remaining, self.n_iter, j);
        let elitist_later = self.options.elitist && j > 1;
        let n_elites = if j > 1 { self.elites.len() as u64 } else { 0 };
        let carry = elitist_later.then_some(EliteCarry {
            n_elites,
            n_old: self.seen as u64,
            new_instances: self.new_instances,
        });
        let sizing = RaceSizing {
            mu: self.mu,
            each: self.options.each_test,
            n_min: self.n_min,
            cap: self.options.max_configurations,
        };
        let plan = plan_nb_configurations(budget_j, j, sizing, carry);
        if plan.new_instances_disabled {
            self.new_instances = 0;
        }
        let n_configurations = plan.n_configurations;
        if n_configurations <= self.n_min || (j > 1 && n_configurations <= n_elites) {
            return Ok(false);
        }
        let t_new = self.options.elitist.then_some(self.new_instances);
        if !first_tests_affordable(n_configurations, n_elites, self.mu, t_new, budget_j) {
            return Ok(false);
        }
        let n_new = n_configurations - n_elites;
        let new = self.sample_new(n_new)?;
        self.ensure_pairs();
        let pairs = self.race_pairs();
        let columns: Vec<u64> = if j > 1 {
            self.elites.iter().copied().chain(new).collect()
        } else {
            new
        };
        let known: Vec<Vec<Option<f64>>> = pairs
            .iter()
            .map(|&p| {
                columns
                    .iter()
                    .map(|&c| self.costs.get(&(p, c)).copied())
                    .collect()
            })
            .collect();
        let (protect, elite_safe) = if elitist_later {
            let old = self.new_instances as usize..self.new_instances as usize + self.seen;
            let protect = (0..columns.len())
                .map(|c| known[old.clone()].iter().filter(|r| r[c].is_some()).count())
                .collect();
            (protect, old.end)
        } else {
            (vec![0; columns.len()], 0)
        };
        let settings = RaceSettings {
            first_test: self.options.first_test as usize,
            each_test: self.options.each_test as usize,
            min_survivors: self.n_min as usize,
            max_experiments: budget_j,
            elitist: self.options.elitist,
            elitist_limit: self.options.elitist_limit,
            test: self.options.test_options(),
        };
        self.racing = Some(Racing {
            race: Race::new(settings, known, protect, elite_safe),
            columns,
            pairs,
        });
        Ok(true)
    }

    /// Appends fresh pairs when fewer than `ceil(remaining / N_min)` unused ones remain.
    fn ensure_pairs(&mut self) {
        let wanted = self.remaining.div_ceil(self.n_min) as usize;
        while self.seeds.len() - self.seen < wanted {
            let s = draw_seed(&mut self.rng);
            self.seeds.push(s);
        }
    }

    /// The race's pair order: first or non-elitist race: the unused pairs in order; later
    /// elitist races: the new pairs, then every old pair in random order, then the unused ones.
    fn race_pairs(&mut self) -> Vec<usize> {
        if !(self.options.elitist && self.j > 1) {
            return (self.seen..self.seeds.len()).collect();
        }
        let t_new = self.new_instances as usize;
        let mut old: Vec<usize> = (0..self.seen).collect();
        self.rng.shuffle(&mut old);
        (self.seen..self.seen + t_new)
            .chain(old)
            .chain(self.seen + t_new..self.seeds.len())
            .collect()
    }

    fn end_race(&mut self) {
        let racing = self.racing.take().expect("a race in progress");
        self.remaining = self.remaining.saturating_sub(racing.race.used());
        let processed = racing.race.position();
        if let Some(max) = racing.pairs[..processed].iter().max() {
            self.seen = self.seen.max(max + 1);
        }
        let mut elites: Vec<u64> = Vec::new();
        for c in racing.race.ranking() {
            let id = racing.columns[c];
            let config = &self.known[id as usize].config;
            if elites
                .iter()
                .any(|&e| &self.known[e as usize].config == config)
            {
                continue; // duplicate elites are dropped (irace >= 3.5)
            }
            elites.push(id);
            if elites.len() as u64 >= self.n_min {
                break;
            }
        }
        if self.j == 1 {
            for &e in &elites {
                self.models.insert(
                    e,
                    Model::initial(&self.space, &self.known[e as usize].config),
                );
            }
        }
        self.elites = elites;
    }

    fn finish(&mut self) {
        let elites = self
            .elites
            .iter()
            .map(|&e| {
                let (mean_score, runs) = self.mean_score(e);
                Elite {
                    candidate: self.known[e as usize].candidate.clone(),
                    mean_score,
                    runs,
                }
            })
            .collect();
        self.done = Some(DesignResult {
            elites,
            budget_used: self.budget - self.remaining,
        });
    }

    fn mean_score(&self, id: u64) -> (f64, u64) {
        match self.totals.get(&id) {
            Some(&(sum, n)) if n > 0 => (sum / n as f64, n),
            _ => (f64::NAN, 0),
        }
    }
}

/// irace's instance seeds: uniform integers in 1..=2^31 - 1.
fn draw_seed(rng: &mut Rng) -> u64 {
    1 + u64::from(rng.uniform_int(0, 2_147_483_647))
}

impl Optimizer for IteratedRacing {
    fn ask(&mut self) -> Ask {
        loop {
            if let Some(done) = &self.done {
                return Ask::Done(done.clone());
            }
            if self.racing.is_none() {
                match self.start_iteration() {
                    Ok(true) => {}
                    Ok(false) => {
                        self.finish();
                        continue;
                    }
                    Err(e) => return Ask::Failed(format!("an iteration could not start: {e}")),
                }
            }
            let racing = self.racing.as_mut().expect("a race");
            match racing.race.step() {
                RaceStep::Run { position, columns } => {
                    let seed = self.seeds[racing.pairs[position]];
                    let tasks = columns
                        .iter()
                        .map(|&c| Task {
                            candidate: racing.columns[c],
                            seed,
                        })
                        .collect();
                    let new_candidates = self.known[self.announced..]
                        .iter()
                        .map(|k| k.candidate.clone())
                        .collect::<Vec<_>>();
                    return Ask::Evaluate {
                        new_candidates,
                        tasks,
                    };
                }
                RaceStep::Finished => self.end_race(),
            }
        }
    }

    fn tell(&mut self, scores: &[f64]) {
        self.announced = self.known.len();
        let racing = self.racing.as_mut().expect("tell after an Evaluate ask");
        let RaceStep::Run { position, columns } = racing.race.step() else {
            panic!("tell without a pending race step");
        };
        let pair = racing.pairs[position];
        let costs: Vec<f64> = scores.iter().map(|s| -s).collect();
        for (&c, &cost) in columns.iter().zip(&costs) {
            let id = racing.columns[c];
            self.costs.insert((pair, id), cost);
            let t = self.totals.entry(id).or_insert((0.0, 0));
            t.0 -= cost;
            t.1 += 1;
        }
        racing.race.record(&costs);
    }

    fn progress(&self) -> Progress {
        // The best elite so far; in the first race, the best mean among the alive candidates.
        let race_best = self.racing.as_ref().and_then(|r| {
            (0..r.columns.len())
                .filter(|&c| r.race.alive()[c])
                .map(|c| self.mean_score(r.columns[c]).0)
                .filter(|m| m.is_finite())
                .max_by(f64::total_cmp)
        });
        let best_mean = self
            .elites
            .first()
            .map(|&e| self.mean_score(e).0)
            .or(race_best);
        let (step, alive) = match &self.racing {
            Some(r) => (
                r.race.position() as u32,
                r.race.alive().iter().filter(|a| **a).count() as u32,
            ),
            None => (0, self.elites.len() as u32),
        };
        let in_race = self.racing.as_ref().map_or(0, |r| r.race.used());
        Progress {
            budget_used: self.budget - self.remaining + in_race,
            budget: self.budget,
            iteration: self.j as u32,
            step,
            alive,
            best_mean,
        }
    }
}
