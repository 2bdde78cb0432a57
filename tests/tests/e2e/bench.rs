//! `arlequin bench --optimizer` and `arlequin bench --service` at small sizes: each runs to its
//! end and reports what it measured (the service at two verification fractions), and the
//! service's designs equal the embedded one; the `--simulated-workers` mode completes every run
//! and refuses bad flags.

use std::process::Command;

fn bench(args: &[&str]) -> serde_json::Value {
    let out = Command::new(tests::arlequin_bin())
        .arg("bench")
        .args(args)
        .arg("--json")
        .output()
        .expect("arlequin runs");
    assert!(
        out.status.success(),
        "bench {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn the_optimizer_bench_reports_its_overhead() {
    let r = bench(&["--optimizer", "--budget", "1500"]);
    assert_eq!(r["budget"], 1500);
    let told = r["runs_told"].as_u64().expect("runs told");
    assert!((1350..=1500).contains(&told), "{r}");
    assert!(
        r["overhead_us_per_run"].as_f64().is_some_and(|v| v > 0.0),
        "{r}"
    );
    assert!(
        r["simulation_ms_per_run"].as_f64().is_some_and(|v| v > 0.0),
        "{r}"
    );
    assert!(r["store_bytes"].as_u64().is_some_and(|v| v > 0), "{r}");
}

#[test]
fn the_service_bench_designs_the_same_and_measures_its_capacity() {
    let worker = tests::worker_bin();
    let r = bench(&[
        "--service",
        "--service-budget",
        "1350",
        "--service-reps",
        "1",
        "--duration",
        "10",
        "--workers",
        "1",
        "--worker-bin",
        worker.to_str().expect("UTF-8 path"),
        "--verify-fraction",
        "0,1",
    ]);
    assert_eq!(r["identical_designs"], true, "{r}");
    assert_eq!(r["reps"], 1);
    for key in [
        "median_embedded_runs_per_s",
        "median_service_runs_per_s",
        "capacity_runs_per_s",
    ] {
        assert!(r[key].as_f64().is_some_and(|v| v > 0.0), "{key}: {r}");
    }
    assert_eq!(r["capacity_runs"], 200_000);
    let points = r["verification"]
        .as_array()
        .expect("one point per fraction");
    let fractions: Vec<f64> = points
        .iter()
        .map(|p| p["verify_fraction"].as_f64().unwrap())
        .collect();
    assert_eq!(fractions, vec![0.0, 1.0], "{r}");
    for p in points {
        for key in ["median_service_runs_per_s", "capacity_runs_per_s"] {
            assert!(p[key].as_f64().is_some_and(|v| v > 0.0), "{key}: {r}");
        }
    }
}

#[test]
fn the_simulated_workers_bench_completes_every_run() {
    let r = bench(&[
        "--service",
        "--simulated-workers",
        "5",
        "--calibration-runs",
        "3",
        "--duration",
        "10",
        "--rounds",
        "60",
        "--delay-scale",
        "0.1",
    ]);
    assert_eq!(r["calibration_runs"], 3, "{r}");
    assert!(r["mean_delay_ms"].as_f64().is_some_and(|v| v > 0.0), "{r}");
    let levels = r["levels"].as_array().expect("levels");
    assert_eq!(levels.len(), 1, "{r}");
    let level = &levels[0];
    assert_eq!(level["workers"], 5, "{r}");
    // Four jobs of 60 / 4 batches of one run per worker.
    assert_eq!(level["runs"], 300, "{r}");
    for key in [
        "runs_per_s",
        "ideal_runs_per_s",
        "efficiency",
        "mean_hold_ms",
        "coordinator_rss_mb",
        "store_bytes_per_1000_evaluations",
    ] {
        assert!(level[key].as_f64().is_some_and(|v| v > 0.0), "{key}: {r}");
    }
    for key in ["dispatch_gap_median_ms", "dispatch_gap_p99_ms"] {
        assert!(level[key].as_f64().is_some_and(|v| v >= 0.0), "{key}: {r}");
    }
}

#[test]
fn the_simulated_workers_bench_refuses_bad_flags() {
    for (args, needle) in [
        (&["--simulated-workers", "0"][..], "--simulated-workers 0"),
        (
            &["--simulated-workers", "5", "--delay-scale", "0"][..],
            "--delay-scale",
        ),
    ] {
        let out = Command::new(tests::arlequin_bin())
            .args(["bench", "--service"])
            .args(args)
            .output()
            .expect("arlequin runs");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}
