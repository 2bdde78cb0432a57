//! The module-parts file: the modules of some behaviours of one module generation plan, written
//! by `arlequin modules generate --behaviours LIST`, and their merge into a module set. Parts let
//! a generation too long for one sitting (the paper's 6 x 10 x 20 000 runs) be split by
//! behaviour across machines or days: a behaviour's module depends only on the plan and the
//! behaviour, so merged parts equal the module set of the whole pipeline.
//!
//! ```json
//! { "format": "arlequin-module-parts", "version": 1,
//!   "plan": { "budget_per_design": 20000, "designs": 10, "reevaluations": 20, "seed": 1,
//!             "robots": 20, "ticks": 1200 },
//!   "modules": [ { "behaviour": "stop", ... as in a module set ... } ] }
//! ```
//! Modules are listed in behaviour-id order, each behaviour at most once. A parts file is never
//! read as a module set (its `format` differs), so a partial set cannot be used by mistake.

use crate::modules::{self, Module, ModuleError, ModuleSet, N_MODULES};
use crate::pipeline::ModulePlan;
use serde::{Deserialize, Serialize};
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use std::path::Path;

/// The value of the `format` field.
pub const FORMAT: &str = "arlequin-module-parts";
/// The only `version` this build reads and writes.
pub const VERSION: u64 = 1;

/// The document of a module-parts file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleParts {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// The generation plan every module of the file comes from.
    pub plan: ModulePlan,
    /// Some modules, in behaviour-id order, each behaviour at most once.
    pub modules: Vec<Module>,
}

impl ModuleParts {
    /// The parts holding `modules` of `plan`, validated; `origin` names the source in errors.
    pub fn new(
        plan: ModulePlan,
        modules: Vec<Module>,
        origin: &str,
    ) -> Result<ModuleParts, ModuleError> {
        let parts = ModuleParts {
            format: FORMAT.to_owned(),
            version: VERSION,
            plan,
            modules,
        };
        parts.validate(origin)?;
        Ok(parts)
    }

