//! The job engine: one loop that drives any optimizer with a store and an evaluator
//!: ask -> look the tasks up in the store -> evaluate only the missing keys ->
//! record each result as it arrives -> tell.
//!
//! Resumption is the same loop: call [`run`] again on the same store with a fresh optimizer
//! built from the same spec. Every ask is then answered from the store (replay) until the first
//! missing key, and the job continues live. Correctness relies only on the optimizer being
//! deterministic and on evaluations being pure; nothing else is checkpointed.
//!
//! Durability: arriving results are written in one `apply_batch` and flushed at most every
//! [`FLUSH_INTERVAL`] and at the end of each batch. A result is durable once flushed; one lost
//! before that is simply computed again after a restart.

use crate::evaluator::{Evaluator, EvaluatorError};
use crate::methods::{Method, MethodOptions};
use crate::optimizer::{Ask, DesignResult, Optimizer, Progress, Task};
use crate::store::keys::KeyTemplate;
use crate::store::{JobStatus, Store, StoreError, StoredKey};
use sim_core::missions::{Direction, ScoreRule};
use sim_core::{ControlSoftware, EvalKey, MissionSpec, ModelParams};
use std::collections::HashMap;
use std::collections::hash_map::Entry;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use tokio::sync::mpsc::unbounded_channel;

mod recorder;

use recorder::{Missing, Recorder, checked, invalid};

/// Longest time an arrived result waits before it is written and flushed.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(200);

/// What a job is asked to do: everything its optimizer is built from.
#[derive(Debug, Clone, PartialEq)]
pub struct JobSpec {
    /// The design method and its options.
    pub options: MethodOptions,
    /// The mission every candidate is evaluated on.
    pub mission: MissionSpec,
    /// The design model.
    pub model: ModelParams,
    /// Simulation budget.
    pub budget: u64,
    /// The job's seed (the optimizer's only source of randomness).
    pub seed: u64,
}

impl JobSpec {
    /// The design method.
    pub fn method(&self) -> Method {
        self.options.method()
    }
}

/// A finished run of the engine.
#[derive(Debug, Clone, PartialEq)]
pub struct EngineOutcome {
    /// The design result.
    pub result: DesignResult,
    /// Simulations run by this call (each distinct missing key once).
    pub evaluated: u64,
    /// Tasks answered without simulating: from the store, or from an identical key of the
    /// same batch. `evaluated + reused` is the number of tasks asked.
    pub reused: u64,
}

