//! The dispatcher with fake workers (channels instead of streams): credit is never exceeded,
//! concurrent jobs take turns, lost workers and expired leases re-queue their runs, late,
//! duplicate and foreign results are ignored, a refused result goes to another worker or is
//! settled by the coordinator's own evaluation, and a liar is quarantined.
//! Every test runs on tokio's paused clock: leases, timeouts and heartbeats expire in virtual
//! time, exactly when the test says, on a fast machine or a slow one.

use coordinator::evaluator::{EvalResult, Evaluator};
use coordinator::service::dispatch::{DispatchConfig, Dispatcher, RemoteEvaluator};
use proto::v1;
use sim_core::controllers::pfsm::parse_config;
use sim_core::{ControlSoftware, EvalKey, MODEL_VERSION, MissionId, MissionSpec, ModelParams};
use std::sync::Arc;
use std::time::Duration;
use tokio::sync::mpsc;

pub(crate) type Inbox = mpsc::UnboundedReceiver<Result<v1::CoordinatorMessage, tonic::Status>>;

pub(crate) fn keys(n: u64, first_seed: u64) -> Vec<EvalKey> {
    let fsm = parse_config("--nstates 1 --s0 1").expect("valid");
    (0..n)
        .map(|i| EvalKey {
            control: ControlSoftware::Fsm(fsm.clone()),
            mission: MissionSpec::new(MissionId::AggregationXor),
            model: ModelParams::DESIGN,
            seed: first_seed + i,
        })
        .collect()
}

/// The tasks a fake worker has received so far.
pub(crate) fn received(inbox: &mut Inbox) -> Vec<v1::Task> {
    let mut tasks = Vec::new();
    while let Ok(message) = inbox.try_recv() {
        if let Ok(v1::CoordinatorMessage {
            kind: Some(v1::coordinator_message::Kind::Tasks(batch)),
        }) = message
        {
            tasks.extend(batch.tasks);
        }
    }
    tasks
}

/// A result of `task` with `score`, of the key's length and this model (what an honest worker
/// sends, whatever the score).
pub(crate) fn ok(task: &v1::Task, score: f64) -> v1::TaskResult {
    let ticks = task
        .key
        .as_ref()
        .and_then(|k| k.mission.as_ref())
        .map_or(0, |m| m.ticks);
    v1::TaskResult {
        id: task.id,
        outcome: Some(v1::task_result::Outcome::Evaluation(v1::Evaluation {
            score,
            ticks,
            model_version: MODEL_VERSION,
            non_finite_commands: 0,
        })),
    }
}

pub(crate) fn seed_of(task: &v1::Task) -> u64 {
    task.key.as_ref().expect("key").seed
}

/// Starts a batch of job `job` on the dispatcher; returns the result stream and the batch.
pub(crate) fn start(
    dispatcher: &Arc<Dispatcher>,
    job: u64,
    keys: Vec<EvalKey>,
) -> (
    mpsc::UnboundedReceiver<EvalResult>,
    tokio::task::JoinHandle<Result<(), coordinator::evaluator::EvaluatorError>>,
) {
    let (tx, rx) = mpsc::unbounded_channel();
    let evaluator = RemoteEvaluator::new(Arc::clone(dispatcher), job);
    let batch = tokio::spawn(async move { evaluator.evaluate(keys, tx).await });
    (rx, batch)
}

/// Dispatch settings without verification: these tests answer made-up scores.
pub(crate) fn unverified() -> DispatchConfig {
    DispatchConfig {
        verify_fraction: 0.0,
        ..DispatchConfig::default()
    }
}

/// Lets the spawned batches reach the dispatcher (virtual time: nothing real is waited for).
pub(crate) async fn settle() {
    tokio::time::sleep(Duration::from_millis(20)).await;
}

#[tokio::test(start_paused = true)]
async fn credit_is_never_exceeded_and_jobs_take_turns() {
    let dispatcher = Dispatcher::new(unverified());
    let (r1, b1) = start(&dispatcher, 1, keys(10, 0));
    let (r2, b2) = start(&dispatcher, 2, keys(10, 100));
    settle().await;
    let (tx, mut inbox) = mpsc::unbounded_channel();
    let (worker, _gone) = dispatcher.add_worker(4, "w".into(), tx).unwrap();
    let mut seen = Vec::new();
    loop {
        let tasks = received(&mut inbox);
        if tasks.is_empty() {
            break;
        }
        assert!(
            tasks.len() <= 4,
            "more runs in flight than slots: {}",
            tasks.len()
        );
        // Both jobs in every round of four: round-robin, one run each in turn.
        let job2 = tasks.iter().filter(|t| seed_of(t) >= 100).count();
        assert!(tasks.len() < 4 || job2 == 2, "unfair round: {job2} of 4");
        seen.extend(tasks.iter().map(seed_of));
        let results = tasks.iter().map(|t| ok(t, 0.5)).collect();
        dispatcher.complete(worker, results);
    }
    assert_eq!(seen.len(), 20);
    assert!(b1.await.expect("joined").is_ok());
    assert!(b2.await.expect("joined").is_ok());
    drop((r1, r2));
}

