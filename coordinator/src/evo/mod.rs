//! EvoStick's evolutionary algorithm as a deterministic ask/tell [`Optimizer`]: a population of
//! 100 perceptrons (50 weights in [-5, 5]), each generation evaluated on 10 seeds shared by the
//! whole generation, fitness = mean score, the 20 best kept unchanged and used as parents, 80
//! offspring by weight mutation only; after the last generation the new population is
//! re-evaluated on 20 fresh seeds and the best mean is the result.
//!
//! The mutation is the one of IRIDIA's EvoStick code (NEAT 1.2.1 weight mutation with power 1 and
//! structural mutation off): a draw uniform on [-1, 1] (NEAT calls the mode "Gaussian", but the
//! draw is uniform); per offspring a coin flip chooses "severe" mutation (each weight perturbed
//! with probability 0.7, replaced with 0.2, kept with 0.1) or not (the first 41 weights always
//! perturbed; the last 9 perturbed with 0.5, replaced with 0.2, kept with 0.3); then clipping to
//! [-5, 5]. Parents are drawn uniformly among the 20 best. The initial population is 100 copies of
//! the all-zero genome with every weight replaced by U(-1, 1).

mod operators;

pub use operators::{WEIGHTS, initial_genome, mutate};

use crate::optimizer::{Ask, Candidate, DesignResult, Elite, Optimizer, Progress, Task};
use serde::{Deserialize, Serialize};
use sim_core::ControlSoftware;
use sim_core::rng::Rng;

/// A genome: the 50 weights of a 25-input, 2-output perceptron.
pub type Genome = [f64; WEIGHTS];

/// Turns a genome into the control software the robots run and a printable form.
pub type GenomeDecoder = fn(&Genome) -> (ControlSoftware, String);

/// EvoStick's settings (the defaults are those of IRIDIA's code).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EvoOptions {
    /// Individuals per generation.
    pub population: usize,
    /// Runs per individual per generation (their seeds are shared by the generation).
    pub runs_per_individual: usize,
    /// The best individuals kept unchanged and used as parents.
    pub elites: usize,
    /// Fresh seeds on which the last population is re-evaluated to choose the result.
    pub post_evaluation_runs: usize,
}