/// Why a run stopped without a result.
#[derive(Debug, thiserror::Error)]
pub enum EngineError {
    /// The store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// No such job.
    #[error("job {0} not found in the store")]
    JobNotFound(u64),
    /// The spec given differs from the one the job was created with.
    #[error("job {0} was created with a different spec; resume it with its own spec")]
    SpecMismatch(u64),
    /// The spec cannot be evaluated. The job is marked failed.
    #[error("invalid job spec: {0}")]
    InvalidSpec(String),
    /// The optimizer asked for a candidate it never announced (an optimizer bug). The job is
    /// marked failed.
    #[error("the optimizer asked for candidate {0}, which it never announced")]
    UnknownCandidate(u64),
    /// A task cannot be evaluated, or its evaluation is not a usable score (a bug or a bad
    /// spec; such a score never reaches the optimizer). The job is marked failed.
    #[error("candidate {candidate} on seed {seed}: {message}")]
    InvalidTask {
        /// The candidate id.
        candidate: u64,
        /// The seed.
        seed: u64,
        /// What is wrong.
        message: String,
    },
    /// The optimizer cannot go on (for example an iteration that cannot start). The job is
    /// marked failed.
    #[error("the design cannot go on: {0}")]
    OptimizerFailed(String),
    /// The evaluator could not finish a batch. The job stays running (resumable).
    #[error(transparent)]
    Evaluator(#[from] EvaluatorError),
    /// Cancelled through the flag; everything evaluated is flushed. The job is marked
    /// cancelled (resumable).
    #[error("job cancelled")]
    Cancelled,
}

impl EngineError {
    /// Whether the error ends the job for good (a bad spec, an optimizer that cannot go on, an
    /// optimizer bug): resuming would fail again.
    fn fails_job(&self) -> bool {
        matches!(
            self,
            EngineError::InvalidSpec(_)
                | EngineError::UnknownCandidate(_)
                | EngineError::InvalidTask { .. }
                | EngineError::OptimizerFailed(_)
                | EngineError::Store(StoreError::CandidateConflict { .. })
        )
    }
}

/// The status a job takes when its run ends with `error`: the one rule, used by the engine, the
/// CLI and the service. A cancellation (asked for, or the error itself) marks it cancelled; an
/// error that would recur marks it failed; anything else (workers gone, a store I/O error, a
/// shutdown) leaves it running, to be resumed. `None` means "leave the status as it is".
pub fn status_after(error: &EngineError, cancel_requested: bool) -> Option<JobStatus> {
    match error {
        _ if cancel_requested => Some(JobStatus::Cancelled),
        EngineError::Cancelled => Some(JobStatus::Cancelled),
        e if e.fails_job() => Some(JobStatus::Failed(e.to_string())),
        _ => None,
    }
}

/// Runs (or resumes) job `job_id` of `store` to its end.
///
/// `optimizer` must be freshly built from `spec`, which must equal the job's stored spec. The
/// loop checks `cancel` between batches. `on_progress` is called after each batch with the
/// optimizer's counters, and about every [`FLUSH_INTERVAL`] during a batch with `budget_used`
/// advanced by the tasks answered so far.
pub async fn run<O: Optimizer, E: Evaluator>(
    job_id: u64,
    spec: &JobSpec,
    mut optimizer: O,
    store: &Store,
    evaluator: &E,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(&Progress),
) -> Result<EngineOutcome, EngineError> {
    let job = store.job(job_id)?.ok_or(EngineError::JobNotFound(job_id))?;
    if job.spec != *spec {
        return Err(EngineError::SpecMismatch(job_id));
    }
    // A finished job is replayed (every answer from the store) but stays finished.
    let finished = job.status == JobStatus::Finished;
    if !finished && job.status != JobStatus::Running {
        store.set_status(job_id, &JobStatus::Running)?;
    }
    let mut engine = Engine {
        job: job_id,
        spec,
        store,
        candidates: HashMap::new(),
        templates: HashMap::new(),
        evaluated: 0,
        reused: 0,
    };
    let outcome = engine.drive(&mut optimizer, evaluator, cancel, &mut on_progress);
    match outcome.await {
        Ok(result) => Ok(EngineOutcome {
            result,
            evaluated: engine.evaluated,
            reused: engine.reused,
        }),
        Err(e) => {
            // A finished job stays finished whatever its replay meets.
            let status = if finished {
                None
            } else {
                status_after(&e, cancel.load(Ordering::SeqCst))
            };
            // Best effort: the error being returned matters more than a failure to record it.
            if let Some(status) = status
                && let Err(store_error) = store.set_status(job_id, &status)
            {
                tracing::warn!(job = job_id, %store_error, "cannot record the job status");
            }
            if let Err(store_error) = store.flush_async().await {
                tracing::warn!(job = job_id, %store_error, "cannot flush the store");
            }
            Err(e)
        }
    }
}

struct Engine<'a> {
    job: u64,
    spec: &'a JobSpec,
    store: &'a Store,
    candidates: HashMap<u64, ControlSoftware>,
    /// Each candidate's key template (its key text is formatted once per job).
    templates: HashMap<u64, KeyTemplate>,
    evaluated: u64,
    reused: u64,
}

