//! A study in parts: the parts file that `arlequin experiment --design-range A..B [--cells
//! MISSION:METHOD,...]` writes (some designs of some cells, with everything that fixes their
//! results), and the merge of parts into the `results.json` of the whole study. A design depends
//! only on the configuration, its cell and its index (its seed is derived from them; see
//! [`crate::seeds::study_design_seed`]), so parts run in different directories or on different
//! machines merge into the very bytes an unsplit run writes.
//!
//! ```json
//! { "format": "arlequin-experiment-part", "version": 1,
//!   "config": { ... as in results.json ... }, "missions": [...], "methods": [...],
//!   "robots": 20, "durations_s": [180.0], "model_version": 2,
//!   "modules_sha256": "...",            // when the part holds Arlequin's cells
//!   "design_range": { "start": 0, "end": 5 },
//!   "cells": [ { "mission": "foraging", "method": "chocolate" } ],
//!   "designs": [ ... records as in results.json, by cell, then design index ... ] }
//! ```

use super::config::{self, Plan};
use super::results::{self, DesignRecord, Results, write_atomic};
use super::select::{Cell, Selection};
use crate::failure::Failure;
use crate::methods::Method;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// The value of the `format` field.
pub const FORMAT: &str = "arlequin-experiment-part";
/// The only `version` this build reads and writes.
pub const VERSION: u64 = 1;

/// The document of a parts file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Part {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// The configuration of the whole study.
    pub config: config::Config,
    /// The study's missions, in configuration order (as in `results.json`).
    pub missions: Vec<String>,
    /// The study's methods, in configuration order.
    pub methods: Vec<String>,
    /// Robots per run.
    pub robots: u32,
    /// Run length, seconds, per mission.
    pub durations_s: Vec<f64>,
    /// The simulation model version of the build that ran the part.
    pub model_version: u32,
    /// SHA-256 of Arlequin's module weights, when the part holds Arlequin's cells (the only ones
    /// that depend on them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modules_sha256: Option<String>,
    /// The designs of each cell the part holds (from 0, end excluded).
    pub design_range: Range<u32>,
    /// The cells the part holds, in configuration order.
    pub cells: Vec<Cell>,
    /// Every design of the part, by cell, then design index.
    pub designs: Vec<DesignRecord>,
}

/// SHA-256 (hex) of the modules' weights of `plan`, if it uses modules.
fn modules_sha256(plan: &Plan) -> Option<String> {
    let modules = plan.modules.as_ref()?;
    let mut hash = Sha256::new();
    for network in modules {
        hash.update((network.len() as u64).to_le_bytes());
        for w in network {
            hash.update(w.to_le_bytes());
        }
    }
    Some(hash.finalize().iter().map(|b| format!("{b:02x}")).collect())
}

/// The default parts file of `selection` in the study directory `dir`:
/// `DIR/parts/designs-A-B.json`, or `DIR/parts/designs-A-B.MISSION.METHOD+....json` for some
/// cells only.
pub fn default_path(dir: &Path, plan: &Plan, selection: &Selection) -> PathBuf {
    let range = &selection.designs;
    let mut name = format!("designs-{}-{}", range.start, range.end);
    if selection.cells.len() != plan.missions.len() * plan.methods.len() {
        let cells: Vec<String> = selection
            .cell_list(plan)
            .iter()
            .map(|c| format!("{}.{}", c.mission, c.method))
            .collect();
        name = format!("{name}.{}", cells.join("+"));
    }
    dir.join("parts").join(name + ".json")
}

impl Part {
    /// The part of `plan` holding `designs`, the records of `selection`.
    pub fn new(plan: &Plan, selection: &Selection, designs: Vec<DesignRecord>) -> Part {
        let header = Results::new(plan, Vec::new());
        Part {
            format: FORMAT.to_owned(),
            version: VERSION,
            config: header.config,
            missions: header.missions,
            methods: header.methods,
            robots: header.robots,
            durations_s: header.durations_s,
            model_version: sim_core::params::MODEL_VERSION,
            // Only Arlequin's cells depend on the modules: a part without them merges with
            // parts made before or after the module set changed.
            modules_sha256: selection
                .cells
                .iter()
                .any(|&(_, m)| plan.methods[m].method == crate::methods::Method::Arlequin)
                .then(|| modules_sha256(plan))
                .flatten(),
            design_range: selection.designs.clone(),
            cells: selection.cell_list(plan),
            designs,
        }
    }

