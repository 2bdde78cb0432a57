//! Job specs on the wire: validation against the server's limits (errors name the field), and
//! the conversions between wire messages and the engine's jobs, progress and results.

use crate::engine::JobSpec;
use crate::irace::iterated::TestKind;
use crate::methods::{self, DesignRequest, Method, MethodOptions};
use crate::modules::pipeline::ModulePlan;
use crate::optimizer::{Candidate, DesignResult, Elite, Progress};
use crate::store::JobStatus;
use proto::v1;
use sim_core::ControlSoftware;
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::{parse_arlequin_config, parse_config};
use sim_core::missions::{MissionId, MissionSpec};
use sim_core::params::TICKS_PER_SECOND;
use tonic::Status;

use super::manager::Snapshot;
use super::wire_check;

/// Limits on what one job may ask for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Largest budget, in runs.
    pub max_budget: u64,
    /// Largest number of robots.
    pub max_robots: u32,
    /// Longest run, in seconds.
    pub max_duration_s: f64,
    /// Largest number of jobs running at once.
    pub max_jobs: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_budget: 10_000_000,
            max_robots: 1_000,
            max_duration_s: 3_600.0,
            max_jobs: 16,
        }
    }
}

/// Validates a submitted spec and builds the engine's spec (the same as `arlequin design`
/// builds from the same options). InvalidArgument names the field; ResourceExhausted names the
/// limit.
pub fn job_spec_from_wire(spec: Option<&v1::JobSpec>, limits: &Limits) -> Result<JobSpec, Status> {
    let spec = spec.ok_or_else(|| Status::invalid_argument("spec is missing"))?;
    let bad = |field: &str, why: String| wire_check::bad(field, &why);
    let method = Method::from_name(&spec.method).map_err(|e| bad("method", e))?;
    wire_check::refuse_unused(method, spec)?;
    if method == Method::Modules {
        return module_spec_from_wire(spec, limits);
    }
    let id =
        proto::convert::mission_id_from_wire(&spec.mission, &spec.mission_file).map_err(|e| {
            if spec.mission_file.is_empty() {
                bad("mission", e.trim_start_matches("id: ").to_owned())
            } else {
                bad("mission_file", e.trim_start_matches("file: ").to_owned())
            }
        })?;
    let (robots, ticks) = robots_and_ticks(spec, id, limits)?;
    let mission = MissionSpec {
        robots,
        ticks,
        ..MissionSpec::new(id)
    };
    mission
        .validate()
        .map_err(|e| bad("mission", format!("invalid options: {e}")))?;
    mission.check_geometry().map_err(|e| bad("robots", e))?;
    if spec.budget > limits.max_budget {
        return Err(Status::resource_exhausted(format!(
            "spec.budget = {}: this coordinator allows at most {} runs",
            spec.budget, limits.max_budget
        )));
    }
    let modules = if spec.modules.is_empty() {
        None
    } else {
        let nets =
            proto::convert::modules_from_wire(&spec.modules).map_err(|e| bad("modules", e))?;
        Some(nets.iter().map(|n| n.weights().to_vec()).collect())
    };
    let test = if spec.test.is_empty() {
        TestKind::default()
    } else {
        TestKind::from_name(&spec.test).map_err(|e| bad("test", e))?
    };
    let request = DesignRequest {
        method,
        mission,
        budget: spec.budget,
        seed: spec.seed,
        non_elitist: spec.non_elitist,
        test,
        modules,
    };
    let job =
        methods::job_spec(&request).map_err(|e| Status::invalid_argument(format!("spec.{e}")))?;
    // Builds the optimizer once: this checks the budget against the method's minimum.
    methods::optimizer(&job).map_err(|e| bad("budget", e))?;
    Ok(job)
}