impl Engine<'_> {
    async fn drive<O: Optimizer, E: Evaluator>(
        &mut self,
        optimizer: &mut O,
        evaluator: &E,
        cancel: &AtomicBool,
        on_progress: &mut impl FnMut(&Progress),
    ) -> Result<DesignResult, EngineError> {
        self.spec
            .mission
            .validate()
            .map_err(EngineError::InvalidSpec)?;
        self.spec
            .model
            .validate()
            .map_err(EngineError::InvalidSpec)?;
        // The one place where a mission's direction meets the design loops: they maximise, so
        // a minimised mission's scores reach them negated (exact), and their means and best
        // scores are turned back before anything records or reports them.
        let minimise = ScoreRule::of(&self.spec.mission).direction == Direction::Minimise;
        let orient = |x: f64| if minimise { -x } else { x };
        let oriented = |mut p: Progress| {
            p.best_mean = p.best_mean.map(orient);
            p
        };
        loop {
            if cancel.load(Ordering::SeqCst) {
                return Err(EngineError::Cancelled);
            }
            match optimizer.ask() {
                Ask::Done(mut result) => {
                    for e in &mut result.elites {
                        e.mean_score = orient(e.mean_score);
                    }
                    self.store.finish_job(self.job, &result)?;
                    self.store
                        .put_progress(self.job, &oriented(optimizer.progress()))?;
                    self.store.flush_async().await?;
                    return Ok(result);
                }
                Ask::Failed(reason) => return Err(EngineError::OptimizerFailed(reason)),
                Ask::Evaluate {
                    new_candidates,
                    tasks,
                } => {
                    let wrote = self.store.put_candidates(self.job, &new_candidates)? > 0;
                    for c in new_candidates {
                        self.candidates.insert(c.id, c.control);
                    }
                    let base = oriented(optimizer.progress());
                    let scores = self.batch(&tasks, evaluator, &base, on_progress, wrote);
                    let mut scores = scores.await?;
                    for s in &mut scores {
                        *s = orient(*s);
                    }
                    optimizer.tell(&scores);
                    let progress = oriented(optimizer.progress());
                    self.store.put_progress(self.job, &progress)?;
                    on_progress(&progress);
                }
            }
        }
    }

    /// Answers one batch: from the store, then from the evaluator. Everything it wrote is
    /// flushed when it returns `Ok` (`new_candidates`: the batch stored new candidates).
    async fn batch<E: Evaluator>(
        &mut self,
        tasks: &[Task],
        evaluator: &E,
        base: &Progress,
        on_progress: &mut impl FnMut(&Progress),
        new_candidates: bool,
    ) -> Result<Vec<f64>, EngineError> {
        let mut scores = vec![None; tasks.len()];
        let mut missing: Vec<Missing> = Vec::new();
        // The keys to evaluate, parallel to `missing` (moved to the evaluator, not cloned).
        let mut keys: Vec<EvalKey> = Vec::new();
        let mut index: HashMap<StoredKey, usize> = HashMap::new();
        for (i, task) in tasks.iter().enumerate() {
            let control = self
                .candidates
                .get(&task.candidate)
                .ok_or(EngineError::UnknownCandidate(task.candidate))?;
            let key = EvalKey {
                control: control.clone(),
                mission: self.spec.mission,
                model: self.spec.model,
                seed: task.seed,
            };
            let template = match self.templates.entry(task.candidate) {
                Entry::Occupied(t) => t.into_mut(),
                Entry::Vacant(slot) => {
                    slot.insert(KeyTemplate::new(&key).map_err(|message| invalid(task, message))?)
                }
            };
            let stored = template.key(task.seed);
            if let Some(e) = self.store.evaluation(&stored)? {
                scores[i] = Some(checked(task, Ok(e))?.score);
                continue;
            }
            match index.entry(stored) {
                Entry::Occupied(j) => missing[*j.get()].tasks.push(i),
                Entry::Vacant(slot) => {
                    missing.push(Missing {
                        stored: slot.key().clone(),
                        task: *task,
                        tasks: vec![i],
                    });
                    keys.push(key);
                    slot.insert(missing.len() - 1);
                }
            }
        }
        if !missing.is_empty() {
            let (tx, rx) = unbounded_channel();
            let recording = Recorder {
                store: self.store,
                job: self.job,
                missing: &missing,
                scores: &mut scores,
                base,
                on_progress,
            };
            let (evaluated, recorded) =
                tokio::join!(evaluator.evaluate(keys, tx), recording.run(rx));
            // The recorder has flushed every result it received (and the candidates with them).
            self.evaluated += recorded?;
            evaluated?;
        } else if new_candidates {
            self.store.flush_async().await?;
        }
        let scores: Vec<f64> = scores.into_iter().flatten().collect();
        if scores.len() != tasks.len() {
            let lost = tasks.len() - scores.len();
            return Err(EvaluatorError(format!(
                "the evaluator returned no result for {lost} tasks"
            ))
            .into());
        }
        self.reused += (tasks.len() - missing.len()) as u64;
        Ok(scores)
    }
}
