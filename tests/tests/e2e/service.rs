//! The distributed service with real processes: a design across workers equals the embedded
//! design; killed and frozen workers and a coordinator killed twice do not change the result,
//! and flushed evaluations are not recomputed; bad tokens and malformed specs get the right
//! status while the coordinator keeps serving; SIGTERM drains and exits.

use super::cluster::{self, Coordinator, Worker};
use proto::v1;
use std::process::Command;
use std::time::Duration;

/// A small real design (the smallest elitist Chocolate budget is 1350).
const BUDGET: u64 = 1500;
const SEED: u64 = 11;
const ROBOTS: u32 = 10;
const DURATION_S: f64 = 20.0;

fn spec() -> v1::JobSpec {
    v1::JobSpec {
        method: "chocolate".into(),
        mission: "foraging".into(),
        robots: ROBOTS,
        duration_s: DURATION_S,
        budget: BUDGET,
        seed: SEED,
        ..Default::default()
    }
}

/// What defines a design: (text, mean, runs) of every elite, and the budget used.
type Design = (Vec<(String, f64, u64)>, u64);

fn design_of(r: &v1::JobResult) -> Design {
    (
        r.elites
            .iter()
            .map(|e| (e.text.clone(), e.mean_score, e.runs))
            .collect(),
        r.budget_used,
    )
}

/// The same design run by `arlequin design` (embedded), computed once per test binary.
fn embedded() -> &'static Design {
    static DESIGN: std::sync::OnceLock<Design> = std::sync::OnceLock::new();
    DESIGN.get_or_init(|| {
        let out = Command::new(tests::arlequin_bin())
            .args(["design", "--method", "chocolate", "--mission", "foraging"])
            .args(["--budget", &BUDGET.to_string(), "--seed", &SEED.to_string()])
            .args(["--robots", &ROBOTS.to_string(), "--duration", "20"])
            .args(["--assess", "0", "--threads", "2", "--json"])
            .output()
            .expect("arlequin design runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let r: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        let elites = r["elites"]
            .as_array()
            .expect("elites")
            .iter()
            .map(|e| {
                (
                    e["fsm"].as_str().expect("fsm").to_owned(),
                    e["race_mean"].as_f64().expect("mean"),
                    e["race_runs"].as_u64().expect("runs"),
                )
            })
            .collect();
        (elites, r["budget_used"].as_u64().expect("budget_used"))
    })
}

const JOB_TIMEOUT: Duration = Duration::from_secs(240);

#[test]
fn a_design_across_three_workers_equals_the_embedded_design() {
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let _workers: Vec<Worker> = (0..3)
        .map(|_| Worker::start(dir.path(), &coordinator.url(), 1, &[]))
        .collect();
    let rt = cluster::runtime();
    let (result, last_event, info) = rt.block_on(async {
        let mut client = cluster::client(&coordinator.url()).await;
        let id = cluster::submit(&mut client, spec()).await;
        // Follow it to its end: the last event of Watch is the job as Get then sees it.
        let mut events = client
            .watch(v1::JobRequest { id })
            .await
            .expect("watch")
            .into_inner();
        let mut last = None;
        while let Some(event) = events.message().await.expect("a watch event") {
            last = event.job;
        }
        let result = cluster::wait_result(&mut client, id, JOB_TIMEOUT).await;
        (
            result,
            last.expect("events"),
            cluster::get(&mut client, id).await,
        )
    });
    assert_eq!(&design_of(&result), embedded());
    assert_eq!(last_event.state, v1::JobState::Finished as i32);
    assert_eq!(last_event, info, "the final Watch event equals Get");
    let progress = last_event.progress.expect("progress");
    assert_eq!(progress.budget_used, result.budget_used);
}

#[test]
fn a_killed_and_a_frozen_worker_do_not_change_the_result() {
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let workers: Vec<Worker> = (0..3)
        .map(|_| Worker::start(dir.path(), &coordinator.url(), 1, &[]))
        .collect();
    let rt = cluster::runtime();
    let result = rt.block_on(async {
        let mut client = cluster::client(&coordinator.url()).await;
        let id = cluster::submit(&mut client, spec()).await;
        cluster::wait_for_runs(&mut client, id, BUDGET / 4, JOB_TIMEOUT).await;
        workers[0].signal("KILL");
        cluster::wait_for_runs(&mut client, id, BUDGET / 2, JOB_TIMEOUT).await;
        // Frozen for good: only keepalive and the silence timeout can move its runs on.
        workers[1].signal("STOP");
        cluster::wait_result(&mut client, id, JOB_TIMEOUT).await
    });
    assert_eq!(&design_of(&result), embedded());
    let log = coordinator.log_text();
    // The killed worker and the frozen one: the job could not finish before the frozen
    // worker's run moved on, because a race step needs every result.
    assert!(
        log.matches("worker dropped").count() >= 2,
        "the coordinator did not drop both workers:\n{log}"
    );
}

