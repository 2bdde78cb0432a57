//! The module-parts file: the modules of some behaviours, or some designs of some behaviours, of
//! one module generation plan, written by `arlequin modules generate --behaviours LIST
//! [--design-range A..B]`, and their merge into a module set. Parts let a generation too long
//! for one sitting (the paper's 6 x 10 x 20 000 runs) be split by behaviour, or by design,
//! across machines or days: a design depends only on the plan, the behaviour and its index, and
//! a behaviour's module only on its designs, so merged parts equal the set of the whole pipeline.
//!
//! ```json
//! { "format": "arlequin-module-parts", "version": 1,
//!   "plan": { "budget_per_design": 20000, "designs": 10, "reevaluations": 20, "seed": 1,
//!             "robots": 20, "ticks": 1200 },
//!   "modules": [ { "behaviour": "stop", ... as in a module set ... } ],
//!   "designs": [ { "behaviour": "phototaxis", "design": 0, "weights": [50 numbers],
//!                  "reevaluation_mean": -61.2 } ] }
//! ```
//! Modules are listed in behaviour-id order, each behaviour at most once; designs (optional) in
//! (behaviour id, design) order, each at most once, of behaviours that have no module in the
//! file. A parts file is never read as a module set (its `format` differs), so a partial set
//! cannot be used by mistake.

use crate::modules::pipeline::{DesignOutcome, ModulePlan, choose_module};
use crate::modules::{self, Module, ModuleError, ModuleSet, N_MODULES};
use serde::{Deserialize, Serialize};
use sim_core::controllers::neural::Network;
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
    /// Some single designs of other behaviours, in (behaviour id, design) order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub designs: Vec<DesignPart>,
}

/// One design of a behaviour: what [`crate::modules::pipeline::choose_module`] needs of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DesignPart {
    /// The behaviour's name.
    pub behaviour: String,
    /// The design's index, below the plan's `designs`.
    pub design: u32,
    /// The 50 weights of the network EvoStick chose, in [`sim_core::controllers::neural::Network`]
    /// order.
    pub weights: Vec<f64>,
    /// Its mean score over the plan's re-evaluation seeds (finite).
    pub reevaluation_mean: f64,
}

impl DesignPart {
    /// The part of a design outcome.
    pub fn of(outcome: &DesignOutcome) -> DesignPart {
        DesignPart {
            behaviour: BEHAVIOUR_NAMES[outcome.behaviour].to_owned(),
            design: outcome.design,
            weights: outcome.network.weights().to_vec(),
            reevaluation_mean: outcome.reevaluation_mean,
        }
    }

    fn behaviour_id(&self) -> usize {
        BEHAVIOUR_NAMES
            .iter()
            .position(|b| *b == self.behaviour)
            .expect("validated parts hold known behaviours")
    }
}

