//! tests: the end-to-end test crate of the workspace.
//!
//! The tests live in `tests/e2e/`: repository-wide checks (every source file documents itself,
//! sim-core stays pure, ARCHITECTURE.md names every crate) and runs of the real `arlequin` binary.
//! The distributed-service tests run a coordinator and workers as separate processes.

/// The workspace root (this crate's parent directory).
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crate has a parent")
        .to_path_buf()
}

/// Path of the `arlequin` binary of this build, building it first if needed (the end-to-end
/// tests run the real binary as separate processes).
pub fn arlequin_bin() -> std::path::PathBuf {
    binary("coordinator", "arlequin")
}

/// Path of the `arlequin-worker` binary of this build, building it first if needed.
pub fn worker_bin() -> std::path::PathBuf {
    binary("worker", "arlequin-worker")
}

fn binary(package: &str, name: &str) -> std::path::PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    // target/<profile>/deps/<test> -> target/<profile>/<name>
    let profile_dir = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target profile directory");
    let bin = profile_dir.join(format!("{name}{}", std::env::consts::EXE_SUFFIX));
    if !bin.exists() || older_than_sources(&bin) {
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut cmd = std::process::Command::new(cargo);
        cmd.args(["build", "-p", package, "--bin", name]);
        if profile_dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        let status = cmd
            .current_dir(workspace_root())
            .status()
            .expect("cargo build runs");
        assert!(status.success(), "building {name} failed");
    }
    bin
}

/// Whether `bin` is older than any source file of the crates it is built from.
fn older_than_sources(bin: &std::path::Path) -> bool {
    fn newest(dir: &std::path::Path) -> std::time::SystemTime {
        let mut t = std::time::SystemTime::UNIX_EPOCH;
        if let Ok(entries) = std::fs::read_dir(dir) {
            for e in entries.flatten() {
                let p = e.path();
                let m = if p.is_dir() {
                    newest(&p)
                } else {
                    e.metadata().and_then(|m| m.modified()).unwrap_or(t)
                };
                t = t.max(m);
            }
        }
        t
    }
    let built = std::fs::metadata(bin)
        .and_then(|m| m.modified())
        .unwrap_or(std::time::SystemTime::UNIX_EPOCH);
    let root = workspace_root();
    [
        "coordinator/src",
        "sim-core/src",
        "proto/src",
        "proto/proto",
        "worker/src",
    ]
    .iter()
    .any(|d| newest(&root.join(d)) > built)
}
