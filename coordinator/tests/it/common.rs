//! What the integration tests of the coordinator share: the `arlequin` binary and the checks of
//! its exit status and output.

use assert_cmd::Command;
use serde_json::Value;

/// The `arlequin` binary of this build, with the logging variable removed.
pub fn arlequin() -> Command {
    let mut c = Command::cargo_bin("arlequin").expect("the arlequin binary is built");
    c.env_remove("ARLEQUIN_LOG");
    c
}

/// Runs `arlequin args`, which must succeed; its standard output.
pub fn ok(args: &[&str]) -> String {
    let out = arlequin().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "arlequin {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// Runs `arlequin args`, which must exit 2 without printing a result; its standard error.
pub fn bad_input(args: &[&str]) -> String {
    let out = arlequin().args(args).output().unwrap();
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(out.status.code(), Some(2), "arlequin {args:?}: {stderr}");
    assert!(out.stdout.is_empty(), "arlequin {args:?} printed a result");
    stderr
}

/// `s` parsed as JSON.
pub fn json(s: &str) -> Value {
    serde_json::from_str(s).unwrap_or_else(|e| panic!("not JSON ({e}): {s}"))
}
