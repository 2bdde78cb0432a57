//! A study in parts: `experiment --design-range/--cells/--part` in different directories, then
//! `experiment merge`, writes the very bytes of the unsplit study's results.json, which `report`
//! reads as usual; parts of another configuration, overlapping or missing designs, a results
//! file given as a part, a range beyond the configuration's designs and unknown cells are
//! refused by name; the range and cell parsers never panic and read back what they print.

use super::common::arlequin;
use coordinator::design_range;
use coordinator::study::select::parse_cell;
use proptest::prelude::*;
use std::path::{Path, PathBuf};

const STUDY: &str = r#"
missions = ["aggregation-xor"]
methods = ["chocolate", "evostick"]
designs = 3
budget = 2000
assessment_seeds = 2
seed = 5
robots = 5
duration = 5
ensemble_members = 2
"#;

/// `arlequin experiment --config CONFIG --out OUT MORE...`: exit code, stdout, stderr.
pub(super) fn experiment(
    config: &Path,
    out: &Path,
    more: &[&str],
) -> (Option<i32>, String, String) {
    let o = arlequin()
        .args(["experiment", "--threads", "2", "--json", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out)
        .args(more)
        .output()
        .expect("runs");
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// Runs a part and returns the path of its parts file (from the JSON summary).
pub(super) fn part(config: &Path, out: &Path, more: &[&str], designs: u64) -> PathBuf {
    let (code, stdout, stderr) = experiment(config, out, more);
    assert_eq!(code, Some(0), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(summary["designs"], designs, "{stdout}");
    assert!(
        !out.join("results.json").exists(),
        "a part writes no results.json"
    );
    PathBuf::from(summary["part"].as_str().expect("the part's path"))
}

/// `arlequin experiment merge PARTS... --out OUT`: exit code and stderr.
pub(super) fn merge(parts: &[&Path], out: &Path) -> (Option<i32>, String) {
    let o = arlequin()
        .args(["experiment", "merge"])
        .args(parts)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn parts_merge_into_the_unsplit_results_and_bad_parts_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name);
    let config = dir("study.toml");
    std::fs::write(&config, STUDY).unwrap();

    let (code, _, stderr) = experiment(&config, &dir("whole"), &[]);
    assert_eq!(code, Some(0), "{stderr}");
    let whole = std::fs::read(dir("whole/results.json")).unwrap();

    // Three parts, each in its own directory (its own store).
    let a = part(&config, &dir("a"), &["--design-range", "0..2"], 4);
    assert_eq!(a, dir("a/parts/designs-0-2.json"));
    let b = part(
        &config,
        &dir("b"),
        &[
            "--design-range",
            "2..3",
            "--cells",
            "aggregation-xor:chocolate",
        ],
        1,
    );
    assert_eq!(b, dir("b/parts/designs-2-3.aggregation-xor.chocolate.json"));
    let explicit = dir("c.json");
    let c = part(
        &config,
        &dir("c"),
        &[
            "--cells=aggregation-xor:evostick",
            "--design-range=2..3",
            "--part",
            explicit.to_str().unwrap(),
        ],
        1,
    );
    assert_eq!(c, explicit);

    // Merged in any order: the bytes of the unsplit run, and the report works.
    let (code, err) = merge(&[&c, &a, &b], &dir("merged"));
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(dir("merged/results.json")).unwrap() == whole);
    let report = arlequin()
        .arg("report")
        .arg(dir("merged"))
        .output()
        .unwrap();
    assert!(
        report.status.success(),
        "{}",
        String::from_utf8_lossy(&report.stderr)
    );
    assert!(dir("merged/report.md").exists());

    // Missing, doubled, of another configuration, not a part.
    let (code, err) = merge(&[&a, &b], &dir("x"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("missing") && err.contains("aggregation-xor:evostick designs 2..3"),
        "{err}"
    );
    let (code, err) = merge(&[&a, &b, &c, &b], &dir("x"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("overlap") && err.contains("design 2 of aggregation-xor:chocolate"),
        "{err}"
    );
    let text = std::fs::read_to_string(&c).unwrap();
    let other = dir("other.json");
    std::fs::write(&other, text.replace("\"budget\": 2000", "\"budget\": 3000")).unwrap();
    let (code, err) = merge(&[&a, &b, &other], &dir("x"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("different studies") && err.contains("budget"),
        "{err}"
    );
    let (code, err) = merge(&[&a, &dir("whole/results.json")], &dir("x"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("results file"), "{err}");
    assert!(!dir("x").exists(), "nothing is written");

    // Merging into a study directory of another configuration is refused.
    let (code, err) = merge(&[&a, &b, &c], &dir("whole"));
    assert_eq!(code, Some(0), "the same configuration: {err}");
    let changed = dir("changed.toml");
    std::fs::write(&changed, STUDY.replace("seed = 5", "seed = 6")).unwrap();
    let (code, _, err) = experiment(&changed, &dir("y"), &["--design-range", "0..1"]);
    assert_eq!(code, Some(0), "{err}");
    let (code, err) = merge(&[&a, &b, &c], &dir("y"));
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("different configuration"), "{err}");
}

#[test]
fn bad_ranges_and_cells_are_refused_before_anything_runs() {
    let tmp = tempfile::tempdir().unwrap();
    let config = tmp.path().join("study.toml");
    std::fs::write(&config, STUDY).unwrap();
    let out = tmp.path().join("out");
    for (more, expected) in [
        (
            &["--design-range", "1..4"][..],
            "the configuration has designs 0..3 (designs = 3)",
        ),
        (&["--design-range", "2..2"], "START < END"),
        (
            &["--cells", "foraging:chocolate"],
            "allowed: aggregation-xor:chocolate, aggregation-xor:evostick",
        ),
        (&["--cells", "aggregation-xor"], "expected MISSION:METHOD"),
        (
            &[
                "--cells",
                "aggregation-xor:chocolate,aggregation-xor:chocolate",
            ],
            "given twice",
        ),
    ] {
        let (code, _, err) = experiment(&config, &out, more);
        assert_eq!(code, Some(2), "{more:?}: {err}");
        assert!(err.contains(expected), "{more:?}: {err}");
        assert!(!out.exists(), "{more:?}: nothing is created");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    #[test]
    fn a_design_range_reads_back_and_never_panics(a in 0u32..2000, b in 0u32..2000, junk in ".{0,12}") {
        let parsed = design_range::parse(&format!("{a}..{b}"));
        if a < b {
            prop_assert_eq!(parsed, Ok(a..b));
        } else {
            prop_assert!(parsed.is_err());
        }
        let _ = design_range::parse(&junk);
        let _ = design_range::parse(&format!("{a}..{junk}"));
        let checked = design_range::check_within(&(a..a + 1), b, "the configuration", "designs");
        prop_assert_eq!(checked.is_ok(), a < b);
    }

    #[test]
    fn a_cell_reads_back_and_never_panics(mission in "[a-z-]{1,12}", method in "[a-z]{1,10}", junk in ".{0,16}") {
        let cell = parse_cell(&format!("{mission}:{method}")).unwrap();
        prop_assert_eq!(&cell.mission, &mission);
        prop_assert_eq!(&cell.method, &method);
        prop_assert_eq!(cell.to_string(), format!("{mission}:{method}"));
        prop_assert!(parse_cell(&mission).is_err());
        if let Ok(c) = parse_cell(&junk) {
            prop_assert_eq!(c.to_string(), junk);
        }
    }
}
