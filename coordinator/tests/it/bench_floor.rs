//! `arlequin bench --floor`: every phase of both benchmark PFSMs timed against its floor on the
//! same recorded run, with the recording's data sizes; options it does not take are refused.

use super::common::{bad_input, json, ok};

#[test]
fn floor_bench_reports_every_phase_against_its_floor() {
    let r = json(&ok(&[
        "bench",
        "--floor",
        "--duration",
        "10",
        "--reps",
        "1",
        "--json",
    ]));
    let runs = r.as_array().expect("one entry per PFSM");
    assert_eq!(runs.len(), 2, "{r}");
    for (run, fsm) in runs.iter().zip(["exploration", "attraction"]) {
        assert_eq!(run["fsm"], fsm);
        assert_eq!(run["mission"], "aggregation-xor");
        assert_eq!(run["robots"], 20);
        assert_eq!(run["steps"], 100, "10 s of 10 steps, after placement");
        assert!(run["mean_near"].as_f64().unwrap() >= 0.0);
        let phases = run["phases"].as_array().unwrap();
        let names: Vec<&str> = phases
            .iter()
            .map(|p| p["phase"].as_str().unwrap())
            .collect();
        assert_eq!(
            names,
            [
                "proximity",
                "light",
                "ground",
                "range-and-bearing",
                "sensing (all, with gathering)",
                "physics"
            ]
        );
        for p in phases {
            let (this, floor) = (
                p["this_code_ns"].as_f64().unwrap(),
                p["floor_ns"].as_f64().unwrap(),
            );
            assert!(this > 0.0 && floor > 0.0, "{p}");
            assert!((p["ratio"].as_f64().unwrap() - this / floor).abs() < 1e-9 * (this / floor));
        }
    }
}

#[test]
fn floor_bench_refuses_what_it_does_not_measure() {
    let e = bad_input(&["bench", "--floor", "--robots", "100"]);
    assert!(e.contains("--robots"), "{e}");
    let e = bad_input(&["bench", "--floor", "--duration", "0"]);
    assert!(e.contains("--duration"), "{e}");
    let e = bad_input(&["bench", "--floor", "--mission", "flocking"]);
    assert!(e.contains("flocking"), "{e}");
}
