//! Running an experiment: every design as a job of one store (`DIR/store`), then each best
//! design assessed on fresh seeds in the design model, in pseudo-reality and in each member of
//! the pseudo-reality ensemble, its scores also kept in the store, so that re-running the same
//! command resumes where it stopped. A run writes `DIR/results.json`, or, for a part of the
//! study ([`Output::Part`]), only the designs of its selection into a parts file.

use super::config::{self, Method, Mission, Plan};
use super::parts::Part;
use super::results::{DesignRecord, Results, write_atomic};
use super::select::Selection;
use super::{RemoteDesigns, StudyProgress};
use crate::engine::{self, EngineError, JobSpec};
use crate::evaluator::local::LocalEvaluator;
use crate::failure::Failure;
use crate::local::{engine_parts, thread_pool};
use crate::methods;
use crate::optimizer::{DesignResult, Progress};
use crate::store::{Job, JobStatus, Store, StoredKey};
use rayon::prelude::*;
use sim_core::{ControlSoftware, EvalKey, Evaluation, ModelParams, evaluate};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// What a run of the experiment writes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Output {
    /// Every design, into `DIR/results.json`.
    Results,
    /// The designs of `selection`, into the parts file `path`.
    Part {
        /// The designs the part holds.
        selection: Selection,
        /// The parts file to write.
        path: PathBuf,
    },
}

/// What a run of the experiment did.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Outcome {
    /// Designs run or resumed (every design of the study, or of the part).
    pub designs: usize,
    /// Simulations run by this call.
    pub simulated_now: u64,
    /// Designs that were already finished in the store.
    pub designs_resumed: usize,
    /// Designs run as jobs of a coordinator by this call.
    pub designs_remote: usize,
    /// The file written: `DIR/results.json`, or the parts file.
    pub written: PathBuf,
}

/// Prepares `dir` (refusing another configuration), then runs or resumes every design of
/// `output` (all, or a part's): in this process, or, when `remote` is given, as jobs of a
/// coordinator first, and writes `output`. `config_text` is the configuration file as given
/// (kept as `DIR/config.toml`); `cancel` stops the study between batches with everything
/// stored; `bar` shows the runs done of all the runs to do.
#[allow(clippy::too_many_arguments)]
pub fn run(
    plan: &Plan,
    config_text: &str,
    dir: &Path,
    threads: usize,
    output: &Output,
    remote: Option<&dyn RemoteDesigns>,
    bar: &dyn StudyProgress,
    cancel: &Arc<AtomicBool>,
) -> Result<Outcome, Failure> {
    let text = config_text;
    let internal = |what: String| Failure {
        code: 1,
        message: what,
    };
    let whole = Selection::whole(plan);
    let selection = match output {
        Output::Results => &whole,
        Output::Part { selection, .. } => selection,
    };
    plan.check_modules(selection.cells.iter().map(|&(_, m)| m))?;
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::usage(format!("--out {}: {e}", dir.display())))?;
    let copy = dir.join("config.toml");
    match std::fs::read_to_string(&copy) {
        Ok(previous) => config::check_same(&previous, &plan.config, dir)?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => write_atomic(&copy, text)?,
        Err(e) => return Err(internal(format!("cannot read {}: {e}", copy.display()))),
    }
    let store = Store::open(dir.join("store")).map_err(|e| Failure::usage(e.to_string()))?;
    let (runtime, evaluator) = engine_parts(threads)?;
    let pool = thread_pool(threads)?;
    let c = &plan.config;
    let members = super::ensemble::members(c.seed, c.ensemble_members);
    // Assessment runs per design: the design model, pseudo-reality and each ensemble member.
    let assessments = (2 + members.len() as u64) * u64::from(c.assessment_seeds);
    let per_design = c.budget + assessments;
    let cells = selection.len();
    bar.set_length(per_design * cells as u64);
    let fetched = match remote {
        Some(r) => r.run_designs(plan, selection, dir, &store, &runtime, bar, cancel)?,
        None => 0,
    };
    let mut designs = Vec::with_capacity(cells);
    let jobs = store.jobs().map_err(|e| Failure::run(e.to_string()))?;
    let mut outcome = Outcome {
        designs: cells,
        simulated_now: 0,
        designs_resumed: 0,
        designs_remote: fetched,
        written: match output {
            Output::Results => dir.join("results.json"),
            Output::Part { path, .. } => path.clone(),
        },
    };
    // With a coordinator every design is finished by now: the bar goes on with the assessments.
    let remote_designs = remote.is_some();
    let mut index = 0;
    for (k, mission) in plan.missions.iter().enumerate() {
        for (m, method) in plan.methods.iter().enumerate() {
            for d in 0..c.designs {
                if !selection.contains(k, m, d) {
                    continue;
                }
                if cancel.load(Ordering::SeqCst) {
                    return Err(interrupted());
                }
                let spec = config::job_spec(plan, method, mission, d)?;
                let ctx = Context {
                    store: &store,
                    jobs: &jobs,
                    members: &members,
                    bar,
                    base: if remote_designs {
                        cells as u64 * c.budget + index * assessments
                    } else {
                        index * per_design
                    },
                };
                index += 1;
                bar.set_message(&format!("{} on {} design {d}", method.name, mission.name));
                let (result, simulated, resumed) =
                    design(&ctx, &spec, &runtime, &evaluator, cancel)?;
                outcome.simulated_now += simulated;
                outcome.designs_resumed += usize::from(resumed);
                if !remote_designs {
                    bar.set_position(ctx.base + c.budget);
                }
                let (record, simulated) =
                    assess(&ctx, plan, method, mission, d, &spec, &result, &pool)?;
                outcome.simulated_now += simulated;
                designs.push(record);
            }
        }
    }
    bar.finish();
    // The designs fetched from the coordinator now were read back from the store too.
    outcome.designs_resumed = outcome.designs_resumed.saturating_sub(fetched);
    match output {
        Output::Results => Results::new(plan, designs).write(&outcome.written)?,
        Output::Part { selection, path } => Part::new(plan, selection, designs).write(path)?,
    }
    Ok(outcome)
}

