//! The job engine's failures: invalid evaluations and an optimizer that cannot go on fail the
//! job with the reason stored; a job resumes only with its own spec.

use super::{Counting, RandomSearch, design, spec};
use coordinator::engine::{self, EngineError, JobSpec};
use coordinator::evaluator::{Evaluator, EvaluatorError, Origin, ResultSender};
use coordinator::optimizer::{Ask, Optimizer, Progress};
use coordinator::store::{JobStatus, Store};
use sim_core::EvalKey;
use std::future::Future;
use std::sync::atomic::AtomicBool;

/// Returns the same broken evaluation for every key.
struct Broken(Result<f64, sim_core::EvalError>);

impl Evaluator for Broken {
    fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        results: ResultSender,
    ) -> impl Future<Output = Result<(), EvaluatorError>> + Send {
        for (i, key) in keys.iter().enumerate() {
            let e = sim_core::evaluate(key).unwrap();
            let r = self
                .0
                .clone()
                .map(|score| sim_core::Evaluation { score, ..e });
            results.send((i, r, Origin::Local)).unwrap();
        }
        async { Ok(()) }
    }
}

#[tokio::test]
async fn invalid_evaluations_fail_the_job() {
    let placement = sim_core::EvalError::Placement("no room".into());
    for (broken, expected) in [(Ok(f64::NAN), "non-finite"), (Err(placement), "no room")] {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let job = store.create_job(&spec()).unwrap();
        let err = design(
            &store,
            job,
            &Broken(broken),
            &AtomicBool::new(false),
            |_| {},
        )
        .await
        .unwrap_err();
        assert!(matches!(err, EngineError::InvalidTask { .. }), "{err}");
        assert!(err.to_string().contains(expected), "{err}");
        let status = store.job(job).unwrap().unwrap().status;
        assert!(matches!(status, JobStatus::Failed(m) if m.contains(expected)));
        assert_eq!(store.evaluation_count(), 0);
    }
}

/// An optimizer that cannot go on.
struct Failing;

impl Optimizer for Failing {
    fn ask(&mut self) -> Ask {
        Ask::Failed("no configuration can be sampled".into())
    }
    fn tell(&mut self, _: &[f64]) {}
    fn progress(&self) -> Progress {
        Progress::default()
    }
}

#[tokio::test]
async fn an_optimizer_that_cannot_go_on_fails_the_job() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let counting = Counting::new(None);
    let err = engine::run(
        job,
        &spec(),
        Failing,
        &store,
        &counting,
        &AtomicBool::new(false),
        |_| {},
    )
    .await
    .unwrap_err();
    assert!(matches!(err, EngineError::OptimizerFailed(_)), "{err}");
    let status = store.job(job).unwrap().unwrap().status;
    assert!(
        matches!(&status, JobStatus::Failed(m) if m.contains("no configuration")),
        "{status:?}"
    );
    // The one status rule: cancellation wins, recurring errors fail, the rest is resumable.
    assert_eq!(engine::status_after(&err, true), Some(JobStatus::Cancelled));
    assert_eq!(
        engine::status_after(
            &EngineError::Evaluator(EvaluatorError("workers gone".into())),
            false
        ),
        None
    );
    assert_eq!(
        engine::status_after(&EngineError::Cancelled, false),
        Some(JobStatus::Cancelled)
    );
}

#[tokio::test]
async fn a_job_resumes_only_with_its_own_spec() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let job = store.create_job(&spec()).unwrap();
    let other = JobSpec { seed: 1, ..spec() };
    let never = AtomicBool::new(false);
    let err = engine::run(
        job,
        &other,
        RandomSearch::new(&other),
        &store,
        &Broken(Ok(0.0)),
        &never,
        |_| {},
    )
    .await
    .unwrap_err();
    assert!(
        matches!(err, EngineError::SpecMismatch(j) if j == job),
        "{err}"
    );
    let err = design(&store, 99, &Broken(Ok(0.0)), &never, |_| {})
        .await
        .unwrap_err();
    assert!(matches!(err, EngineError::JobNotFound(99)), "{err}");
}
