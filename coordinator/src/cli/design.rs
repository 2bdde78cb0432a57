//! `arlequin design`: an automatic design on the embedded engine (in-process evaluator, sled
//! store), resumable from its store, with a progress bar, the best design, its mean over the race
//! instances and its assessment on fresh seeds.

use super::CliError;
use super::options::{MissionArgs, ModelName, engine_parts, store_dir, thread_pool};
use coordinator::design_report::DesignReport;
use coordinator::engine::{self, EngineError, JobSpec};
use coordinator::irace::iterated::TestKind;
use coordinator::methods::{self, Method};
use coordinator::optimizer::Progress;
use coordinator::stats::Summary;
use coordinator::store::Store;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::Serialize;
use sim_core::{EvalKey, evaluate};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Arguments of `arlequin design`.
#[derive(Debug, clap::Args)]
pub struct DesignArgs {
    /// Design method: chocolate (iterated racing of PFSMs), evostick (neuro-evolution) or
    /// arlequin (iterated racing of PFSMs whose states run the neural modules of `--modules`,
    /// by default the shipped set).
    #[arg(long, value_parser = Method::design_from_name)]
    method: Method,
    #[command(flatten)]
    mission: MissionArgs,
    /// Arlequin's module-set file (from `arlequin modules generate`) [default: the shipped set,
    /// embedded in the binary].
    #[arg(long)]
    modules: Option<PathBuf>,
    /// Simulation budget (runs); AutoMoDe uses 200000.
    #[arg(long)]
    budget: u64,
    /// Seed of the design.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Store directory: created, or resumed if it holds this design (default: a temporary one).
    #[arg(long)]
    store: Option<PathBuf>,
    /// Fresh seeds on which the best design is assessed at the end (0 = none).
    #[arg(long, default_value_t = 100)]
    assess: u32,
    /// Model of the assessment (the design always uses the design model): design or pseudo-reality.
    #[arg(long, value_enum, default_value_t = ModelName::Design)]
    assess_model: ModelName,
    /// Worker threads (0 = one per core). The result does not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Non-elitist racing (irace 1.x behaviour, as in the Chocolate paper's era; chocolate only).
    #[arg(long)]
    non_elitist: bool,
    /// Statistical test of the races.
    #[arg(long, value_enum, default_value_t = TestKind::FTest)]
    test: TestKind,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Report {
    /// What `arlequin result` reports of a job too.
    #[serde(flatten)]
    design: DesignReport,
    /// Arlequin's module set: the file given, or the shipped set (absent for other methods).
    #[serde(skip_serializing_if = "Option::is_none")]
    modules: Option<String>,
    assessment: Option<Assessment>,
    simulated_now: u64,
    reused_from_store: u64,
    wall_time_s: f64,
}

#[derive(Debug, Serialize)]
struct Assessment {
    model: String,
    seeds: u32,
    scores: Vec<f64>,
    summary: Summary,
}

/// Runs the command.
pub fn run(args: DesignArgs) -> Result<(), CliError> {
    let mission = args.mission.spec()?;
    // Arlequin without --modules runs the shipped module set; other methods take no module set
    // (methods::job_spec refuses one given to them).
    let modules = if args.modules.is_some() || args.method == Method::Arlequin {
        Some(
            coordinator::modules::shipped::weights_or_default(args.modules.as_deref())
                .map_err(|e| CliError::usage(e.to_string()))?,
        )
    } else {
        None
    };
    let spec = methods::job_spec(&methods::DesignRequest {
        method: args.method,
        mission,
        budget: args.budget,
        seed: args.seed,
        non_elitist: args.non_elitist,
        test: args.test,
        modules,
    })
    .map_err(|e| CliError::usage(format!("--{e}")))?;
    // Validates the method, its options and the budget before anything touches the disk.
    methods::optimizer(&spec).map_err(CliError::usage)?;
    let (dir, temporary) = store_dir(&args.store, "design");
    let store = Store::open(&dir).map_err(|e| CliError::usage(e.to_string()))?;
    let job = find_or_create_job(&store, &spec, &dir)?;
    let started = Instant::now();
    let outcome = run_engine(&args, &spec, &store, job);
    let result = match outcome {
        Ok(o) => o,
        Err(e) => {
            if temporary {
                drop(store);
                let _ = std::fs::remove_dir_all(&dir);
            }
            return Err(e);
        }
    };
    let wall = started.elapsed().as_secs_f64();
    let assessment = assess(&args, &spec, &result.result)?;
    let r = &result.result;
    let report = Report {
        design: DesignReport::of(job, &spec, r),
        modules: (spec.method() == Method::Arlequin).then(|| {
            args.modules.as_ref().map_or_else(
                || format!("{} (shipped)", coordinator::modules::shipped::PATH),
                |p| p.display().to_string(),
            )
        }),
        assessment,
        simulated_now: result.evaluated,
        reused_from_store: result.reused,
        wall_time_s: wall,
    };
    drop(store);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| CliError::from(anyhow::Error::from(e)))?
        );
    } else {
        print_text(&report);
    }
    Ok(())
}

