//! Verification by re-execution in the dispatcher, with fake workers on tokio's paused clock:
//! the sampling rule and its bound, results held until a later result of the same worker is
//! verified and released in order, a batch that lacks only held results forcing a
//! re-execution, and a plausible liar found, quarantined and its results evaluated again.

use super::dispatch::{Inbox, received, seed_of, settle, start};
use coordinator::evaluator::Origin;
use coordinator::service::dispatch::{DispatchConfig, Dispatcher, Sampling};
use proto::v1;
use sim_core::controllers::pfsm::parse_config;
use sim_core::{ControlSoftware, EvalKey, MissionId, MissionSpec, ModelParams};
use std::collections::HashMap;
use tokio::sync::mpsc;

/// Keys of 4 robots for 20 steps: simulated in microseconds.
fn short_keys(n: u64) -> Vec<EvalKey> {
    let fsm = parse_config("--nstates 1 --s0 1").expect("valid");
    let mission = MissionSpec {
        robots: 4,
        ticks: 20,
        ..MissionSpec::new(MissionId::AggregationXor)
    };
    (0..n)
        .map(|seed| EvalKey {
            control: ControlSoftware::Fsm(fsm.clone()),
            mission,
            model: ModelParams::DESIGN,
            seed,
        })
        .collect()
}

/// The true evaluation of each key, by seed, as a worker sends it.
fn truths(keys: &[EvalKey]) -> HashMap<u64, v1::Evaluation> {
    let wire = |k: &EvalKey| proto::convert::evaluation_to_wire(&sim_core::evaluate(k).unwrap());
    keys.iter().map(|k| (k.seed, wire(k))).collect()
}

fn answer(task: &v1::Task, e: v1::Evaluation) -> v1::TaskResult {
    v1::TaskResult {
        id: task.id,
        outcome: Some(v1::task_result::Outcome::Evaluation(e)),
    }
}

/// An admissible score that is not the true one: the neighbouring k/N.
fn plausible_lie(mut e: v1::Evaluation, robots: u32) -> v1::Evaluation {
    let n = f64::from(robots);
    let k = (e.score * n).round();
    e.score = if k < n { k + 1.0 } else { k - 1.0 } / n;
    e
}

fn verified(fraction: f64) -> DispatchConfig {
    DispatchConfig {
        verify_fraction: fraction,
        ..DispatchConfig::default()
    }
}

fn add(d: &std::sync::Arc<Dispatcher>, slots: usize, name: &str) -> (u64, Inbox) {
    let (tx, inbox) = mpsc::unbounded_channel();
    let (id, _) = d.add_worker(slots, name.into(), tx).unwrap();
    (id, inbox)
}

#[test]
fn the_sampling_rule_and_its_bound() {
    assert_eq!(Sampling::new(0.01).period(), Some(100));
    assert_eq!(Sampling::new(0.3).period(), Some(4));
    assert_eq!(Sampling::new(1.0).period(), Some(1));
    assert_eq!(Sampling::new(0.0).period(), None);
    assert_eq!(Sampling::new(f64::NAN).period(), None);
    assert!(!Sampling::new(0.0).samples(1));
    let s = Sampling::new(0.01);
    let sampled: Vec<u64> = (1..=301).filter(|&n| s.samples(n)).collect();
    assert_eq!(
        sampled,
        vec![1, 101, 201, 301],
        "the first, then every 100th"
    );
    // The bound: lies from rank m on are met by a re-execution of rank at most m + P - 1.
    for f in [0.001, 0.01, 0.05, 0.3, 0.5, 1.0] {
        let s = Sampling::new(f);
        let p = s.period().unwrap();
        for m in 1..=1000 {
            assert!((m..m + p).any(|n| s.samples(n)), "F {f}, lies from {m}");
        }
    }
}