impl ModuleParts {
    /// The parts holding `modules` of `plan`, validated; `origin` names the source in errors.
    pub fn new(
        plan: ModulePlan,
        modules: Vec<Module>,
        designs: Vec<DesignPart>,
        origin: &str,
    ) -> Result<ModuleParts, ModuleError> {
        let parts = ModuleParts {
            format: FORMAT.to_owned(),
            version: VERSION,
            plan,
            modules,
            designs,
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

    /// Checks format, version, and the modules: at least one module or design, behaviours in id
    /// order without repetition, each a valid module (weights, provenance) whose provenance
    /// matches the plan; designs as [`ModuleParts::validate_designs`] says.
    pub fn validate(&self, file: &str) -> Result<(), ModuleError> {
        if self.format != FORMAT || self.version != VERSION {
            let message = format!(
                "must be \"{FORMAT}\" version {VERSION}, found \"{}\" version {}",
                self.format, self.version
            );
            return Err(modules::invalid(file, "format", message));
        }
        if self.modules.is_empty() && self.designs.is_empty() {
            return Err(modules::invalid(
                file,
                "modules",
                "holds no module and no design; a parts file holds 1 to 6 behaviours or some designs",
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
        self.validate_designs(file)
    }

    /// Checks the designs: known behaviours without a module in the file, indices below the
    /// plan's `designs`, (behaviour id, design) strictly increasing, 50 valid weights, a finite
    /// mean.
    fn validate_designs(&self, file: &str) -> Result<(), ModuleError> {
        let mut previous: Option<(usize, u32)> = None;
        for (i, d) in self.designs.iter().enumerate() {
            let field = |name: &str| format!("designs[{i}].{name}");
            let Some(id) = BEHAVIOUR_NAMES.iter().position(|b| *b == d.behaviour) else {
                let message = format!(
                    "unknown behaviour \"{}\"; allowed: {}",
                    d.behaviour,
                    modules::behaviour_list()
                );
                return Err(modules::invalid(file, field("behaviour"), message));
            };
            if self.modules.iter().any(|m| m.behaviour == d.behaviour) {
                let message = format!(
                    "\"{}\" also has a module in this file; a behaviour comes whole or by designs",
                    d.behaviour
                );
                return Err(modules::invalid(file, field("behaviour"), message));
            }
            if d.design >= self.plan.designs {
                let message = format!(
                    "{} is not a design index of the plan (0..{})",
                    d.design, self.plan.designs
                );
                return Err(modules::invalid(file, field("design"), message));
            }
            if previous.is_some_and(|p| (id, d.design) <= p) {
                let message = format!(
                    "design {} of \"{}\" is out of order or repeated; designs appear at most once, by behaviour id then index",
                    d.design, d.behaviour
                );
                return Err(modules::invalid(file, field("design"), message));
            }
            previous = Some((id, d.design));
            if let Err(e) = Network::from_slice(&d.weights) {
                let message = format!("{e}; a design has 50 finite weights in [-5, 5]");
                return Err(modules::invalid(file, field("weights"), message));
            }
            if !d.reevaluation_mean.is_finite() {
                let message = format!("{} is not a finite number", d.reevaluation_mean);
                return Err(modules::invalid(file, field("reevaluation_mean"), message));
            }
        }
        Ok(())
    }
}

/// What the parts give of one behaviour while merging.
enum Slot<'a> {
    Empty,
    /// A whole module, from a file.
    Whole(&'a str, &'a Module),
    /// Some of its designs, each with the file it came from.
    Designs(Vec<Option<(&'a str, &'a DesignPart)>>),
}

/// Merges parts files (each `(file name, parts)`) of one plan into the module set: every
/// behaviour exactly once across the parts, whole or by all its designs. Errors name the
/// files: a plan that differs, a behaviour or design found twice, the behaviours or designs
/// missing.
pub fn merge(parts: &[(String, ModuleParts)]) -> Result<ModuleSet, ModuleError> {
    let Some((first_file, first)) = parts.first() else {
        return Err(modules::invalid(
            "<merge>",
            "parts",
            "no parts file given; merge takes the parts files of all six behaviours",
        ));
    };
    let plan = first.plan;
    let mut slots: Vec<Slot<'_>> = (0..N_MODULES).map(|_| Slot::Empty).collect();
    for (file, p) in parts {
        if p.plan != plan {
            let message = format!(
                "{:?} differs from the plan of {first_file} ({plan:?}); only parts of one plan merge",
                p.plan
            );
            return Err(modules::invalid(file, "plan", message));
        }
        for module in &p.modules {
            let id = BEHAVIOUR_NAMES
                .iter()
                .position(|b| *b == module.behaviour)
                .expect("validated parts hold known behaviours");
            match &slots[id] {
                Slot::Empty => slots[id] = Slot::Whole(file, module),
                Slot::Whole(other, _) => {
                    let message = format!("behaviour \"{}\" is also in {other}", module.behaviour);
                    return Err(modules::invalid(file, "modules", message));
                }
                Slot::Designs(d) => {
                    let other = d.iter().flatten().next().expect("a design").0;
                    let message = format!(
                        "behaviour \"{}\" also has designs in {other}; a behaviour comes whole or by designs",
                        module.behaviour
                    );
                    return Err(modules::invalid(file, "modules", message));
                }
            }
        }
        for d in &p.designs {
            let id = d.behaviour_id();
            if matches!(slots[id], Slot::Empty) {
                slots[id] = Slot::Designs(vec![None; plan.designs as usize]);
            }
            match &mut slots[id] {
                Slot::Designs(list) => {
                    let slot = &mut list[d.design as usize];
                    if let Some((other, _)) = slot {
                        let message = format!(
                            "design {} of \"{}\" is also in {other}",
                            d.design, d.behaviour
                        );
                        return Err(modules::invalid(file, "designs", message));
                    }
                    *slot = Some((file, d));
                }
                Slot::Whole(other, _) => {
                    let message = format!(
                        "behaviour \"{}\" has a whole module in {other}; a behaviour comes whole or by designs",
                        d.behaviour
                    );
                    return Err(modules::invalid(file, "designs", message));
                }
                Slot::Empty => unreachable!("filled above"),
            }
        }
    }
    let mut missing = Vec::new();
    let mut modules = Vec::with_capacity(N_MODULES);
    for (id, slot) in slots.iter().enumerate() {
        match slot {
            Slot::Empty => missing.push(BEHAVIOUR_NAMES[id].to_owned()),
            Slot::Whole(_, module) => modules.push((*module).clone()),
            Slot::Designs(list) => {
                let absent: Vec<String> = (0..list.len())
                    .filter(|&k| list[k].is_none())
                    .map(|k| k.to_string())
                    .collect();
                if !absent.is_empty() {
                    missing.push(format!(
                        "designs [{}] of {}",
                        absent.join(", "),
                        BEHAVIOUR_NAMES[id]
                    ));
                    continue;
                }
                let designs: Vec<(f64, Network)> = list
                    .iter()
                    .map(|d| {
                        let d = d.expect("checked").1;
                        let network =
                            Network::from_slice(&d.weights).expect("validated parts hold networks");
                        (d.reevaluation_mean, network)
                    })
                    .collect();
                modules.push(choose_module(&plan, id, &designs));
            }
        }
    }
    if !missing.is_empty() {
        let message = format!(
            "no part holds {}; a module set needs all six behaviours, each whole or by all its designs",
            missing.join(", ")
        );
        return Err(modules::invalid("<merge>", "modules", message));
    }
    ModuleSet::new(modules, "<merge>")
}
