//! tests: the end-to-end test crate of the workspace.
//!
//! The tests live in `tests/e2e/`: repository-wide checks (every source file documents itself,
//! sim-core stays pure, ARCHITECTURE.md names every crate) and runs of the real `arlequin` binary.
//! Later, the distributed-service tests (coordinator and workers as separate processes) join them.

/// The workspace root (this crate's parent directory).
pub fn workspace_root() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("crate has a parent")
        .to_path_buf()
}
