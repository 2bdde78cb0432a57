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

pub use super::remote::RemoteEvaluator;

use super::faults::{Quarantine, check_result};
use crate::evaluator::{EvaluatorError, ResultSender};
use proto::v1;
use sim_core::{EvalError, EvalKey};
use std::collections::{BTreeMap, HashMap, HashSet, VecDeque};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;
use tokio::sync::{mpsc, oneshot};
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// What the stream handler of a worker receives to send on its response stream.
pub type WorkerSender = mpsc::UnboundedSender<Result<v1::CoordinatorMessage, tonic::Status>>;

/// Dispatch settings.
#[derive(Debug, Clone, Copy)]
pub struct DispatchConfig {
    /// Shortest lease of a task.
    pub min_lease: Duration,
    /// A lease lasts this many times the median run time, if that is longer than `min_lease`.
    pub lease_factor: u32,
    /// A worker that sent nothing (results or heartbeats) for this long is dropped.
    pub worker_timeout: Duration,
    /// Refused results after which a worker is quarantined.
    pub max_faults: u32,
    /// How long a quarantined worker's name is refused.
    pub quarantine_for: Duration,
    /// Largest number of tasks in one message.
    pub max_batch: usize,
}

impl Default for DispatchConfig {
    fn default() -> Self {
        DispatchConfig {
            min_lease: Duration::from_secs(10),
            lease_factor: 10,
            worker_timeout: Duration::from_secs(10),
            max_faults: 3,
            quarantine_for: Duration::from_secs(600),
            max_batch: 256,
        }
    }
}

/// Counters for logs and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DispatchStats {
    /// Tasks sent to workers (re-sends included).
    pub dispatched: u64,
    /// Tasks completed (first valid result).
    pub completed: u64,
    /// Tasks put back in a queue (worker lost, lease expired, result refused).
    pub requeued: u64,
    /// Results refused as a worker's fault.
    pub faults: u64,
    /// Workers quarantined.
    pub quarantined: u64,
    /// Keys the coordinator evaluated itself to settle a refused result.
    pub confirmed_locally: u64,
    /// Results dropped as late, duplicate or not assigned to the sender.
    pub ignored: u64,
    /// Workers connected now.
    pub workers: u64,
    /// Tasks waiting for a worker now.
    pub queued: u64,
}

struct TaskEntry {
    job: u64,
    batch: u64,
    index: usize,
    key: v1::EvalKey,
    /// The key as sim-core evaluates it (for checks and local confirmation).
    sim_key: EvalKey,
    /// The workers whose results for it were refused.
    refused_by: Vec<u64>,
    /// The worker holding the current lease, and when it expires.
    lease: Option<(u64, Instant, Instant)>,
}

struct Batch {
    results: ResultSender,
    remaining: usize,
    done: Option<oneshot::Sender<Result<(), EvaluatorError>>>,
    tasks: Vec<u64>,
}

struct WorkerEntry {
    slots: usize,
    holding: HashSet<u64>,
    tx: WorkerSender,
    last_seen: Instant,
    gone: CancellationToken,
    name: String,
    faults: u32,
}

#[derive(Default)]
struct State {
    next_task: u64,
    next_batch: u64,
    next_worker: u64,
    tasks: HashMap<u64, TaskEntry>,
    batches: HashMap<u64, Batch>,
    queues: BTreeMap<u64, VecDeque<u64>>,
    /// The job served last, for round-robin.
    last_job: u64,
    workers: BTreeMap<u64, WorkerEntry>,
    durations: VecDeque<f64>,
    stats: DispatchStats,
    closed: bool,
    quarantine: Quarantine,
    /// Why the dispatcher dropped a worker, until its stream handler asks.
    drop_reasons: HashMap<u64, String>,
}

