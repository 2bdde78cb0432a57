//! The results of an experiment, `DIR/results.json`: the configuration, then one record per
//! design with its best control software and its assessment in both models.

use crate::failure::Failure;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The value of the `format` field.
pub const FORMAT: &str = "arlequin-experiment";
/// The only `version` this build reads and writes.
pub const VERSION: u64 = 1;

/// The document of `results.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Results {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// The configuration the experiment ran with.
    pub config: super::config::Config,
    /// Missions, in configuration order.
    pub missions: Vec<String>,
    /// Methods, in configuration order.
    pub methods: Vec<String>,
    /// Robots per run.
    pub robots: u32,
    /// Run length, seconds, per mission (same order as `missions`).
    pub durations_s: Vec<f64>,
    /// The members of the pseudo-reality ensemble (none without `ensemble_members`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ensemble: Vec<super::ensemble::Member>,
    /// Every design, by mission, then method, then design index.
    pub designs: Vec<DesignRecord>,
}

/// One design and its assessment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DesignRecord {
    /// Method name.
    pub method: String,
    /// Mission name.
    pub mission: String,
    /// Index of the design within its (method, mission) cell, from 0.
    pub design: u32,
    /// The design's seed.
    pub seed: u64,
    /// The best control software: the AutoMoDe configuration string of a PFSM, or the
    /// canonical text of a network.
    pub best: String,
    /// The best network's weights (EvoStick), for `arlequin eval --network`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_weights: Option<Vec<f64>>,
    /// The best design's mean score at the end of the design (over its race instances, or its
    /// post-evaluation runs for EvoStick).
    pub final_mean: f64,
    /// Number of runs behind `final_mean`.
    pub final_runs: u64,
    /// Simulation runs the design used.
    pub budget_used: u64,
    /// Scores on the assessment seeds in the design model.
    pub design_model_scores: Vec<f64>,
    /// Scores on the same seeds in pseudo-reality.
    pub pseudo_reality_scores: Vec<f64>,
    /// Scores on the same seeds in each member of the ensemble, member by member.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub ensemble_scores: Vec<Vec<f64>>,
}

/// The mean of a record's scores (0 for none, which a finished study never has).
fn mean(v: &[f64]) -> f64 {
    if v.is_empty() {
        0.0
    } else {
        crate::stats::mean(v)
    }
}

impl DesignRecord {
    /// Mean assessment score in the design model.
    pub fn design_model_mean(&self) -> f64 {
        mean(&self.design_model_scores)
    }

    /// Mean assessment score in pseudo-reality.
    pub fn pseudo_reality_mean(&self) -> f64 {
        mean(&self.pseudo_reality_scores)
    }

    /// The drop: how much worse the design does in pseudo-reality, in its mission's direction:
    /// design-model mean minus pseudo-reality mean, the reverse for a minimised mission (SPC),
    /// so that a positive drop is always a loss.
    pub fn drop(&self) -> f64 {
        self.drop_to(self.pseudo_reality_mean())
    }

    /// Mean assessment score in ensemble member `k` (NaN when the record has no such member).
    pub fn member_mean(&self, k: usize) -> f64 {
        self.ensemble_scores.get(k).map_or(f64::NAN, |s| mean(s))
    }

    /// The drop to ensemble member `k`, as [`DesignRecord::drop`] defines it.
    pub fn member_drop(&self, k: usize) -> f64 {
        self.drop_to(self.member_mean(k))
    }

    /// The drop from the design-model mean to `other`, in the mission's direction.
    fn drop_to(&self, other: f64) -> f64 {
        let d = self.design_model_mean() - other;
        if minimised(&self.mission) { -d } else { d }
    }
}

/// Whether the score of mission `name` is minimised (SPC): lower is better.
pub fn minimised(name: &str) -> bool {
    sim_core::MissionId::from_name(name).is_ok_and(|id| {
        sim_core::missions::ScoreRule::of(&sim_core::MissionSpec::new(id)).direction
            == sim_core::missions::Direction::Minimise
    })
}

impl Results {
    /// The results of `plan` with `designs` (by mission, then method, then design index).
    pub fn new(plan: &super::config::Plan, designs: Vec<DesignRecord>) -> Results {
        Results {
            format: FORMAT.to_owned(),
            version: VERSION,
            config: plan.config.clone(),
            missions: plan.missions.iter().map(|m| m.name.to_owned()).collect(),
            methods: plan.methods.iter().map(|m| m.name.to_owned()).collect(),
            robots: plan.missions[0].spec.robots,
            durations_s: plan
                .missions
                .iter()
                .map(|m| f64::from(m.spec.ticks) / f64::from(sim_core::params::TICKS_PER_SECOND))
                .collect(),
            ensemble: super::ensemble::members(plan.config.seed, plan.config.ensemble_members),
            designs,
        }
    }

    /// Reads `path`, refusing another format or version (exit 2).
    pub fn read(path: &Path) -> Result<Results, Failure> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Failure::usage(format!(
                "{}: {e} (run `arlequin experiment` first)",
                path.display()
            ))
        })?;
        let value: serde_json::Value = serde_json::from_str(&text)
            .map_err(|e| Failure::usage(format!("{}: {e}", path.display())))?;
        if value.get("format").and_then(|f| f.as_str()) != Some(FORMAT)
            || value.get("version").and_then(serde_json::Value::as_u64) != Some(VERSION)
        {
            return Err(Failure::usage(format!(
                "{}: not an experiment results file (format {FORMAT}, version {VERSION})",
                path.display()
            )));
        }
        serde_json::from_value(value)
            .map_err(|e| Failure::usage(format!("{}: {e}", path.display())))
    }

    /// Writes `path` atomically (a temporary file renamed over it).
    pub fn write(&self, path: &Path) -> Result<(), Failure> {
        let text = serde_json::to_string_pretty(self).map_err(anyhow::Error::from)?;
        write_atomic(path, &(text + "\n"))
    }

    /// The designs of one cell, by design index.
    pub fn cell(&self, mission: &str, method: &str) -> Vec<&DesignRecord> {
        let mut v: Vec<&DesignRecord> = self
            .designs
            .iter()
            .filter(|d| d.mission == mission && d.method == method)
            .collect();
        v.sort_by_key(|d| d.design);
        v
    }
}

/// Writes `text` to `path` through a temporary file in the same directory.
pub fn write_atomic(path: &Path, text: &str) -> Result<(), Failure> {
    write_bytes_atomic(path, text.as_bytes())
}

/// Writes `bytes` to `path` through a temporary file in the same directory.
pub fn write_bytes_atomic(path: &Path, bytes: &[u8]) -> Result<(), Failure> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, bytes)
        .and_then(|()| std::fs::rename(&tmp, path))
        .map_err(|e| Failure {
            code: 1,
            message: format!("cannot write {}: {e}", path.display()),
        })
}