impl Default for EvoOptions {
    fn default() -> Self {
        EvoOptions {
            population: 100,
            runs_per_individual: 10,
            elites: 20,
            post_evaluation_runs: 20,
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Phase {
    Generation,
    PostEvaluation,
    Done,
}

/// The EvoStick optimizer.
pub struct EvoStick {
    options: EvoOptions,
    decode: GenomeDecoder,
    rng: Rng,
    generations: u64,
    generation: u64,
    /// The current population as candidate ids, and every genome by id.
    population: Vec<u64>,
    genomes: Vec<Genome>,
    candidates: Vec<Candidate>,
    announced: usize,
    seeds: Vec<u64>,
    phase: Phase,
    runs: u64,
    best: Option<(u64, f64)>,
    result: Option<DesignResult>,
}

impl EvoStick {
    /// A design with `budget` runs (`generations = budget / (population x runs)`), seeded by `seed`.
    pub fn new(
        options: EvoOptions,
        decode: GenomeDecoder,
        budget: u64,
        seed: u64,
    ) -> Result<EvoStick, String> {
        if options.population == 0 || options.runs_per_individual == 0 {
            return Err("population and runs per individual must be positive".into());
        }
        if options.elites == 0 || options.elites > options.population {
            return Err(format!(
                "elites = {} must be in 1..={}",
                options.elites, options.population
            ));
        }
        let per_generation = (options.population * options.runs_per_individual) as u64;
        let generations = budget / per_generation;
        if generations == 0 {
            return Err(format!(
                "budget {budget} is below one generation ({per_generation} runs = {} individuals x {} runs)",
                options.population, options.runs_per_individual
            ));
        }
        let mut evo = EvoStick {
            options,
            decode,
            rng: crate::seeds::optimizer_rng(crate::seeds::Purpose::Evolution, seed),
            generations,
            generation: 0,
            population: Vec::new(),
            genomes: Vec::new(),
            candidates: Vec::new(),
            announced: 0,
            seeds: Vec::new(),
            phase: Phase::Generation,
            runs: 0,
            best: None,
            result: None,
        };
        for _ in 0..options.population {
            let g = initial_genome(&mut evo.rng);
            let id = evo.add(g);
            evo.population.push(id);
        }
        evo.draw_seeds(options.runs_per_individual);
        Ok(evo)
    }

    /// Generations this design runs.
    pub fn generations(&self) -> u64 {
        self.generations
    }

    fn add(&mut self, genome: Genome) -> u64 {
        let id = self.genomes.len() as u64;
        let (control, text) = (self.decode)(&genome);
        self.genomes.push(genome);
        self.candidates.push(Candidate { id, control, text });
        id
    }

    fn draw_seeds(&mut self, n: usize) {
        self.seeds = (0..n)
            .map(|_| 1 + u64::from(self.rng.uniform_int(0, 2_147_483_647)))
            .collect();
    }

    fn tasks(&self) -> Vec<Task> {
        self.population
            .iter()
            .flat_map(|&candidate| self.seeds.iter().map(move |&seed| Task { candidate, seed }))
            .collect()
    }

    /// Mean score of each individual, in population order.
    fn means(&self, scores: &[f64]) -> Vec<f64> {
        let k = self.seeds.len();
        scores
            .chunks(k)
            .map(|c| c.iter().sum::<f64>() / k as f64)
            .collect()
    }

    /// Indices of the population sorted by decreasing fitness (ties: earlier first).
    fn ranking(means: &[f64]) -> Vec<usize> {
        let mut order: Vec<usize> = (0..means.len()).collect();
        order.sort_by(|&a, &b| means[b].total_cmp(&means[a]).then(a.cmp(&b)));
        order
    }
}

impl Optimizer for EvoStick {
    fn ask(&mut self) -> Ask {
        match self.phase {
            Phase::Done => Ask::Done(self.result.clone().expect("a result once done")),
            Phase::Generation | Phase::PostEvaluation => Ask::Evaluate {
                new_candidates: self.candidates[self.announced..].to_vec(),
                tasks: self.tasks(),
            },
        }
    }

    fn tell(&mut self, scores: &[f64]) {
        assert_eq!(
            scores.len(),
            self.population.len() * self.seeds.len(),
            "one score per task"
        );
        self.announced = self.candidates.len();
        let means = self.means(scores);
        let order = Self::ranking(&means);
        match self.phase {
            Phase::Generation => {
                self.runs += scores.len() as u64;
                self.generation += 1;
                let best = self.population[order[0]];
                self.best = Some((best, means[order[0]]));
                // Truncation selection: the elites survive unchanged and are the parents.
                let parents: Vec<u64> = order[..self.options.elites]
                    .iter()
                    .map(|&i| self.population[i])
                    .collect();
                let mut next = parents.clone();
                while next.len() < self.options.population {
                    let p = parents[self.rng.uniform_int(0, parents.len() as u32) as usize];
                    let child = mutate(&self.genomes[p as usize], &mut self.rng);
                    next.push(self.add(child));
                }
                self.population = next;
                if self.generation >= self.generations {
                    self.phase = Phase::PostEvaluation;
                    self.draw_seeds(self.options.post_evaluation_runs.max(1));
                } else {
                    self.draw_seeds(self.options.runs_per_individual);
                }
            }
            Phase::PostEvaluation => {
                let runs = self.seeds.len() as u64;
                let elites = order
                    .iter()
                    .take(self.options.elites)
                    .map(|&i| Elite {
                        candidate: self.candidates[self.population[i] as usize].clone(),
                        mean_score: means[i],
                        runs,
                    })
                    .collect();
                self.result = Some(DesignResult {
                    elites,
                    budget_used: self.runs,
                });
                self.phase = Phase::Done;
            }
            Phase::Done => panic!("tell after the design ended"),
        }
    }

    fn progress(&self) -> Progress {
        Progress {
            budget_used: self.runs,
            budget: self.generations
                * (self.options.population * self.options.runs_per_individual) as u64,
            iteration: self.generation as u32,
            step: 0,
            alive: self.population.len() as u32,
            best_mean: self.best.map(|b| b.1),
        }
    }
}