#[tokio::test(start_paused = true)]
async fn a_lost_worker_requeues_and_late_duplicate_and_foreign_results_are_ignored() {
    let dispatcher = Dispatcher::new(unverified());
    let (mut results, batch) = start(&dispatcher, 1, keys(2, 0));
    settle().await;
    let (tx_a, mut inbox_a) = mpsc::unbounded_channel();
    let (a, _) = dispatcher.add_worker(2, "a".into(), tx_a).unwrap();
    let tasks_a = received(&mut inbox_a);
    assert_eq!(tasks_a.len(), 2);
    let (tx_b, mut inbox_b) = mpsc::unbounded_channel();
    let (b, _) = dispatcher.add_worker(2, "b".into(), tx_b).unwrap();
    assert!(received(&mut inbox_b).is_empty(), "nothing left to send");
    // A result from a worker that does not hold the task is ignored.
    dispatcher.complete(b, vec![ok(&tasks_a[0], 9.0)]);
    dispatcher.remove_worker(a);
    let tasks_b = received(&mut inbox_b);
    assert_eq!(tasks_b.len(), 2, "the lost worker's runs moved on");
    dispatcher.complete(b, tasks_b.iter().map(|t| ok(t, 0.25)).collect());
    // A late result of the lost worker, and a duplicate: ignored.
    dispatcher.complete(a, vec![ok(&tasks_a[1], 7.0)]);
    dispatcher.complete(b, vec![ok(&tasks_b[0], 8.0)]);
    assert!(batch.await.expect("joined").is_ok());
    let mut scores = Vec::new();
    while let Some((_, e, _)) = results.recv().await {
        scores.push(e.expect("evaluation").score);
    }
    assert_eq!(scores, vec![0.25, 0.25]);
    assert!(dispatcher.stats().ignored >= 3, "{:?}", dispatcher.stats());
}

#[tokio::test(start_paused = true)]
async fn expired_leases_and_silent_workers_move_runs_on() {
    let config = DispatchConfig {
        min_lease: Duration::from_millis(50),
        worker_timeout: Duration::from_millis(200),
        ..unverified()
    };
    let dispatcher = Dispatcher::new(config);
    let (_results, batch) = start(&dispatcher, 1, keys(1, 0));
    settle().await;
    let (tx_a, mut inbox_a) = mpsc::unbounded_channel();
    let (_a, gone_a) = dispatcher.add_worker(1, "slow".into(), tx_a).unwrap();
    assert_eq!(received(&mut inbox_a).len(), 1);
    let (tx_b, mut inbox_b) = mpsc::unbounded_channel();
    let (b, _) = dispatcher.add_worker(1, "fast".into(), tx_b).unwrap();
    tokio::time::sleep(Duration::from_millis(80)).await;
    dispatcher.check_leases();
    let again = received(&mut inbox_b);
    assert_eq!(again.len(), 1, "the expired lease was re-dispatched");
    dispatcher.complete(b, vec![ok(&again[0], 1.0)]);
    assert!(batch.await.expect("joined").is_ok());
    // The slow worker said nothing since: dropped after the timeout.
    tokio::time::sleep(Duration::from_millis(250)).await;
    dispatcher.touch(b);
    dispatcher.check_leases();
    assert!(gone_a.is_cancelled(), "a silent worker is dropped");
    assert_eq!(dispatcher.stats().workers, 1);
}

#[tokio::test(start_paused = true)]
async fn a_refused_result_moves_the_task_to_another_worker() {
    let dispatcher = Dispatcher::new(unverified());
    let (mut results, batch) = start(&dispatcher, 1, keys(1, 0));
    settle().await;
    let (tx_bad, mut inbox_bad) = mpsc::unbounded_channel();
    let (bad, _) = dispatcher.add_worker(1, "bad".into(), tx_bad).unwrap();
    let (tx_good, mut inbox_good) = mpsc::unbounded_channel();
    let (good, _) = dispatcher.add_worker(1, "good".into(), tx_good).unwrap();
    let tasks = received(&mut inbox_bad);
    assert_eq!(tasks.len(), 1);
    // 7.5 on AGGREGATION-XOR (at most 1): the worker's fault; the task goes to the other one.
    dispatcher.complete(bad, vec![ok(&tasks[0], 7.5)]);
    let again = received(&mut inbox_good);
    assert_eq!(again.len(), 1, "the refused task moved to the other worker");
    assert!(
        received(&mut inbox_bad).is_empty(),
        "never back to the worker that refused it"
    );
    dispatcher.complete(good, vec![ok(&again[0], 0.35)]);
    assert!(batch.await.expect("joined").is_ok());
    let (_, outcome, _) = results.recv().await.expect("one result");
    assert_eq!(outcome.expect("an evaluation").score, 0.35);
    let stats = dispatcher.stats();
    assert_eq!((stats.faults, stats.confirmed_locally), (1, 0), "{stats:?}");
}

