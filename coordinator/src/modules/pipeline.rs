//! The Arlequin module-generation pipeline on the job engine, shared by `arlequin modules
//! generate` (local evaluator) and the service (remote evaluator): for each behaviour, K
//! independent EvoStick designs on its training mission (each a job of the store), each result
//! re-evaluated on R fresh seeds (the evaluations recorded in the store), the best kept.
//!
//! Everything is keyed: a design found finished in the store is not run again, a
//! re-evaluation found in the store is not simulated again. So the pipeline resumes after any
//! interruption, and assembling the module set of a finished pipeline only reads the store.

use crate::engine::{self, EngineError, JobSpec};
use crate::evaluator::{Evaluator, EvaluatorError};
use crate::methods::{self, EvoJobOptions, MethodOptions};
use crate::modules::{Module, ModuleSet, Provenance};
use crate::seeds;
use crate::store::{JobStatus, Store};
use serde::{Deserialize, Serialize};
use sim_core::controllers::neural::Network;
use sim_core::missions::{MissionId, MissionSpec};
use sim_core::params::TICKS_PER_SECOND;
use sim_core::{ControlSoftware, EvalKey, ModelParams};
use std::sync::atomic::AtomicBool;

mod reevaluation;
use reevaluation::reevaluate;

/// The training mission of each behaviour, in behaviour-id order.
pub const TRAINING_MISSIONS: [MissionId; 6] = [
    MissionId::Exploration,
    MissionId::Stop,
    MissionId::Phototaxis,
    MissionId::AntiPhototaxis,
    MissionId::Attraction,
    MissionId::Repulsion,
];

/// What a module generation is asked to do (stored as the options of a `modules` job).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModulePlan {
    /// Runs per EvoStick design.
    pub budget_per_design: u64,
    /// Independent designs per behaviour.
    pub designs: u32,
    /// Fresh seeds on which each design's result is re-evaluated.
    pub reevaluations: u32,
    /// Master seed.
    pub seed: u64,
    /// Robots of the training missions.
    pub robots: u32,
    /// Run length of the training missions in control steps.
    pub ticks: u32,
    /// The simulation model the designs run on ([`sim_core::MODEL_VERSION`] of the build that
    /// made them). Absent in files written before model version 2, whose modules are of model 1
    /// ([`model_version_before_the_field`]). Parts of different models never merge.
    #[serde(default = "model_version_before_the_field")]
    pub model_version: u32,
}

/// The model version of plans and provenances written before the field existed: 1.
pub fn model_version_before_the_field() -> u32 {
    1
}

impl ModulePlan {
    /// Every run of the pipeline: the designs and the re-evaluations.
    pub fn total_runs(&self) -> u64 {
        6 * self.runs_per_behaviour()
    }

    /// The runs of one behaviour: its designs (each its budget and EvoStick's final choice
    /// among its last population) and their re-evaluations.
    pub fn runs_per_behaviour(&self) -> u64 {
        u64::from(self.designs) * (self.runs_per_design() + u64::from(self.reevaluations))
    }

    /// The runs of one design: its budget, then the last population re-evaluated on fresh seeds
    /// to choose the result (outside the budget, as in EvoStick).
    pub fn runs_per_design(&self) -> u64 {
        let evo = EvoJobOptions::default().evo;
        self.budget_per_design + (evo.population * evo.post_evaluation_runs) as u64
    }

    /// The job spec of design `design` of behaviour `behaviour`.
    pub fn design_spec(&self, behaviour: usize, design: u32) -> Result<JobSpec, String> {
        let mission = MissionSpec {
            robots: self.robots,
            ticks: self.ticks,
            ..MissionSpec::new(TRAINING_MISSIONS[behaviour])
        };
        mission.validate()?;
        Ok(JobSpec {
            options: MethodOptions::Evostick(EvoJobOptions::default()),
            mission,
            model: ModelParams::DESIGN,
            budget: self.budget_per_design,
            seed: seeds::module_design_seed(self.seed, behaviour, design),
        })
    }

    /// Checks every design spec (budget, mission options) before anything runs.
    pub fn validate(&self) -> Result<(), String> {
        if self.designs == 0 || self.reevaluations == 0 {
            return Err("designs and reevaluations must be at least 1".to_owned());
        }
        for b in 0..6 {
            methods::optimizer(&self.design_spec(b, 0)?)?;
        }
        Ok(())
    }

