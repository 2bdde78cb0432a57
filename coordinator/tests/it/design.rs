//! `arlequin design` and `arlequin grammar` through the real binary: bad input is refused with
//! the allowed values (exit 2) and nothing is overwritten; the result does not depend on the
//! thread count; the grammar prints in irace's format.

use super::common::arlequin;

const SMALL: &[&str] = &[
    "design",
    "--method",
    "chocolate",
    "--mission",
    "aggregation-xor",
    "--budget",
    "1400",
    "--seed",
    "5",
    "--duration",
    "10",
    "--robots",
    "6",
    "--assess",
    "3",
    "--json",
];

pub(super) fn bad(args: &[&str]) -> String {
    let out = arlequin().args(args).output().expect("runs");
    assert_eq!(
        out.status.code(),
        Some(2),
        "exit code for {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn with(args: &[&str], key: &str, value: &str) -> Vec<String> {
    let mut v: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let at = v.iter().position(|a| a == key).expect("key present");
    v[at + 1] = value.to_string();
    v
}

fn strs(v: &[String]) -> Vec<&str> {
    v.iter().map(String::as_str).collect()
}

#[test]
fn bad_design_input_names_what_is_allowed() {
    let e = bad(&strs(&with(SMALL, "--budget", "1000")));
    assert!(e.contains("1350"), "the minimum budget is stated: {e}");
    let e = bad(&strs(&with(SMALL, "--method", "irace")));
    assert!(e.contains("chocolate"), "{e}");
    let e = bad(&strs(&with(SMALL, "--mission", "aggregation")));
    assert!(
        e.contains("aggregation-xor") && e.contains("foraging"),
        "{e}"
    );
    let mut args = SMALL.to_vec();
    args.extend(["--test", "anova"]);
    assert!(bad(&args).contains("f-test"));
}

#[test]
fn an_unusable_store_directory_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, b"not a store").unwrap();
    let mut args = SMALL.to_vec();
    let store = file.join("store");
    args.extend(["--store", store.to_str().unwrap()]);
    let e = bad(&args);
    assert!(e.contains("store"), "{e}");
    assert_eq!(
        std::fs::read(&file).unwrap(),
        b"not a store",
        "nothing overwritten"
    );
}

#[test]
fn the_design_does_not_depend_on_the_thread_count() {
    let run = |threads: &str| {
        let mut args = SMALL.to_vec();
        args.extend(["--threads", threads]);
        let out = arlequin().args(&args).output().expect("runs");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let mut v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let one = run("1");
    assert_eq!(one, run("2"));
    assert!(one["budget_used"].as_u64().unwrap() <= 1400);
    assert!(one["best"].as_str().unwrap().starts_with("--nstates"));
    assert_eq!(one["assessment"]["scores"].as_array().unwrap().len(), 3);
}

#[test]
fn the_grammars_print_in_irace_format() {
    let out = arlequin().args(["grammar", "chocolate"]).output().unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    let params = text
        .lines()
        .filter(|l| !l.starts_with('#') && l.contains('"'))
        .count();
    assert_eq!(params, 133);
    assert!(text.contains("N0x0") && text.contains("NumStates - 2"));
    let out = arlequin()
        .args(["grammar", "arlequin", "--json"])
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["parameters"].as_array().unwrap().len(), 121);
    assert!(bad(&["grammar", "vanilla"]).contains("chocolate, arlequin"));
}

#[test]
fn an_evostick_design_gives_a_network_that_eval_accepts() {
    let dir = tempfile::tempdir().unwrap();
    let out = arlequin()
        .args([
            "design",
            "--method",
            "evostick",
            "--mission",
            "foraging",
            "--budget",
            "1000",
            "--seed",
            "2",
            "--duration",
            "5",
            "--robots",
            "4",
            "--assess",
            "2",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["budget_used"].as_u64(),
        Some(1000),
        "one generation of 100 x 10"
    );
    let weights = v["best_weights"].as_array().expect("weights").clone();
    assert_eq!(weights.len(), 50);
    let file = dir.path().join("net.json");
    std::fs::write(&file, serde_json::json!({ "weights": weights }).to_string()).unwrap();
    let out = arlequin()
        .args([
            "eval",
            "--mission",
            "foraging",
            "--duration",
            "5",
            "--robots",
            "4",
            "--runs",
            "2",
            "--json",
            "--network",
        ])
        .arg(&file)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let e: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(e["network"].as_str().unwrap().split(' ').count() == 50);
    std::fs::write(&file, "1 2 3").unwrap();
    let out = arlequin()
        .args(["eval", "--mission", "foraging", "--network"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("50 weights"));
    assert!(
        bad(&[
            "design",
            "--method",
            "evostick",
            "--mission",
            "foraging",
            "--budget",
            "999"
        ])
        .contains("generation")
    );
}

#[test]
fn eval_and_assessment_take_the_pseudo_reality_model() {
    let base = [
        "eval",
        "--mission",
        "foraging",
        "--fsm",
        "--nstates 1 --s0 2",
        "--runs",
        "3",
        "--duration",
        "10",
        "--json",
        "--model",
    ];
    let run = |model: &str| {
        let mut args = base.to_vec();
        args.push(model);
        let out = arlequin().args(&args).output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["model"], model);
        v["runs"].clone()
    };
    assert_ne!(run("design"), run("pseudo-reality"));
    let mut args = base.to_vec();
    args.push("reality");
    assert!(bad(&args).contains("pseudo-reality"));
    let mut design = SMALL.to_vec();
    design.extend(["--assess-model", "pseudo-reality"]);
    let out = arlequin().args(&design).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["assessment"]["model"], "pseudo-reality");
}
