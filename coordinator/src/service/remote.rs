//! The evaluator of one job of the service: its batches go to the workers through the
//! dispatcher.

use super::dispatch::Dispatcher;
use crate::evaluator::{Evaluator, EvaluatorError, ResultSender};
use sim_core::EvalKey;
use std::future::Future;
use std::sync::Arc;

/// The evaluator of one job of the service: its batches go to the workers.
#[derive(Debug, Clone)]
pub struct RemoteEvaluator {
    dispatcher: Arc<Dispatcher>,
    job: u64,
}

impl RemoteEvaluator {
    /// The evaluator of job `job`.
    pub fn new(dispatcher: Arc<Dispatcher>, job: u64) -> RemoteEvaluator {
        RemoteEvaluator { dispatcher, job }
    }
}

impl Evaluator for RemoteEvaluator {
    fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> impl Future<Output = Result<(), EvaluatorError>> + Send {
        let done = self.dispatcher.submit(self.job, keys, results);
        async move {
            done.await
                .unwrap_or_else(|_| Err(EvaluatorError("the dispatcher stopped".to_owned())))
        }
    }
}
