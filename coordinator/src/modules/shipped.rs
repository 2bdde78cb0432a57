//! The module set Arlequin uses when none is given, embedded in the binary so that it works from
//! any directory and in the container images.
//!
//! It is `data/modules/paper-seed1.json`: the set of the paper's protocol (master seed 1, 10
//! EvoStick designs of 20 000 runs per behaviour, best of 20 re-evaluations) made under the
//! present simulation model (version 2, whose neural controllers read gray floors as real e-pucks
//! do), merged from the parts in `data/modules/parts/` (the test `shipped_parts` holds it to
//! them). The earlier run of the same protocol under model version 1 stays, labelled, in
//! `data/modules/model1/`. Reports name the set they used, and [`read_or_default`] warns when a
//! set was trained under another model than this build's.

use crate::modules::{ModuleError, ModuleSet};
use std::path::Path;

/// Where the embedded set lives in the repository (how errors and reports name it).
pub const PATH: &str = "data/modules/paper-seed1.json";

/// The text of [`PATH`], as the repository holds it.
pub const TEXT: &str = include_str!("../../../data/modules/paper-seed1.json");

/// The shipped module set.
///
/// # Panics
/// Never for a build of this repository: the test `default_set_is_valid` parses [`TEXT`].
pub fn set() -> ModuleSet {
    ModuleSet::from_json(TEXT).expect("the shipped module set is valid")
}

/// The module set of the file at `path`, or the shipped set when no path is given.
pub fn read_or_default(path: Option<&Path>) -> Result<ModuleSet, ModuleError> {
    let set = match path {
        Some(path) => ModuleSet::read(path)?,
        None => set(),
    };
    let name = path.map_or_else(|| PATH.to_owned(), |p| p.display().to_string());
    for version in set.model_versions() {
        if version != sim_core::MODEL_VERSION {
            tracing::warn!(
                "module set {name} was trained under simulation model version {version}; this \
                 build simulates model version {}, so its modules may perform differently here",
                sim_core::MODEL_VERSION
            );
        }
    }
    Ok(set)
}

/// The fifty weights of each module of [`read_or_default`]'s set, in behaviour-id order.
pub fn weights_or_default(path: Option<&Path>) -> Result<Vec<Vec<f64>>, ModuleError> {
    Ok(read_or_default(path)?
        .modules
        .into_iter()
        .map(|m| m.weights)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_set_is_valid() {
        let set = set();
        assert_eq!(set.modules.len(), crate::modules::N_MODULES);
        // The embedded text is the file itself, so `--modules <PATH>` and no `--modules` design
        // the same.
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("..").join(PATH);
        assert_eq!(ModuleSet::read(file).unwrap(), set);
    }
}
