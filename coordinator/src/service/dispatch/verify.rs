//! Verification by re-execution: which results are re-run ([`Sampling`]), the holding of a
//! worker's results until one of its later results is verified, and what a mismatch does.
//!
//! With a verification fraction F > 0, every result a worker gives that passes the checks of
//! [`super::super::faults`] is held, not delivered. Its `n`-th result (from 1) is re-executed
//! when [`Sampling::samples`]`(n)`, on a connected worker that did not produce it, else by the
//! coordinator itself. When the two agree bit for bit (score bits, steps, model version,
//! diagnostics), every result of that worker up to the `n`-th is released to its job. When they
//! differ, a local evaluation decides who lied (the producer, the verifier or both); a liar is
//! quarantined at once and every result it holds (all it gave since its last verified one) is
//! re-queued for another worker. When a batch lacks only held results, the latest held result
//! of each of their workers is re-executed at once, so a batch never waits for a sample that
//! will not come.

use super::Dispatcher;
use super::state::{Check, State, TaskEntry};
use crate::evaluator::Origin;
use sim_core::{EvalKey, Evaluation};
use std::sync::Arc;
use tokio::time::Instant;

/// The deterministic rule choosing the results re-executed: a worker's first result, then
/// every `P`-th one, with `P = ceil(1 / F)` for a fraction `F` in (0, 1] (`F >= 1`: every
/// result; `F <= 0` or NaN: none). Any `P` consecutive results of a worker hold one sampled
/// result, so a worker that lies on every result from its `m`-th on is found by the
/// re-execution of a result of rank at most `m + P - 1` (at most `P` of its results after its
/// first lie), and none of its lies is delivered meanwhile: they are held.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sampling {
    period: Option<u64>,
}

impl Sampling {
    /// The rule for fraction `fraction`.
    pub fn new(fraction: f64) -> Sampling {
        let period = if fraction.is_nan() || fraction <= 0.0 {
            None
        } else if fraction >= 1.0 {
            Some(1)
        } else {
            // `as` saturates: a tiny fraction gives a huge period, never zero.
            Some(((1.0 / fraction).ceil() as u64).max(1))
        };
        Sampling { period }
    }

    /// `P`, or `None` when verification is off.
    pub fn period(self) -> Option<u64> {
        self.period
    }

    /// Whether a worker's `n`-th accepted result (from 1) is re-executed.
    pub fn samples(self, n: u64) -> bool {
        self.period
            .is_some_and(|p| n >= 1 && (n - 1).is_multiple_of(p))
    }
}

/// Bit-for-bit equality of two evaluations in everything a result carries.
pub fn identical(a: &Evaluation, b: &Evaluation) -> bool {
    a.score.to_bits() == b.score.to_bits()
        && a.ticks == b.ticks
        && a.model_version == b.model_version
        && a.diagnostics == b.diagnostics
}

/// A short name of a key for messages: mission, seed and the control software (truncated).
fn describe(key: &EvalKey) -> String {
    let text = crate::store::StoredKey::new(key)
        .map(|k| k.as_str().to_owned())
        .unwrap_or_default();
    let control = text.split_once(" control=").map_or("", |(_, c)| c);
    let shown: String = control.chars().take(80).collect();
    let more = if shown.len() < control.len() {
        "…"
    } else {
        ""
    };
    format!(
        "{} seed {} `{shown}{more}`",
        key.mission.id.name(),
        key.seed
    )
}

impl Dispatcher {
    /// Holds the accepted result `evaluation` of `worker` for task `id`.
    pub(super) fn hold(self: &Arc<Self>, s: &mut State, worker: u64, id: u64, e: Evaluation) {
        let Some(ledger) = s.ledgers.get_mut(&worker) else {
            // No account (found lying meanwhile): the task goes to another worker.
            if let Some(t) = s.tasks.get_mut(&id) {
                t.lease = None;
            }
            s.requeue_front(id);
            return;
        };
        ledger.accepted += 1;
        let seq = ledger.accepted;
        ledger.held.insert(seq, id);
        let task = s.tasks.get_mut(&id).expect("present");
        task.lease = None;
        task.held = Some(super::state::Held {
            worker,
            seq,
            evaluation: e,
        });
        let batch = task.batch;
        if let Some(b) = s.batches.get_mut(&batch) {
            b.held += 1;
            let max = b.held_max.entry(worker).or_insert(seq);
            *max = (*max).max(seq);
        }
        if self.sampling.samples(seq) {
            self.start_check(s, worker, seq);
        }
        self.unblock(s, batch);
    }

    /// Starts the re-execution of the held result `seq` of `worker`.
    fn start_check(self: &Arc<Self>, s: &mut State, worker: u64, seq: u64) {
        let Some(ledger) = s.ledgers.get_mut(&worker) else {
            return;
        };
        let Some(&of) = ledger.held.get(&seq) else {
            return;
        };
        if !ledger.checking.insert(seq) {
            return;
        }
        let t = &s.tasks[&of];
        let claimed = t.held.as_ref().expect("a held task").evaluation;
        let entry = TaskEntry {
            job: t.job,
            batch: t.batch,
            index: t.index,
            key: t.key.clone(),
            sim_key: t.sim_key.clone(),
            refused_by: vec![worker],
            lease: None,
            held: None,
            check: Some(Check {
                worker,
                seq,
                claimed,
                verifier: None,
            }),
        };
        s.next_task += 1;
        let id = s.next_task;
        s.tasks.insert(id, entry);
        s.stats.verifications += 1;
        tracing::debug!(worker, result = seq, task = id, "re-executing a result");
        if s.someone_may_take(id) {
            s.checks.entry(worker).or_default().push_back(id);
        } else {
            self.settle_locally(s, id);
        }
    }