#[test]
fn a_coordinator_killed_twice_resumes_to_the_same_result_without_recomputing() {
    let dir = tempfile::tempdir().expect("temp dir");
    let store = dir.path().join("store");
    let first = Coordinator::start(&store, "127.0.0.1:0", &[]);
    let addr = first.addr.clone();
    let url = first.url();
    let _workers: Vec<Worker> = (0..2)
        .map(|_| Worker::start(dir.path(), &url, 1, &[]))
        .collect();
    let rt = cluster::runtime();
    let id = rt.block_on(async {
        let mut client = cluster::client(&url).await;
        let id = cluster::submit(&mut client, spec()).await;
        cluster::wait_for_runs(&mut client, id, BUDGET / 3, JOB_TIMEOUT).await;
        id
    });
    first.kill();
    let second = Coordinator::start(&store, &addr, &[]);
    rt.block_on(async {
        let mut client = cluster::client(&url).await;
        cluster::wait_for_runs(&mut client, id, 2 * BUDGET / 3, JOB_TIMEOUT).await;
    });
    second.kill();
    let third = Coordinator::start(&store, &addr, &[]);
    let result = rt.block_on(async {
        let mut client = cluster::client(&url).await;
        cluster::wait_result(&mut client, id, JOB_TIMEOUT).await
    });
    assert_eq!(&design_of(&result), embedded());
    let log_path = third.log.clone();
    let done = third.terminate(Duration::from_secs(15));
    assert!(done.is_some_and(|s| s.success()), "SIGTERM did not stop it");
    let log = std::fs::read_to_string(&log_path).expect("log");
    let opened = log
        .lines()
        .find(|l| l.contains("store opened") && l.contains("evaluations="))
        .expect("store opened line");
    let stored_at_start = cluster::last_field(opened, "evaluations").expect("count");
    let stopped = log
        .lines()
        .find(|l| l.contains("stopped") && l.contains("evaluations="))
        .expect("stopped line");
    let stored_at_end = cluster::last_field(stopped, "evaluations").expect("count");
    let simulated = cluster::last_field(&log, "simulated").expect("job finished line");
    // Every simulation of the last life added a new evaluation: none of the evaluations
    // flushed before the kills was run again.
    assert!(stored_at_start > 0, "nothing survived the kills:\n{log}");
    assert_eq!(
        simulated,
        stored_at_end - stored_at_start,
        "the last coordinator re-ran stored evaluations:\n{log}"
    );
}

#[test]
fn a_module_generation_on_workers_equals_the_embedded_one() {
    let dir = tempfile::tempdir().expect("temp dir");
    let embedded_file = dir.path().join("embedded.json");
    let out = Command::new(tests::arlequin_bin())
        .args([
            "modules",
            "generate",
            "--budget-per-design",
            "1000",
            "--designs",
            "2",
        ])
        .args([
            "--reevaluations",
            "2",
            "--seed",
            "4",
            "--robots",
            "3",
            "--duration",
            "3",
        ])
        .arg("--out")
        .arg(&embedded_file)
        .output()
        .expect("arlequin runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let embedded: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&embedded_file).expect("module set"))
            .expect("JSON");

    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let _workers: Vec<Worker> = (0..2)
        .map(|_| Worker::start(dir.path(), &coordinator.url(), 1, &[]))
        .collect();
    let rt = cluster::runtime();
    let result = rt.block_on(async {
        let mut client = cluster::client(&coordinator.url()).await;
        let spec = v1::JobSpec {
            method: "modules".into(),
            robots: 3,
            duration_s: 3.0,
            budget: 1000,
            seed: 4,
            designs: 2,
            reevaluations: 2,
            ..Default::default()
        };
        let id = cluster::submit(&mut client, spec).await;
        cluster::wait_result(&mut client, id, JOB_TIMEOUT).await
    });
    assert_eq!(result.elites.len(), 6);
    let served: serde_json::Value =
        serde_json::from_str(&result.module_set_json).expect("module set JSON");
    assert_eq!(served["modules"], embedded["modules"]);
}

#[test]
fn a_job_without_workers_says_it_waits_and_a_cancelled_one_says_so() {
    let dir = tempfile::tempdir().expect("temp dir");
    let coordinator = Coordinator::start(&dir.path().join("store"), "127.0.0.1:0", &[]);
    let rt = cluster::runtime();
    rt.block_on(async {
        let mut client = cluster::client(&coordinator.url()).await;
        let id = cluster::submit(&mut client, spec()).await;
        // No worker: the job says it waits, with its runs queued.
        let started = std::time::Instant::now();
        let info = loop {
            let info = cluster::get(&mut client, id).await;
            if info.queued_runs > 0 || started.elapsed() > Duration::from_secs(30) {
                break info;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        };
        assert_eq!(info.state, v1::JobState::Running as i32);
        assert!(info.waiting_for_workers && info.workers == 0, "{info:?}");
        assert!(info.queued_runs > 0, "{info:?}");
        // Cancelled: the answer is cancelled, or cancelling until it stops; then cancelled.
        let answer = client
            .cancel(v1::JobRequest { id })
            .await
            .expect("cancel")
            .into_inner();
        let states = [
            v1::JobState::Cancelled as i32,
            v1::JobState::Cancelling as i32,
        ];
        assert!(states.contains(&answer.state), "{answer:?}");
        let end = cluster::wait_for_runs(&mut client, id, u64::MAX, Duration::from_secs(30)).await;
        let end = if end.state == v1::JobState::Cancelling as i32 {
            tokio::time::sleep(Duration::from_secs(2)).await;
            cluster::get(&mut client, id).await
        } else {
            end
        };
        assert_eq!(end.state, v1::JobState::Cancelled as i32, "{end:?}");
        assert!(!end.waiting_for_workers);
    });
}
