//! Evaluators: where the simulations of a batch of evaluation keys run.
//!
//! The engine hands an [`Evaluator`] the keys it could not answer from the store and records
//! each result as it arrives, so a long batch is made durable progressively. Two
//! implementations fit this interface: [`LocalEvaluator`] (rayon in this process, for
//! `arlequin design`) and a remote one (gRPC workers, for `arlequin serve`); the engine does
//! not know which it drives.

pub mod local;
pub mod trivial;

pub use local::LocalEvaluator;

use sim_core::{EvalError, EvalKey, Evaluation};
use std::future::Future;
use tokio::sync::mpsc::UnboundedSender;

/// One result: the index of its key in the batch, the evaluation, and who produced it.
pub type EvalResult = (usize, Result<Evaluation, EvalError>, Origin);

/// The provenance name of the evaluations made in this process.
pub const LOCAL_ORIGIN: &str = "local";

/// Who produced an evaluation; the store records it as the evaluation's provenance.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Origin {
    /// This process: the embedded engine, or a coordinator evaluating a key itself.
    Local,
    /// A worker of the service, by the name from its hello.
    Worker(String),
}

impl Origin {
    /// The name recorded in the store: [`LOCAL_ORIGIN`], or the worker's name.
    pub fn name(&self) -> &str {
        match self {
            Origin::Local => LOCAL_ORIGIN,
            Origin::Worker(name) => name,
        }
    }
}

/// Where an evaluator sends its results.
pub type ResultSender = UnboundedSender<EvalResult>;

/// The evaluator could not finish a batch (it was shut down, lost its workers, a simulation
/// panicked). Unlike an [`EvalError`], this says nothing about the keys: the batch may be
/// retried, and the job resumed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("evaluator failed: {0}")]
pub struct EvaluatorError(pub String);

/// Runs batches of evaluations.
pub trait Evaluator {
    /// Evaluates every key of `keys`, sending each result on `results` as soon as it is known,
    /// tagged with the key's index in `keys`.
    ///
    /// Contract: on `Ok(())` every index has been sent at least once (duplicates are allowed
    /// and ignored: evaluations are pure); the future completes only when the batch is done,
    /// and drops `results`. If the receiving side closes (`results.is_closed()`), the evaluator
    /// may skip the remaining keys and return `Ok(())`. An `Err` means the batch was not
    /// finished; the results already sent stay valid.
    fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> impl Future<Output = Result<(), EvaluatorError>> + Send;
}