    /// The job spec of the whole pipeline, as the service stores it.
    pub fn job_spec(&self) -> JobSpec {
        JobSpec {
            options: MethodOptions::Modules(*self),
            mission: MissionSpec {
                robots: self.robots,
                ticks: self.ticks,
                ..MissionSpec::new(MissionId::Exploration)
            },
            model: ModelParams::DESIGN,
            budget: self.total_runs(),
            seed: self.seed,
        }
    }

    /// The plan of a `modules` job spec.
    pub fn of_job(spec: &JobSpec) -> Result<ModulePlan, String> {
        match &spec.options {
            MethodOptions::Modules(plan) => Ok(*plan),
            other => Err(format!(
                "job of method {} is not a module generation",
                other.method()
            )),
        }
    }

    /// Run length in seconds.
    pub fn duration_s(&self) -> f64 {
        f64::from(self.ticks) / f64::from(TICKS_PER_SECOND)
    }
}

/// An evaluator that has nothing to evaluate: reading back a finished pipeline, every answer
/// must come from the store.
#[derive(Debug, Clone, Copy)]
pub struct StoreOnly;

impl Evaluator for StoreOnly {
    async fn evaluate(
        &self,
        keys: Vec<EvalKey>,
        _results: crate::evaluator::ResultSender,
    ) -> Result<(), EvaluatorError> {
        Err(EvaluatorError(format!(
            "{} evaluations of a finished module generation are missing from the store",
            keys.len()
        )))
    }
}

/// Where the pipeline stands, for progress bars: runs done (or answered) of the total, and
/// which design runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PipelineProgress {
    /// Runs done so far.
    pub runs: u64,
    /// Behaviour being designed (0..6).
    pub behaviour: usize,
    /// Design of that behaviour (0..designs).
    pub design: u32,
}

/// Runs (or resumes, or only reads back) the pipeline of `plan` on `store`.
pub async fn generate<E: Evaluator>(
    plan: &ModulePlan,
    store: &Store,
    evaluator: &E,
    cancel: &AtomicBool,
    on_progress: impl FnMut(PipelineProgress),
) -> Result<ModuleSet, EngineError> {
    let all: Vec<usize> = (0..TRAINING_MISSIONS.len()).collect();
    let modules = generate_modules(plan, &all, store, evaluator, cancel, on_progress).await?;
    ModuleSet::new(modules, "<generated>").map_err(|e| EngineError::InvalidSpec(e.to_string()))
}

/// Runs (or resumes) the pipeline of `plan` for the behaviours `behaviours` only (ids, in the
/// order given), and returns their modules. A behaviour's designs and re-evaluations depend on
/// the plan and the behaviour id alone, so a module generated here is the one the whole pipeline
/// gives: generations of disjoint behaviour subsets (on other machines, or one after another)
/// merge into the same module set. Progress counts the runs of these behaviours only.
pub async fn generate_modules<E: Evaluator>(
    plan: &ModulePlan,
    behaviours: &[usize],
    store: &Store,
    evaluator: &E,
    cancel: &AtomicBool,
    on_progress: impl FnMut(PipelineProgress),
) -> Result<Vec<Module>, EngineError> {
    let all = 0..plan.designs;
    let outcomes =
        generate_designs(plan, behaviours, all, store, evaluator, cancel, on_progress).await?;
    Ok(modules_of(plan, behaviours, &outcomes))
}

/// The module of each of `behaviours` from `outcomes`, all the plan's designs of each behaviour
/// in the order [`generate_designs`] returns them.
///
/// # Panics
/// If `outcomes` does not hold `plan.designs` designs per behaviour.
pub fn modules_of(
    plan: &ModulePlan,
    behaviours: &[usize],
    outcomes: &[DesignOutcome],
) -> Vec<Module> {
    let per = plan.designs as usize;
    assert_eq!(
        outcomes.len(),
        per * behaviours.len(),
        "every design of every behaviour"
    );
    behaviours
        .iter()
        .zip(outcomes.chunks(per))
        .map(|(&b, chunk)| {
            let designs: Vec<(f64, Network)> = chunk
                .iter()
                .map(|o| (o.reevaluation_mean, o.network.clone()))
                .collect();
            choose_module(plan, b, &designs)
        })
        .collect()
}

