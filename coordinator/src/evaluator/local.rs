//! The in-process evaluator: `sim_core::evaluate` on a dedicated rayon pool, never on the
//! async executor's threads.

use super::{Evaluator, EvaluatorError, Origin, ResultSender};
use rayon::prelude::*;
use sim_core::EvalKey;
use std::future::Future;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;

/// Evaluates batches on a rayon pool of its own.
#[derive(Debug, Clone)]
pub struct LocalEvaluator {
    pool: Arc<rayon::ThreadPool>,
}

impl LocalEvaluator {
    /// A pool of `threads` threads (0: one per available core).
    pub fn new(threads: usize) -> Result<LocalEvaluator, EvaluatorError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("arlequin-eval-{i}"))
            .build()
            .map_err(|e| EvaluatorError(format!("cannot start the evaluation threads: {e}")))?;
        Ok(LocalEvaluator {
            pool: Arc::new(pool),
        })
    }

    /// Number of threads of the pool.
    pub fn threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl Evaluator for LocalEvaluator {
    fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> impl Future<Output = Result<(), EvaluatorError>> + Send {
        let pool = Arc::clone(&self.pool);
        async move {
            let (done_tx, done_rx) = tokio::sync::oneshot::channel();
            pool.spawn(move || {
                let outcome = catch_unwind(AssertUnwindSafe(|| {
                    keys.into_par_iter()
                        .with_max_len(1) // one simulation per rayon task: even load
                        .enumerate()
                        .for_each_with(results, |tx, (i, key)| {
                            if !tx.is_closed() {
                                // A send fails only if the engine stopped listening.
                                let _ = tx.send((i, sim_core::evaluate(&key), Origin::Local));
                            }
                        });
                }));
                let _ = done_tx.send(outcome.map_err(|panic| {
                    panic
                        .downcast_ref::<&str>()
                        .map(|s| (*s).to_owned())
                        .or_else(|| panic.downcast_ref::<String>().cloned())
                        .unwrap_or_else(|| "unknown panic".to_owned())
                }));
            });
            match done_rx.await {
                Ok(Ok(())) => Ok(()),
                Ok(Err(message)) => {
                    Err(EvaluatorError(format!("a simulation panicked: {message}")))
                }
                Err(_) => Err(EvaluatorError("the evaluation pool stopped".to_owned())),
            }
        }
    }
}
