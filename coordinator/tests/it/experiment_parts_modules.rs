//! A study's parts without Arlequin's cells do not need the module set: they run before the
//! set's file exists and merge with the Arlequin parts made once it does, into the bytes of the
//! unsplit run; a run that needs the missing set is refused with exit 2, creating nothing.

use super::experiment_parts::{experiment, merge, part};

#[test]
fn parts_without_arlequin_run_before_the_module_set_exists() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = |name: &str| tmp.path().join(name);
    let modules = dir("modules.json");
    let config = dir("study.toml");
    std::fs::write(
        &config,
        format!(
            "missions = [\"aggregation-xor\"]\nmethods = [\"chocolate\", \"arlequin\"]\n\
             designs = 1\nbudget = 2000\nassessment_seeds = 2\nseed = 3\nrobots = 5\n\
             duration = 5\nmodules = {:?}\n",
            modules.to_str().unwrap()
        ),
    )
    .unwrap();

    // The set does not exist yet: the whole study and an Arlequin part are refused.
    let (code, _, stderr) = experiment(&config, &dir("whole"), &[]);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("modules"), "{stderr}");
    assert!(!dir("whole").exists(), "nothing created");
    let arlequin_cell = ["--cells", "aggregation-xor:arlequin"];
    let (code, _, stderr) = experiment(&config, &dir("b"), &arlequin_cell);
    assert_eq!(code, Some(2), "{stderr}");
    // Chocolate's part runs.
    let a = part(
        &config,
        &dir("a"),
        &["--cells", "aggregation-xor:chocolate"],
        1,
    );

    // The set appears: Arlequin's part, then the merge equals the unsplit run.
    let reduced = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/modules-reduced.json");
    std::fs::copy(reduced, &modules).unwrap();
    let b = part(&config, &dir("b"), &arlequin_cell, 1);
    let (code, stderr) = merge(&[&b, &a], &dir("merged"));
    assert_eq!(code, Some(0), "{stderr}");
    let (code, _, stderr) = experiment(&config, &dir("whole"), &[]);
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(
        std::fs::read(dir("merged/results.json")).unwrap(),
        std::fs::read(dir("whole/results.json")).unwrap()
    );
}
