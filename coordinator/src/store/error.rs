//! The errors of the store; each message names the store, record or job concerned.

use std::path::PathBuf;

/// Why a store operation failed.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The directory cannot be created, opened or written.
    #[error("cannot open store {}: {source}", path.display())]
    Open {
        /// The store directory.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Another `Store` holds the directory.
    #[error("store {} is in use by another process", path.display())]
    InUse {
        /// The store directory.
        path: PathBuf,
    },
    /// The store was written with another layout version.
    #[error(
        "store {} has format version {found}, but this build of arlequin reads format \
         version {expected} only; use a matching arlequin or another directory", path.display()
    )]
    FormatVersion {
        /// The store directory.
        path: PathBuf,
        /// The version on disk.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// The store's jobs were designed with another simulation model.
    #[error(
        "store {} holds designs made with simulation model version {found}, but this build of \
         arlequin simulates model version {expected}; its designs would not be this model's: use \
         another directory (or the arlequin that made them)", path.display()
    )]
    ModelVersion {
        /// The store directory.
        path: PathBuf,
        /// The model version of the store's jobs.
        found: u32,
        /// The model version of this build.
        expected: u32,
    },
    /// The format record is missing from a non-empty store, or unreadable.
    #[error("store {} has no readable format record ({detail}); refusing to use it", path.display())]
    BadFormat {
        /// The store directory.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
    /// A record has a version this build does not read.
    #[error("{what} record has version {found}, but this build reads version {expected} only")]
    RecordVersion {
        /// Record kind.
        what: &'static str,
        /// The version on disk.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// A record cannot be parsed.
    #[error("corrupt {what} record: {detail}")]
    Corrupt {
        /// Record kind.
        what: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// A value cannot be stored (a non-finite real).
    #[error("cannot store {what} record: {detail}")]
    Invalid {
        /// Record kind.
        what: &'static str,
        /// What is wrong.
        detail: String,
    },
    /// No such job.
    #[error("job {0} not found")]
    JobNotFound(u64),
    /// A candidate id was stored before with different contents.
    #[error(
        "candidate {id} of job {job} differs from the stored one (the optimizer is not \
         deterministic, or the job spec changed)"
    )]
    CandidateConflict {
        /// The job.
        job: u64,
        /// The candidate id.
        id: u64,
    },
    /// sled failed.
    #[error("store error: {0}")]
    Sled(#[from] sled::Error),
}
