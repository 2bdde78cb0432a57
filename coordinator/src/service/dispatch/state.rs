//! The dispatcher's state: tasks, batches, workers and their ledgers, the queues, and the
//! moves between them (choosing the next task, re-queueing, sending to workers, aborting).

use super::super::faults::Quarantine;
use super::{DispatchStats, Dispatcher, WorkerSender};
use crate::evaluator::{EvaluatorError, ResultSender};
use proto::v1;
use sim_core::{EvalKey, Evaluation};
use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet, VecDeque};
use std::time::Duration;
use tokio::sync::oneshot;
use tokio::time::Instant;
use tokio_util::sync::CancellationToken;

/// A result accepted from a worker and held until a verification of that worker passes.
pub(super) struct Held {
    pub worker: u64,
    /// Its rank among the worker's accepted results (from 1).
    pub seq: u64,
    pub evaluation: Evaluation,
}

/// What a re-execution checks: the held result `seq` of `worker`.
pub(super) struct Check {
    pub worker: u64,
    pub seq: u64,
    pub claimed: Evaluation,
    /// A verifying worker whose answer differed from `claimed` (a local evaluation decides).
    pub verifier: Option<(u64, Evaluation)>,
}

pub(super) struct TaskEntry {
    pub job: u64,
    pub batch: u64,
    pub index: usize,
    pub key: v1::EvalKey,
    /// The key as sim-core evaluates it (for checks and local evaluations).
    pub sim_key: EvalKey,
    /// Workers that may not take it: those whose results for it were refused or discarded,
    /// and, for a re-execution, the worker that produced the result it checks.
    pub refused_by: Vec<u64>,
    /// The worker holding the current lease, when it expires, and when it began.
    pub lease: Option<(u64, Instant, Instant)>,
    /// The accepted result waiting for its worker's verification (a batch task).
    pub held: Option<Held>,
    /// Set when the task is the re-execution of a held result, not a key of a batch.
    pub check: Option<Check>,
}

pub(super) struct Batch {
    pub results: ResultSender,
    /// Tasks not delivered yet.
    pub remaining: usize,
    /// Of those, the tasks whose result is held.
    pub held: usize,
    /// The highest rank of a result held for this batch, per worker (an upper bound once some
    /// are released or re-queued).
    pub held_max: BTreeMap<u64, u64>,
    pub done: Option<oneshot::Sender<Result<(), EvaluatorError>>>,
    pub tasks: Vec<u64>,
}

pub(super) struct WorkerEntry {
    pub slots: usize,
    pub holding: HashSet<u64>,
    pub tx: WorkerSender,
    pub last_seen: Instant,
    pub gone: CancellationToken,
    pub name: String,
    pub faults: u32,
}

/// A worker's verification account; it outlives the connection while results are held.
pub(super) struct Ledger {
    pub name: String,
    /// Results accepted so far.
    pub accepted: u64,
    /// Held results: rank -> task id.
    pub held: BTreeMap<u64, u64>,
    /// Ranks of the held results being re-executed.
    pub checking: BTreeSet<u64>,
}

#[derive(Default)]
pub(super) struct State {
    pub next_task: u64,
    pub next_batch: u64,
    pub next_worker: u64,
    pub tasks: HashMap<u64, TaskEntry>,
    pub batches: HashMap<u64, Batch>,
    pub queues: BTreeMap<u64, VecDeque<u64>>,
    /// Re-executions waiting for a worker, by the worker whose result they check (none of
    /// them may go to it), served before every job's queue; no empty queue is kept.
    pub checks: BTreeMap<u64, VecDeque<u64>>,
    /// The job served last, for round-robin.
    pub last_job: u64,
    pub workers: BTreeMap<u64, WorkerEntry>,
    pub ledgers: BTreeMap<u64, Ledger>,
    pub durations: VecDeque<f64>,
    pub stats: DispatchStats,
    pub closed: bool,
    pub quarantine: Quarantine,
    /// Why the dispatcher dropped a worker, until its stream handler asks.
    pub drop_reasons: HashMap<u64, String>,
}

impl State {
    /// Puts task `id` back at the front of its queue.
    pub fn requeue_front(&mut self, id: u64) {
        let Some(t) = self.tasks.get(&id) else {
            return;
        };
        if let Some(c) = &t.check {
            self.checks.entry(c.worker).or_default().push_front(id);
        } else {
            self.queues.entry(t.job).or_default().push_front(id);
        }
    }

    /// Whether a connected worker may take task `id`.
    pub fn someone_may_take(&self, id: u64) -> bool {
        self.tasks
            .get(&id)
            .is_some_and(|t| self.workers.keys().any(|w| !t.refused_by.contains(w)))
    }

    /// Forgets the ledger of a gone worker that holds nothing.
    pub fn forget_ledger(&mut self, worker: u64) {
        if !self.workers.contains_key(&worker)
            && self
                .ledgers
                .get(&worker)
                .is_some_and(|l| l.held.is_empty() && l.checking.is_empty())
        {
            self.ledgers.remove(&worker);
        }
    }
}

impl Dispatcher {
    pub(super) fn lease(&self, s: &State) -> Duration {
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

    /// Sends queued tasks to workers with free slots: re-executions first, then jobs taking
    /// turns.
    pub(super) fn pump(&self, s: &mut State) {
        if s.closed || (s.checks.is_empty() && s.queues.values().all(VecDeque::is_empty)) {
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
}

/// The next task for `worker`: the first re-execution it may take, else the first task it may
/// take of the next job in round-robin order over the jobs with queued tasks.
fn next_task_for(s: &mut State, worker: u64) -> Option<u64> {
    let may_take = |s: &State, id: &u64| {
        s.tasks
            .get(id)
            .is_none_or(|t| !t.refused_by.contains(&worker))
    };
    let producers: Vec<u64> = s.checks.keys().copied().filter(|p| *p != worker).collect();
    for producer in producers {
        let q = &s.checks[&producer];
        let Some(pos) = q.iter().position(|id| may_take(s, id)) else {
            continue;
        };
        let q = s.checks.get_mut(&producer).expect("listed");
        let id = q.remove(pos);
        if q.is_empty() {
            s.checks.remove(&producer);
        }
        return id;
    }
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
        let Some(pos) = q.iter().position(|id| may_take(s, id)) else {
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
pub(super) fn abort(s: &mut State, b: u64, why: &str) {
    let Some(mut batch) = s.batches.remove(&b) else {
        return;
    };
    for id in &batch.tasks {
        let Some(t) = s.tasks.remove(id) else {
            continue;
        };
        if let Some(q) = s.queues.get_mut(&t.job) {
            q.retain(|x| x != id);
        }
        if let Some(h) = t.held
            && let Some(l) = s.ledgers.get_mut(&h.worker)
        {
            l.held.remove(&h.seq);
        }
    }
    s.queues.retain(|_, q| !q.is_empty());
    let ledgers: Vec<u64> = s.ledgers.keys().copied().collect();
    for worker in ledgers {
        s.forget_ledger(worker);
    }
    if let Some(done) = batch.done.take() {
        let _ = done.send(Err(EvaluatorError(why.to_owned())));
    }
}