/// The robots and run length in ticks of a spec (0 means the default: 20 robots, the mission's
/// duration), checked against the limits.
fn robots_and_ticks(
    spec: &v1::JobSpec,
    mission: MissionId,
    limits: &Limits,
) -> Result<(u32, u32), Status> {
    let robots = if spec.robots == 0 {
        mission.default_robots()
    } else {
        spec.robots
    };
    if robots > limits.max_robots {
        return Err(Status::resource_exhausted(format!(
            "spec.robots = {robots}: this coordinator allows at most {}",
            limits.max_robots
        )));
    }
    let duration_s = if spec.duration_s == 0.0 {
        f64::from(mission.default_duration_s())
    } else {
        spec.duration_s
    };
    let ticks = duration_s * f64::from(TICKS_PER_SECOND);
    if !ticks.is_finite() || ticks < 1.0 || (ticks - ticks.round()).abs() > 1e-6 {
        return Err(Status::invalid_argument(format!(
            "spec.duration_s: {} is not a positive multiple of the 0.1 s control step",
            wire_check::num(duration_s)
        )));
    }
    if duration_s > limits.max_duration_s {
        return Err(Status::resource_exhausted(format!(
            "spec.duration_s = {}: this coordinator allows at most {} s",
            wire_check::num(duration_s),
            limits.max_duration_s
        )));
    }
    Ok((robots, ticks.round() as u32))
}

/// A module generation's spec: the training missions' robots and duration, the plan.
fn module_spec_from_wire(spec: &v1::JobSpec, limits: &Limits) -> Result<JobSpec, Status> {
    let bad = |field: &str, why: String| wire_check::bad(field, &why);
    let generation = Method::Modules.budget_rule().1;
    if !spec.budget.is_multiple_of(generation) {
        return Err(bad(
            "budget",
            format!(
                "{}: the budget of each EvoStick design must be a multiple of {generation} \
                 (one generation of 100 individuals x 10 runs)",
                spec.budget
            ),
        ));
    }
    let (robots, ticks) = robots_and_ticks(spec, MissionId::Exploration, limits)?;
    let designs = if spec.designs == 0 { 10 } else { spec.designs };
    if designs > 1000 {
        return Err(bad("designs", format!("{designs}: allowed 1 to 1000")));
    }
    let reevaluations = if spec.reevaluations == 0 {
        20
    } else {
        spec.reevaluations
    };
    if reevaluations > 100_000 {
        return Err(bad(
            "reevaluations",
            format!("{reevaluations}: allowed 1 to 100000"),
        ));
    }
    let plan = ModulePlan {
        budget_per_design: spec.budget,
        designs,
        reevaluations,
        seed: spec.seed,
        robots,
        ticks,
        model_version: sim_core::MODEL_VERSION,
    };
    if plan.total_runs() > limits.max_budget {
        return Err(Status::resource_exhausted(format!(
            "spec.budget: the generation needs {} runs; this coordinator allows at most {}",
            plan.total_runs(),
            limits.max_budget
        )));
    }
    plan.validate().map_err(|e| bad("budget", e))?;
    Ok(plan.job_spec())
}

/// The wire form of an engine spec (what was submitted, defaults filled in).
pub fn job_spec_to_wire(spec: &JobSpec) -> v1::JobSpec {
    if let MethodOptions::Modules(plan) = &spec.options {
        return v1::JobSpec {
            method: Method::Modules.name().to_owned(),
            robots: plan.robots,
            duration_s: plan.duration_s(),
            budget: plan.budget_per_design,
            seed: plan.seed,
            designs: plan.designs,
            reevaluations: plan.reevaluations,
            ..v1::JobSpec::default()
        };
    }
    let (non_elitist, test) = match spec.options.racing() {
        Some(r) => (!r.elitist, r.test.name().to_owned()),
        None => (false, String::new()),
    };
    let modules = spec
        .options
        .modules()
        .unwrap_or_default()
        .iter()
        .map(|weights| v1::Network {
            weights: weights.clone(),
        })
        .collect();
    v1::JobSpec {
        method: spec.method().name().to_owned(),
        mission: spec.mission.id.name().to_owned(),
        mission_file: match spec.mission.id {
            MissionId::File(_) => spec.mission.id.file_text().unwrap_or_default().to_owned(),
            _ => String::new(),
        },
        robots: spec.mission.robots,
        duration_s: f64::from(spec.mission.ticks) / f64::from(TICKS_PER_SECOND),
        budget: spec.budget,
        seed: spec.seed,
        non_elitist,
        test,
        modules,
        designs: 0,
        reevaluations: 0,
    }
}