struct Context<'a> {
    store: &'a Store,
    /// The jobs of the store when the experiment started.
    jobs: &'a [Job],
    /// The pseudo-reality ensemble every best design is also assessed in.
    members: &'a [super::ensemble::Member],
    bar: &'a dyn StudyProgress,
    /// Position of the bar when this design started.
    base: u64,
}

/// Runs (or resumes) one design; a finished one is read from the store without replay.
/// Returns the result, the simulations run now, and whether it was already finished.
fn design(
    ctx: &Context<'_>,
    spec: &JobSpec,
    runtime: &tokio::runtime::Runtime,
    evaluator: &LocalEvaluator,
    cancel: &AtomicBool,
) -> Result<(DesignResult, u64, bool), Failure> {
    let store_err = |e: crate::store::StoreError| Failure::run(e.to_string());
    let job = match ctx.jobs.iter().find(|j| j.spec == *spec) {
        Some(j) => {
            if let (JobStatus::Finished, Some(result)) = (&j.status, &j.result) {
                return Ok((result.clone(), 0, true));
            }
            j.id
        }
        None => ctx.store.create_job(spec).map_err(store_err)?,
    };
    let optimizer = methods::optimizer(spec).map_err(Failure::usage)?;
    let bar = ctx.bar;
    let base = ctx.base;
    let outcome = runtime.block_on(engine::run(
        job,
        spec,
        optimizer,
        ctx.store,
        evaluator,
        cancel,
        |p: &Progress| bar.set_position(base + p.budget_used.min(p.budget)),
    ));
    match outcome {
        Ok(o) => Ok((o.result, o.evaluated, false)),
        Err(EngineError::Cancelled) => Err(interrupted()),
        Err(e) => Err(Failure {
            code: 1,
            message: format!("design of job {job}: {e}"),
        }),
    }
}