/// Shared dispatcher of one coordinator.
pub struct Dispatcher {
    state: Mutex<State>,
    config: DispatchConfig,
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
            queued: s.queues.values().map(|q| q.len() as u64).sum(),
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
        &self,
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
                name,
                faults: 0,
            },
        );
        tracing::info!(worker = id, slots, "worker connected");
        self.pump(&mut s);
        Ok((id, gone))
    }

    /// Why the dispatcher dropped `worker` (silence, quarantine), once.
    pub fn drop_reason(&self, worker: u64) -> Option<String> {
        self.lock().drop_reasons.remove(&worker)
    }

    /// Removes a worker (its stream ended); its tasks go back to their queues.
    pub fn remove_worker(&self, worker: u64) {
        let mut s = self.lock();
        self.drop_worker(&mut s, worker, "its stream ended");
        // Its handler ended the stream itself: nobody asks for the reason.
        s.drop_reasons.remove(&worker);
        self.pump(&mut s);
    }

    fn drop_worker(&self, s: &mut State, worker: u64, why: &str) {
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
                let job = t.job;
                s.queues.entry(job).or_default().push_front(task);
                requeued += 1;
            }
        }
        s.stats.requeued += requeued;
        tracing::warn!(worker, name = %w.name, requeued, "worker dropped: {why}");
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

    fn complete_one(self: &Arc<Self>, s: &mut State, worker: u64, r: v1::TaskResult, now: Instant) {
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
        let task = s.tasks.remove(&r.id).expect("present");
        s.stats.completed += 1;
        self.deliver(s, task, Ok(evaluation));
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
        let other = s.workers.keys().any(|w| !task.refused_by.contains(w));
        if task.refused_by.len() < 2 && other {
            let job = task.job;
            s.queues.entry(job).or_default().push_front(id);
            s.stats.requeued += 1;
            return;
        }
        // Settled here: the key is evaluated by the coordinator itself.
        s.stats.confirmed_locally += 1;
        let key = task.sim_key.clone();
        let refusals = task.refused_by.len();
        let dispatcher = Arc::clone(self);
        tokio::task::spawn_blocking(move || {
            let outcome = sim_core::evaluate(&key);
            let mut s = dispatcher.lock();
            let Some(task) = s.tasks.remove(&id) else {
                return; // its batch was aborted meanwhile
            };
            let evaluation = outcome.map_err(|e| {
                EvalError::Control(format!(
                    "the key fails on {refusals} worker(s) and on the coordinator: {e}"
                ))
            });
            s.stats.completed += 1;
            dispatcher.deliver(&mut s, task, evaluation);
            dispatcher.pump(&mut s);
        });
    }

    fn deliver(
        &self,
        s: &mut State,
        task: TaskEntry,
        evaluation: Result<sim_core::Evaluation, EvalError>,
    ) {
        let Some(batch) = s.batches.get_mut(&task.batch) else {
            return;
        };
        // A send fails only when the engine stopped listening; the batch is then abandoned.
        let _ = batch.results.send((task.index, evaluation));
        batch.remaining -= 1;
        if batch.remaining == 0 {
            let mut batch = s.batches.remove(&task.batch).expect("present");
            if let Some(done) = batch.done.take() {
                let _ = done.send(Ok(()));
            }
        }
    }

    fn lease(&self, s: &State) -> Duration {
        if s.durations.is_empty() {
            return self.config.min_lease;
        }
        let mut d: Vec<f64> = s.durations.iter().copied().collect();
        d.sort_by(f64::total_cmp);
        let median = d[d.len() / 2];
        self.config.min_lease.max(Duration::from_secs_f64(
            median * f64::from(self.config.lease_factor),
        ))
    }

    /// Sends queued tasks to workers with free slots, jobs taking turns.
    fn pump(&self, s: &mut State) {
        if s.closed || s.queues.values().all(VecDeque::is_empty) {
            return;
        }
        let lease = self.lease(s);
        let now = Instant::now();
        let worker_ids: Vec<u64> = s.workers.keys().copied().collect();
        for worker in worker_ids {
            // Fill the worker's credit, in messages of at most `max_batch` tasks.
            loop {
                let free = {
                    let w = &s.workers[&worker];
                    w.slots.saturating_sub(w.holding.len())
                };
                let mut tasks = Vec::new();
                while tasks.len() < free.min(self.config.max_batch) {
                    let Some(id) = next_task_for(s, worker) else {
                        break;
                    };
                    let t = s.tasks.get_mut(&id).expect("queued tasks exist");
                    t.lease = Some((worker, now + lease, now));
                    tasks.push(v1::Task {
                        id,
                        key: Some(t.key.clone()),
                    });
                }
                if tasks.is_empty() {
                    break;
                }
                let w = s.workers.get_mut(&worker).expect("listed");
                w.holding.extend(tasks.iter().map(|t| t.id));
                s.stats.dispatched += tasks.len() as u64;
                let message = v1::CoordinatorMessage {
                    kind: Some(v1::coordinator_message::Kind::Tasks(v1::TaskBatch {
                        tasks,
                    })),
                };
                // If the stream is gone, its handler will remove the worker and requeue.
                let _ = w.tx.send(Ok(message));
            }
        }
    }

    /// Re-queues the tasks of expired leases and drops silent workers; call periodically.
    pub fn check_leases(&self) {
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
            s.queues.entry(job).or_default().push_front(id);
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
                },
            );
        }
        s.queues.entry(job).or_default().extend(ids.iter().copied());
        s.batches.insert(
            batch,
            Batch {
                results,
                remaining: keys.len(),
                done: Some(done),
                tasks: ids,
            },
        );
        self.pump(&mut s);
        rx
    }
}

/// The next task for `worker` in round-robin order over the jobs with queued tasks: the first
/// of the next job's queue that `worker` has not refused.
fn next_task_for(s: &mut State, worker: u64) -> Option<u64> {
    let after = s.last_job;
    let jobs: Vec<u64> = s
        .queues
        .range(after + 1..)
        .chain(s.queues.range(..=after))
        .filter(|(_, q)| !q.is_empty())
        .map(|(job, _)| *job)
        .collect();
    for job in jobs {
        let q = &s.queues[&job];
        let Some(pos) = q.iter().position(|id| {
            s.tasks
                .get(id)
                .is_none_or(|t| !t.refused_by.contains(&worker))
        }) else {
            continue;
        };
        s.last_job = job;
        let q = s.queues.get_mut(&job).expect("found");
        let id = q.remove(pos);
        if q.is_empty() {
            s.queues.remove(&job);
        }
        return id;
    }
    None
}

/// Ends batch `b` with an error and forgets its tasks (results still in flight are ignored).
fn abort(s: &mut State, b: u64, why: &str) {
    let Some(mut batch) = s.batches.remove(&b) else {
        return;
    };
    for id in &batch.tasks {
        if let Some(t) = s.tasks.remove(id)
            && let Some(q) = s.queues.get_mut(&t.job)
        {
            q.retain(|x| x != id);
        }
    }
    s.queues.retain(|_, q| !q.is_empty());
    if let Some(done) = batch.done.take() {
        let _ = done.send(Err(EvaluatorError(why.to_owned())));
    }
}
