//! A trivial evaluator for measuring the design loop's own overhead: it returns at once a
//! deterministic pseudo-score (a hash of the key's canonical text, mapped to a score the mission
//! admits: `ScoreRule::pseudo_score`) instead of
//! simulating, so everything left in the run time is optimizer, engine and store.

use super::{Evaluator, EvaluatorError, Origin, ResultSender};
use crate::store::StoredKey;
use sim_core::{EvalKey, Evaluation, MODEL_VERSION};

/// Scores keys by hashing them; no simulation.
#[derive(Debug, Clone, Copy, Default)]
pub struct TrivialEvaluator;

/// The pseudo-score of `key`: FNV-1a of its canonical text mapped to [0, 1), then to a score of
/// the key's mission.
pub fn pseudo_score(key: &EvalKey) -> f64 {
    let text = StoredKey::new(key)
        .map(|k| k.as_str().to_owned())
        .unwrap_or_default();
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    let u = (sim_core::rng::mix64(h) >> 11) as f64 / (1u64 << 53) as f64;
    sim_core::missions::ScoreRule::of(&key.mission).pseudo_score(u)
}

impl Evaluator for TrivialEvaluator {
    async fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> Result<(), EvaluatorError> {
        for (i, key) in keys.iter().enumerate() {
            let e = Evaluation {
                score: pseudo_score(key),
                ticks: key.mission.ticks,
                model_version: MODEL_VERSION,
                diagnostics: Default::default(),
            };
            let _ = results.send((i, Ok(e), Origin::Local));
        }
        Ok(())
    }
}
