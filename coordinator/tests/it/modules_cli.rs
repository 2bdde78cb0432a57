//! `arlequin modules generate` and the NEAT genome export and import through the real binary:
//! a generated set is valid and resumes from its store, bad plans are refused, and modules
//! round-trip through genome files.

use super::common::arlequin;
use super::design::bad;

#[test]
fn module_generation_writes_a_valid_set_and_resumes_from_its_store() {
    let dir = tempfile::tempdir().unwrap();
    let store = dir.path().join("store");
    let run = |out: &std::path::Path| {
        let o = arlequin()
            .args([
                "modules",
                "generate",
                "--budget-per-design",
                "1000",
                "--designs",
                "2",
                "--reevaluations",
                "2",
                "--seed",
                "4",
                "--robots",
                "3",
                "--duration",
                "3",
                "--out",
            ])
            .arg(out)
            .arg("--store")
            .arg(&store)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    let (a, b) = (dir.path().join("a.json"), dir.path().join("b.json"));
    run(&a);
    run(&b); // every design replays from the store
    let set = coordinator::modules::ModuleSet::read(&a).unwrap();
    assert_eq!(set.modules.len(), 6);
    assert_eq!(set.modules[0].provenance.design_scores.len(), 2);
    assert_eq!(
        std::fs::read(&a).unwrap(),
        std::fs::read(&b).unwrap(),
        "resumed generation is identical"
    );
    let neat = dir.path().join("neat");
    let o = arlequin()
        .args(["modules", "export-neat", "--modules"])
        .arg(&a)
        .arg("--dir")
        .arg(&neat)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(neat.join("antiphototaxis").exists() && neat.join("repulsion").exists());
    assert!(
        bad(&[
            "modules",
            "generate",
            "--budget-per-design",
            "999",
            "--out",
            "/tmp/x.json"
        ])
        .contains("generation")
    );
    // The evidence table: one row per behaviour, three summaries each.
    let o = arlequin()
        .args([
            "modules",
            "evidence",
            "--seeds",
            "2",
            "--robots",
            "3",
            "--duration",
            "3",
            "--json",
            "--modules",
        ])
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(rows.as_array().unwrap().len(), 6);
    assert_eq!(rows[1]["behaviour"], "stop");
    // Chocolate's stop behaviour does not move: the stop objective (minus displacement) is 0.
    assert_eq!(rows[1]["chocolate"]["mean"].as_f64(), Some(0.0));
    // An Arlequin PFSM over the generated modules.
    let arlequin_fsm = "--nstates 2 --s0 2 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.1 --s1 1";
    let o = arlequin()
        .args([
            "eval",
            "--mission",
            "foraging",
            "--runs",
            "2",
            "--duration",
            "3",
            "--robots",
            "3",
            "--json",
            "--fsm",
        ])
        .arg(arlequin_fsm)
        .arg("--modules")
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["fsm"], arlequin_fsm);
    let e = bad(&[
        "eval",
        "--mission",
        "foraging",
        "--fsm",
        "--nstates 1 --s0 0 --rwm0 5",
        "--modules",
        a.to_str().unwrap(),
    ]);
    assert!(e.contains("no behaviour parameters"), "{e}");
    // An Arlequin design over them.
    let o = arlequin()
        .args([
            "design",
            "--method",
            "arlequin",
            "--mission",
            "foraging",
            "--budget",
            "1100",
            "--seed",
            "3",
            "--duration",
            "3",
            "--robots",
            "3",
            "--assess",
            "2",
            "--json",
            "--modules",
        ])
        .arg(&a)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let best = v["best"].as_str().unwrap();
    assert!(
        best.starts_with("--nstates") && !best.contains("--rwm") && !best.contains("--att"),
        "{best}"
    );
    assert!(v["budget_used"].as_u64().unwrap() <= 1100);
}

#[test]
fn modules_round_trip_through_neat_genome_files() {
    let dir = tempfile::tempdir().unwrap();
    let set = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/modules-reduced.json");
    let genomes = dir.path().join("genomes");
    let o = arlequin()
        .args(["modules", "export-neat", "--modules"])
        .arg(&set)
        .arg("--dir")
        .arg(&genomes)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let back = dir.path().join("back.json");
    let o = arlequin()
        .args(["modules", "import-neat", "--dir"])
        .arg(&genomes)
        .arg("--out")
        .arg(&back)
        .args(["--reevaluations", "2", "--robots", "3", "--duration", "3"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let read = |p: &std::path::Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
    };
    let (original, imported) = (read(&set), read(&back));
    for k in 0..6 {
        assert_eq!(
            original["modules"][k]["weights"], imported["modules"][k]["weights"],
            "module {k}"
        );
        let p = &imported["modules"][k]["provenance"];
        assert_eq!(p["reevaluations"], 2);
        assert!(p["reevaluation_mean"].as_f64().unwrap().is_finite());
    }
    // A directory without the genome files: a clear error naming the file.
    let o = arlequin()
        .args(["modules", "import-neat", "--dir"])
        .arg(dir.path())
        .arg("--out")
        .arg(&back)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("exploration"));
}
