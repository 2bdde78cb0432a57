//! The module sets shipped in `data/modules/`.
//!
//! - `data/modules/parts/`: the parts of the paper-protocol set under this build's simulation
//!   model (model version 2: real gray ground readings), generated part by part. Each is a valid
//!   parts file of the paper's plan (master seed 1) and this model; no behaviour or design is
//!   there twice; their merge is `data/modules/paper-seed1.json`, Arlequin's default.
//! - `data/modules/model1/`: the earlier run of the same protocol under model version 1 (a gray
//!   ground input drawn from a narrow band), kept as a labelled earlier run: its parts merge to
//!   its set. It was Arlequin's default until the model-2 set was complete.

use std::path::{Path, PathBuf};

use coordinator::modules::ModuleSet;
use coordinator::modules::parts::{ModuleParts, merge};
use coordinator::modules::pipeline::ModulePlan;
use coordinator::modules::shipped;

/// The plan of `arlequin modules generate --seed 1` with every default, on model `model_version`.
const fn paper_plan(model_version: u32) -> ModulePlan {
    ModulePlan {
        budget_per_design: 20_000,
        designs: 10,
        reevaluations: 20,
        seed: 1,
        robots: 20,
        ticks: 1200,
        model_version,
    }
}

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every parts file of `dir`, by file name, each checked against `plan`.
fn parts_of(dir: &Path, plan: ModulePlan) -> Vec<(String, ModuleParts)> {
    let mut parts = Vec::new();
    for entry in std::fs::read_dir(dir).expect("the parts directory exists") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let p = ModuleParts::read(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p.plan, plan, "{}", path.display());
            parts.push((path.display().to_string(), p));
        }
    }
    parts.sort_by(|a, b| a.0.cmp(&b.0));
    parts
}

#[test]
fn the_model_1_parts_merge_to_the_model_1_set() {
    let parts = parts_of(&root().join("data/modules/model1/parts"), paper_plan(1));
    let merged = merge(&parts).unwrap_or_else(|e| panic!("{e}"));
    let shipped = ModuleSet::read(root().join("data/modules/model1/paper-seed1.json")).unwrap();
    assert_eq!(
        merged, shipped,
        "data/modules/model1/paper-seed1.json is not the merge of its parts"
    );
    assert!(
        shipped
            .modules
            .iter()
            .all(|m| m.provenance.model_version == 1)
    );
}

#[test]
fn the_model_2_parts_merge_to_the_default_set() {
    assert_eq!(
        sim_core::MODEL_VERSION,
        2,
        "a new model needs a new module set"
    );
    let parts = parts_of(
        &root().join("data/modules/parts"),
        paper_plan(sim_core::MODEL_VERSION),
    );
    let merged = merge(&parts).unwrap_or_else(|e| panic!("{e}"));
    let shipped = ModuleSet::read(root().join("data/modules/paper-seed1.json")).unwrap();
    assert_eq!(
        merged, shipped,
        "data/modules/paper-seed1.json is not the merge of the parts"
    );
    assert_eq!(shipped::PATH, "data/modules/paper-seed1.json");
    assert_eq!(shipped::set(), shipped);
    assert!(
        shipped
            .modules
            .iter()
            .all(|m| m.provenance.model_version == sim_core::MODEL_VERSION)
    );
}
