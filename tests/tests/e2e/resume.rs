//! Process-level resumption: a design killed with SIGKILL (twice) and restarted on its store
//! ends with exactly the design and scores of an uninterrupted run with the same seed, and a
//! second process on a store in use is refused.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// A small but real design: the smallest elitist budget for the Chocolate grammar is 1350.
const ARGS: &[&str] = &[
    "design",
    "--method",
    "chocolate",
    "--mission",
    "foraging",
    "--budget",
    "1500",
    "--seed",
    "11",
    "--duration",
    "20",
    "--robots",
    "10",
    "--assess",
    "5",
    "--threads",
    "2",
    "--json",
];

fn design(store: &std::path::Path) -> serde_json::Value {
    let out = Command::new(tests::arlequin_bin())
        .args(ARGS)
        .arg("--store")
        .arg(store)
        .output()
        .expect("arlequin runs");
    assert!(
        out.status.success(),
        "design failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON report")
}

/// Starts a design and kills it with SIGKILL as soon as its progress log (one line every
/// 0.1 s) reports at least `runs` runs done; returns whether it was killed (rather than finished
/// first, which the thresholds below make impossible on any machine: they are well below the
/// budget and the kill follows the line at once).
fn killed_design(store: &std::path::Path, runs: u64) -> bool {
    use std::io::BufRead;
    let mut child = Command::new(tests::arlequin_bin())
        .args(ARGS)
        .arg("--store")
        .arg(store)
        .env("ARLEQUIN_PROGRESS_EVERY", "0.1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("arlequin starts");
    let stderr = child.stderr.take().expect("piped");
    let mut killed = false;
    for line in std::io::BufReader::new(stderr).lines() {
        let Ok(line) = line else { break };
        let done = line
            .split_whitespace()
            .find_map(|w| w.strip_prefix("done="))
            .and_then(|n| n.parse::<u64>().ok());
        if done.is_some_and(|d| d >= runs) {
            killed = child.kill().is_ok();
            break;
        }
    }
    let status = child.wait().expect("reaped");
    killed && !status.success()
}

fn stable(report: &serde_json::Value) -> serde_json::Value {
    // Everything that defines the design; timing and how much came from the store differ.
    serde_json::json!({
        "best": report["best"],
        "best_race_mean": report["best_race_mean"],
        "best_race_runs": report["best_race_runs"],
        "elites": report["elites"],
        "assessment": report["assessment"],
        "budget_used": report["budget_used"],
    })
}

#[test]
fn a_design_killed_twice_resumes_to_the_uninterrupted_result() {
    let base = tempfile::tempdir().expect("temp dir");
    let reference = design(&base.path().join("reference"));
    assert_eq!(
        reference["reused_from_store"].as_u64().map(|r| r < 1500),
        Some(true)
    );
    let total = reference["simulated_now"].as_u64().expect("count");

    let store = base.path().join("killed");
    // Killed once a fifth of the budget is done, then again past the half.
    assert!(
        killed_design(&store, 300),
        "the first run was killed mid-design"
    );
    assert!(
        killed_design(&store, 800),
        "the second run was killed mid-design"
    );
    let resumed = design(&store);
    assert_eq!(
        stable(&resumed),
        stable(&reference),
        "same design and scores as the uninterrupted run"
    );
    // Nothing flushed was simulated again: the last process simulated only what was missing.
    let last = resumed["simulated_now"].as_u64().expect("count");
    assert!(
        last < total,
        "the restart reused stored evaluations ({last} of {total} simulated again)"
    );

    // Resuming a finished design simulates nothing and reports the same result.
    let again = design(&store);
    assert_eq!(again["simulated_now"].as_u64(), Some(0));
    assert_eq!(stable(&again), stable(&reference));
}

#[test]
fn a_second_process_on_the_same_store_is_refused() {
    let base = tempfile::tempdir().expect("temp dir");
    let store = base.path().join("busy");
    let mut first = Command::new(tests::arlequin_bin())
        .args(ARGS)
        .arg("--store")
        .arg(&store)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("arlequin starts");
    // Wait until the first process has created the store.
    let started = Instant::now();
    while !store.join("arlequin.lock").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(200));
    let second = Command::new(tests::arlequin_bin())
        .args(ARGS)
        .arg("--store")
        .arg(&store)
        .output()
        .expect("runs");
    let _ = first.kill();
    let _ = first.wait();
    assert_eq!(
        second.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(err.contains("in use"), "{err}");
}

#[test]
fn a_store_of_another_design_is_refused_and_left_untouched() {
    let base = tempfile::tempdir().expect("temp dir");
    let store = base.path().join("other");
    design(&store);
    let out = Command::new(tests::arlequin_bin())
        .args(ARGS.iter().map(|a| if *a == "11" { "12" } else { a }))
        .arg("--store")
        .arg(&store)
        .output()
        .expect("runs");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("different design"), "{err}");
    // The original design is still there and complete.
    assert_eq!(design(&store)["simulated_now"].as_u64(), Some(0));
}

#[test]
fn sigterm_stops_a_design_cleanly_and_it_resumes() {
    let base = tempfile::tempdir().expect("temp dir");
    let store = base.path().join("terminated");
    let mut child = Command::new(tests::arlequin_bin())
        .args(ARGS)
        .arg("--store")
        .arg(&store)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("arlequin starts");
    // Once the store exists the design is under way (the signal handlers are set first).
    let started = Instant::now();
    while !store.join("arlequin.lock").exists() && started.elapsed() < Duration::from_secs(20) {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(500));
    let finished_early = child.try_wait().expect("status").is_some();
    if !finished_early {
        let status = Command::new("kill")
            .arg("-TERM")
            .arg(child.id().to_string())
            .status()
            .expect("kill runs");
        assert!(status.success());
    }
    let out = child.wait_with_output().expect("exits");
    if !finished_early && out.status.code() == Some(130) {
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("resume"), "{err}");
    } else {
        assert!(
            out.status.success() || out.status.code() == Some(130),
            "{:?}",
            out.status
        );
    }
    let resumed = design(&store);
    assert!(
        resumed["best"]
            .as_str()
            .expect("a design")
            .starts_with("--nstates")
    );
}

/// An EvoStick design: 5 generations of 100 individuals x 10 runs, then the post-evaluation.
const EVO_ARGS: &[&str] = &[
    "design",
    "--method",
    "evostick",
    "--mission",
    "foraging",
    "--budget",
    "5000",
    "--seed",
    "5",
    "--duration",
    "20",
    "--robots",
    "6",
    "--assess",
    "3",
    "--threads",
    "2",
    "--json",
];

fn run_evo(store: &std::path::Path) -> serde_json::Value {
    let out = Command::new(tests::arlequin_bin())
        .args(EVO_ARGS)
        .arg("--store")
        .arg(store)
        .output()
        .expect("runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON report")
}

#[test]
fn an_evolution_killed_mid_generation_resumes_to_the_uninterrupted_result() {
    let base = tempfile::tempdir().expect("temp dir");
    let reference = run_evo(&base.path().join("reference"));
    let store = base.path().join("killed");
    let mut child = Command::new(tests::arlequin_bin())
        .args(EVO_ARGS)
        .arg("--store")
        .arg(&store)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("starts");
    std::thread::sleep(Duration::from_millis(1500));
    let _ = child.kill();
    let _ = child.wait();
    let resumed = run_evo(&store);
    for field in [
        "best",
        "best_weights",
        "best_race_mean",
        "elites",
        "assessment",
        "budget_used",
    ] {
        assert_eq!(resumed[field], reference[field], "{field}");
    }
}
