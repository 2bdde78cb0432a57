//! The optimizer interface shared by every design method: a deterministic ask/tell state
//! machine. `ask` returns the next batch of evaluations to run (a whole race step, a whole
//! generation), `tell` feeds their scores back. Given the job's seed and the same scores, an
//! optimizer asks for the same batches in the same order; it never sees a clock, a worker, the
//! store or the network. This is what makes resumption a replay: rebuild the optimizer from the
//! job spec and answer its asks from the stored evaluations.

use sim_core::ControlSoftware;

/// A candidate design known to the optimizer, with a stable id within its job.
#[derive(Debug, Clone, PartialEq)]
pub struct Candidate {
    /// Id within the job, assigned in creation order (0, 1, 2, ...).
    pub id: u64,
    /// What runs on the robots, in canonical form.
    pub control: ControlSoftware,
    /// Human-readable form (the AutoMoDe configuration string for a PFSM).
    pub text: String,
}

/// One run to evaluate: a candidate on an instance (a seed).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Task {
    /// The candidate's id.
    pub candidate: u64,
    /// The simulation seed (irace's instance seed: common to every candidate on that instance).
    pub seed: u64,
}

/// What an optimizer wants next.
#[derive(Debug, Clone, PartialEq)]
pub enum Ask {
    /// Evaluate these tasks (candidates are announced first in `new_candidates`) and `tell`
    /// their scores in the same order.
    Evaluate {
        /// Candidates appearing for the first time in this batch.
        new_candidates: Vec<Candidate>,
        /// The runs, in the order their scores must be told.
        tasks: Vec<Task>,
    },
    /// The design is finished.
    Done(DesignResult),
    /// The design cannot go on (for example an iteration that cannot start): the job fails with
    /// this reason.
    Failed(String),
}

/// One final elite of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct Elite {
    /// The candidate.
    pub candidate: Candidate,
    /// Its mean score over the instances it was evaluated on.
    pub mean_score: f64,
    /// The runs behind that mean.
    pub runs: u64,
}

/// The outcome of a design.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignResult {
    /// The best elite first, then the other final elites.
    pub elites: Vec<Elite>,
    /// Simulation runs used (one per task actually evaluated; reused results cost nothing).
    pub budget_used: u64,
}

impl DesignResult {
    /// The best elite (none only for a design that ended without one).
    pub fn best(&self) -> Option<&Elite> {
        self.elites.first()
    }
}

/// Progress counters an optimizer reports for progress bars and logs.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Progress {
    /// Runs used so far.
    pub budget_used: u64,
    /// Total budget.
    pub budget: u64,
    /// Current iteration (1-based; 0 before the first).
    pub iteration: u32,
    /// Current race step within the iteration.
    pub step: u32,
    /// Candidates still alive in the current race.
    pub alive: u32,
    /// Best mean score so far, in the mission's own terms (the engine turns a minimised
    /// mission's scores back), if any.
    pub best_mean: Option<f64>,
}

impl<O: Optimizer + ?Sized> Optimizer for Box<O> {
    fn ask(&mut self) -> Ask {
        (**self).ask()
    }
    fn tell(&mut self, scores: &[f64]) {
        (**self).tell(scores)
    }
    fn progress(&self) -> Progress {
        (**self).progress()
    }
}

/// A deterministic design loop.
pub trait Optimizer {
    /// The next batch, or the final result. Calling `ask` twice without `tell` in between
    /// returns the same batch.
    fn ask(&mut self) -> Ask;
    /// The scores of the last batch, in task order (higher is better).
    fn tell(&mut self, scores: &[f64]);
    /// Counters for progress reporting.
    fn progress(&self) -> Progress;
}
