//! Splitting a module generation by behaviour or by design: `modules generate --behaviours
//! [--design-range]` writes parts files, `modules merge` builds from them exactly the module set
//! of the whole generation, and bad parts (a module set, overlapping or missing behaviours or
//! designs, another plan, modules out of order, unknown or of another plan inside a file) are
//! refused by name.

use super::common::arlequin;
use std::path::Path;

/// `modules generate` of a tiny plan (seed `seed`), optionally for some behaviours only.
fn generate(out: &Path, seed: &str, behaviours: Option<&str>) {
    generate_with(out, seed, behaviours, &[]);
}

/// `generate` with more arguments.
fn generate_with(out: &Path, seed: &str, behaviours: Option<&str>, more: &[&str]) {
    let mut cmd = arlequin();
    cmd.args([
        "modules",
        "generate",
        "--budget-per-design",
        "1000",
        "--designs",
        "2",
        "--reevaluations",
        "2",
        "--robots",
        "3",
        "--duration",
        "2",
        "--seed",
        seed,
        "--out",
    ])
    .arg(out);
    if let Some(b) = behaviours {
        cmd.args(["--behaviours", b]);
    }
    cmd.args(more);
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// `modules merge` of `parts` into `out`: its exit code and stderr.
fn merge(parts: &[&Path], out: &Path) -> (Option<i32>, String) {
    let o = arlequin()
        .args(["modules", "merge"])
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
fn merged_parts_equal_the_whole_generation_and_bad_parts_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    generate(&path("whole.json"), "7", None);
    generate(&path("a.json"), "7", Some("repulsion,stop"));
    generate(
        &path("b.json"),
        "7",
        Some("exploration,phototaxis,anti-phototaxis,attraction"),
    );
    let parts = coordinator::modules::parts::ModuleParts::read(path("a.json")).unwrap();
    let names: Vec<&str> = parts.modules.iter().map(|m| m.behaviour.as_str()).collect();
    assert_eq!(names, ["stop", "repulsion"], "behaviour-id order");
    assert_eq!(parts.plan.seed, 7);

    let (code, err) = merge(&[&path("b.json"), &path("a.json")], &path("merged.json"));
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read(path("merged.json")).unwrap(),
        std::fs::read(path("whole.json")).unwrap(),
        "merged parts are the whole generation's module set, byte for byte"
    );

    // The evidence of a parts file is the merged set's evidence, for its behaviours.
    let evidence = |flag: &str, file: &str| {
        let o = arlequin()
            .args(["modules", "evidence", "--seeds", "2", "--duration", "2"])
            .args(["--robots", "3", "--json", flag])
            .arg(path(file))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    let whole_rows = evidence("--modules", "whole.json");
    let part_rows = evidence("--parts", "a.json");
    assert_eq!(part_rows.as_array().unwrap().len(), 2);
    assert_eq!(part_rows[0], whole_rows[1], "stop");
    assert_eq!(part_rows[1], whole_rows[5], "repulsion");

    // Split by design too: the four behaviours of b.json, design 0 then design 1.
    let four = Some("exploration,phototaxis,anti-phototaxis,attraction");
    generate_with(&path("d0.json"), "7", four, &["--design-range", "0..1"]);
    generate_with(&path("d1.json"), "7", four, &["--design-range", "1..2"]);
    let d0 = coordinator::modules::parts::ModuleParts::read(path("d0.json")).unwrap();
    assert!(d0.modules.is_empty());
    assert_eq!(d0.designs.len(), 4);
    let (code, err) = merge(
        &[&path("d1.json"), &path("a.json"), &path("d0.json")],
        &path("merged-designs.json"),
    );
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(
        std::fs::read(path("merged-designs.json")).unwrap(),
        std::fs::read(path("whole.json")).unwrap(),
        "parts split by design merge into the whole generation's module set, byte for byte"
    );
    for (files, expected) in [
        (&["a.json", "d0.json"][..], "designs [1] of exploration"),
        (
            &["a.json", "d0.json", "d0.json"][..],
            "design 0 of \"exploration\" is also in",
        ),
        (
            &["b.json", "d0.json"][..],
            "a behaviour comes whole or by designs",
        ),
    ] {
        let files: Vec<_> = files.iter().map(|f| path(f)).collect();
        let refs: Vec<&Path> = files.iter().map(|f| f.as_path()).collect();
        let (code, err) = merge(&refs, &path("x.json"));
        assert_eq!(code, Some(2), "{err}");
        assert!(err.contains(expected), "{files:?}: {err}");
    }
    for (range, expected) in [
        ("1..3", "the plan has designs 0..2"),
        ("1..1", "START < END"),
    ] {
        let o = arlequin()
            .args(["modules", "generate", "--designs", "2", "--out"])
            .arg(path("y.json"))
            .args(["--design-range", range])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{range}: {err}");
    }

    // A parts file is not a module set, and a module set is not a parts file.
    let o = arlequin()
        .args(["modules", "export-neat", "--dir"])
        .arg(path("neat"))
        .arg("--modules")
        .arg(path("a.json"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("arlequin-modules"));
    let (code, err) = merge(&[&path("whole.json")], &path("x.json"));
    assert_eq!(code, Some(2));
    assert!(err.contains("complete module set"), "{err}");

    // Missing and overlapping behaviours.
    let (code, err) = merge(&[&path("a.json")], &path("x.json"));
    assert_eq!(code, Some(2));
    assert!(
        err.contains("exploration, phototaxis, anti-phototaxis, attraction"),
        "{err}"
    );
    let (code, err) = merge(&[&path("a.json"), &path("a.json")], &path("x.json"));
    assert_eq!(code, Some(2));
    assert!(err.contains("\"stop\" is also in"), "{err}");

    // Another plan (seed 8) does not merge.
    generate(
        &path("c.json"),
        "8",
        Some("exploration,phototaxis,anti-phototaxis,attraction"),
    );
    let (code, err) = merge(&[&path("a.json"), &path("c.json")], &path("x.json"));
    assert_eq!(code, Some(2));
    assert!(err.contains("only parts of one plan merge"), "{err}");
    assert!(!path("x.json").exists(), "nothing written on error");

    // A parts file edited by hand: its modules are checked against their names, order and plan.
    let text = std::fs::read_to_string(path("a.json")).unwrap();
    type Edit = fn(&mut serde_json::Value);
    let edits: [(&str, Edit); 3] = [
        ("out of order or repeated", |v| {
            v["modules"].as_array_mut().unwrap().reverse()
        }),
        ("unknown behaviour \"walk\"", |v| {
            v["modules"][0]["behaviour"] = "walk".into()
        }),
        ("differ from the file's plan", |v| {
            v["modules"][1]["provenance"]["seed"] = 8.into()
        }),
    ];
    for (expected, edit) in edits {
        let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
        edit(&mut v);
        std::fs::write(path("edited.json"), v.to_string()).unwrap();
        let err = coordinator::modules::parts::ModuleParts::read(path("edited.json"))
            .unwrap_err()
            .to_string();
        assert!(
            err.contains(expected) && err.contains("edited.json"),
            "{err}"
        );
    }

    // Unknown and repeated behaviour names.
    for (list, expected) in [
        ("stop,walk", "unknown behaviour \"walk\""),
        ("stop,stop", "given twice"),
    ] {
        let o = arlequin()
            .args(["modules", "generate", "--out"])
            .arg(path("y.json"))
            .args(["--behaviours", list])
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(expected), "{err}");
        assert!(!path("y.json").exists());
    }
}
