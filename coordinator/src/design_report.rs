//! What a finished design reports: one type for `arlequin design` (an embedded design) and
//! `arlequin result` (a job of the service), so that both describe a result with the same fields
//! and the same text.

use crate::engine::JobSpec;
use crate::optimizer::DesignResult;
use proto::v1;
use serde::Serialize;
use sim_core::ControlSoftware;
use sim_core::missions::{DEFAULT_ROBOTS, MissionId};
use sim_core::params::TICKS_PER_SECOND;

/// A finished design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// Its job.
    pub job: u64,
    /// The design method.
    pub method: String,
    /// The mission.
    pub mission: String,
    /// Robots.
    pub robots: u32,
    /// Run length, s (0 when the mission is unknown to this build and the job used its default).
    pub duration_s: f64,
    /// Budget asked for.
    pub budget: u64,
    /// Runs used.
    pub budget_used: u64,
    /// The design's seed.
    pub seed: u64,
    /// The best design's text (AutoMoDe string or network).
    pub best: String,
    /// The best network's weights (EvoStick), for `eval --network`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub best_weights: Option<Vec<f64>>,
    /// The best design's mean over its race (or final-choice) runs; none without elites.
    pub best_race_mean: Option<f64>,
    /// The runs behind that mean.
    pub best_race_runs: u64,
    /// Every final elite, the best first.
    pub elites: Vec<EliteReport>,
}

/// One final elite.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EliteReport {
    /// Its text.
    pub fsm: String,
    /// Its mean score over its runs.
    pub race_mean: f64,
    /// Its runs.
    pub race_runs: u64,
    /// A network's weights (empty for a PFSM).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub weights: Vec<f64>,
}

fn weights(control: &ControlSoftware) -> Vec<f64> {
    match control {
        ControlSoftware::Network(n) => n.weights().to_vec(),
        _ => Vec::new(),
    }
}

impl DesignReport {
    /// The report of job `job` of `spec`, finished with `result`.
    pub fn of(job: u64, spec: &JobSpec, result: &DesignResult) -> DesignReport {
        let elites: Vec<EliteReport> = result
            .elites
            .iter()
            .map(|e| EliteReport {
                fsm: e.candidate.text.clone(),
                race_mean: e.mean_score,
                race_runs: e.runs,
                weights: weights(&e.candidate.control),
            })
            .collect();
        DesignReport {
            job,
            method: spec.method().name().to_owned(),
            mission: spec.mission.id.name().to_owned(),
            robots: spec.mission.robots,
            duration_s: f64::from(spec.mission.ticks) / f64::from(TICKS_PER_SECOND),
            budget: spec.budget,
            budget_used: result.budget_used,
            seed: spec.seed,
            best: String::new(),
            best_weights: None,
            best_race_mean: None,
            best_race_runs: 0,
            elites,
        }
        .with_best()
    }

    /// The report of a job of the service, from its wire description and result.
    pub fn from_wire(job: &v1::JobInfo, result: &v1::JobResult) -> DesignReport {
        let spec = job.spec.clone().unwrap_or_default();
        let duration_s = if spec.duration_s > 0.0 {
            spec.duration_s
        } else {
            MissionId::from_name(&spec.mission).map_or(0.0, |id| f64::from(id.default_duration_s()))
        };
        let budget = match job.progress {
            Some(p) if p.budget > 0 => p.budget,
            _ => spec.budget,
        };
        let elites: Vec<EliteReport> = result
            .elites
            .iter()
            .map(|e| EliteReport {
                fsm: e.text.clone(),
                race_mean: e.mean_score,
                race_runs: e.runs,
                weights: e.weights.clone(),
            })
            .collect();
        DesignReport {
            job: result.id,
            method: spec.method,
            mission: spec.mission,
            robots: if spec.robots == 0 {
                DEFAULT_ROBOTS
            } else {
                spec.robots
            },
            duration_s,
            budget,
            budget_used: result.budget_used,
            seed: spec.seed,
            best: String::new(),
            best_weights: None,
            best_race_mean: None,
            best_race_runs: 0,
            elites,
        }
        .with_best()
    }

    /// The `best_*` fields, from the first elite.
    fn with_best(mut self) -> DesignReport {
        if let Some(e) = self.elites.first() {
            self.best = e.fsm.clone();
            self.best_weights = (!e.weights.is_empty()).then(|| e.weights.clone());
            self.best_race_mean = Some(e.race_mean);
            self.best_race_runs = e.race_runs;
        }
        self
    }

    /// The first line of the text: method, mission, runs and seed, then `tail` (what each
    /// command adds: the job, or the wall time).
    pub fn headline(&self, tail: &str) -> String {
        format!(
            "{} design on {} ({} robots, {} s): {} of {} runs, seed {}{tail}",
            self.method,
            self.mission,
            self.robots,
            self.duration_s,
            self.budget_used,
            self.budget,
            self.seed
        )
    }

    /// The best design's lines (`best:` and its mean), or the line that says there is none.
    pub fn best_lines(&self) -> Vec<String> {
        match self.best_race_mean {
            Some(mean) => vec![
                format!("best: {}", self.best),
                format!("mean over its {} race runs: {mean:.4}", self.best_race_runs),
            ],
            None => vec!["no design: the job ended without elites".to_owned()],
        }
    }

    /// One line per elite after the best.
    pub fn elite_lines(&self) -> Vec<String> {
        self.elites
            .iter()
            .enumerate()
            .skip(1)
            .map(|(k, e)| {
                format!(
                    "elite {k}: {:.4} over {} runs: {}",
                    e.race_mean, e.race_runs, e.fsm
                )
            })
            .collect()
    }
}