/// Assesses the best design of `result` on the experiment's fresh seeds in both models and in
/// each ensemble member (the seeds of `arlequin design`'s assessment, the same in every model);
/// scores already in the store are reused.
#[allow(clippy::too_many_arguments)]
fn assess(
    ctx: &Context<'_>,
    plan: &Plan,
    method: &Method,
    mission: &Mission,
    design: u32,
    spec: &JobSpec,
    result: &DesignResult,
    pool: &rayon::ThreadPool,
) -> Result<(DesignRecord, u64), Failure> {
    let best = result.best().map(|e| &e.candidate).ok_or_else(|| Failure {
        code: 1,
        message: format!(
            "{} design {design} on {} has no result",
            method.name, mission.name
        ),
    })?;
    let seeds = plan.config.assessment_seeds;
    let mut simulated = 0;
    let mut scores = Vec::new();
    let models = [ModelParams::DESIGN, ModelParams::PSEUDO_REALITY];
    let members = ctx.members.iter().map(|m| m.model);
    for model in models.into_iter().chain(members) {
        let keys: Vec<EvalKey> = (0..seeds)
            .map(|i| EvalKey {
                control: best.control.clone(),
                mission: spec.mission,
                model,
                seed: crate::seeds::run_seed(
                    crate::seeds::Purpose::Assessment,
                    spec.seed,
                    u64::from(i),
                ),
            })
            .collect();
        let (s, n) = scores_of(ctx, &keys, pool)?;
        simulated += n;
        scores.push(s);
    }
    let ensemble_scores = scores.split_off(2);
    let pseudo_reality_scores = scores.pop().unwrap_or_default();
    let design_model_scores = scores.pop().unwrap_or_default();
    let record = DesignRecord {
        method: method.name.to_owned(),
        mission: mission.name.to_owned(),
        design,
        seed: spec.seed,
        best: best.text.clone(),
        best_weights: match &best.control {
            ControlSoftware::Network(n) => Some(n.weights().to_vec()),
            _ => None,
        },
        final_mean: result.best().map_or(f64::NAN, |e| e.mean_score),
        final_runs: result.best().map_or(0, |e| e.runs),
        budget_used: result.budget_used,
        design_model_scores,
        pseudo_reality_scores,
        ensemble_scores,
    };
    Ok((record, simulated))
}

/// The scores of `keys`: from the store when there, else simulated (in parallel) and stored.
fn scores_of(
    ctx: &Context<'_>,
    keys: &[EvalKey],
    pool: &rayon::ThreadPool,
) -> Result<(Vec<f64>, u64), Failure> {
    let internal = |message: String| Failure { code: 1, message };
    let stored: Vec<StoredKey> = keys
        .iter()
        .map(StoredKey::new)
        .collect::<Result<_, _>>()
        .map_err(internal)?;
    let mut found: Vec<Option<Evaluation>> = Vec::with_capacity(keys.len());
    for k in &stored {
        let e = ctx
            .store
            .evaluation(k)
            .map_err(|e| internal(e.to_string()))?;
        if e.is_some() {
            ctx.bar.inc(1);
        }
        found.push(e);
    }
    let missing: Vec<usize> = (0..keys.len()).filter(|i| found[*i].is_none()).collect();
    let fresh: Result<Vec<Evaluation>, String> = pool.install(|| {
        missing
            .par_iter()
            .map(|i| {
                let e = evaluate(&keys[*i]).map_err(|e| e.to_string());
                ctx.bar.inc(1);
                e
            })
            .collect()
    });
    let fresh = fresh.map_err(internal)?;
    let to_store: Vec<(StoredKey, Evaluation)> = missing
        .iter()
        .zip(&fresh)
        .map(|(i, e)| (stored[*i].clone(), *e))
        .collect();
    // Recorded under job 0: no design job owns the assessment runs.
    ctx.store
        .put_evaluations(0, &to_store)
        .and_then(|()| ctx.store.flush())
        .map_err(|e| internal(e.to_string()))?;
    for (i, e) in missing.iter().zip(fresh) {
        found[*i] = Some(e);
    }
    let scores = found.into_iter().flatten().map(|e| e.score).collect();
    Ok((scores, missing.len() as u64))
}

/// The failure of an interrupted study.
pub fn interrupted() -> Failure {
    Failure::interrupted(
        "interrupted; everything evaluated is stored: run the same command to resume",
    )
}
