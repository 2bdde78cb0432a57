//! The store: one sled 0.34 directory holding every job, candidate, evaluation and progress
//! report.
//!
//! # Layout
//! Trees: `meta` (key `format`: the [`FORMAT_VERSION`] of the whole layout), `jobs` (job id
//! big-endian -> [`records::JobRecord`]), `candidates` (job id ++ candidate id, big-endian ->
//! [`records::CandidateRecord`]), `evaluations` ([`StoredKey`], the canonical evaluation key ->
//! [`records::EvaluationRecord`]), `provenance` ([`StoredKey`] -> the name of who produced the
//! evaluation: a worker's name from its hello, or `local`; see [`Store::workers`]) and `progress`
//! (job id -> [`records::ProgressRecord`]). Values are versioned JSON records (see [`records`]);
//! keys are described in [`keys`]. A store written before `provenance` existed simply has no
//! provenance for its older evaluations.
//!
//! # Durability and ownership
//! Writes are in memory until a flush ([`Store::flush`], [`Store::flush_async`]; sled also
//! flushes in the background every 500 ms). A flush covers every tree. After a process crash
//! sled recovers a prefix of the writes that includes everything flushed, each `apply_batch`
//! atomically; a lost, unflushed evaluation is simply computed again.
//!
//! One `Store` owns its directory. [`Store::open`] takes an exclusive `flock` on
//! `DIR/arlequin.lock` before opening sled (which takes its own on `DIR/db`); a second opener,
//! in another process or in this one (flock locks belong to an open file, so a second open in
//! the same process conflicts too), gets [`StoreError::InUse`]. Dropping the `Store` releases
//! both locks at once.

mod error;
pub mod keys;
mod model;
mod provenance;
pub mod records;

pub use error::StoreError;
pub use keys::StoredKey;
pub use model::META_MODEL_KEY;
pub use provenance::{Purged, WorkerEvaluations};

#[cfg(test)]
mod tests;

use crate::engine::JobSpec;
use crate::optimizer::{Candidate, DesignResult, Progress};
use records::{
    CandidateRecord, EvaluationRecord, JobRecord, JobSpecRecord, MetaRecord, ProgressRecord,
    Record, ResultRecord, StatusRecord, decode, encode,
};
use sim_core::Evaluation;
use std::fs::{self, File, TryLockError};
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

/// Version of the store layout (trees, keys, record versions). A store written with another
/// version is refused.
pub const FORMAT_VERSION: u32 = 1;
/// The `format` field of the meta record.
pub const FORMAT_NAME: &str = "arlequin-store";
/// sled's page cache size (its default, 1 GiB, is too much for a container).
pub const CACHE_CAPACITY: u64 = 64 << 20;
/// The lock file inside the store directory.
pub const LOCK_FILE: &str = "arlequin.lock";
/// Key of the format record in tree `meta`.
pub const META_FORMAT_KEY: &[u8] = b"format";

/// Where a job stands.
#[derive(Debug, Clone, PartialEq)]
pub enum JobStatus {
    /// Running, or interrupted by a crash or shutdown (resumable).
    Running,
    /// Finished; the job has a result.
    Finished,
    /// Failed with this message.
    Failed(String),
    /// Cancelled on request (resumable).
    Cancelled,
}

/// A job as stored.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// Its id (1, 2, ... in creation order).
    pub id: u64,
    /// What was asked.
    pub spec: JobSpec,
    /// Where it stands.
    pub status: JobStatus,
    /// Creation time, milliseconds since the Unix epoch.
    pub created_ms: u64,
    /// The result, once finished.
    pub result: Option<DesignResult>,
}

/// The sled store of jobs, candidates, evaluations and progress.
pub struct Store {
    path: PathBuf,
    jobs: sled::Tree,
    candidates: sled::Tree,
    evaluations: sled::Tree,
    provenance: sled::Tree,
    progress: sled::Tree,
    db: sled::Db,
    // Declared last: released after sled has closed.
    _lock: File,
}

impl std::fmt::Debug for Store {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Store").field("path", &self.path).finish()
    }
}

