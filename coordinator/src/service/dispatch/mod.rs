//! The dispatcher: queues of tasks per job, connected workers with their credit, leases, fair
//! sharing, and the checks of workers' results.
//!
//! A task is one evaluation key of one engine batch. It is queued for its job, assigned to a
//! worker that has a free slot (jobs take turns, one task each, so concurrent jobs share the
//! workers evenly), and done when the first valid result for it arrives. A worker never has
//! more tasks in flight than its slots. When a worker's stream ends, when it has been silent
//! for [`DispatchConfig::worker_timeout`] or when a task's lease expires, its tasks go back to
//! the front of their queue. A late or duplicate result is dropped: evaluations are pure, so the
//! first result is as good as any.
//!
//! A result is checked against its key ([`super::faults::check_result`]). A refused one is the
//! worker's fault, never the job's: the task goes to a worker that has not refused it; when no
//! such worker is connected, or when two workers have refused it, the coordinator evaluates the
//! key itself (it links sim-core) and that evaluation settles it: its result is used (it is the
//! one any honest worker gives), or, if the key cannot be evaluated here either, the job fails
//! with a message that says where it failed. A worker with [`DispatchConfig::max_faults`] faults
//! is quarantined: dropped with the reason, and its name refused for
//! [`DispatchConfig::quarantine_for`].
//!
//! A result that passes those checks is verified by re-execution ([`verify`]) on a sample of
//! [`DispatchConfig::verify_fraction`]: with a fraction above 0, a worker's results are held
//! until a re-execution of one of them, given at or after it, agrees bit for bit, so no result
//! reaches a job before a result of the same worker, at least as recent, was reproduced by
//! another worker or by the coordinator. A worker found lying is quarantined and its held
//! results are evaluated again elsewhere. Every delivered result names who produced it
//! ([`crate::evaluator::Origin`]), for the store's provenance.
//!
//! - `config`: [`DispatchConfig`], [`LocalEvaluation`], [`DispatchStats`].
//! - [`state`]: the tasks, batches, workers, ledgers and queues, and sending to workers.
//! - [`results`]: a worker's result checked, refused, held or delivered; local evaluations.
//! - [`verify`]: the sampling rule, holding, release and mismatch.

mod config;
mod results;
mod state;
pub mod verify;

pub use super::remote::RemoteEvaluator;
pub use config::{DispatchConfig, DispatchStats, LocalEvaluation};
pub use verify::Sampling;

use crate::evaluator::{EvaluatorError, ResultSender};
use proto::v1;
use sim_core::EvalKey;
use state::{Batch, Ledger, State, TaskEntry, WorkerEntry, abort};
use std::collections::{BTreeMap, BTreeSet, HashSet};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;
use tokio::sync::{mpsc, oneshot};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// What the stream handler of a worker receives to send on its response stream.
pub type WorkerSender = mpsc::UnboundedSender<Result<v1::CoordinatorMessage, tonic::Status>>;

/// Shared dispatcher of one coordinator.
pub struct Dispatcher {
    state: Mutex<State>,
    config: DispatchConfig,
    sampling: Sampling,
}

impl std::fmt::Debug for Dispatcher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Dispatcher")
            .field("config", &self.config)
            .finish()
    }
}

impl Dispatcher {
    /// A dispatcher; call [`Dispatcher::watch_leases`] to enforce leases and timeouts.
    pub fn new(config: DispatchConfig) -> Arc<Dispatcher> {
        Arc::new(Dispatcher {
            state: Mutex::new(State::default()),
            config,
            sampling: Sampling::new(config.verify_fraction),
        })
    }

    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic while holding the lock is a bug; the state is still consistent enough to
        // keep serving (every mutation is a few statements), so recover the guard.
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Counters now.
    pub fn stats(&self) -> DispatchStats {
        let s = self.lock();
        DispatchStats {
            workers: s.workers.len() as u64,
            queued: s.queues.values().map(|q| q.len() as u64).sum::<u64>()
                + s.checks.values().map(|q| q.len() as u64).sum::<u64>(),
            held: s.ledgers.values().map(|l| l.held.len() as u64).sum(),
            ..s.stats
        }
    }

