//! A study with a pseudo-reality ensemble through the real binary: its results hold the members
//! and their scores, a re-run reuses them from the store, and its report has the ensemble
//! section, figure and findings; an old results file (no ensemble) reads, writes back byte for
//! byte and reports without that section.

use super::common::arlequin;
use coordinator::study::ensemble;
use coordinator::study::results::Results;
use serde_json::Value;
use std::path::Path;

const TINY: &str = r#"
missions = ["aggregation-xor"]
methods = ["chocolate", "evostick"]
designs = 2
budget = 2000
assessment_seeds = 2
seed = 5
robots = 5
duration = 5
ensemble_members = 2
"#;

fn experiment(config: &Path, out: &Path) -> Value {
    let o = arlequin()
        .args(["experiment", "--threads", "2", "--json", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).expect("JSON")
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn experiment_with_an_ensemble_keeps_resumes_and_reports_it() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("tiny.toml");
    std::fs::write(&config, TINY).unwrap();
    let out = tmp.path().join("study");

    let first = experiment(&config, &out);
    assert!(first["simulated_now"].as_u64().unwrap() > 0);
    let text = std::fs::read_to_string(out.join("results.json")).unwrap();
    let value: Value = serde_json::from_str(&text).unwrap();
    let members = value["ensemble"].as_array().unwrap();
    assert_eq!(members.len(), 2);
    let expected = ensemble::members(5, 2);
    for (m, e) in members.iter().zip(&expected) {
        let read: ensemble::Member = serde_json::from_value(m.clone()).unwrap();
        assert_eq!(&read, e);
    }
    assert_eq!(value["config"]["ensemble_members"], 2);
    let designs = value["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 4);
    for d in designs {
        let scores = d["ensemble_scores"].as_array().unwrap();
        assert_eq!(scores.len(), 2);
        for s in scores {
            assert_eq!(s.as_array().unwrap().len(), 2);
        }
    }

    // A re-run reads every score, the members' too, from the store.
    let second = experiment(&config, &out);
    assert_eq!(second["simulated_now"], 0);
    assert_eq!(second["designs_resumed"], 4);
    assert_eq!(
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        text
    );

    let report = arlequin()
        .args(["report", "--json"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let report: Value = serde_json::from_slice(&report.stdout).unwrap();
    let e = &report["report"]["ensemble"];
    assert_eq!(e["members"], 2);
    let mission = &e["missions"][0];
    assert_eq!(mission["mission"], "aggregation-xor");
    for m in mission["methods"].as_array().unwrap() {
        let name = m["method"].as_str().unwrap();
        let cell: Vec<&Value> = designs.iter().filter(|d| d["method"] == name).collect();
        for k in 0..2 {
            // Member k's drop: the median (of two designs, their mean) of the designs' drops.
            let drops: Vec<f64> = cell
                .iter()
                .map(|d| {
                    mean(&floats(&d["design_model_scores"]))
                        - mean(&floats(&d["ensemble_scores"][k]))
                })
                .collect();
            let reported = m["member_drops"][k].as_f64().unwrap();
            assert!((reported - mean(&drops)).abs() < 1e-9, "{name} member {k}");
        }
        let single = m["pseudo_reality_drop"].as_f64().unwrap();
        let median_drop = report["report"]["missions"][0]["methods"]
            .as_array()
            .unwrap()
            .iter()
            .find(|r| r["method"] == name)
            .unwrap()["median_drop"]
            .as_f64()
            .unwrap();
        assert_eq!(single, median_drop, "{name}");
    }
    let findings = mission["findings"].as_array().unwrap();
    // Least and most for each of the two methods, then the rank inversion.
    assert_eq!(findings.len(), 5);
    assert!(
        findings[4]["finding"]
            .as_str()
            .unwrap()
            .contains("rank inversion")
    );
    for f in findings {
        assert!(f["members_holding"].as_u64().unwrap() <= 2);
        assert_eq!(f["members"], 2);
    }
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        md.contains("### Across the pseudo-reality ensemble (2 members)"),
        "{md}"
    );
    assert!(
        md.contains("members where it holds") && md.contains("of 2 |"),
        "{md}"
    );
    assert!(md.contains("## The pseudo-reality ensemble"), "{md}");
    assert!(md.contains("aggregation-xor-ensemble.svg"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("aggregation-xor-ensemble.svg") && html.contains("rank inversion"));
    let svg = std::fs::read_to_string(out.join("aggregation-xor-ensemble.svg")).unwrap();
    assert!(svg.trim_start().starts_with("<svg"));
    let png = std::fs::read(out.join("aggregation-xor-ensemble.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
}

#[test]
fn experiment_results_without_an_ensemble_read_write_and_report_as_before() {
    let published = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/study/model1/results.json");
    let original = std::fs::read(&published).unwrap();
    let results = Results::read(&published).unwrap();
    assert!(results.ensemble.is_empty());
    assert_eq!(results.config.ensemble_members, 0);
    let tmp = tempfile::tempdir().unwrap();
    let copy = tmp.path().join("results.json");
    results.write(&copy).unwrap();
    assert!(std::fs::read(&copy).unwrap() == original, "byte for byte");

    let report = arlequin()
        .args(["report", "--json"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let report: Value = serde_json::from_slice(&report.stdout).unwrap();
    assert!(report["report"].get("ensemble").is_none());
    assert_eq!(report["files"].as_array().unwrap().len(), 6);
    let md = std::fs::read_to_string(tmp.path().join("report.md")).unwrap();
    assert!(!md.contains("ensemble"), "{md}");
    assert!(!tmp.path().join("foraging-ensemble.svg").exists());
}

#[test]
fn experiment_refuses_too_many_ensemble_members() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("bad.toml");
    std::fs::write(
        &config,
        TINY.replace("ensemble_members = 2", "ensemble_members = 101"),
    )
    .unwrap();
    let o = arlequin()
        .args(["experiment", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(tmp.path().join("out"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ensemble_members") && err.contains("100"),
        "{err}"
    );
    assert!(!tmp.path().join("out").exists());
}

/// One design record of a hand-made results file: one assessment seed per model.
fn record(method: &str, dm: f64, pr: f64, members: [f64; 3]) -> Value {
    serde_json::json!({
        "method": method, "mission": "aggregation-xor", "design": 0, "seed": 1,
        "best": "--nstates 1 --s0 0 --rwm0 5", "final_mean": dm, "final_runs": 1,
        "budget_used": 1, "design_model_scores": [dm], "pseudo_reality_scores": [pr],
        "ensemble_scores": members.map(|m| vec![m]),
    })
}

#[test]
fn experiment_report_counts_the_members_where_each_finding_holds() {
    let tmp = tempfile::tempdir().unwrap();
    let results = serde_json::json!({
        "format": "arlequin-experiment", "version": 1,
        "config": {
            "missions": ["aggregation-xor"], "methods": ["chocolate", "evostick"],
            "designs": 1, "budget": 2000, "assessment_seeds": 1, "seed": 1,
            "ensemble_members": 3,
        },
        "missions": ["aggregation-xor"], "methods": ["chocolate", "evostick"],
        "robots": 20, "durations_s": [180.0],
        "ensemble": ensemble::members(1, 3),
        "designs": [
            // Drops: pseudo-reality 0.05, members 0.1, 0, 0.3.
            record("chocolate", 0.5, 0.45, [0.4, 0.5, 0.2]),
            // Drops: pseudo-reality 0.3, members 0.05, 0.4, 0.5.
            record("evostick", 0.6, 0.3, [0.55, 0.2, 0.1]),
        ],
    });
    std::fs::write(tmp.path().join("results.json"), results.to_string()).unwrap();
    let out = arlequin()
        .args(["report", "--json"])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let mission = &report["report"]["ensemble"]["missions"][0];
    let found: Vec<(String, bool, u64)> = mission["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            (
                f["finding"].as_str().unwrap().to_owned(),
                f["in_pseudo_reality"].as_bool().unwrap(),
                f["members_holding"].as_u64().unwrap(),
            )
        })
        .collect();
    let expected = [
        ("chocolate drops least", true, 2),
        ("chocolate drops most", false, 1),
        ("evostick drops least", false, 1),
        ("evostick drops most", true, 2),
    ];
    for (f, (name, single, members)) in found.iter().zip(expected) {
        assert_eq!((f.0.as_str(), f.1, f.2), (name, single, members));
    }
    assert!(found[4].0.starts_with("rank inversion"));
    assert_eq!((found[4].1, found[4].2), (true, 2));
    let chocolate = &mission["methods"][0];
    let relative = floats(&chocolate["member_relative_drops"]);
    assert!((relative[2] - 0.6).abs() < 1e-12, "{relative:?}");
    assert_eq!(chocolate["drop"]["max"].as_f64().unwrap(), 0.5 - 0.2);
}
