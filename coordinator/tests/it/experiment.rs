//! `arlequin experiment` and `arlequin report` through the real binary: a tiny study runs,
//! resumes from its store without simulating again, refuses another configuration, and its
//! report writes Markdown, HTML, SVG and PNG; configuration errors exit 2 naming the key.

use super::common::arlequin;
use std::path::Path;
use std::time::Instant;

const TINY: &str = r#"
missions = ["aggregation-xor"]
methods = ["chocolate", "evostick"]
designs = 2
budget = 2000
assessment_seeds = 3
seed = 11
robots = 5
duration = 5
"#;

fn write_config(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).expect("write the configuration");
    path
}

fn experiment(config: &Path, out: &Path) -> std::process::Output {
    arlequin()
        .args(["experiment", "--threads", "2", "--json", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .output()
        .expect("runs")
}

#[test]
fn tiny_experiment_runs_resumes_and_reports() {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path(), "tiny.toml", TINY);
    let out = tmp.path().join("study");

    let started = Instant::now();
    let first = experiment(&config, &out);
    let first_time = started.elapsed();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&first.stdout).unwrap();
    assert_eq!(summary["designs"], 4);
    assert_eq!(summary["designs_resumed"], 0);
    assert!(summary["simulated_now"].as_u64().unwrap() > 0);
    let results = std::fs::read_to_string(out.join("results.json")).unwrap();
    let value: serde_json::Value = serde_json::from_str(&results).unwrap();
    let designs = value["designs"].as_array().unwrap();
    assert_eq!(designs.len(), 4);
    for d in designs {
        assert_eq!(d["design_model_scores"].as_array().unwrap().len(), 3);
        assert_eq!(d["pseudo_reality_scores"].as_array().unwrap().len(), 3);
        assert!(!d["best"].as_str().unwrap().is_empty());
        assert_eq!(d["mission"], "aggregation-xor");
    }
    assert!(designs.iter().any(|d| d["method"] == "evostick"
        && d["best_weights"].as_array().is_some_and(|w| w.len() == 50)));
    assert_ne!(designs[0]["seed"], designs[1]["seed"]);
    assert!(out.join("config.toml").exists());

    // Re-running resumes from the store: nothing simulated, same results.
    let started = Instant::now();
    let second = experiment(&config, &out);
    let second_time = started.elapsed();
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&second.stdout).unwrap();
    assert_eq!(summary["designs_resumed"], 4);
    assert_eq!(summary["simulated_now"], 0);
    assert!(
        second_time < first_time,
        "{second_time:?} vs {first_time:?}"
    );
    assert_eq!(
        std::fs::read_to_string(out.join("results.json")).unwrap(),
        results
    );

    // Another configuration on the same directory is refused, naming the key.
    let other = write_config(
        tmp.path(),
        "other.toml",
        &TINY.replace("seed = 11", "seed = 12"),
    );
    let refused = experiment(&other, &out);
    assert_eq!(refused.status.code(), Some(2));
    let err = String::from_utf8_lossy(&refused.stderr);
    assert!(
        err.contains("different configuration") && err.contains("seed"),
        "{err}"
    );

    // The report.
    let report = arlequin().arg("report").arg(&out).output().unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    let svg = std::fs::read_to_string(out.join("aggregation-xor.svg")).unwrap();
    assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
    let png = std::fs::read(out.join("aggregation-xor.png")).unwrap();
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"));
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("## aggregation-xor"), "{md}");
    assert!(md.contains("median") && md.contains("chocolate") && md.contains("evostick"));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>") && html.contains("aggregation-xor.svg"));

    // The medians in the markdown are those of the designs' mean scores.
    let json = arlequin()
        .args(["report", "--json"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(json.status.success());
    let report: serde_json::Value = serde_json::from_slice(&json.stdout).unwrap();
    let methods = report["report"]["missions"][0]["methods"]
        .as_array()
        .unwrap();
    assert_eq!(methods.len(), 2);
    for (k, m) in methods.iter().enumerate() {
        let name = m["method"].as_str().unwrap();
        let means: Vec<f64> = designs
            .iter()
            .filter(|d| d["method"] == name)
            .map(|d| {
                let s = d["design_model_scores"].as_array().unwrap();
                s.iter().map(|x| x.as_f64().unwrap()).sum::<f64>() / s.len() as f64
            })
            .collect();
        let median = (means[0] + means[1]) / 2.0;
        let reported = m["design_model"]["median"].as_f64().unwrap();
        assert!((reported - median).abs() < 1e-9, "method {k}");
        assert!(md.contains(&format!("{median:.4}")), "{median:.4} in\n{md}");
    }
    let tests = report["report"]["missions"][0]["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 1);
    assert_eq!(tests[0]["pairs"], 2);
}

fn refused(text: &str) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let config = write_config(tmp.path(), "bad.toml", text);
    let out = experiment(&config, &tmp.path().join("out"));
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!tmp.path().join("out").exists(), "nothing is created");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn configuration_errors_name_the_key() {
    let e = refused(&format!("{TINY}colour = 3\n"));
    assert!(e.contains("colour"), "{e}");
    let e = refused(&TINY.replace("\"evostick\"", "\"evolution\""));
    assert!(
        e.contains("methods") && e.contains("evolution") && e.contains("chocolate, evostick"),
        "{e}"
    );
    let e = refused(&TINY.replace("designs = 2", "designs = 0"));
    assert!(e.contains("designs"), "{e}");
    let e = refused(&TINY.replace("budget = 2000", "budget = 1500"));
    assert!(e.contains("budget") && e.contains("1000"), "{e}");
    let e = refused(&TINY.replace("[\"aggregation-xor\"]", "[\"xor\"]"));
    assert!(e.contains("missions") && e.contains("foraging"), "{e}");
    let e = refused(&TINY.replace("budget = 2000", "budget = \"lots\""));
    assert!(e.contains("budget"), "{e}");
}