    /// When every result batch `b` lacks is held, re-executes the latest held result of each
    /// of their workers that has no re-execution covering them yet.
    pub(super) fn unblock(self: &Arc<Self>, s: &mut State, b: u64) {
        let Some(batch) = s.batches.get(&b) else {
            return;
        };
        if batch.held == 0 || batch.held < batch.remaining {
            return;
        }
        let needed: Vec<(u64, u64)> = batch.held_max.iter().map(|(w, s)| (*w, *s)).collect();
        for (worker, seq) in needed {
            let Some(l) = s.ledgers.get(&worker) else {
                continue;
            };
            // Covered by a re-execution in progress, or nothing of it held up to `seq` (so
            // nothing for this batch: `seq` bounds its ranks here).
            if l.checking.range(seq..).next().is_some() || l.held.range(..=seq).next().is_none() {
                continue;
            }
            let Some(&latest) = l.held.keys().next_back() else {
                continue;
            };
            s.stats.forced += 1;
            self.start_check(s, worker, latest);
        }
    }

    /// A worker's answer to re-execution `id`, already past the result checks.
    pub(super) fn checked(self: &Arc<Self>, s: &mut State, verifier: u64, id: u64, e: Evaluation) {
        let task = s.tasks.get_mut(&id).expect("present");
        let check = task.check.as_mut().expect("a re-execution");
        if identical(&check.claimed, &e) {
            let (worker, seq) = (check.worker, check.seq);
            s.tasks.remove(&id);
            self.passed(s, worker, seq);
            return;
        }
        // Two workers disagree: the coordinator's own evaluation says which one lied.
        check.verifier = Some((verifier, e));
        task.lease = None;
        self.settle_locally(s, id);
    }

    /// The coordinator's own evaluation of re-execution `task`: whoever differs from it lied.
    pub(super) fn settled_check(
        self: &Arc<Self>,
        s: &mut State,
        task: TaskEntry,
        truth: Result<Evaluation, sim_core::EvalError>,
    ) {
        let check = task.check.as_ref().expect("a re-execution");
        let agrees = |e: &Evaluation| truth.as_ref().is_ok_and(|t| identical(t, e));
        if let Some((verifier, answer)) = &check.verifier
            && !agrees(answer)
        {
            self.mismatch(s, *verifier, &task.sim_key, None);
        }
        if agrees(&check.claimed) {
            self.passed(s, check.worker, check.seq);
        } else {
            self.mismatch(s, check.worker, &task.sim_key, Some(check.seq));
        }
    }

    /// Result `seq` of `worker` is verified: its results up to it go to their jobs.
    fn passed(self: &Arc<Self>, s: &mut State, worker: u64, seq: u64) {
        let Some(ledger) = s.ledgers.get_mut(&worker) else {
            return; // found lying meanwhile: its results were re-queued
        };
        if !ledger.checking.remove(&seq) {
            return;
        }
        s.stats.verified += 1;
        let later = ledger.held.split_off(&(seq + 1));
        let released = std::mem::replace(&mut ledger.held, later);
        let origin = Origin::Worker(ledger.name.clone());
        tracing::debug!(worker, result = seq, released = released.len(), "verified");
        for id in released.into_values() {
            let Some(mut task) = s.tasks.remove(&id) else {
                continue;
            };
            let held = task.held.take().expect("a held task");
            if let Some(b) = s.batches.get_mut(&task.batch) {
                b.held -= 1;
            }
            self.deliver(s, task, Ok(held.evaluation), origin.clone());
        }
        s.forget_ledger(worker);
    }

    /// `worker` gave a result (its `rank`-th, or a verifier's answer) that differs from its
    /// re-execution: quarantined, and every result it holds is evaluated again elsewhere.
    fn mismatch(self: &Arc<Self>, s: &mut State, worker: u64, key: &EvalKey, rank: Option<u64>) {
        let Some(ledger) = s.ledgers.remove(&worker) else {
            return; // already found lying
        };
        s.stats.mismatches += 1;
        s.stats.quarantined += 1;
        let why = match rank {
            Some(n) => format!(
                "result of key {} differs from its re-execution (its result {n})",
                describe(key)
            ),
            None => format!(
                "its re-execution of key {} differs from the coordinator's evaluation",
                describe(key)
            ),
        };
        let until = Instant::now() + self.config.quarantine_for;
        s.quarantine.add(&ledger.name, until, why.clone());
        let discarded = ledger.held.len();
        tracing::warn!(worker, name = %ledger.name, discarded, "{why}");
        self.drop_worker(s, worker, &format!("quarantined: {why}"));
        for id in ledger.held.into_values().rev() {
            let Some(t) = s.tasks.get_mut(&id) else {
                continue;
            };
            t.held = None;
            t.refused_by.push(worker);
            if let Some(b) = s.batches.get_mut(&t.batch) {
                b.held -= 1;
            }
            s.stats.requeued += 1;
            if s.someone_may_take(id) {
                s.requeue_front(id);
            } else {
                self.settle_locally(s, id);
            }
        }
    }

    /// Re-executions that no connected worker may take are evaluated here.
    pub(super) fn rescue_checks(self: &Arc<Self>, s: &mut State) {
        let stranded: Vec<u64> = s
            .checks
            .values()
            .flatten()
            .copied()
            .filter(|id| !s.someone_may_take(*id))
            .collect();
        for id in stranded {
            for q in s.checks.values_mut() {
                q.retain(|x| *x != id);
            }
            self.settle_locally(s, id);
        }
        s.checks.retain(|_, q| !q.is_empty());
    }
}
