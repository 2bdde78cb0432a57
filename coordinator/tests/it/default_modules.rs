//! The shipped module set as Arlequin's default, through the real binary: every command that
//! takes `--modules` gives without it what it gives with `--modules` naming the shipped file.

use super::common::arlequin;
use std::path::PathBuf;

fn shipped() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join(coordinator::modules::shipped::PATH)
}

/// Runs `args`, then `args --modules <shipped set>`, and returns both JSON outputs.
fn with_and_without(args: &[&str]) -> (serde_json::Value, serde_json::Value) {
    let run = |modules: bool| {
        let mut cmd = arlequin();
        cmd.args(args);
        if modules {
            cmd.arg("--modules").arg(shipped());
        }
        let o = cmd.output().unwrap();
        assert!(
            o.status.success(),
            "{args:?} (modules: {modules}): {}",
            String::from_utf8_lossy(&o.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&o.stdout).unwrap()
    };
    (run(false), run(true))
}

#[test]
fn arlequin_design_defaults_to_the_shipped_set() {
    let (default, given) = with_and_without(&[
        "design",
        "--method",
        "arlequin",
        "--mission",
        "foraging",
        "--budget",
        "1100",
        "--seed",
        "4",
        "--duration",
        "3",
        "--robots",
        "3",
        "--assess",
        "2",
        "--json",
    ]);
    assert!(default["best"].as_str().unwrap().starts_with("--nstates"));
    let shipped_name = format!("{} (shipped)", coordinator::modules::shipped::PATH);
    assert_eq!(default["modules"], shipped_name.as_str());
    for field in ["best", "budget_used", "elites", "assessment"] {
        assert_eq!(default[field], given[field], "{field}");
    }
}

#[test]
fn eval_arlequin_defaults_to_the_shipped_set() {
    // One phototaxis state: a valid Chocolate string too, so --arlequin says which it is.
    let fsm = "--nstates 1 --s0 2";
    let base = [
        "eval",
        "--mission",
        "phototaxis",
        "--runs",
        "3",
        "--duration",
        "5",
        "--robots",
        "4",
        "--json",
        "--fsm",
        fsm,
    ];
    let mut args = base.to_vec();
    args.push("--arlequin");
    let (default, given) = with_and_without(&args);
    assert_eq!(default["runs"], given["runs"]);
    assert_eq!(
        default["modules"],
        format!("{} (shipped)", coordinator::modules::shipped::PATH)
    );
    // Without --arlequin the same string is Chocolate's hand-coded phototaxis.
    let o = arlequin().args(base).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let chocolate: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_ne!(chocolate["runs"], default["runs"]);
    assert!(chocolate.get("modules").is_none(), "{chocolate}");
    // --arlequin needs an --fsm.
    let o = arlequin()
        .args(["eval", "--mission", "foraging", "--arlequin"])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn evidence_and_export_default_to_the_shipped_set() {
    let (default, given) = with_and_without(&[
        "modules",
        "evidence",
        "--seeds",
        "1",
        "--duration",
        "2",
        "--robots",
        "3",
        "--json",
    ]);
    assert_eq!(default, given);
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    let export = |dir: &PathBuf, modules: bool| {
        let mut cmd = arlequin();
        cmd.args(["modules", "export-neat", "--dir"]).arg(dir);
        if modules {
            cmd.arg("--modules").arg(shipped());
        }
        let o = cmd.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    export(&a, false);
    export(&b, true);
    for name in coordinator::modules::NEAT_FILE_NAMES {
        assert_eq!(
            std::fs::read(a.join(name)).unwrap(),
            std::fs::read(b.join(name)).unwrap(),
            "{name}"
        );
    }
}

#[test]
fn a_missing_module_set_is_named() {
    let o = arlequin()
        .args([
            "design",
            "--method",
            "arlequin",
            "--mission",
            "foraging",
            "--budget",
            "1100",
            "--modules",
            "no/such/set.json",
        ])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no/such/set.json"), "{err}");
}
