//! `arlequin model-check`: a sample is deterministic whatever the thread count, two samples of
//! one model on different run seeds are compared, a shifted sample is found not equivalent (exit
//! 1), and samples that cannot be compared are refused with exit 2.

use super::common::{arlequin, bad_input, json, ok};
use std::path::Path;

/// A small sample: 3 PFSMs and 1 network, 6 runs of 10 s per cell on both missions.
fn sample(out: &Path, runs_seed: u32, threads: u32) -> String {
    ok(&[
        "model-check",
        "sample",
        "--out",
        out.to_str().unwrap(),
        "--pfsms",
        "3",
        "--networks",
        "1",
        "--seeds",
        "6",
        "--duration",
        "10",
        "--runs-seed",
        &runs_seed.to_string(),
        "--threads",
        &threads.to_string(),
    ])
}

#[test]
fn samples_are_deterministic_compared_and_a_shift_is_found() {
    let dir = tempfile::tempdir().unwrap();
    let (a, a2, b) = (
        dir.path().join("a.json"),
        dir.path().join("a2.json"),
        dir.path().join("b.json"),
    );
    assert!(sample(&a, 1, 1).contains("48 runs"));
    sample(&a2, 1, 2);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&a2).unwrap());
    sample(&b, 2, 0);
    let doc = json(&std::fs::read_to_string(&a).unwrap());
    assert_eq!(doc["controllers"].as_array().unwrap().len(), 4);
    assert_eq!(doc["cells"].as_array().unwrap().len(), 8);
    assert_eq!(doc["model_version"], sim_core::MODEL_VERSION);

    // The same model on other seeds: a comparison with every cell reported (its verdict on so
    // few runs is whatever chance gives; the exit code follows it).
    let out = arlequin()
        .args(["model-check", "compare", "--json"])
        .arg(&a)
        .arg(&b)
        .output()
        .unwrap();
    let c = json(&String::from_utf8(out.stdout).unwrap());
    assert_eq!(c["cells"].as_array().unwrap().len(), 8);
    let equivalent = c["equivalent"].as_bool().unwrap();
    assert_eq!(out.status.code(), Some(if equivalent { 0 } else { 1 }));
    for cell in c["cells"].as_array().unwrap() {
        let p = &cell["p"];
        assert!(p.is_null() || (0.0..=1.0).contains(&p.as_f64().unwrap()));
    }

    // Every FORAGING score raised by 5 objects: far beyond 3 se + 1 on such short runs.
    let mut shifted = json(&std::fs::read_to_string(&b).unwrap());
    for cell in shifted["cells"].as_array_mut().unwrap() {
        if cell["mission"] == "foraging" {
            for s in cell["scores"].as_array_mut().unwrap() {
                *s = (s.as_f64().unwrap() + 5.0).into();
            }
        }
    }
    let s = dir.path().join("shifted.json");
    std::fs::write(&s, shifted.to_string()).unwrap();
    let out = arlequin()
        .args(["model-check", "compare"])
        .arg(&a)
        .arg(&s)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("NOT equivalent") && text.contains("fails:"),
        "{text}"
    );
}

#[test]
fn samples_that_cannot_be_compared_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.json");
    sample(&a, 1, 0);
    let path = a.to_str().unwrap();
    let e = bad_input(&["model-check", "compare", path, path]);
    assert!(e.contains("another --runs-seed"), "{e}");
    // Control software that is not what the spec draws.
    let mut doc = json(&std::fs::read_to_string(&a).unwrap());
    doc["controllers"][0] = "--nstates 1 --s0 0 --rwm0 1".into();
    doc["spec"]["runs_seed"] = 9.into();
    let edited = dir.path().join("edited.json");
    std::fs::write(&edited, doc.to_string()).unwrap();
    let e = bad_input(&["model-check", "compare", path, edited.to_str().unwrap()]);
    assert!(e.contains("not the one its spec draws"), "{e}");
    let e = bad_input(&["model-check", "compare", path, "/nonexistent/sample.json"]);
    assert!(e.contains("cannot read"), "{e}");
    let e = bad_input(&[
        "model-check",
        "sample",
        "--out",
        path,
        "--missions",
        "nowhere",
    ]);
    assert!(e.contains("nowhere"), "{e}");
    let e = bad_input(&["model-check", "sample", "--out", path, "--seeds", "1"]);
    assert!(e.contains("--seeds"), "{e}");
}