#[tokio::test(start_paused = true)]
async fn results_are_held_until_a_later_result_of_their_worker_is_verified() {
    let dispatcher = Dispatcher::new(verified(0.5));
    let keys = short_keys(3);
    let truth = truths(&keys);
    let (mut results, batch) = start(&dispatcher, 1, keys);
    settle().await;
    let (a, mut inbox_a) = add(&dispatcher, 3, "a");
    let tasks = received(&mut inbox_a);
    assert_eq!(tasks.len(), 3);
    let (b, mut inbox_b) = add(&dispatcher, 1, "b");
    assert!(received(&mut inbox_b).is_empty());
    let honest = |t: &v1::Task| answer(t, truth[&seed_of(t)]);
    dispatcher.complete(a, tasks.iter().map(honest).collect());
    assert!(
        results.try_recv().is_err(),
        "nothing is delivered unverified"
    );
    // P = 2: results 1 and 3 are re-executed, on the other worker, one at a time (1 slot).
    let check = received(&mut inbox_b);
    assert_eq!(check.len(), 1);
    assert_eq!(seed_of(&check[0]), seed_of(&tasks[0]), "result 1 first");
    dispatcher.complete(b, vec![honest(&check[0])]);
    let (i, e, origin) = results.try_recv().expect("result 1 released");
    assert_eq!((i, origin), (0, Origin::Worker("a".into())));
    assert_eq!(e.unwrap().score, truth[&seed_of(&tasks[0])].score);
    assert!(results.try_recv().is_err(), "result 2 waits for result 3");
    let check = received(&mut inbox_b);
    assert_eq!(seed_of(&check[0]), seed_of(&tasks[2]), "then result 3");
    dispatcher.complete(b, vec![honest(&check[0])]);
    assert!(batch.await.expect("joined").is_ok());
    let mut rest: Vec<usize> = Vec::new();
    while let Some((i, _, origin)) = results.recv().await {
        assert_eq!(origin, Origin::Worker("a".into()));
        rest.push(i);
    }
    assert_eq!(rest, vec![1, 2], "released together, in order");
    let stats = dispatcher.stats();
    assert_eq!(
        (
            stats.verifications,
            stats.verified,
            stats.forced,
            stats.held
        ),
        (2, 2, 0, 0),
        "{stats:?}"
    );
}

#[tokio::test(start_paused = true)]
async fn a_batch_lacking_only_held_results_forces_a_reexecution() {
    let dispatcher = Dispatcher::new(verified(0.01));
    let keys = short_keys(4);
    let truth = truths(&keys);
    let (results, batch) = start(&dispatcher, 1, keys);
    settle().await;
    let (a, mut inbox_a) = add(&dispatcher, 4, "a");
    let tasks = received(&mut inbox_a);
    let (b, mut inbox_b) = add(&dispatcher, 4, "b");
    let honest = |t: &v1::Task| answer(t, truth[&seed_of(t)]);
    dispatcher.complete(a, tasks.iter().map(honest).collect());
    // Result 1 is sampled; result 4, the last the batch lacks, is re-executed at once, without
    // waiting for result 101.
    let checks = received(&mut inbox_b);
    let seeds: Vec<u64> = checks.iter().map(seed_of).collect();
    assert_eq!(seeds, vec![seed_of(&tasks[0]), seed_of(&tasks[3])]);
    dispatcher.complete(b, checks.iter().map(honest).collect());
    assert!(batch.await.expect("joined").is_ok());
    drop(results);
    let stats = dispatcher.stats();
    assert_eq!((stats.forced, stats.verified), (1, 2), "{stats:?}");
}

#[tokio::test(start_paused = true)]
async fn a_plausible_liar_is_found_quarantined_and_its_results_evaluated_again() {
    let dispatcher = Dispatcher::new(verified(1.0));
    let keys = short_keys(2);
    let truth = truths(&keys);
    let (mut results, batch) = start(&dispatcher, 1, keys);
    settle().await;
    let (liar, mut inbox_liar) = add(&dispatcher, 2, "liar");
    let tasks = received(&mut inbox_liar);
    let (honest, mut inbox_honest) = add(&dispatcher, 2, "honest");
    let true_answer = |t: &v1::Task| answer(t, truth[&seed_of(t)]);
    let lie = |t: &v1::Task| answer(t, plausible_lie(truth[&seed_of(t)], 4));
    dispatcher.complete(liar, tasks.iter().map(lie).collect());
    // Both results re-executed by the honest worker; they differ, so the coordinator's own
    // evaluation decides: the liar is quarantined, its held results go to the honest worker.
    let checks = received(&mut inbox_honest);
    assert_eq!(checks.len(), 2);
    dispatcher.complete(honest, checks.iter().map(true_answer).collect());
    let mut again = Vec::new();
    // The coordinator's evaluations run on blocking threads: wait for them in real time.
    for _ in 0..400 {
        std::thread::sleep(std::time::Duration::from_millis(5));
        again.extend(received(&mut inbox_honest));
        if again.len() == 2 {
            break;
        }
    }
    assert_eq!(again.len(), 2, "the liar's results are evaluated again");
    dispatcher.complete(honest, again.iter().map(true_answer).collect());
    assert!(batch.await.expect("joined").is_ok());
    let mut scores = vec![f64::NAN; 2];
    while let Some((i, e, origin)) = results.recv().await {
        assert_eq!(origin, Origin::Worker("honest".into()), "never the liar's");
        scores[i] = e.unwrap().score;
    }
    let expected: Vec<f64> = (0..2).map(|seed| truth[&seed].score).collect();
    assert_eq!(scores, expected);
    let why = dispatcher.drop_reason(liar).expect("dropped with a reason");
    assert!(why.contains("differs from its re-execution"), "{why}");
    let (tx, _inbox) = mpsc::unbounded_channel();
    let refused = dispatcher.add_worker(1, "liar".into(), tx).unwrap_err();
    assert!(refused.contains("quarantined"), "{refused}");
    let stats = dispatcher.stats();
    assert_eq!((stats.mismatches, stats.quarantined), (1, 1), "{stats:?}");
}

