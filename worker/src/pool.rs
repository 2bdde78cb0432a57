//! Evaluating tasks: the rayon pool that runs simulations off the async executor (a panic
//! becomes an error result), and the trivial pseudo-evaluation used for benchmarking.

use crate::WorkerError;
use proto::v1::{self, TaskResult, task_result::Outcome};
use sim_core::{EvalError, EvalKey, Evaluation};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use tokio::sync::mpsc::UnboundedSender;

/// The simulation pool: one thread per slot; results go back through a tokio channel.
#[derive(Debug)]
pub struct Pool {
    threads: rayon::ThreadPool,
}

impl Pool {
    /// A pool of `threads` simulation threads.
    pub fn new(threads: usize) -> Result<Pool, WorkerError> {
        let threads = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("sim-{i}"))
            .build()
            .map_err(|e| WorkerError::Fatal(format!("cannot start the simulation pool: {e}")))?;
        Ok(Pool { threads })
    }

    /// Queues the evaluation of task `id`. Its result is sent to `results` unless `live` has
    /// been cleared before it started (its session is gone: the coordinator re-queues it).
    pub fn submit(
        &self,
        id: u64,
        key: EvalKey,
        live: Arc<AtomicBool>,
        results: UnboundedSender<TaskResult>,
    ) {
        self.threads.spawn(move || {
            if !live.load(Ordering::Acquire) {
                return;
            }
            let result = evaluate_guarded(id, || crate::evaluate(&key));
            // A closed channel means the session ended meanwhile: the result is dropped.
            let _ = results.send(result);
        });
    }
}

/// Runs `evaluate` and turns its outcome, a panic included, into the result of task `id`.
pub fn evaluate_guarded(
    id: u64,
    evaluate: impl FnOnce() -> Result<Evaluation, EvalError>,
) -> TaskResult {
    let outcome = match catch_unwind(AssertUnwindSafe(evaluate)) {
        Ok(Ok(evaluation)) => Outcome::Evaluation(proto::convert::evaluation_to_wire(&evaluation)),
        Ok(Err(e)) => Outcome::Error(e.to_string()),
        Err(payload) => Outcome::Error(format!(
            "simulation panicked: {}",
            panic_message(payload.as_ref())
        )),
    };
    TaskResult {
        id,
        outcome: Some(outcome),
    }
}

/// The message of a panic payload (a `&str` or a `String`; anything else is unnamed).
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_owned()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "(no message)".to_owned()
    }
}

/// The error result of task `id`.
pub fn error_result(id: u64, message: String) -> TaskResult {
    TaskResult {
        id,
        outcome: Some(Outcome::Error(message)),
    }
}

/// The trivial evaluation of a key (benchmark mode): a deterministic pseudo-score from the FNV-1a
/// hash of the key's protobuf encoding mixed by `mix64`, mapped to a score the key's mission
/// admits (`ScoreRule::pseudo_score`), the mission's ticks and the current model version. No
/// simulation runs.
pub fn trivial_evaluation(key: &v1::EvalKey) -> v1::Evaluation {
    let bytes = prost::Message::encode_to_vec(key);
    let hash = sim_core::rng::mix64(fnv1a(&bytes));
    let u = (hash >> 11) as f64 / (1u64 << 53) as f64;
    let score = key
        .mission
        .as_ref()
        .and_then(|m| proto::convert::mission_from_wire(m).ok())
        .map_or(u, |m| sim_core::missions::ScoreRule::of(&m).pseudo_score(u));
    v1::Evaluation {
        score,
        ticks: key.mission.as_ref().map_or(0, |m| m.ticks),
        model_version: sim_core::MODEL_VERSION,
        non_finite_commands: 0,
    }
}

/// 64-bit FNV-1a.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panics_become_error_results() {
        let r = evaluate_guarded(7, || panic!("boom {}", 42));
        assert_eq!(r.id, 7);
        assert_eq!(
            r.outcome,
            Some(Outcome::Error("simulation panicked: boom 42".into()))
        );
        let r = evaluate_guarded(8, || std::panic::panic_any(3_u8));
        assert_eq!(
            r.outcome,
            Some(Outcome::Error("simulation panicked: (no message)".into()))
        );
    }

    #[test]
    fn eval_errors_become_error_results() {
        let r = evaluate_guarded(1, || Err(EvalError::Mission("robots = 0".into())));
        assert_eq!(
            r.outcome,
            Some(Outcome::Error("invalid mission options: robots = 0".into()))
        );
    }

    #[test]
    fn trivial_scores_are_deterministic_and_in_the_unit_interval() {
        let mut key = v1::EvalKey {
            seed: 1,
            mission: Some(v1::Mission {
                ticks: 77,
                ..Default::default()
            }),
            ..Default::default()
        };
        let a = trivial_evaluation(&key);
        assert_eq!(a, trivial_evaluation(&key));
        assert!((0.0..1.0).contains(&a.score));
        assert_eq!(a.ticks, 77);
        assert_eq!(a.model_version, sim_core::MODEL_VERSION);
        key.seed = 2;
        assert_ne!(trivial_evaluation(&key).score, a.score);
    }

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        assert_eq!(fnv1a(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[tokio::test]
    async fn the_pool_skips_tasks_of_a_finished_session() {
        let pool = Pool::new(1).unwrap();
        let (tx, mut rx) = tokio::sync::mpsc::unbounded_channel();
        let key = sim_core::EvalKey {
            control: sim_core::ControlSoftware::Fsm(
                sim_core::controllers::pfsm::parse_config("--nstates 1 --s0 1").unwrap(),
            ),
            mission: sim_core::MissionSpec {
                ticks: 10,
                robots: 2,
                ..sim_core::MissionSpec::new(sim_core::MissionId::AggregationXor)
            },
            model: sim_core::ModelParams::DESIGN,
            seed: 3,
        };
        pool.submit(1, key.clone(), Arc::new(AtomicBool::new(false)), tx.clone());
        pool.submit(2, key, Arc::new(AtomicBool::new(true)), tx);
        let r = rx.recv().await.unwrap();
        assert_eq!(r.id, 2);
        assert!(matches!(r.outcome, Some(Outcome::Evaluation(_))));
        assert!(rx.recv().await.is_none());
    }
}
