//! `arlequin report DIR --compare OTHER` through the real binary: two studies on the same seeds
//! (the second made from the first with known changes) are compared cell by cell and design by
//! design, cells of one study alone are named, ensemble members are compared only where both
//! studies have the same member, and studies on other seeds are refused without writing anything.

use super::common::arlequin;
use serde_json::Value;
use std::path::Path;

const TINY: &str = r#"
missions = ["aggregation-xor"]
methods = ["chocolate", "evostick"]
designs = 2
budget = 2000
assessment_seeds = 2
seed = 9
robots = 5
duration = 5
ensemble_members = 2
"#;

fn report(dir: &Path, other: &Path) -> std::process::Output {
    arlequin()
        .args(["report", "--json"])
        .arg(dir)
        .arg("--compare")
        .arg(other)
        .output()
        .expect("runs")
}

fn write(dir: &Path, value: &Value) {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("results.json"), value.to_string()).unwrap();
}

#[test]
fn report_compares_two_studies_on_the_same_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("tiny.toml");
    std::fs::write(&config, TINY).unwrap();
    let this = tmp.path().join("this");
    let o = arlequin()
        .args(["experiment", "--threads", "2", "--json", "--config"])
        .arg(&config)
        .arg("--out")
        .arg(&this)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(this.join("results.json")).unwrap()).unwrap();

    // The other study: Chocolate's designs only, each design-model score 1 higher, and a
    // second ensemble member drawn from another seed.
    let mut other = results.clone();
    let designs = other["designs"].as_array_mut().unwrap();
    designs.retain(|d| d["method"] == "chocolate");
    for d in designs.iter_mut() {
        for s in d["design_model_scores"].as_array_mut().unwrap() {
            *s = Value::from(s.as_f64().unwrap() + 1.0);
        }
    }
    other["ensemble"][1]["seed"] = Value::from(12345u64);
    let other_dir = tmp.path().join("other");
    write(&other_dir, &other);

    let o = report(&this, &other_dir);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out: Value = serde_json::from_slice(&o.stdout).unwrap();
    let c = &out["comparison"];
    assert_eq!(c["shared_members"], 1);
    assert_eq!(
        c["unshared"],
        serde_json::json!(["aggregation-xor:evostick"])
    );
    let cells = c["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 1);
    let cell = &cells[0];
    assert_eq!(
        (cell["mission"].as_str(), cell["method"].as_str()),
        (Some("aggregation-xor"), Some("chocolate"))
    );
    assert_eq!(cell["pairs"], 2);
    let f = |v: &Value| v.as_f64().unwrap();
    let (a, b) = (&cell["this"], &cell["other"]);
    assert!((f(&b["design_model_median"]) - f(&a["design_model_median"]) - 1.0).abs() < 1e-9);
    assert_eq!(a["pseudo_reality_median"], b["pseudo_reality_median"]);
    assert!((f(&b["median_drop"]) - f(&a["median_drop"]) - 1.0).abs() < 1e-9);
    let tests = cell["tests"].as_array().unwrap();
    assert_eq!(tests.len(), 3);
    assert!(
        (f(&tests[0]["pseudo_median"]) + 1.0).abs() < 1e-9,
        "{}",
        tests[0]
    );
    assert_eq!(tests[1]["n"], 0, "no pseudo-reality score differs");
    assert!(
        (f(&tests[2]["pseudo_median"]) + 1.0).abs() < 1e-9,
        "{}",
        tests[2]
    );
    assert_eq!(a["member_median_drops"].as_array().unwrap().len(), 1);
    assert_eq!(cell["members_with_lower_drop"], 1);
    let md = std::fs::read_to_string(this.join("comparison-other.md")).unwrap();
    assert!(md.contains("## aggregation-xor x chocolate"), "{md}");
    assert!(
        md.contains("in only one of the studies (not compared): aggregation-xor:evostick"),
        "{md}"
    );
    assert!(md.contains("in 1 of them"), "{md}");
}

#[test]
fn report_refuses_to_compare_studies_on_other_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let published = Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/study/model1/results.json");
    let results: Value =
        serde_json::from_str(&std::fs::read_to_string(published).unwrap()).unwrap();
    let this = tmp.path().join("this");
    write(&this, &results);
    let mut other = results.clone();
    other["designs"][0]["seed"] = Value::from(7u64);
    let other_dir = tmp.path().join("other");
    write(&other_dir, &other);
    let o = report(&this, &other_dir);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("has seed") && err.contains("not on the same seeds"),
        "{err}"
    );
    assert!(!this.join("report.md").exists() && !this.join("comparison-other.md").exists());

    // Studies with no cell in common.
    let mut disjoint = results.clone();
    disjoint["designs"] = Value::Array(vec![]);
    write(&other_dir, &disjoint);
    let o = report(&this, &other_dir);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("share no cell"));
}