#[tokio::test(start_paused = true)]
async fn a_lone_liar_is_settled_by_a_local_evaluation_and_quarantined() {
    let config = DispatchConfig {
        max_faults: 2,
        ..unverified()
    };
    let dispatcher = Dispatcher::new(config);
    let mut short = keys(2, 40);
    for k in &mut short {
        k.mission.ticks = 20;
        k.mission.robots = 4;
    }
    let expected: Vec<f64> = short
        .iter()
        .map(|k| sim_core::evaluate(k).unwrap().score)
        .collect();
    let (mut results, batch) = start(&dispatcher, 1, short);
    settle().await;
    let (tx, mut inbox) = mpsc::unbounded_channel();
    let (liar, gone) = dispatcher.add_worker(2, "liar".into(), tx).unwrap();
    let tasks = received(&mut inbox);
    assert_eq!(tasks.len(), 2);
    // Wrong ticks, then a model version from elsewhere: no other worker, so the coordinator
    // evaluates both keys itself, and the liar is quarantined after its second fault.
    let mut wrong_ticks = ok(&tasks[0], 0.25);
    if let Some(v1::task_result::Outcome::Evaluation(e)) = &mut wrong_ticks.outcome {
        e.ticks = 1;
    }
    let mut wrong_model = ok(&tasks[1], 0.25);
    if let Some(v1::task_result::Outcome::Evaluation(e)) = &mut wrong_model.outcome {
        e.model_version += 1;
    }
    dispatcher.complete(liar, vec![wrong_ticks, wrong_model]);
    assert!(batch.await.expect("joined").is_ok());
    let mut scores = vec![f64::NAN; 2];
    while let Some((i, e, _)) = results.recv().await {
        scores[i] = e.expect("settled locally").score;
    }
    assert_eq!(scores, expected, "the coordinator's own evaluations");
    assert!(gone.is_cancelled(), "the liar is dropped");
    let why = dispatcher.drop_reason(liar).expect("a reason");
    assert!(why.contains("quarantined after 2 refused results"), "{why}");
    let (tx, _inbox) = mpsc::unbounded_channel();
    let refused = dispatcher.add_worker(1, "liar".into(), tx).unwrap_err();
    assert!(refused.contains("quarantined"), "{refused}");
    let stats = dispatcher.stats();
    assert_eq!(
        (stats.faults, stats.quarantined, stats.confirmed_locally),
        (2, 1, 2)
    );
}

#[tokio::test(start_paused = true)]
async fn a_key_that_fails_everywhere_fails_with_a_message_that_says_so() {
    let dispatcher = Dispatcher::new(unverified());
    let mut broken = keys(1, 0);
    broken[0].mission.robots = 0; // no evaluation is possible
    let (mut results, batch) = start(&dispatcher, 1, broken);
    settle().await;
    let (tx, mut inbox) = mpsc::unbounded_channel();
    let (w, _) = dispatcher.add_worker(1, "honest".into(), tx).unwrap();
    let tasks = received(&mut inbox);
    let error = v1::TaskResult {
        id: tasks[0].id,
        outcome: Some(v1::task_result::Outcome::Error(
            "invalid mission options".into(),
        )),
    };
    dispatcher.complete(w, vec![error]);
    assert!(batch.await.expect("joined").is_ok());
    let (_, outcome, _) = results.recv().await.expect("one result");
    let message = outcome.expect_err("fails here too").to_string();
    assert!(
        message.contains("fails on 1 worker(s) and on the coordinator"),
        "{message}"
    );
}

#[tokio::test(start_paused = true)]
async fn closing_ends_the_batches_in_progress_with_an_error() {
    let dispatcher = Dispatcher::new(unverified());
    let (_results, batch) = start(&dispatcher, 1, keys(3, 0));
    settle().await;
    dispatcher.close();
    let outcome = batch.await.expect("joined");
    assert!(
        outcome.is_err(),
        "a closed dispatcher cannot finish a batch"
    );
    let (_results, batch) = start(&dispatcher, 2, keys(1, 0));
    assert!(
        batch.await.expect("joined").is_err(),
        "nor accept a new one"
    );
}