    /// Reads and validates the parts file at `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<ModuleParts, ModuleError> {
        let (file, text) = modules::read_text(path.as_ref())?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|source| ModuleError::Json {
                file: file.clone(),
                source,
            })?;
        // Format and version first, so that a module set or a newer document is refused by name.
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(modules::FORMAT) => {
                let message = format!(
                    "this is a complete module set (\"{}\"); merge takes parts files (\"{FORMAT}\"), written by `modules generate --behaviours`",
                    modules::FORMAT
                );
                return Err(modules::invalid(&file, "format", message));
            }
            _ => {
                let found = value
                    .get("format")
                    .map_or("nothing".into(), |v| v.to_string());
                let message = format!("must be \"{FORMAT}\", found {found}");
                return Err(modules::invalid(&file, "format", message));
            }
        }
        match value.get("version") {
            Some(v) if v.as_u64() == Some(VERSION) => {}
            other => {
                return Err(ModuleError::Version {
                    file,
                    found: other.map_or("nothing".into(), |v| v.to_string()),
                });
            }
        }
        let parts: ModuleParts =
            serde_json::from_value(value).map_err(|source| ModuleError::Json {
                file: file.clone(),
                source,
            })?;
        parts.validate(&file)?;
        Ok(parts)
    }

    /// Validates the parts and writes them to `path` (pretty JSON, exact round-trip floats).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), ModuleError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        self.validate(&file)?;
        let text = serde_json::to_string_pretty(self).expect("module parts always serialize");
        std::fs::write(path, text + "\n").map_err(|source| ModuleError::Io { file, source })
    }

    /// Checks format, version, and the modules: at least one, behaviours in id order without
    /// repetition, each a valid module (weights, provenance) whose provenance matches the plan.
    pub fn validate(&self, file: &str) -> Result<(), ModuleError> {
        if self.format != FORMAT || self.version != VERSION {
            let message = format!(
                "must be \"{FORMAT}\" version {VERSION}, found \"{}\" version {}",
                self.format, self.version
            );
            return Err(modules::invalid(file, "format", message));
        }
        if self.modules.is_empty() {
            return Err(modules::invalid(
                file,
                "modules",
                "holds no module; a parts file holds 1 to 6 behaviours",
            ));
        }
        let mut previous: Option<usize> = None;
        for (i, module) in self.modules.iter().enumerate() {
            let Some(id) = BEHAVIOUR_NAMES.iter().position(|b| *b == module.behaviour) else {
                let message = format!(
                    "unknown behaviour \"{}\"; allowed: {}",
                    module.behaviour,
                    modules::behaviour_list()
                );
                return Err(modules::invalid(
                    file,
                    format!("modules[{i}].behaviour"),
                    message,
                ));
            };
            if previous.is_some_and(|p| id <= p) {
                let message = format!(
                    "\"{}\" is out of order or repeated; behaviours appear at most once, in id order: {}",
                    module.behaviour,
                    modules::behaviour_list()
                );
                return Err(modules::invalid(
                    file,
                    format!("modules[{i}].behaviour"),
                    message,
                ));
            }
            previous = Some(id);
            module.validate_as(id, i, file)?;
            let p = &module.provenance;
            let plan = &self.plan;
            if (p.seed, p.budget_per_design, p.designs, p.reevaluations)
                != (
                    plan.seed,
                    plan.budget_per_design,
                    plan.designs,
                    plan.reevaluations,
                )
            {
                let message = format!(
                    "seed {}, budget_per_design {}, designs {}, reevaluations {} differ from the file's plan ({}, {}, {}, {})",
                    p.seed,
                    p.budget_per_design,
                    p.designs,
                    p.reevaluations,
                    plan.seed,
                    plan.budget_per_design,
                    plan.designs,
                    plan.reevaluations
                );
                return Err(modules::invalid(
                    file,
                    format!("modules[{i}].provenance"),
                    message,
                ));
            }
        }
        Ok(())
    }
}

/// Merges parts files (each `(file name, parts)`) of one plan into the module set: every
/// behaviour exactly once across the parts. Errors name the files: a plan that differs, a
/// behaviour found twice, the behaviours missing.
pub fn merge(parts: &[(String, ModuleParts)]) -> Result<ModuleSet, ModuleError> {
    let Some((first_file, first)) = parts.first() else {
        return Err(modules::invalid(
            "<merge>",
            "parts",
            "no parts file given; merge takes the parts files of all six behaviours",
        ));
    };
    let mut slots: [Option<(&str, &Module)>; N_MODULES] = [None; N_MODULES];
    for (file, p) in parts {
        if p.plan != first.plan {
            let message = format!(
                "{:?} differs from the plan of {first_file} ({:?}); only parts of one plan merge",
                p.plan, first.plan
            );
            return Err(modules::invalid(file, "plan", message));
        }
        for module in &p.modules {
            let id = BEHAVIOUR_NAMES
                .iter()
                .position(|b| *b == module.behaviour)
                .expect("validated parts hold known behaviours");
            if let Some((other, _)) = slots[id] {
                let message = format!("behaviour \"{}\" is also in {other}", module.behaviour);
                return Err(modules::invalid(file, "modules", message));
            }
            slots[id] = Some((file, module));
        }
    }
    let missing: Vec<&str> = (0..N_MODULES)
        .filter(|&k| slots[k].is_none())
        .map(|k| BEHAVIOUR_NAMES[k])
        .collect();
    if !missing.is_empty() {
        let message = format!(
            "no part holds {}; a module set needs all six behaviours",
            missing.join(", ")
        );
        return Err(modules::invalid("<merge>", "modules", message));
    }
    let modules = slots
        .into_iter()
        .map(|s| s.expect("checked").1.clone())
        .collect();
    ModuleSet::new(modules, "<merge>")
}