/// The wire form of progress counters.
pub fn progress_to_wire(p: &Progress) -> v1::Progress {
    v1::Progress {
        budget_used: p.budget_used,
        budget: p.budget,
        iteration: p.iteration,
        step: p.step,
        alive: p.alive,
        best_mean: p.best_mean,
    }
}

/// The wire form of a job.
pub fn job_info(s: &Snapshot) -> v1::JobInfo {
    let (state, message) = match &s.job.status {
        JobStatus::Running => (v1::JobState::Running, String::new()),
        JobStatus::Finished => (v1::JobState::Finished, String::new()),
        JobStatus::Failed(m) => (v1::JobState::Failed, m.clone()),
        JobStatus::Cancelled => (v1::JobState::Cancelled, String::new()),
    };
    let mut progress = progress_to_wire(&s.progress);
    if let Some(r) = &s.job.result {
        progress.budget_used = r.budget_used;
    }
    v1::JobInfo {
        id: s.job.id,
        spec: Some(job_spec_to_wire(&s.job.spec)),
        state: state as i32,
        message,
        progress: Some(progress),
        created_ms: s.job.created_ms,
        ..v1::JobInfo::default()
    }
}

/// The wire form of a design result.
pub fn result_to_wire(id: u64, r: &DesignResult) -> v1::JobResult {
    let elites = r
        .elites
        .iter()
        .map(|e| v1::Elite {
            text: e.candidate.text.clone(),
            mean_score: e.mean_score,
            runs: e.runs,
            weights: match &e.candidate.control {
                sim_core::ControlSoftware::Network(n) => n.weights().to_vec(),
                _ => Vec::new(),
            },
        })
        .collect();
    v1::JobResult {
        id,
        elites,
        budget_used: r.budget_used,
        module_set_json: String::new(),
    }
}
/// The design result of a finished job, its control software rebuilt from the wire (the
/// elites' ids are their ranks: the coordinator does not send candidate ids).
pub fn result_from_wire(spec: &JobSpec, result: &v1::JobResult) -> Result<DesignResult, String> {
    let modules = match spec.options.modules() {
        Some(weights) => {
            let networks: Result<Vec<Network>, String> = weights
                .iter()
                .map(|w| Network::from_slice(w).map_err(|e| e.to_string()))
                .collect();
            let networks: [Network; 6] = networks?
                .try_into()
                .map_err(|_| "an Arlequin job needs six modules".to_owned())?;
            Some(Box::new(networks))
        }
        None => None,
    };
    let mut elites = Vec::with_capacity(result.elites.len());
    for (rank, e) in result.elites.iter().enumerate() {
        let control = match spec.method() {
            Method::Chocolate => {
                ControlSoftware::Fsm(parse_config(&e.text).map_err(|e| e.to_string())?)
            }
            Method::Arlequin => ControlSoftware::Arlequin {
                fsm: parse_arlequin_config(&e.text).map_err(|e| e.to_string())?,
                modules: modules.clone().expect("set for arlequin"),
            },
            Method::Evostick => ControlSoftware::Network(
                Network::from_slice(&e.weights).map_err(|e| e.to_string())?,
            ),
            Method::Modules => return Err("method modules has no design result".to_owned()),
        };
        elites.push(Elite {
            candidate: Candidate {
                id: rank as u64,
                control,
                text: e.text.clone(),
            },
            mean_score: e.mean_score,
            runs: e.runs,
        });
    }
    if elites.is_empty() {
        return Err("the job finished without a design".to_owned());
    }
    Ok(DesignResult {
        elites,
        budget_used: result.budget_used,
    })
}
