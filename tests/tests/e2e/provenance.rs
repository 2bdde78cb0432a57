//! Provenance: a store records which worker produced each evaluation; `arlequin store workers`
//! counts them and `arlequin store purge` removes exactly one worker's, after which the same
//! design on that store simulates exactly the purged evaluations again and ends the same.

use super::cluster::{self, Coordinator, Worker};
use super::liars::{JOB_TIMEOUT, LogOnPanic, design_embedded, design_of, embedded, spec};
use std::path::Path;
use std::process::Command;
use std::time::Duration;

fn store_command(args: &[&str], store: &Path) -> serde_json::Value {
    let out = Command::new(tests::arlequin_bin())
        .arg("store")
        .args(args)
        .arg("--store")
        .arg(store)
        .arg("--json")
        .output()
        .expect("arlequin runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "store {args:?}: {stderr}");
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn a_purge_removes_exactly_one_workers_evaluations_and_they_are_simulated_again() {
    let expected = embedded();
    let dir = tempfile::tempdir().expect("temp dir");
    let store = dir.path().join("store");
    let coordinator = Coordinator::start(&store, "127.0.0.1:0", &["--verify-fraction", "0"]);
    let guard = LogOnPanic(&coordinator);
    let url = coordinator.url();
    let _alpha = Worker::start(dir.path(), &url, 1, &["--name", "alpha"]);
    let _beta = Worker::start(dir.path(), &url, 1, &["--name", "beta"]);
    super::liars::wait_until("both workers connected", Duration::from_secs(30), || {
        coordinator.log_text().matches("worker connected").count() >= 2
    });
    let result = cluster::runtime().block_on(async {
        let mut client = cluster::client(&url).await;
        let id = cluster::submit(&mut client, spec()).await;
        cluster::wait_result(&mut client, id, JOB_TIMEOUT).await
    });
    assert_eq!(&design_of(&result), expected);
    drop(guard);
    let stopped = coordinator.terminate(Duration::from_secs(20));
    assert!(stopped.is_some_and(|s| s.success()), "{stopped:?}");

    let before = store_command(&["workers"], &store);
    let count = |v: &serde_json::Value, name: &str| v["workers"][name].as_u64().unwrap_or(0);
    let (alpha, beta) = (count(&before, "alpha"), count(&before, "beta"));
    assert!(alpha > 0 && beta > 0, "{before}");
    assert_eq!(before["workers"].as_object().map(|o| o.len()), Some(2));
    assert_eq!(before["without_provenance"], 0, "{before}");

    let purged = store_command(&["purge", "--worker", "alpha"], &store);
    assert_eq!(purged["worker"], "alpha");
    assert_eq!(purged["evaluations"].as_u64(), Some(alpha), "{purged}");
    let after = store_command(&["workers"], &store);
    assert_eq!(
        after["workers"],
        serde_json::json!({ "beta": beta }),
        "{after}"
    );

    // The same design on the store: alpha's evaluations are missing, so they are simulated
    // again (here, by this process), and the design is the same.
    let (design, report) = design_embedded(Some(&store));
    assert_eq!(&design, expected);
    assert_eq!(report["simulated_now"].as_u64(), Some(alpha), "{report}");
    assert_eq!(
        report["reused_from_store"].as_u64().map(|r| r > 0),
        Some(true)
    );
    let last = store_command(&["workers"], &store);
    let both = serde_json::json!({ "beta": beta, "local": alpha });
    assert_eq!(last["workers"], both, "{last}");
}
