//! Repository-wide checks that are cheap to make mechanically: every Rust file opens with a `//!`
//! line, files stay within the size budget, sim-core depends on nothing impure, and
//! ARCHITECTURE.md and README.md keep naming what they must.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).expect("readable directory") {
        let path = entry.expect("directory entry").path();
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
        if path.is_dir() {
            if name != "target" && !name.starts_with('.') && !name.starts_with("target-") {
                rust_files(&path, out);
            }
        } else if name.ends_with(".rs") {
            out.push(path);
        }
    }
}

fn all_rust_files() -> Vec<PathBuf> {
    let root = tests::workspace_root();
    let mut files = Vec::new();
    for krate in ["proto", "sim-core", "coordinator", "worker", "tests"] {
        rust_files(&root.join(krate), &mut files);
    }
    assert!(files.len() > 20, "found only {} files", files.len());
    files
}

#[test]
fn every_rust_file_opens_with_a_module_doc() {
    let missing: Vec<_> = all_rust_files()
        .into_iter()
        .filter(|f| {
            !std::fs::read_to_string(f)
                .expect("utf-8 source")
                .starts_with("//!")
        })
        .collect();
    assert!(
        missing.is_empty(),
        "files without a leading //! line: {missing:?}"
    );
}

#[test]
fn files_stay_within_the_size_budget() {
    // Generated reference data (flat tables of uniform entries) is exempt.
    let too_long: Vec<_> = all_rust_files()
        .into_iter()
        .filter(|f| !f.components().any(|c| c.as_os_str() == "testdata"))
        .filter_map(|f| {
            let lines = std::fs::read_to_string(&f)
                .expect("utf-8 source")
                .lines()
                .count();
            (lines > 800).then_some((f, lines))
        })
        .collect();
    assert!(
        too_long.is_empty(),
        "files past 800 lines (split them): {too_long:?}"
    );
}

#[test]
fn sim_core_stays_pure() {
    let manifest =
        std::fs::read_to_string(tests::workspace_root().join("sim-core/Cargo.toml")).unwrap();
    let deps = manifest
        .split("[dependencies]")
        .nth(1)
        .expect("a dependencies table");
    let deps = deps.split("\n[").next().unwrap_or("");
    for forbidden in [
        "tokio",
        "tonic",
        "prost",
        "sled",
        "rayon",
        "proto",
        "coordinator",
    ] {
        assert!(
            !deps.lines().any(|l| l.trim_start().starts_with(forbidden)),
            "sim-core must not depend on {forbidden}"
        );
    }
    let mut files = Vec::new();
    rust_files(&tests::workspace_root().join("sim-core/src"), &mut files);
    for f in files {
        let source = std::fs::read_to_string(&f).unwrap();
        let text: String = source
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for forbidden in [
            "std::time",
            "std::fs",
            "std::net",
            "thread_rng",
            "StdRng",
            "SmallRng",
            "HashMap",
        ] {
            assert!(
                !text.contains(forbidden),
                "{} uses {forbidden}",
                f.display()
            );
        }
    }
}

#[test]
fn architecture_and_readme_name_what_they_must() {
    let root = tests::workspace_root();
    let arch = std::fs::read_to_string(root.join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    for krate in [
        "proto",
        "sim-core",
        "coordinator",
        "worker",
        "tests",
        "deploy",
    ] {
        assert!(
            arch.contains(&format!("`{krate}`")),
            "ARCHITECTURE.md does not describe `{krate}`"
        );
    }
    let readme = std::fs::read_to_string(root.join("README.md")).expect("README.md");
    assert!(
        readme.contains("cargo test --workspace"),
        "README.md gives the test command"
    );
    let ci = std::fs::read_to_string(root.join(".ci/run")).expect(".ci/run");
    assert!(
        ci.contains("cargo test --workspace"),
        ".ci/run runs the README's test command"
    );
}

#[test]
fn architecture_names_every_public_module_of_every_library() {
    let root = tests::workspace_root();
    let arch = std::fs::read_to_string(root.join("ARCHITECTURE.md")).expect("ARCHITECTURE.md");
    let mut missing = Vec::new();
    for lib in [
        "sim-core/src/lib.rs",
        "coordinator/src/lib.rs",
        "worker/src/lib.rs",
        "proto/src/lib.rs",
    ] {
        let text = std::fs::read_to_string(root.join(lib)).expect("lib.rs");
        for line in text.lines() {
            let Some(rest) = line.trim().strip_prefix("pub mod ") else {
                continue;
            };
            let name = rest.trim_end_matches([';', '{', ' ']);
            let named = [
                format!("{name}.rs"),
                format!("{name}/"),
                format!("`{name}`"),
                format!("{name} ("),
            ]
            .iter()
            .any(|form| arch.contains(form.as_str()));
            if !named {
                missing.push(format!("{lib}: {name}"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "public modules ARCHITECTURE.md does not name: {missing:?}"
    );
}