fn find_or_create_job(
    store: &Store,
    spec: &JobSpec,
    dir: &std::path::Path,
) -> Result<u64, CliError> {
    let jobs = store
        .jobs()
        .map_err(|e| CliError::from(anyhow::Error::from(e)))?;
    if let Some(j) = jobs.iter().find(|j| j.spec == *spec) {
        tracing::info!(job = j.id, status = ?j.status, "resuming the design found in the store");
        return Ok(j.id);
    }
    if let Some(other) = jobs.first() {
        return Err(CliError::usage(format!(
            "store {} holds a different design (method {}, budget {}, seed {}); use another --store",
            dir.display(),
            other.spec.method(),
            other.spec.budget,
            other.spec.seed
        )));
    }
    store
        .create_job(spec)
        .map_err(|e| CliError::from(anyhow::Error::from(e)))
}

fn run_engine(
    args: &DesignArgs,
    spec: &JobSpec,
    store: &Store,
    job: u64,
) -> Result<engine::EngineOutcome, CliError> {
    let optimizer = methods::optimizer(spec).map_err(CliError::usage)?;
    let (runtime, evaluator) = engine_parts(args.threads)?;
    let bar = progress_bar(spec.budget);
    let cancel = Arc::new(AtomicBool::new(false));
    let started = Instant::now();
    let outcome = runtime.block_on(async {
        // Ctrl-C or SIGTERM (docker stop): stop between race steps with everything flushed.
        // The handlers are registered here, before the first batch, not in the task.
        let flag = cancel.clone();
        let signal = proto::transport::shutdown_signal();
        tokio::spawn(async move {
            signal.await;
            tracing::warn!("stopping after the current batch; the store keeps everything");
            flag.store(true, Ordering::SeqCst);
        });
        engine::run(
            job,
            spec,
            optimizer,
            store,
            &evaluator,
            &cancel,
            |p: &Progress| {
                bar.set_position(p.budget_used.min(p.budget));
                let rate = p.budget_used as f64 / started.elapsed().as_secs_f64().max(1e-9);
                let best = p.best_mean.map_or("-".to_string(), |b| format!("{b:.4}"));
                bar.set_message(format!(
                    "iteration {} step {} alive {} best {best} ({rate:.0} runs/s)",
                    p.iteration, p.step, p.alive
                ));
            },
        )
        .await
    });
    bar.finish_and_clear();
    match outcome {
        Ok(o) => Ok(o),
        Err(EngineError::Cancelled) => Err(CliError {
            code: 130,
            message: format!(
                "interrupted; everything evaluated is stored{}",
                args.store.as_ref().map_or(String::new(), |d| format!(
                    ": run the same command with --store {} to resume",
                    d.display()
                ))
            ),
        }),
        // The engine has recorded the job's status (engine::status_after).
        Err(e) => Err(CliError {
            code: 1,
            message: e.to_string(),
        }),
    }
}

fn progress_bar(budget: u64) -> ProgressBar {
    super::progress::bar(budget, super::progress::RUNS, "design")
}

/// Evaluates the best design on `--assess` fresh seeds (a stream the design never uses).
fn assess(
    args: &DesignArgs,
    spec: &JobSpec,
    result: &coordinator::optimizer::DesignResult,
) -> Result<Option<Assessment>, CliError> {
    let Some(best) = result.elites.first() else {
        return Ok(None);
    };
    if args.assess == 0 {
        return Ok(None);
    }
    let model = args.assess_model.params();
    let keys: Vec<EvalKey> = (0..args.assess)
        .map(|i| EvalKey {
            control: best.candidate.control.clone(),
            mission: spec.mission,
            model,
            seed: coordinator::seeds::run_seed(
                coordinator::seeds::Purpose::Assessment,
                spec.seed,
                u64::from(i),
            ),
        })
        .collect();
    let pool = thread_pool(args.threads)?;
    let scores: Result<Vec<f64>, String> = pool.install(|| {
        keys.par_iter()
            .map(|k| evaluate(k).map(|e| e.score).map_err(|e| e.to_string()))
            .collect()
    });
    let scores = scores.map_err(|e| CliError {
        code: 1,
        message: e,
    })?;
    let summary = Summary::of(&scores).expect("at least one seed");
    Ok(Some(Assessment {
        model: args.assess_model.name().to_owned(),
        seeds: args.assess,
        scores,
        summary,
    }))
}

fn print_text(r: &Report) {
    let d = &r.design;
    println!(
        "{}",
        d.headline(&format!(
            ", {:.1} s ({} simulated now, {} from the store)",
            r.wall_time_s, r.simulated_now, r.reused_from_store
        ))
    );
    let Some(mean) = d.best_race_mean else {
        println!("no design: the job ended without elites");
        return;
    };
    println!("best: {}", d.best);
    if let Some(m) = &r.modules {
        println!("modules: {m}");
    }
    println!("mean over its {} race runs: {mean:.4}", d.best_race_runs);
    if let Some(a) = &r.assessment {
        let s = &a.summary;
        println!(
            "assessment on {} fresh seeds: mean {:.4}  sd {:.4}  median {:.4}  q1 {:.4}  q3 {:.4}",
            a.seeds, s.mean, s.sd, s.median, s.q1, s.q3
        );
    }
    for line in d.elite_lines() {
        println!("{line}");
    }
}