#[tokio::test(start_paused = true)]
async fn a_worker_that_starts_lying_is_found_within_the_bound_and_no_lie_is_delivered() {
    // F = 0.25: P = 4, results 1, 5, 9, ... are re-executed. Honest for 5 results, then lying:
    // the first lie is result 6, so a re-execution of rank at most 6 + 4 - 1 = 9 finds it.
    let dispatcher = Dispatcher::new(verified(0.25));
    let keys = short_keys(12);
    let truth = truths(&keys);
    let (mut results, batch) = start(&dispatcher, 1, keys);
    settle().await;
    let (a, mut inbox_a) = add(&dispatcher, 12, "turncoat");
    let tasks = received(&mut inbox_a);
    assert_eq!(tasks.len(), 12);
    let (b, mut inbox_b) = add(&dispatcher, 12, "b");
    let true_answer = |t: &v1::Task| answer(t, truth[&seed_of(t)]);
    let answers = tasks[..10].iter().enumerate().map(|(i, t)| {
        if i < 5 {
            true_answer(t)
        } else {
            answer(t, plausible_lie(truth[&seed_of(t)], 4))
        }
    });
    // Ten results: the batch still lacks two, so only the sampled ranks are re-executed.
    dispatcher.complete(a, answers.collect());
    let checks = received(&mut inbox_b);
    let ranks: Vec<u64> = checks
        .iter()
        .map(|c| tasks.iter().position(|t| seed_of(t) == seed_of(c)).unwrap() as u64 + 1)
        .collect();
    assert_eq!(ranks, vec![1, 5, 9]);
    dispatcher.complete(b, checks.iter().map(true_answer).collect());
    for _ in 0..400 {
        if dispatcher.stats().mismatches == 1 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let why = dispatcher.drop_reason(a).expect("quarantined");
    assert!(why.contains("(its result 9)"), "{why}");
    // Results 1 to 5 were verified (by result 5) and delivered; none of the lies was.
    let mut delivered = 0;
    while let Ok((i, e, origin)) = results.try_recv() {
        assert_eq!(origin, Origin::Worker("turncoat".into()));
        assert_eq!(e.unwrap().score, truth[&seed_of(&tasks[i])].score);
        assert!(i < 5, "result {} was a lie", i + 1);
        delivered += 1;
    }
    assert_eq!(delivered, 5);
    // Its five held lies and its two unanswered tasks go to the honest worker.
    let again = received(&mut inbox_b);
    assert_eq!(again.len(), 7);
    dispatcher.complete(b, again.iter().map(true_answer).collect());
    for _ in 0..400 {
        if batch.is_finished() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
        settle().await;
    }
    assert!(batch.await.expect("joined").is_ok());
}

#[test]
fn no_worker_may_call_itself_local() {
    let hello = v1::Hello {
        api_version: proto::API_VERSION,
        model_version: sim_core::MODEL_VERSION,
        slots: 1,
        name: "local".into(),
    };
    let status = coordinator::service::work::check_hello(&hello).unwrap_err();
    assert_eq!(status.code(), tonic::Code::InvalidArgument);
    assert!(status.message().contains("reserved"), "{status:?}");
}