    /// Tasks of `job` waiting for a worker now.
    pub fn queued_for(&self, job: u64) -> u64 {
        self.lock().queues.get(&job).map_or(0, |q| q.len() as u64)
    }

    /// Adds a connected worker; returns its id and a token cancelled when the dispatcher
    /// drops it (silence, quarantine: [`Dispatcher::drop_reason`] says why), so that its stream
    /// handler ends the stream. A quarantined name is refused with the reason.
    pub fn add_worker(
        self: &Arc<Self>,
        slots: usize,
        name: String,
        tx: WorkerSender,
    ) -> Result<(u64, CancellationToken), String> {
        let mut s = self.lock();
        if let Some(why) = s.quarantine.refuses(&name, Instant::now()) {
            return Err(why);
        }
        s.next_worker += 1;
        let id = s.next_worker;
        let gone = CancellationToken::new();
        s.workers.insert(
            id,
            WorkerEntry {
                slots,
                holding: HashSet::new(),
                tx,
                last_seen: Instant::now(),
                gone: gone.clone(),
                name: name.clone(),
                faults: 0,
            },
        );
        let ledger = Ledger {
            name,
            accepted: 0,
            held: BTreeMap::new(),
            checking: BTreeSet::new(),
        };
        s.ledgers.insert(id, ledger);
        tracing::info!(worker = id, slots, "worker connected");
        self.pump(&mut s);
        Ok((id, gone))
    }

    /// Why the dispatcher dropped `worker` (silence, quarantine), once.
    pub fn drop_reason(&self, worker: u64) -> Option<String> {
        self.lock().drop_reasons.remove(&worker)
    }

    /// Removes a worker (its stream ended); its tasks go back to their queues.
    pub fn remove_worker(self: &Arc<Self>, worker: u64) {
        let mut s = self.lock();
        self.drop_worker(&mut s, worker, "its stream ended");
        // Its handler ended the stream itself: nobody asks for the reason.
        s.drop_reasons.remove(&worker);
        self.pump(&mut s);
    }

    fn drop_worker(self: &Arc<Self>, s: &mut State, worker: u64, why: &str) {
        let Some(w) = s.workers.remove(&worker) else {
            return;
        };
        s.drop_reasons.insert(worker, why.to_owned());
        w.gone.cancel();
        let mut requeued = 0;
        for task in w.holding {
            if let Some(t) = s.tasks.get_mut(&task)
                && matches!(t.lease, Some((holder, ..)) if holder == worker)
            {
                t.lease = None;
                s.requeue_front(task);
                requeued += 1;
            }
        }
        s.stats.requeued += requeued;
        tracing::warn!(worker, name = %w.name, requeued, "worker dropped: {why}");
        s.forget_ledger(worker);
        self.rescue_checks(s);
    }

    /// Notes that `worker` is alive.
    pub fn touch(&self, worker: u64) {
        if let Some(w) = self.lock().workers.get_mut(&worker) {
            w.last_seen = Instant::now();
        }
    }

    /// Records results sent by `worker`.
    pub fn complete(self: &Arc<Self>, worker: u64, results: Vec<v1::TaskResult>) {
        let mut s = self.lock();
        let now = Instant::now();
        match s.workers.get_mut(&worker) {
            Some(w) => w.last_seen = now,
            None => {
                s.stats.ignored += results.len() as u64;
                return;
            }
        }
        for r in results {
            self.complete_one(&mut s, worker, r, now);
        }
        self.pump(&mut s);
    }

