//! The parts of the job record: mirrors of the mission, model, spec, control software and
//! result, with their conversions from and to the domain types.

use super::{JobRecord, Record, corrupt, finite};
use crate::engine::JobSpec;
use crate::methods::{Method, MethodOptions};
use crate::optimizer::{Candidate, DesignResult, Elite};
use crate::store::StoreError;
use serde::{Deserialize, Serialize};
use sim_core::controllers::pfsm::{parse_config, print_config};
use sim_core::{ControlSoftware, MissionId, MissionSpec, ModelParams};
/// A mission with its options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MissionRecord {
    /// The mission's command-line name (`foraging`, ...; a mission file's own name).
    pub id: String,
    /// A mission file's canonical text (absent for a built-in mission).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub file: Option<String>,
    /// Number of robots.
    pub robots: u32,
    /// Run length in control steps.
    pub ticks: u32,
    /// Arena scale.
    pub arena_scale: f64,
}

impl MissionRecord {
    fn from_spec(m: &MissionSpec) -> Result<MissionRecord, StoreError> {
        let MissionSpec {
            id,
            robots,
            ticks,
            arena_scale,
        } = *m;
        Ok(MissionRecord {
            id: id.name().to_owned(),
            file: match id {
                MissionId::File(_) => id.file_text().map(str::to_owned),
                _ => None,
            },
            robots,
            ticks,
            arena_scale: finite(JobRecord::KIND, "arena_scale", arena_scale)?,
        })
    }

    fn to_spec(&self) -> Result<MissionSpec, StoreError> {
        Ok(MissionSpec {
            id: match &self.file {
                Some(text) => sim_core::missions::data::register(text)
                    .map(MissionId::File)
                    .map_err(|e| corrupt(JobRecord::KIND, format!("mission file: {e}")))?,
                None => MissionId::from_name(&self.id).map_err(|e| corrupt(JobRecord::KIND, e))?,
            },
            robots: self.robots,
            ticks: self.ticks,
            arena_scale: self.arena_scale,
        })
    }
}

/// The noise parameters of a simulation model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelRecord {
    /// `ModelParams::wheel_noise_sd`.
    pub wheel_noise_sd: f64,
    /// `ModelParams::proximity_noise`.
    pub proximity_noise: f64,
    /// `ModelParams::light_noise`.
    pub light_noise: f64,
    /// `ModelParams::ground_noise`.
    pub ground_noise: f64,
    /// `ModelParams::rab_loss_probability`.
    pub rab_loss_probability: f64,
    /// `ModelParams::rab_range_m`.
    pub rab_range_m: f64,
    /// `ModelParams::distortion` (pseudo-reality; absent in older records = none).
    #[serde(default)]
    pub distortion: [f64; 4],
}

impl ModelRecord {
    fn from_params(m: &ModelParams) -> Result<ModelRecord, StoreError> {
        let ModelParams {
            wheel_noise_sd,
            proximity_noise,
            light_noise,
            ground_noise,
            rab_loss_probability,
            rab_range_m,
            distortion,
        } = *m;
        let d = [
            distortion.proximity_power,
            distortion.range_power,
            distortion.wheels_power,
            distortion.wheels_max_alpha,
        ];
        let f = |name, v| finite(JobRecord::KIND, name, v);
        Ok(ModelRecord {
            wheel_noise_sd: f("wheel_noise_sd", wheel_noise_sd)?,
            proximity_noise: f("proximity_noise", proximity_noise)?,
            light_noise: f("light_noise", light_noise)?,
            ground_noise: f("ground_noise", ground_noise)?,
            rab_loss_probability: f("rab_loss_probability", rab_loss_probability)?,
            rab_range_m: f("rab_range_m", rab_range_m)?,
            distortion: [
                f("distortion.proximity_power", d[0])?,
                f("distortion.range_power", d[1])?,
                f("distortion.wheels_power", d[2])?,
                f("distortion.wheels_max_alpha", d[3])?,
            ],
        })
    }

    fn to_params(&self) -> ModelParams {
        ModelParams {
            wheel_noise_sd: self.wheel_noise_sd,
            proximity_noise: self.proximity_noise,
            light_noise: self.light_noise,
            ground_noise: self.ground_noise,
            rab_loss_probability: self.rab_loss_probability,
            rab_range_m: self.rab_range_m,
            distortion: sim_core::pseudo_reality::Distortion {
                proximity_power: self.distortion[0],
                range_power: self.distortion[1],
                wheels_power: self.distortion[2],
                wheels_max_alpha: self.distortion[3],
            },
        }
    }
}

/// What a job was asked to do.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JobSpecRecord {
    /// Design method name.
    pub method: String,
    /// The mission.
    pub mission: MissionRecord,
    /// The design model.
    pub model: ModelRecord,
    /// Simulation budget.
    pub budget: u64,
    /// The job's seed.
    pub seed: u64,
    /// Method-specific options, opaque to the store.
    pub options: serde_json::Value,
}

impl JobSpecRecord {
    /// The record of a spec.
    pub fn from_spec(s: &JobSpec) -> Result<JobSpecRecord, StoreError> {
        Ok(JobSpecRecord {
            method: s.method().name().to_owned(),
            mission: MissionRecord::from_spec(&s.mission)?,
            model: ModelRecord::from_params(&s.model)?,
            budget: s.budget,
            seed: s.seed,
            options: s.options.to_value(),
        })
    }

    /// The spec of a record.
    pub fn to_spec(&self) -> Result<JobSpec, StoreError> {
        let corrupt = |detail: String| StoreError::Corrupt {
            what: "job spec",
            detail,
        };
        let method = Method::from_name(&self.method).map_err(corrupt)?;
        Ok(JobSpec {
            options: MethodOptions::from_value(method, &self.options).map_err(corrupt)?,
            mission: self.mission.to_spec()?,
            model: self.model.to_params(),
            budget: self.budget,
            seed: self.seed,
        })
    }
}

