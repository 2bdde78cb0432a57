//! The parts of the paper-protocol module set in `data/modules/parts/`: each a valid parts file of
//! the paper's plan (master seed 1), no behaviour or design twice, all six behaviours there, and
//! their merge exactly the shipped set `data/modules/paper-seed1.json`, Arlequin's default.

use coordinator::default_modules;
use coordinator::module_parts::{ModuleParts, merge};
use coordinator::modules::ModuleSet;
use coordinator::pipeline::ModulePlan;

/// The plan of `arlequin modules generate --seed 1` with every default.
const PAPER_PLAN: ModulePlan = ModulePlan {
    budget_per_design: 20_000,
    designs: 10,
    reevaluations: 20,
    seed: 1,
    robots: 20,
    ticks: 1200,
};

#[test]
fn shipped_parts_are_of_the_paper_plan_and_merge() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../data/modules/parts");
    let mut parts = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("data/modules/parts exists") {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "json") {
            let p = ModuleParts::read(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(p.plan, PAPER_PLAN, "{}", path.display());
            parts.push((path.display().to_string(), p));
        }
    }
    parts.sort_by(|a, b| a.0.cmp(&b.0));
    assert!(!parts.is_empty(), "no parts in {}", dir.display());
    let merged = merge(&parts).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(merged.modules.len(), 6);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let shipped = ModuleSet::read(root.join("data/modules/paper-seed1.json")).unwrap();
    assert_eq!(
        merged, shipped,
        "data/modules/paper-seed1.json is not the merge of the parts"
    );
    assert_eq!(default_modules::PATH, "data/modules/paper-seed1.json");
    assert_eq!(default_modules::set(), shipped);
}
