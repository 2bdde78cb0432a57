//! Evaluations with their provenance: who produced each one (tree `provenance`, keyed like
//! `evaluations`), the count per producer, and the purge of one producer's evaluations.
//!
//! The provenance of a batch is written before its evaluations, each in one atomic batch, so
//! after a crash every stored evaluation written this way has its provenance; a provenance
//! whose evaluation was lost is not counted. Evaluations stored before this tree existed have
//! none and are counted apart.

use super::records::{EvaluationRecord, encode};
use super::{Store, StoreError, StoredKey};
use crate::evaluator::{LOCAL_ORIGIN, Origin};
use sim_core::Evaluation;
use std::collections::BTreeMap;

/// The evaluations of a store by producer.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct WorkerEvaluations {
    /// Producer name (a worker's name, or `local`) -> number of stored evaluations.
    pub workers: BTreeMap<String, u64>,
    /// Stored evaluations with no provenance (written before provenance was recorded).
    pub without_provenance: u64,
}

/// What a purge removed.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Purged {
    /// The producer whose evaluations were removed.
    pub worker: String,
    /// Evaluations removed.
    pub evaluations: u64,
}

impl Store {
    /// Records evaluations computed in this process for job `job` (provenance `local`).
    pub fn put_evaluations(
        &self,
        job: u64,
        evaluations: &[(StoredKey, Evaluation)],
    ) -> Result<(), StoreError> {
        self.put_named(job, evaluations.iter().map(|(k, e)| (k, e, LOCAL_ORIGIN)))
    }

    /// Records evaluations computed for job `job` with who produced each one.
    pub fn put_attributed(
        &self,
        job: u64,
        evaluations: &[(StoredKey, Evaluation, Origin)],
    ) -> Result<(), StoreError> {
        self.put_named(job, evaluations.iter().map(|(k, e, o)| (k, e, o.name())))
    }

    fn put_named<'a>(
        &self,
        job: u64,
        evaluations: impl Iterator<Item = (&'a StoredKey, &'a Evaluation, &'a str)>,
    ) -> Result<(), StoreError> {
        let mut names = sled::Batch::default();
        let mut batch = sled::Batch::default();
        for (key, e, name) in evaluations {
            names.insert(key.as_bytes(), name.as_bytes());
            let record = encode(&EvaluationRecord::from_evaluation(job, e)?)?;
            batch.insert(key.as_bytes(), record);
        }
        self.provenance.apply_batch(names)?;
        Ok(self.evaluations.apply_batch(batch)?)
    }

    /// Who produced the stored evaluation of `key`, if it is recorded.
    pub fn provenance(&self, key: &StoredKey) -> Result<Option<String>, StoreError> {
        Ok(self
            .provenance
            .get(key.as_bytes())?
            .map(|v| String::from_utf8_lossy(&v).into_owned()))
    }

    /// The stored evaluations counted by producer (a full scan).
    pub fn workers(&self) -> Result<WorkerEvaluations, StoreError> {
        let mut workers = BTreeMap::new();
        let mut attributed = 0;
        for kv in self.provenance.iter() {
            let (key, name) = kv?;
            if self.evaluations.contains_key(&key)? {
                *workers
                    .entry(String::from_utf8_lossy(&name).into_owned())
                    .or_insert(0) += 1;
                attributed += 1;
            }
        }
        let total = self.evaluations.len() as u64;
        Ok(WorkerEvaluations {
            workers,
            without_provenance: total.saturating_sub(attributed),
        })
    }

    /// Removes every evaluation produced by `worker`, and their provenance, then flushes; a job
    /// resumed afterwards evaluates those keys again.
    pub fn purge_worker(&self, worker: &str) -> Result<Purged, StoreError> {
        let mut keys = Vec::new();
        for kv in self.provenance.iter() {
            let (key, name) = kv?;
            if name.as_ref() == worker.as_bytes() {
                keys.push(key);
            }
        }
        let mut removed = 0;
        let mut evaluations = sled::Batch::default();
        let mut names = sled::Batch::default();
        for key in &keys {
            if self.evaluations.contains_key(key)? {
                removed += 1;
            }
            evaluations.remove(key.as_ref());
            names.remove(key.as_ref());
        }
        // Evaluations first: a crash in between leaves provenance without evaluations, which is
        // not counted, and a second purge removes it.
        self.evaluations.apply_batch(evaluations)?;
        self.provenance.apply_batch(names)?;
        self.flush()?;
        Ok(Purged {
            worker: worker.to_owned(),
            evaluations: removed,
        })
    }
}