/// A job's status.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "kebab-case", deny_unknown_fields)]
pub enum StatusRecord {
    /// Running, or interrupted before it finished (resumable).
    Running,
    /// Finished with a result.
    Finished,
    /// Failed.
    Failed {
        /// Why.
        message: String,
    },
    /// Cancelled on request (resumable).
    Cancelled,
}

/// Control software in canonical text form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum ControlRecord {
    /// A Chocolate PFSM as its canonical AutoMoDe configuration string.
    Fsm {
        /// The configuration string.
        config: String,
    },
    /// An Arlequin PFSM: its canonical string and its six modules' weights.
    Arlequin {
        /// The Arlequin configuration string.
        config: String,
        /// Each module's weights, space-separated, by behaviour id.
        modules: Vec<String>,
    },
    /// An EvoStick perceptron as its 50 weights in canonical text form.
    Network {
        /// The weights, space-separated.
        weights: String,
    },
}

impl ControlRecord {
    /// The record of a control software.
    pub fn from_control(c: &ControlSoftware) -> ControlRecord {
        match c {
            ControlSoftware::Fsm(spec) => ControlRecord::Fsm {
                config: print_config(spec),
            },
            ControlSoftware::Arlequin { fsm, modules } => ControlRecord::Arlequin {
                config: sim_core::controllers::pfsm::print_arlequin_config(fsm),
                modules: modules
                    .iter()
                    .map(sim_core::controllers::neural::print_network)
                    .collect(),
            },
            ControlSoftware::Network(n) => ControlRecord::Network {
                weights: sim_core::controllers::neural::print_network(n),
            },
        }
    }

    /// The control software of a record.
    pub fn to_control(&self, what: &'static str) -> Result<ControlSoftware, StoreError> {
        match self {
            ControlRecord::Fsm { config } => parse_config(config)
                .map(ControlSoftware::Fsm)
                .map_err(|e| corrupt(what, format!("configuration `{config}`: {e}"))),
            ControlRecord::Arlequin { config, modules } => {
                let fsm = sim_core::controllers::pfsm::parse_arlequin_config(config)
                    .map_err(|e| corrupt(what, format!("configuration `{config}`: {e}")))?;
                let nets: Result<Vec<_>, _> = modules
                    .iter()
                    .map(|m| sim_core::controllers::neural::parse_network(m))
                    .collect();
                let nets = nets.map_err(|e| corrupt(what, format!("module: {e}")))?;
                let modules: Box<[sim_core::controllers::neural::Network; 6]> =
                    nets.try_into().map(Box::new).map_err(|v: Vec<_>| {
                        corrupt(what, format!("{} modules, expected 6", v.len()))
                    })?;
                Ok(ControlSoftware::Arlequin { fsm, modules })
            }
            ControlRecord::Network { weights } => {
                sim_core::controllers::neural::parse_network(weights)
                    .map(ControlSoftware::Network)
                    .map_err(|e| corrupt(what, format!("network: {e}")))
            }
        }
    }
}

/// A candidate as stored inside another record.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CandidateBody {
    /// Id within the job.
    pub id: u64,
    /// Human-readable form.
    pub text: String,
    /// Canonical form.
    pub control: ControlRecord,
}

impl CandidateBody {
    fn from_candidate(c: &Candidate) -> CandidateBody {
        CandidateBody {
            id: c.id,
            text: c.text.clone(),
            control: ControlRecord::from_control(&c.control),
        }
    }

    fn to_candidate(&self, what: &'static str) -> Result<Candidate, StoreError> {
        Ok(Candidate {
            id: self.id,
            control: self.control.to_control(what)?,
            text: self.text.clone(),
        })
    }
}

/// The outcome of a finished job.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ResultRecord {
    /// The best candidate first, then the other elites.
    pub elites: Vec<CandidateBody>,
    /// Mean score of each elite.
    pub mean_scores: Vec<f64>,
    /// Runs behind each mean.
    pub runs: Vec<u64>,
    /// Simulation runs used.
    pub budget_used: u64,
}

impl ResultRecord {
    /// The record of a result.
    pub fn from_result(r: &DesignResult) -> Result<ResultRecord, StoreError> {
        let mean_scores = r
            .elites
            .iter()
            .map(|e| finite(JobRecord::KIND, "mean score", e.mean_score))
            .collect::<Result<_, _>>()?;
        Ok(ResultRecord {
            elites: r
                .elites
                .iter()
                .map(|e| CandidateBody::from_candidate(&e.candidate))
                .collect(),
            mean_scores,
            runs: r.elites.iter().map(|e| e.runs).collect(),
            budget_used: r.budget_used,
        })
    }

    /// The result of a record.
    pub fn to_result(&self) -> Result<DesignResult, StoreError> {
        let n = self.elites.len();
        if self.mean_scores.len() != n || self.runs.len() != n {
            return Err(corrupt(
                JobRecord::KIND,
                format!(
                    "result of {n} elites with {} mean scores and {} run counts",
                    self.mean_scores.len(),
                    self.runs.len()
                ),
            ));
        }
        let elites = (self.elites.iter().zip(&self.mean_scores).zip(&self.runs))
            .map(|((c, &mean_score), &runs)| {
                Ok(Elite {
                    candidate: c.to_candidate(JobRecord::KIND)?,
                    mean_score,
                    runs,
                })
            })
            .collect::<Result<_, StoreError>>()?;
        Ok(DesignResult {
            elites,
            budget_used: self.budget_used,
        })
    }
}
