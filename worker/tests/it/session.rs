//! The worker library against a fake coordinator: hello, evaluations, batching, reconnection,
//! token, health, refusal and shutdown.

use super::common::{FakeCoordinator, bounded, config, small_key, task};
use proto::v1::task_result::Outcome;
use proto::v1::worker_message::Kind as Out;
use std::collections::BTreeMap;
use std::time::{Duration, Instant};
use tokio_util::sync::CancellationToken;
use tonic::{Code, Status};
use worker::{Worker, WorkerError};

/// Starts `config` in the background; the handle yields `run`'s result.
fn spawn(
    config: worker::WorkerConfig,
    shutdown: &CancellationToken,
) -> tokio::task::JoinHandle<Result<(), WorkerError>> {
    tokio::spawn(worker::run(config, shutdown.clone()))
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hello_comes_first_with_the_versions_and_slots() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let running = spawn(config(&fake.url, 3), &shutdown);
        let mut session = fake.accept().await;
        let hello = session.hello().await;
        assert_eq!(hello.api_version, proto::API_VERSION);
        assert_eq!(hello.model_version, sim_core::MODEL_VERSION);
        assert_eq!(hello.slots, 3);
        assert_eq!(hello.name, "test-worker");
        assert!(session.metadata.get("authorization").is_none());
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn evaluations_are_bit_identical_and_bad_keys_are_errors() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let running = spawn(config(&fake.url, 2), &shutdown);
        let mut session = fake.accept().await;
        session.hello().await;
        session.welcome(1).await;
        let (a, b) = (small_key(11), small_key(12));
        let mut bad = task(3, &a);
        bad.key.as_mut().unwrap().mission.as_mut().unwrap().robots = 0;
        session.tasks(vec![task(1, &a), task(2, &b), bad]).await;
        let (results, _) = session.results(3).await;
        let by_id: BTreeMap<u64, Outcome> = results
            .into_iter()
            .map(|r| (r.id, r.outcome.expect("an outcome")))
            .collect();
        assert_eq!(by_id.len(), 3);
        for (id, key) in [(1, &a), (2, &b)] {
            let expected = proto::convert::evaluation_to_wire(&sim_core::evaluate(key).unwrap());
            match &by_id[&id] {
                Outcome::Evaluation(e) => {
                    assert_eq!(e.score.to_bits(), expected.score.to_bits());
                    assert_eq!(*e, expected);
                }
                other => panic!("task {id}: {other:?}"),
            }
        }
        match &by_id[&3] {
            Outcome::Error(e) => assert!(e.contains("key.mission"), "{e}"),
            other => panic!("task 3: {other:?}"),
        }
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trivial_results_come_back_batched() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let cfg = worker::WorkerConfig {
            trivial: true,
            ..config(&fake.url, 500)
        };
        let running = spawn(cfg, &shutdown);
        let mut session = fake.accept().await;
        session.hello().await;
        session.welcome(1).await;
        let tasks: Vec<_> = (1..=500).map(|i| task(i, &small_key(i))).collect();
        session.tasks(tasks).await;
        let (results, batches) = session.results(500).await;
        assert!(batches <= 20, "500 results took {batches} batches");
        let mut ids: Vec<u64> = results.iter().map(|r| r.id).collect();
        ids.sort_unstable();
        assert_eq!(ids, (1..=500).collect::<Vec<_>>());
        for r in &results {
            match r.outcome.as_ref().unwrap() {
                Outcome::Evaluation(e) => {
                    // A score the key's mission can produce, so that it passes the coordinator's
                    // checks.
                    let rule = sim_core::missions::ScoreRule::of(&small_key(1).mission);
                    assert!(rule.admits(e.score).is_ok(), "{}", e.score);
                    assert_eq!(e.ticks, 50);
                    assert_eq!(e.model_version, sim_core::MODEL_VERSION);
                }
                other => panic!("{other:?}"),
            }
        }
        // The same key gets the same pseudo-score, in a later batch too.
        session.tasks(vec![task(9001, &small_key(7))]).await;
        let (again, _) = session.results(1).await;
        let first = results.iter().find(|r| r.id == 7).unwrap();
        assert_eq!(again[0].outcome, first.outcome);
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_worker_reconnects_after_the_stream_is_dropped() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let running = spawn(config(&fake.url, 1), &shutdown);
        let mut first = fake.accept().await;
        first.hello().await;
        first.welcome(1).await;
        // A task in flight when the stream goes is dropped; the next session starts clean.
        first.tasks(vec![task(1, &small_key(1))]).await;
        drop(first);
        let mut second = fake.accept().await;
        assert_eq!(second.hello().await.slots, 1);
        second.welcome(2).await;
        second.tasks(vec![task(5, &small_key(5))]).await;
        let (results, _) = second.results(1).await;
        assert_eq!(results[0].id, 5);
        // An error status (a restarting coordinator) is followed by a reconnection too.
        second.fail(Status::unavailable("restarting")).await;
        drop(second);
        let mut third = fake.accept().await;
        third.hello().await;
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_token_is_sent_as_a_bearer() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let cfg = worker::WorkerConfig {
            token: Some("s3cret-token".into()),
            ..config(&fake.url, 1)
        };
        let running = spawn(cfg, &shutdown);
        let mut session = fake.accept().await;
        assert_eq!(
            session.metadata.get("authorization").unwrap(),
            "Bearer s3cret-token"
        );
        session.hello().await;
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

/// Polls the health endpoint until it reports `serving` (or gives up after 10 s).
async fn wait_health(addr: &str, serving: bool) {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let now = worker::health::check(addr, Duration::from_secs(2))
            .await
            .is_ok();
        if now == serving {
            return;
        }
        assert!(Instant::now() < deadline, "health never became {serving}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_is_serving_only_while_connected() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let cfg = worker::WorkerConfig {
            health_listen: Some("127.0.0.1:0".parse().unwrap()),
            ..config(&fake.url, 1)
        };
        let worker = Worker::bind(cfg).await.unwrap();
        let addr = worker.health_addr().unwrap().to_string();
        let why = worker::health::check(&addr, Duration::from_secs(2)).await;
        assert!(why.unwrap_err().contains("not serving"));
        let running = tokio::spawn(worker.run(shutdown.clone()));
        let mut session = fake.accept().await;
        session.hello().await;
        // Hello alone is not a session: still not serving until Welcome.
        assert!(
            worker::health::check(&addr, Duration::from_secs(2))
                .await
                .is_err()
        );
        session.welcome(1).await;
        wait_health(&addr, true).await;
        drop(session);
        wait_health(&addr, false).await;
        let mut session = fake.accept().await;
        session.hello().await;
        session.welcome(2).await;
        wait_health(&addr, true).await;
        shutdown.cancel();
        running.await.unwrap().unwrap();
        // The endpoint goes away with the worker.
        tokio::time::sleep(Duration::from_millis(100)).await;
        assert!(
            worker::health::check(&addr, Duration::from_millis(500))
                .await
                .is_err()
        );
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_refusal_ends_the_worker() {
    bounded(async {
        let refusal = Status::failed_precondition("model version 9 != 1");
        let fake = FakeCoordinator::start(Some(refusal)).await;
        let started = Instant::now();
        let result = worker::run(config(&fake.url, 1), CancellationToken::new()).await;
        match result {
            Err(WorkerError::Refused { code, message }) => {
                assert_eq!(code, Code::FailedPrecondition);
                assert!(message.contains("model version"));
            }
            other => panic!("{other:?}"),
        }
        assert!(started.elapsed() < Duration::from_secs(5));

        // A refusal on the stream after Hello counts the same.
        let mut fake = FakeCoordinator::start(None).await;
        let running = spawn(config(&fake.url, 1), &CancellationToken::new());
        let mut session = fake.accept().await;
        session.hello().await;
        session.fail(Status::unauthenticated("bad token")).await;
        let result = running.await.unwrap();
        assert!(
            matches!(
                result,
                Err(WorkerError::Refused {
                    code: Code::Unauthenticated,
                    ..
                })
            ),
            "{result:?}"
        );
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_is_prompt_even_mid_simulation() {
    bounded(async {
        let mut fake = FakeCoordinator::start(None).await;
        let shutdown = CancellationToken::new();
        let running = spawn(config(&fake.url, 1), &shutdown);
        let mut session = fake.accept().await;
        session.hello().await;
        session.welcome(1).await;
        let mut long = small_key(3);
        long.mission.ticks = 40_000;
        long.mission.robots = 20;
        session.tasks(vec![task(1, &long)]).await;
        tokio::time::sleep(Duration::from_millis(100)).await;
        let started = Instant::now();
        shutdown.cancel();
        running.await.unwrap().unwrap();
        assert!(started.elapsed() < Duration::from_millis(500));
        // The stream is gone: the fake sees its end.
        loop {
            match session.next().await {
                None => break,
                Some(Out::Heartbeat(_)) => {}
                Some(other) => panic!("{other:?}"),
            }
        }
    })
    .await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_worker_waits_for_a_coordinator_that_is_not_up_yet() {
    bounded(async {
        // Find a free port, then start the worker before anything listens on it.
        let port = std::net::TcpListener::bind("127.0.0.1:0")
            .unwrap()
            .local_addr()
            .unwrap()
            .port();
        let shutdown = CancellationToken::new();
        let running = spawn(config(&format!("http://127.0.0.1:{port}"), 1), &shutdown);
        tokio::time::sleep(Duration::from_millis(700)).await;
        assert!(!running.is_finished());
        shutdown.cancel();
        running.await.unwrap().unwrap();
    })
    .await;
}

#[tokio::test]
async fn bad_configurations_are_refused_before_dialling() {
    bounded(bad_configurations()).await;
}

async fn bad_configurations() {
    let e = worker::run(config("http://127.0.0.1:1", 0), CancellationToken::new())
        .await
        .unwrap_err();
    assert!(matches!(e, WorkerError::Config(_)), "{e:?}");
    let e = worker::run(config("https://127.0.0.1:1", 1), CancellationToken::new())
        .await
        .unwrap_err();
    assert!(e.to_string().contains("--ca-cert"), "{e}");
    let cfg = worker::WorkerConfig {
        name: "x".repeat(300),
        ..config("http://127.0.0.1:1", 1)
    };
    assert!(matches!(
        worker::run(cfg, CancellationToken::new()).await,
        Err(WorkerError::Config(_))
    ));
}
