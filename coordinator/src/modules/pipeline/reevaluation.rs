//! The re-evaluation of a pipeline design's result on the plan's fresh seeds, read from the
//! store where it is there and simulated (then recorded) where it is not.

use super::ModulePlan;
use crate::engine::{EngineError, JobSpec};
use crate::evaluator::{Evaluator, EvaluatorError};
use crate::seeds::{self, Purpose};
use crate::store::{Store, StoredKey};
use sim_core::{ControlSoftware, EvalKey};

/// The mean score of `control` over the plan's fresh seeds (a stream no design uses), from the
/// store where possible; new evaluations are recorded and flushed.
pub(super) async fn reevaluate<E: Evaluator>(
    plan: &ModulePlan,
    spec: &JobSpec,
    control: &ControlSoftware,
    store: &Store,
    evaluator: &E,
) -> Result<f64, EngineError> {
    let keys: Vec<EvalKey> = (0..plan.reevaluations)
        .map(|i| EvalKey {
            control: control.clone(),
            mission: spec.mission,
            model: spec.model,
            seed: seeds::run_seed(Purpose::ModuleReevaluation, spec.seed, u64::from(i)),
        })
        .collect();
    let mut scores = vec![None; keys.len()];
    let mut missing = Vec::new();
    let mut stored_keys = Vec::new();
    for (i, key) in keys.iter().enumerate() {
        let stored = StoredKey::new(key).map_err(EngineError::InvalidSpec)?;
        match store.evaluation(&stored)? {
            Some(e) => scores[i] = Some(e.score),
            None => {
                missing.push(i);
                stored_keys.push(stored);
            }
        }
    }
    if !missing.is_empty() {
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel();
        let batch: Vec<EvalKey> = missing.iter().map(|&i| keys[i].clone()).collect();
        let evaluating = evaluator.evaluate(batch, tx);
        let collecting = async {
            let mut got = Vec::new();
            while let Some((j, result, _)) = rx.recv().await {
                got.push((j, result));
            }
            got
        };
        let (outcome, got) = tokio::join!(evaluating, collecting);
        outcome?;
        let mut records = Vec::new();
        for (j, result) in got {
            let e = result.map_err(|e| EngineError::InvalidTask {
                candidate: 0,
                seed: keys[missing[j]].seed,
                message: format!("re-evaluation failed: {e}"),
            })?;
            if !e.score.is_finite() || e.model_version != sim_core::MODEL_VERSION {
                return Err(EngineError::InvalidTask {
                    candidate: 0,
                    seed: keys[missing[j]].seed,
                    message: format!(
                        "re-evaluation gave score {} of model version {}",
                        e.score, e.model_version
                    ),
                });
            }
            if scores[missing[j]].replace(e.score).is_none() {
                records.push((stored_keys[j].clone(), e));
            }
        }
        // Job 0: re-evaluations belong to no design job.
        store.put_evaluations(0, &records)?;
        store.flush_async().await?;
    }
    let scores: Vec<f64> = scores.into_iter().flatten().collect();
    if scores.len() != keys.len() {
        return Err(EvaluatorError(
            "the evaluator returned no result for some re-evaluations".into(),
        )
        .into());
    }
    Ok(scores.iter().sum::<f64>() / scores.len() as f64)
}