/// One finished design of the pipeline: the network EvoStick chose and its re-evaluation mean.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignOutcome {
    /// Behaviour id (0..6).
    pub behaviour: usize,
    /// Design index (0..designs).
    pub design: u32,
    /// The design's result.
    pub network: Network,
    /// Its mean score over the plan's re-evaluation seeds.
    pub reevaluation_mean: f64,
}

/// Runs (or resumes) designs `designs` (a range of indices below `plan.designs`) of each of the
/// behaviours `behaviours`, each with its re-evaluation, and returns them behaviour by
/// behaviour, design by design. A design depends on the plan, the behaviour and its index
/// alone, so disjoint ranges (other machines, other days) give the designs of the whole
/// pipeline, and [`choose_module`] over all of them gives its module. Progress counts the runs
/// of these designs only.
pub async fn generate_designs<E: Evaluator>(
    plan: &ModulePlan,
    behaviours: &[usize],
    designs: std::ops::Range<u32>,
    store: &Store,
    evaluator: &E,
    cancel: &AtomicBool,
    mut on_progress: impl FnMut(PipelineProgress),
) -> Result<Vec<DesignOutcome>, EngineError> {
    plan.validate().map_err(EngineError::InvalidSpec)?;
    if let Some(b) = behaviours.iter().find(|&&b| b >= TRAINING_MISSIONS.len()) {
        return Err(EngineError::InvalidSpec(format!(
            "no behaviour {b}; behaviour ids are 0..{}",
            TRAINING_MISSIONS.len()
        )));
    }
    if designs.is_empty() || designs.end > plan.designs {
        return Err(EngineError::InvalidSpec(format!(
            "designs {}..{}: a non-empty range of design indices within 0..{}",
            designs.start, designs.end, plan.designs
        )));
    }
    let mut outcomes = Vec::new();
    let mut done = 0u64;
    for &b in behaviours {
        for k in designs.clone() {
            let spec = plan.design_spec(b, k).map_err(EngineError::InvalidSpec)?;
            let found = store.jobs()?.into_iter().find(|j| j.spec == spec);
            let result = match found {
                Some(job) if job.status == JobStatus::Finished && job.result.is_some() => {
                    job.result.expect("checked")
                }
                found => {
                    let id = match found {
                        Some(job) => job.id,
                        None => store.create_job(&spec)?,
                    };
                    let optimizer = methods::optimizer(&spec).map_err(EngineError::InvalidSpec)?;
                    let base = done;
                    let progress = |p: &crate::optimizer::Progress| {
                        on_progress(PipelineProgress {
                            runs: base + p.budget_used,
                            behaviour: b,
                            design: k,
                        });
                    };
                    engine::run(id, &spec, optimizer, store, evaluator, cancel, progress)
                        .await?
                        .result
                }
            };
            done += plan.runs_per_design();
            let control = result
                .elites
                .first()
                .ok_or_else(|| EngineError::InvalidSpec("a design without a result".into()))?
                .candidate
                .control
                .clone();
            let mean = reevaluate(plan, &spec, &control, store, evaluator).await?;
            done += u64::from(plan.reevaluations);
            on_progress(PipelineProgress {
                runs: done,
                behaviour: b,
                design: k,
            });
            let ControlSoftware::Network(network) = control else {
                return Err(EngineError::InvalidSpec(
                    "EvoStick returned a non-network design".into(),
                ));
            };
            outcomes.push(DesignOutcome {
                behaviour: b,
                design: k,
                network,
                reevaluation_mean: mean,
            });
        }
    }
    Ok(outcomes)
}

/// The module of behaviour `behaviour` from all its designs (`(re-evaluation mean, network)` in
/// design order): the design with the highest mean, the first of equal ones, with the provenance
/// of the plan.
///
/// # Panics
/// If `designs` is empty or `behaviour >= 6`.
pub fn choose_module(plan: &ModulePlan, behaviour: usize, designs: &[(f64, Network)]) -> Module {
    let mut best = 0;
    for (k, (mean, _)) in designs.iter().enumerate() {
        if *mean > designs[best].0 {
            best = k;
        }
    }
    let provenance = Provenance {
        seed: plan.seed,
        budget_per_design: plan.budget_per_design,
        designs: plan.designs,
        reevaluations: plan.reevaluations,
        design_scores: designs.iter().map(|(mean, _)| *mean).collect(),
        reevaluation_mean: designs[best].0,
        mission: TRAINING_MISSIONS[behaviour].name().to_owned(),
        model_version: plan.model_version,
    };
    Module::new(behaviour, &designs[best].1, provenance)
}