impl Store {
    /// Creates the store in `dir`, or opens it. Refuses a store of another format version, a
    /// directory held by another `Store`, and a directory that cannot be written.
    pub fn open(dir: impl AsRef<Path>) -> Result<Store, StoreError> {
        let path = dir.as_ref().to_path_buf();
        let open_err = |source| StoreError::Open {
            path: path.clone(),
            source,
        };
        fs::create_dir_all(&path).map_err(open_err)?;
        let lock = fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .read(true)
            .write(true)
            .open(path.join(LOCK_FILE))
            .map_err(open_err)?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => return Err(StoreError::InUse { path }),
            Err(TryLockError::Error(e)) => return Err(open_err(e)),
        }
        // We hold the owner lock, so a sled lock still held can only be a handle of this process
        // that was just dropped (sled's flusher lets go a moment later): wait for it briefly.
        let mut attempt = 0;
        let opened = loop {
            let result = sled::Config::new()
                .path(&path)
                .cache_capacity(CACHE_CAPACITY)
                .open();
            match &result {
                Err(sled::Error::Io(io))
                    if io.to_string().contains("could not acquire lock") && attempt < 200 =>
                {
                    attempt += 1;
                    std::thread::sleep(std::time::Duration::from_millis(10));
                }
                _ => break result,
            }
        };
        let db = opened.map_err(|e| match e {
            // sled's own lock (a process that bypassed ours): its only signal is the text.
            sled::Error::Io(io) if io.to_string().contains("could not acquire lock") => {
                StoreError::InUse { path: path.clone() }
            }
            sled::Error::Io(io) => open_err(io),
            e => StoreError::Sled(e),
        })?;
        let meta = db.open_tree("meta")?;
        let store = Store {
            jobs: db.open_tree("jobs")?,
            candidates: db.open_tree("candidates")?,
            evaluations: db.open_tree("evaluations")?,
            provenance: db.open_tree("provenance")?,
            progress: db.open_tree("progress")?,
            db,
            path,
            _lock: lock,
        };
        store.check_format(&meta)?;
        model::check_model_version(&store.path, &meta, &store.jobs)?;
        store.flush()?;
        Ok(store)
    }

    fn check_format(&self, meta: &sled::Tree) -> Result<(), StoreError> {
        let bad = |detail: String| StoreError::BadFormat {
            path: self.path.clone(),
            detail,
        };
        match meta.get(META_FORMAT_KEY)? {
            Some(bytes) => {
                #[derive(serde::Deserialize)]
                struct Probe {
                    format: Option<String>,
                    version: u32,
                }
                let probe: Probe = serde_json::from_slice(&bytes)
                    .map_err(|e| bad(format!("`{}`: {e}", String::from_utf8_lossy(&bytes))))?;
                if probe.version != FORMAT_VERSION {
                    return Err(StoreError::FormatVersion {
                        path: self.path.clone(),
                        found: probe.version,
                        expected: FORMAT_VERSION,
                    });
                }
                if probe.format.as_deref() != Some(FORMAT_NAME) {
                    return Err(bad(format!("format {:?}", probe.format)));
                }
                Ok(())
            }
            None => {
                let trees = [
                    &self.jobs,
                    &self.candidates,
                    &self.evaluations,
                    &self.progress,
                ];
                if trees.iter().any(|t| !t.is_empty()) {
                    return Err(bad("the store has data but no format record".into()));
                }
                let record = MetaRecord {
                    format: FORMAT_NAME.to_owned(),
                    version: FORMAT_VERSION,
                };
                let bytes = serde_json::to_vec(&record).map_err(|e| bad(e.to_string()))?;
                meta.insert(META_FORMAT_KEY, bytes)?;
                self.flush()
            }
        }
    }

    /// The store directory.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Records a new job (status [`JobStatus::Running`]) and returns its id.
    pub fn create_job(&self, spec: &JobSpec) -> Result<u64, StoreError> {
        let created_ms = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| u64::try_from(d.as_millis()).unwrap_or(u64::MAX));
        let spec = JobSpecRecord::from_spec(spec)?;
        loop {
            let id = match self.jobs.last()? {
                Some((k, _)) => keys::read_id(&k).map_or(1, |last| last + 1),
                None => 1,
            };
            let record = JobRecord {
                version: JobRecord::VERSION,
                id,
                spec: spec.clone(),
                status: StatusRecord::Running,
                created_ms,
                result: None,
            };
            let key = keys::job_key(id);
            let swapped = self
                .jobs
                .compare_and_swap(key, None::<&[u8]>, Some(encode(&record)?))?;
            if swapped.is_ok() {
                return Ok(id);
            }
        }
    }

    /// The job `id`, if it exists.
    pub fn job(&self, id: u64) -> Result<Option<Job>, StoreError> {
        self.jobs
            .get(keys::job_key(id))?
            .map(|bytes| job_of(&decode(&bytes)?))
            .transpose()
    }

    /// Every job, in id order.
    pub fn jobs(&self) -> Result<Vec<Job>, StoreError> {
        self.jobs
            .iter()
            .map(|kv| job_of(&decode(&kv?.1)?))
            .collect()
    }

    /// Sets the status of job `id`.
    pub fn set_status(&self, id: u64, status: &JobStatus) -> Result<(), StoreError> {
        let status = match status {
            JobStatus::Running => StatusRecord::Running,
            JobStatus::Finished => StatusRecord::Finished,
            JobStatus::Failed(message) => StatusRecord::Failed {
                message: message.clone(),
            },
            JobStatus::Cancelled => StatusRecord::Cancelled,
        };
        self.update_job(id, |r| r.status = status.clone())
    }

    /// Records the result of job `id` and marks it finished, in one write.
    pub fn finish_job(&self, id: u64, result: &DesignResult) -> Result<(), StoreError> {
        let result = ResultRecord::from_result(result)?;
        self.update_job(id, |r| {
            r.status = StatusRecord::Finished;
            r.result = Some(result.clone());
        })
    }

    fn update_job(&self, id: u64, change: impl Fn(&mut JobRecord)) -> Result<(), StoreError> {
        let key = keys::job_key(id);
        loop {
            let old = self.jobs.get(key)?.ok_or(StoreError::JobNotFound(id))?;
            let mut record: JobRecord = decode(&old)?;
            change(&mut record);
            let swapped = self
                .jobs
                .compare_and_swap(key, Some(old), Some(encode(&record)?))?;
            if swapped.is_ok() {
                return Ok(());
            }
        }
    }

    /// Records the candidates of job `job` (one batch) and returns how many were new. A
    /// candidate already stored must be identical (replay), otherwise
    /// [`StoreError::CandidateConflict`].
    pub fn put_candidates(&self, job: u64, candidates: &[Candidate]) -> Result<usize, StoreError> {
        let mut batch = sled::Batch::default();
        let mut new = 0;
        for c in candidates {
            let key = keys::candidate_key(job, c.id);
            let record = CandidateRecord::from_candidate(job, c);
            match self.candidates.get(key)? {
                Some(old) if decode::<CandidateRecord>(&old)? == record => {}
                Some(_) => return Err(StoreError::CandidateConflict { job, id: c.id }),
                None => {
                    batch.insert(&key, encode(&record)?);
                    new += 1;
                }
            }
        }
        self.candidates.apply_batch(batch)?;
        Ok(new)
    }

    /// The candidates of job `job`, in id order.
    pub fn candidates(&self, job: u64) -> Result<Vec<Candidate>, StoreError> {
        self.candidates
            .scan_prefix(keys::job_key(job))
            .map(|kv| decode::<CandidateRecord>(&kv?.1)?.to_candidate())
            .collect()
    }

    /// The stored evaluation of `key`, if any.
    pub fn evaluation(&self, key: &StoredKey) -> Result<Option<Evaluation>, StoreError> {
        self.evaluations
            .get(key.as_bytes())?
            .map(|bytes| Ok(decode::<EvaluationRecord>(&bytes)?.to_evaluation()))
            .transpose()
    }

    /// Number of stored evaluations (a full scan; for tests and statistics).
    pub fn evaluation_count(&self) -> usize {
        self.evaluations.len()
    }

    /// Records the last progress report of job `job`.
    pub fn put_progress(&self, job: u64, progress: &Progress) -> Result<(), StoreError> {
        let record = ProgressRecord::from_progress(progress);
        self.progress.insert(keys::job_key(job), encode(&record)?)?;
        Ok(())
    }

    /// The last progress report of job `job`, if any.
    pub fn progress(&self, job: u64) -> Result<Option<Progress>, StoreError> {
        self.progress
            .get(keys::job_key(job))?
            .map(|bytes| Ok(decode::<ProgressRecord>(&bytes)?.to_progress()))
            .transpose()
    }

    /// Makes every previous write durable (against a process crash), blocking.
    pub fn flush(&self) -> Result<(), StoreError> {
        self.db.flush()?;
        Ok(())
    }

    /// [`Store::flush`] on sled's own thread pool, for async callers.
    pub async fn flush_async(&self) -> Result<(), StoreError> {
        self.db.flush_async().await?;
        Ok(())
    }
}

fn job_of(r: &JobRecord) -> Result<Job, StoreError> {
    Ok(Job {
        id: r.id,
        spec: r.spec.to_spec()?,
        status: match &r.status {
            StatusRecord::Running => JobStatus::Running,
            StatusRecord::Finished => JobStatus::Finished,
            StatusRecord::Failed { message } => JobStatus::Failed(message.clone()),
            StatusRecord::Cancelled => JobStatus::Cancelled,
        },
        created_ms: r.created_ms,
        result: r.result.as_ref().map(ResultRecord::to_result).transpose()?,
    })
}
