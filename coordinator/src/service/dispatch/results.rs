//! What the dispatcher does with a worker's result: checked against its key, refused (the
//! worker's fault: another worker or a local evaluation settles the key), held for
//! verification, or delivered to its job.

use super::state::{State, TaskEntry};
use super::{Dispatcher, LocalEvaluation};
use crate::evaluator::Origin;
use crate::service::faults::check_result;
use proto::v1;
use sim_core::{EvalError, EvalKey, Evaluation, MODEL_VERSION};
use std::sync::Arc;
use tokio::time::Instant;

impl Dispatcher {
    pub(super) fn complete_one(
        self: &Arc<Self>,
        s: &mut State,
        worker: u64,
        r: v1::TaskResult,
        now: Instant,
    ) {
        let held = s
            .workers
            .get_mut(&worker)
            .is_some_and(|w| w.holding.remove(&r.id));
        if !held {
            s.stats.ignored += 1;
            tracing::debug!(
                worker,
                task = r.id,
                "result for a task this worker does not hold"
            );
            return;
        }
        let Some(task) = s.tasks.get_mut(&r.id) else {
            s.stats.ignored += 1; // already done (a duplicate after a re-dispatch)
            return;
        };
        if !matches!(task.lease, Some((holder, ..)) if holder == worker) {
            s.stats.ignored += 1; // the task moved on to another worker meanwhile
            return;
        }
        let evaluation = match check_result(&task.sim_key.mission, r.outcome) {
            Ok(e) => e,
            Err(why) => {
                task.lease = None;
                task.refused_by.push(worker);
                self.refused(s, worker, r.id, why);
                return;
            }
        };
        if let Some((_, _, since)) = task.lease {
            let d = now.saturating_duration_since(since).as_secs_f64();
            s.durations.push_back(d);
            if s.durations.len() > 255 {
                s.durations.pop_front();
            }
        }
        if task.check.is_some() {
            self.checked(s, worker, r.id, evaluation);
        } else if self.sampling.period().is_some() {
            self.hold(s, worker, r.id, evaluation);
        } else {
            let task = s.tasks.remove(&r.id).expect("present");
            let name = s.workers.get(&worker).map(|w| w.name.clone());
            self.deliver(
                s,
                task,
                Ok(evaluation),
                Origin::Worker(name.unwrap_or_default()),
            );
        }
    }

    /// A refused result of `worker` for task `id`: the worker's fault; the task goes to another
    /// worker, or is settled by a local evaluation.
    fn refused(self: &Arc<Self>, s: &mut State, worker: u64, id: u64, why: String) {
        s.stats.faults += 1;
        tracing::warn!(worker, task = id, "result refused (a worker fault): {why}");
        if let Some(w) = s.workers.get_mut(&worker) {
            w.faults += 1;
            if w.faults >= self.config.max_faults {
                let name = w.name.clone();
                let reason = format!(
                    "quarantined after {} refused results; the last: {why}",
                    w.faults
                );
                s.quarantine.add(
                    &name,
                    Instant::now() + self.config.quarantine_for,
                    why.clone(),
                );
                s.stats.quarantined += 1;
                self.drop_worker(s, worker, &reason);
            }
        }
        let task = s.tasks.get(&id).expect("present");
        // A re-execution never goes to the worker it checks: that one is not a refusal.
        let refusals = task.refused_by.len() - usize::from(task.check.is_some());
        if refusals < 2 && s.someone_may_take(id) {
            s.requeue_front(id);
            s.stats.requeued += 1;
            return;
        }
        s.stats.confirmed_locally += 1;
        self.settle_locally(s, id);
    }

    /// The coordinator evaluates task `id` itself (it links sim-core), on a blocking thread;
    /// the evaluation settles the task (a batch key) or the re-execution (a check).
    pub(super) fn settle_locally(self: &Arc<Self>, s: &mut State, id: u64) {
        let Some(task) = s.tasks.get(&id) else {
            return;
        };
        let key = task.sim_key.clone();
        let refusals = task.refused_by.len();
        let dispatcher = Arc::clone(self);
        tokio::task::spawn_blocking(move || {
            let outcome = dispatcher.evaluate_here(&key);
            let mut s = dispatcher.lock();
            let Some(task) = s.tasks.remove(&id) else {
                return; // its batch was aborted meanwhile
            };
            if task.check.is_some() {
                dispatcher.settled_check(&mut s, task, outcome);
            } else {
                let evaluation = outcome.map_err(|e| {
                    EvalError::Control(format!(
                        "the key fails on {refusals} worker(s) and on the coordinator: {e}"
                    ))
                });
                dispatcher.deliver(&mut s, task, evaluation, Origin::Local);
            }
            dispatcher.pump(&mut s);
        });
    }

    /// The coordinator's own evaluation of `key` ([`super::DispatchConfig::local`]).
    fn evaluate_here(&self, key: &EvalKey) -> Result<Evaluation, EvalError> {
        match self.config.local {
            LocalEvaluation::Simulate => sim_core::evaluate(key),
            LocalEvaluation::Pseudo => Ok(Evaluation {
                score: worker_pseudo_score(key),
                ticks: key.mission.ticks,
                model_version: MODEL_VERSION,
                diagnostics: Default::default(),
            }),
        }
    }

    /// Sends the result of a batch task to its job; ends the batch when it was the last one.
    pub(super) fn deliver(
        self: &Arc<Self>,
        s: &mut State,
        task: TaskEntry,
        evaluation: Result<Evaluation, EvalError>,
        origin: Origin,
    ) {
        let Some(batch) = s.batches.get_mut(&task.batch) else {
            return;
        };
        s.stats.completed += 1;
        // A send fails only when the engine stopped listening; the batch is then abandoned.
        let _ = batch.results.send((task.index, evaluation, origin));
        batch.remaining -= 1;
        if batch.remaining == 0 {
            let mut batch = s.batches.remove(&task.batch).expect("present");
            if let Some(done) = batch.done.take() {
                let _ = done.send(Ok(()));
            }
        } else {
            self.unblock(s, task.batch);
        }
    }
}

/// The score `arlequin-worker --trivial` answers for `key`: FNV-1a of the key's protobuf
/// encoding, mixed by `mix64`, mapped to a score of the key's mission (computed the same way as
/// the worker does, so that a re-execution of its answer agrees bit for bit).
fn worker_pseudo_score(key: &EvalKey) -> f64 {
    let bytes = prost::Message::encode_to_vec(&proto::convert::key_to_wire(key));
    let hash = bytes.iter().fold(0xcbf2_9ce4_8422_2325_u64, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    });
    let u = (sim_core::rng::mix64(hash) >> 11) as f64 / (1u64 << 53) as f64;
    sim_core::missions::ScoreRule::of(&key.mission).pseudo_score(u)
}