    /// Reads and checks the parts file at `path` (exit 2 for anything wrong, naming the file).
    pub fn read(path: &Path) -> Result<Part, Failure> {
        let file = path.display().to_string();
        let text =
            std::fs::read_to_string(path).map_err(|e| Failure::usage(format!("{file}: {e}")))?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Failure::usage(format!("{file}: not a study parts file (JSON): {e}")))?;
        match value.get("format").and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(results::FORMAT) => {
                return Err(Failure::usage(format!(
                    "{file}: this is the results file of a study; merge takes parts files (\"{FORMAT}\"), written by `arlequin experiment --design-range/--cells/--part`"
                )));
            }
            _ => {
                return Err(Failure::usage(format!(
                    "{file}: not a study parts file (format \"{FORMAT}\")"
                )));
            }
        }
        if value.get("version").and_then(serde_json::Value::as_u64) != Some(VERSION) {
            return Err(Failure::usage(format!(
                "{file}: version must be {VERSION}, found {}",
                value
                    .get("version")
                    .map_or("nothing".into(), |v| v.to_string())
            )));
        }
        let part: Part =
            serde_json::from_value(value).map_err(|e| Failure::usage(format!("{file}: {e}")))?;
        part.validate(&file)?;
        Ok(part)
    }

    /// Checks the part and writes it to `path` atomically (its directory created if needed).
    pub fn write(&self, path: &Path) -> Result<(), Failure> {
        let file = path.display().to_string();
        self.validate(&file)?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|e| Failure::usage(format!("{}: {e}", parent.display())))?;
        }
        let text = serde_json::to_string_pretty(self).map_err(anyhow::Error::from)?;
        write_atomic(path, &(text + "\n"))
    }

    /// Checks that the part is whole and true to its configuration: the missions and methods
    /// are the configuration's, the range lies within its designs, the cells are its own in
    /// its order, and the designs are exactly those of the cells and the range, in order, each
    /// with the seed of its cell and index and one score per assessment seed in each model.
    pub fn validate(&self, file: &str) -> Result<(), Failure> {
        let bad = |what: String| Failure::usage(format!("{file}: {what}"));
        let c = &self.config;
        if self.missions != c.missions || self.methods != c.methods {
            return Err(bad(
                "missions and methods differ from the configuration's".into()
            ));
        }
        if self.durations_s.len() != self.missions.len() {
            return Err(bad("durations_s must give one duration per mission".into()));
        }
        let range = &self.design_range;
        if range.start >= range.end || range.end > c.designs {
            return Err(bad(format!(
                "design_range {}..{} must be a non-empty range within 0..{} (designs = {})",
                range.start, range.end, c.designs, c.designs
            )));
        }
        if self.cells.is_empty() {
            return Err(bad("cells: holds no cell".into()));
        }
        let mut previous = None;
        let mut expected = Vec::new();
        for cell in &self.cells {
            let k = self.missions.iter().position(|m| *m == cell.mission);
            let m = self.methods.iter().position(|m| *m == cell.method);
            let (Some(k), Some(m)) = (k, m) else {
                return Err(bad(format!(
                    "cells: {cell} is not a cell of the configuration"
                )));
            };
            if previous.is_some_and(|p| (k, m) <= p) {
                return Err(bad(format!(
                    "cells: {cell} is out of order or repeated (configuration order, each once)"
                )));
            }
            previous = Some((k, m));
            let seed = |d: u32| design_seed(c.seed, cell, d).map_err(&bad);
            for d in range.clone() {
                expected.push((cell, d, seed(d)?));
            }
        }
        if self.designs.len() != expected.len() {
            return Err(bad(format!(
                "holds {} designs; its cells and range make {}",
                self.designs.len(),
                expected.len()
            )));
        }
        let seeds = c.assessment_seeds as usize;
        for (i, (r, (cell, d, seed))) in self.designs.iter().zip(&expected).enumerate() {
            if r.mission != cell.mission || r.method != cell.method || r.design != *d {
                return Err(bad(format!(
                    "designs[{i}] is design {} of {}:{}; expected design {d} of {cell}",
                    r.design, r.mission, r.method
                )));
            }
            if r.seed != *seed {
                return Err(bad(format!(
                    "designs[{i}] (design {d} of {cell}) has seed {}, not its cell's {seed}",
                    r.seed
                )));
            }
            if r.design_model_scores.len() != seeds
                || r.pseudo_reality_scores.len() != seeds
                || r.ensemble_scores.len() != c.ensemble_members as usize
                || r.ensemble_scores.iter().any(|m| m.len() != seeds)
            {
                return Err(bad(format!(
                    "designs[{i}] (design {d} of {cell}) must hold {seeds} scores in each model (assessment_seeds) and each of the {} ensemble members",
                    c.ensemble_members
                )));
            }
        }
        Ok(())
    }
}