    /// Re-queues the tasks of expired leases and drops silent workers; call periodically.
    pub fn check_leases(self: &Arc<Self>) {
        let mut s = self.lock();
        let now = Instant::now();
        let silent: Vec<u64> = s
            .workers
            .iter()
            .filter(|(_, w)| {
                now.saturating_duration_since(w.last_seen) > self.config.worker_timeout
            })
            .map(|(id, _)| *id)
            .collect();
        // Ids in ascending order, never in hash order (here and below).
        for worker in silent {
            self.drop_worker(&mut s, worker, "silent for longer than the worker timeout");
        }
        let mut expired: Vec<u64> = s
            .tasks
            .iter()
            .filter(|(_, t)| matches!(t.lease, Some((_, deadline, _)) if deadline <= now))
            .map(|(id, _)| *id)
            .collect();
        // Re-queued at the front: the highest id first, so the lowest ends first in the queue.
        expired.sort_unstable_by(|a, b| b.cmp(a));
        for id in expired {
            let t = s.tasks.get_mut(&id).expect("listed");
            // The worker keeps the slot until it answers or goes: its credit stays honest.
            t.lease = None;
            let job = t.job;
            s.requeue_front(id);
            s.stats.requeued += 1;
            tracing::warn!(task = id, job, "lease expired; task re-queued");
        }
        self.pump(&mut s);
    }

    /// Runs [`Dispatcher::check_leases`] every 250 ms until `stop` is cancelled.
    pub async fn watch_leases(self: Arc<Self>, stop: CancellationToken) {
        let mut tick = tokio::time::interval(Duration::from_millis(250));
        loop {
            tokio::select! {
                _ = stop.cancelled() => return,
                _ = tick.tick() => self.check_leases(),
            }
        }
    }

    /// Stops dispatching: every batch in progress ends with an error (the jobs stay
    /// resumable) and no new batch is accepted.
    pub fn close(&self) {
        let mut s = self.lock();
        s.closed = true;
        let mut batches: Vec<u64> = s.batches.keys().copied().collect();
        batches.sort_unstable();
        for b in batches {
            abort(&mut s, b, "the coordinator is shutting down");
        }
    }

    /// Ends the batches of `job` in progress with an error (the job is being cancelled).
    pub fn abort_job(&self, job: u64) {
        let mut s = self.lock();
        let batches: Vec<u64> = s
            .tasks
            .values()
            .filter(|t| t.job == job)
            .map(|t| t.batch)
            .collect::<std::collections::BTreeSet<_>>()
            .into_iter()
            .collect();
        for b in batches {
            abort(&mut s, b, "the job was cancelled");
        }
    }

    /// Queues a batch of job `job`; the receiver completes when every key has a result.
    pub(super) fn submit(
        &self,
        job: u64,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> oneshot::Receiver<Result<(), EvaluatorError>> {
        let (done, rx) = oneshot::channel();
        let mut s = self.lock();
        if s.closed {
            let _ = done.send(Err(EvaluatorError(
                "the coordinator is shutting down".to_owned(),
            )));
            return rx;
        }
        if keys.is_empty() {
            let _ = done.send(Ok(()));
            return rx;
        }
        s.next_batch += 1;
        let batch = s.next_batch;
        let mut ids = Vec::with_capacity(keys.len());
        for (index, key) in keys.iter().enumerate() {
            s.next_task += 1;
            let id = s.next_task;
            ids.push(id);
            s.tasks.insert(
                id,
                TaskEntry {
                    job,
                    batch,
                    index,
                    key: proto::convert::key_to_wire(key),
                    sim_key: key.clone(),
                    refused_by: Vec::new(),
                    lease: None,
                    held: None,
                    check: None,
                },
            );
        }
        s.queues.entry(job).or_default().extend(ids.iter().copied());
        s.batches.insert(
            batch,
            Batch {
                results,
                remaining: keys.len(),
                held: 0,
                held_max: BTreeMap::new(),
                done: Some(done),
                tasks: ids,
            },
        );
        self.pump(&mut s);
        rx
    }
}
