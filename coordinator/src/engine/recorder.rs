//! Recording one batch's results as they arrive: each checked (no evaluation error, a finite
//! score, this model version), written with its producer and flushed at most every
//! [`FLUSH_INTERVAL`](super::FLUSH_INTERVAL), duplicates of at-least-once delivery dropped.

use super::{EngineError, FLUSH_INTERVAL};
use crate::evaluator::{EvalResult, EvaluatorError, Origin};
use crate::optimizer::{Progress, Task};
use crate::store::{Store, StoredKey};
use sim_core::{Evaluation, MODEL_VERSION};
use tokio::sync::mpsc::UnboundedReceiver;
use tokio::time::Instant;

/// A distinct missing key of a batch and the tasks waiting for it.
pub(super) struct Missing {
    pub(super) stored: StoredKey,
    pub(super) task: Task,
    pub(super) tasks: Vec<usize>,
}

/// Records the results of one batch as they arrive.
pub(super) struct Recorder<'a, P> {
    pub(super) store: &'a Store,
    pub(super) job: u64,
    pub(super) missing: &'a [Missing],
    pub(super) scores: &'a mut [Option<f64>],
    pub(super) base: &'a Progress,
    pub(super) on_progress: &'a mut P,
}

impl<P: FnMut(&Progress)> Recorder<'_, P> {
    /// Returns the number of distinct keys recorded. Every valid result received is written
    /// and flushed before returning, even on error.
    pub(super) async fn run(
        mut self,
        mut rx: UnboundedReceiver<EvalResult>,
    ) -> Result<u64, EngineError> {
        let mut pending: Vec<(StoredKey, Evaluation, Origin)> = Vec::new();
        let mut received = vec![false; self.missing.len()];
        let mut count = 0;
        let mut last_commit = Instant::now();
        let outcome = loop {
            let next = if pending.is_empty() {
                rx.recv().await
            } else {
                match tokio::time::timeout_at(last_commit + FLUSH_INTERVAL, rx.recv()).await {
                    Ok(next) => next,
                    Err(_elapsed) => {
                        self.commit(&mut pending).await?;
                        last_commit = Instant::now();
                        continue;
                    }
                }
            };
            let Some((i, result, origin)) = next else {
                break Ok(());
            };
            let Some(m) = self.missing.get(i) else {
                let n = self.missing.len();
                break Err(
                    EvaluatorError(format!("result index {i} outside a batch of {n}")).into(),
                );
            };
            if std::mem::replace(&mut received[i], true) {
                continue; // a duplicate (at-least-once delivery)
            }
            let evaluation = match checked(&m.task, result) {
                Ok(e) => e,
                Err(e) => break Err(e),
            };
            count += 1;
            for &t in &m.tasks {
                self.scores[t] = Some(evaluation.score);
            }
            pending.push((m.stored.clone(), evaluation, origin));
            if last_commit.elapsed() >= FLUSH_INTERVAL {
                self.commit(&mut pending).await?;
                last_commit = Instant::now();
            }
        };
        drop(rx); // lets the evaluator skip what is left after an error
        self.commit(&mut pending).await?;
        outcome.map(|()| count)
    }

    /// Writes and flushes the pending results, then reports progress.
    async fn commit(
        &mut self,
        pending: &mut Vec<(StoredKey, Evaluation, Origin)>,
    ) -> Result<(), EngineError> {
        if pending.is_empty() {
            return Ok(());
        }
        self.store.put_attributed(self.job, pending)?;
        self.store.flush_async().await?;
        pending.clear();
        let answered = self.scores.iter().filter(|s| s.is_some()).count() as u64;
        let progress = Progress {
            budget_used: self.base.budget_used + answered,
            ..self.base.clone()
        };
        (self.on_progress)(&progress);
        Ok(())
    }
}

pub(super) fn invalid(task: &Task, message: impl Into<String>) -> EngineError {
    EngineError::InvalidTask {
        candidate: task.candidate,
        seed: task.seed,
        message: message.into(),
    }
}

/// Refuses an evaluation error, a non-finite score and a result of another model version.
pub(super) fn checked(
    task: &Task,
    result: Result<Evaluation, sim_core::EvalError>,
) -> Result<Evaluation, EngineError> {
    let e = result.map_err(|e| invalid(task, format!("evaluation failed: {e}")))?;
    if !e.score.is_finite() {
        return Err(invalid(
            task,
            format!("the evaluation returned a non-finite score ({})", e.score),
        ));
    }
    if e.model_version != MODEL_VERSION {
        return Err(invalid(
            task,
            format!(
                "evaluated with model version {}, expected {MODEL_VERSION}",
                e.model_version
            ),
        ));
    }
    Ok(e)
}