/// The seed of design `design` of `cell` in a study of seed `seed`.
fn design_seed(seed: u64, cell: &Cell, design: u32) -> Result<u64, String> {
    let method = Method::design_from_name(&cell.method)?;
    let method = Method::DESIGN
        .iter()
        .position(|m| *m == method)
        .ok_or_else(|| format!("{} is not a design method", cell.method))?;
    let mission = sim_core::MISSIONS
        .iter()
        .position(|m| m.name == cell.mission)
        .ok_or_else(|| format!("unknown mission {}", cell.mission))?;
    Ok(crate::seeds::study_design_seed(
        seed, method, mission, design,
    ))
}

/// Merges `parts` (each with the name of its file) into the results of the whole study: they
/// must share the configuration, the model version and the modules, and hold together every
/// design of every cell exactly once. The errors (exit 2) name the files and the cells and
/// designs doubled or missing.
pub fn merge(parts: &[(String, Part)]) -> Result<Results, Failure> {
    let Some((first_file, first)) = parts.first() else {
        return Err(Failure::usage("no parts file to merge"));
    };
    // The first part with Arlequin's cells, and the hash of its modules.
    let mut modules: Option<(String, String)> = first
        .modules_sha256
        .clone()
        .map(|h| (first_file.clone(), h));
    for (file, part) in &parts[1..] {
        let differ = |what: &str| {
            Failure::usage(format!(
                "{file} and {first_file} are parts of different studies ({what})"
            ))
        };
        if part.config != first.config {
            let keys = config::differing_keys(&part.config, &first.config)?;
            return Err(differ(&format!(
                "configuration keys differing: {}",
                keys.join(", ")
            )));
        }
        if part.model_version != first.model_version {
            return Err(differ(&format!(
                "simulation model versions {} and {}",
                part.model_version, first.model_version
            )));
        }
        match (&part.modules_sha256, &modules) {
            (Some(a), Some((other, b))) if a != b => {
                return Err(Failure::usage(format!(
                    "{file} and {other} are parts of different studies (Arlequin's module sets \
                     differ)"
                )));
            }
            (Some(a), None) => modules = Some((file.clone(), a.clone())),
            _ => {}
        }
        if (
            &part.missions,
            &part.methods,
            part.robots,
            &part.durations_s,
        ) != (
            &first.missions,
            &first.methods,
            first.robots,
            &first.durations_s,
        ) {
            return Err(differ("robots or run durations differ"));
        }
    }
    // Every design, by (mission, method, design) in configuration order, with its file.
    let mut found: BTreeMap<(usize, usize, u32), (&str, &DesignRecord)> = BTreeMap::new();
    let mut doubled = Vec::new();
    for (file, part) in parts {
        for r in &part.designs {
            let k = first.missions.iter().position(|m| *m == r.mission);
            let m = first.methods.iter().position(|m| *m == r.method);
            let key = (k.unwrap_or(usize::MAX), m.unwrap_or(usize::MAX), r.design);
            if let Some((other, _)) = found.get(&key) {
                doubled.push(format!(
                    "design {} of {}:{} is in {other} and {file}",
                    r.design, r.mission, r.method
                ));
            } else {
                found.insert(key, (file.as_str(), r));
            }
        }
    }
    if !doubled.is_empty() {
        return Err(Failure::usage(format!(
            "parts overlap: {}",
            doubled.join("; ")
        )));
    }
    let mut missing = Vec::new();
    let designs = first.config.designs;
    for (k, mission) in first.missions.iter().enumerate() {
        for (m, method) in first.methods.iter().enumerate() {
            let absent: Vec<u32> = (0..designs)
                .filter(|d| !found.contains_key(&(k, m, *d)))
                .collect();
            for run in runs(&absent) {
                missing.push(format!(
                    "{mission}:{method} designs {}..{}",
                    run.start, run.end
                ));
            }
        }
    }
    if !missing.is_empty() {
        return Err(Failure::usage(format!(
            "parts missing: {} (run `arlequin experiment` with --cells and --design-range for them)",
            missing.join(", ")
        )));
    }
    Ok(Results {
        format: results::FORMAT.to_owned(),
        version: results::VERSION,
        config: first.config.clone(),
        missions: first.missions.clone(),
        methods: first.methods.clone(),
        robots: first.robots,
        durations_s: first.durations_s.clone(),
        ensemble: super::ensemble::members(first.config.seed, first.config.ensemble_members),
        designs: found.into_values().map(|(_, r)| r.clone()).collect(),
    })
}

/// The runs of consecutive numbers of the sorted `values`, as ranges.
fn runs(values: &[u32]) -> Vec<Range<u32>> {
    let mut out: Vec<Range<u32>> = Vec::new();
    for &v in values {
        match out.last_mut() {
            Some(r) if r.end == v => r.end = v + 1,
            _ => out.push(v..v + 1),
        }
    }
    out
}
