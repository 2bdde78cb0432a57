//! The versioned on-disk records of the store and their conversions from and to domain types.
//!
//! Every sled value is the serde_json text of one record. Each record has an explicit `version`
//! field; [`decode`] reads it first and refuses any version other than the one this build
//! writes (a record is never guessed at), then parses the whole record with unknown fields
//! denied. The records mirror the domain types (sim-core's `MissionSpec`, `ModelParams` and
//! `ControlSoftware`, the optimizer's `Candidate` and `DesignResult`, the engine's `JobSpec`)
//! instead of embedding them, so that a change to a domain type is a compile error in the
//! conversions below, not a silent change of the on-disk format. Control software is stored as
//! its canonical text (`{"kind": "fsm", "config": "--nstates 1 ..."}`), mission ids by name.
//!
//! Reals: serde_json (built with `float_roundtrip`) reads back the exact bits it wrote. JSON has
//! no NaN or infinity (serde_json would write `null`), so non-finite values are refused when a
//! record is built ([`StoreError::Invalid`]) rather than written unreadable.

mod parts;

pub use parts::{
    CandidateBody, ControlRecord, JobSpecRecord, MissionRecord, ModelRecord, ResultRecord,
    StatusRecord,
};

use super::StoreError;
use crate::optimizer::{Candidate, Progress};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use sim_core::Evaluation;
use sim_core::simulation::Diagnostics;

/// A versioned record type.
pub trait Record: Serialize + DeserializeOwned {
    /// What the record is, for error messages.
    const KIND: &'static str;
    /// The only version this build reads and writes.
    const VERSION: u32;
}

/// Encodes a record as JSON.
pub fn encode<R: Record>(record: &R) -> Result<Vec<u8>, StoreError> {
    serde_json::to_vec(record).map_err(|e| StoreError::Invalid {
        what: R::KIND,
        detail: e.to_string(),
    })
}

/// Decodes a record, refusing any version but [`Record::VERSION`].
pub fn decode<R: Record>(bytes: &[u8]) -> Result<R, StoreError> {
    #[derive(Deserialize)]
    struct Probe {
        version: u32,
    }
    let corrupt = |e: serde_json::Error| StoreError::Corrupt {
        what: R::KIND,
        detail: e.to_string(),
    };
    let probe: Probe = serde_json::from_slice(bytes).map_err(corrupt)?;
    if probe.version != R::VERSION {
        return Err(StoreError::RecordVersion {
            what: R::KIND,
            found: probe.version,
            expected: R::VERSION,
        });
    }
    serde_json::from_slice(bytes).map_err(corrupt)
}

pub(crate) fn finite(what: &'static str, name: &str, v: f64) -> Result<f64, StoreError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(StoreError::Invalid {
            what,
            detail: format!("{name} = {v} is not finite"),
        })
    }
}

pub(crate) fn corrupt(what: &'static str, detail: impl Into<String>) -> StoreError {
    StoreError::Corrupt {
        what,
        detail: detail.into(),
    }
}

/// The store's format record (tree `meta`, key `format`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MetaRecord {
    /// Always `"arlequin-store"`.
    pub format: String,
    /// The store format version (layout of trees, keys and records).
    pub version: u32,
}

/// A job (tree `jobs`, key: job id big-endian).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobRecord {
    /// Record version.
    pub version: u32,
    /// Job id.
    pub id: u64,
    /// What was asked.
    pub spec: JobSpecRecord,
    /// Where it stands.
    pub status: StatusRecord,
    /// Creation time, milliseconds since the Unix epoch.
    pub created_ms: u64,
    /// The result, once finished.
    pub result: Option<ResultRecord>,
}

impl Record for JobRecord {
    const KIND: &'static str = "job";
    const VERSION: u32 = 1;
}

/// A candidate (tree `candidates`, key: job id then candidate id, big-endian).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateRecord {
    /// Record version.
    pub version: u32,
    /// The job that created it.
    pub job: u64,
    /// Id within the job.
    pub id: u64,
    /// Human-readable form.
    pub text: String,
    /// Canonical form.
    pub control: ControlRecord,
}

impl Record for CandidateRecord {
    const KIND: &'static str = "candidate";
    const VERSION: u32 = 1;
}

impl CandidateRecord {
    /// The record of a candidate of `job`.
    pub fn from_candidate(job: u64, c: &Candidate) -> CandidateRecord {
        CandidateRecord {
            version: Self::VERSION,
            job,
            id: c.id,
            text: c.text.clone(),
            control: ControlRecord::from_control(&c.control),
        }
    }

    /// The candidate of a record.
    pub fn to_candidate(&self) -> Result<Candidate, StoreError> {
        Ok(Candidate {
            id: self.id,
            control: self.control.to_control(Self::KIND)?,
            text: self.text.clone(),
        })
    }
}

/// An evaluation (tree `evaluations`, key: [`StoredKey`](super::StoredKey)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluationRecord {
    /// Record version.
    pub version: u32,
    /// The mission's score.
    pub score: f64,
    /// Control steps simulated.
    pub ticks: u32,
    /// Simulation model version that produced it.
    pub model_version: u32,
    /// Diagnostics: wheel commands that were not finite.
    pub non_finite_commands: u64,
    /// Provenance: the job that had it computed.
    pub job: u64,
}

impl Record for EvaluationRecord {
    const KIND: &'static str = "evaluation";
    const VERSION: u32 = 1;
}

impl EvaluationRecord {
    /// The record of an evaluation computed for `job`.
    pub fn from_evaluation(job: u64, e: &Evaluation) -> Result<EvaluationRecord, StoreError> {
        let Evaluation {
            score,
            ticks,
            model_version,
            diagnostics: Diagnostics {
                non_finite_commands,
            },
        } = *e;
        Ok(EvaluationRecord {
            version: Self::VERSION,
            score: finite(Self::KIND, "score", score)?,
            ticks,
            model_version,
            non_finite_commands,
            job,
        })
    }

    /// The evaluation of a record.
    pub fn to_evaluation(&self) -> Evaluation {
        Evaluation {
            score: self.score,
            ticks: self.ticks,
            model_version: self.model_version,
            diagnostics: Diagnostics {
                non_finite_commands: self.non_finite_commands,
            },
        }
    }
}

/// The last progress reported by a job (tree `progress`, key: job id big-endian).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ProgressRecord {
    /// Record version.
    pub version: u32,
    /// Runs used so far.
    pub budget_used: u64,
    /// Total budget.
    pub budget: u64,
    /// Current iteration.
    pub iteration: u32,
    /// Current race step.
    pub step: u32,
    /// Candidates alive.
    pub alive: u32,
    /// Best mean score so far (finite), if any.
    pub best_mean: Option<f64>,
}

impl Record for ProgressRecord {
    const KIND: &'static str = "progress";
    const VERSION: u32 = 1;
}

impl ProgressRecord {
    /// The record of a progress report (a non-finite best mean is stored as none).
    pub fn from_progress(p: &Progress) -> ProgressRecord {
        ProgressRecord {
            version: Self::VERSION,
            budget_used: p.budget_used,
            budget: p.budget,
            iteration: p.iteration,
            step: p.step,
            alive: p.alive,
            best_mean: p.best_mean.filter(|m| m.is_finite()),
        }
    }

    /// The progress of a record.
    pub fn to_progress(&self) -> Progress {
        Progress {
            budget_used: self.budget_used,
            budget: self.budget,
            iteration: self.iteration,
            step: self.step,
            alive: self.alive,
            best_mean: self.best_mean,
        }
    }
}

#[cfg(test)]
mod tests;
