//! `arlequin modules`: generate Arlequin's six neural modules with EvoStick (for each behaviour,
//! K independent designs on its training mission, each re-evaluated on R fresh seeds, the best
//! kept), and export or import a module set as NEAT 1.2 genome files. Every design is a job of
//! one store, so an interrupted generation resumes where it stopped.

use super::CliError;
use super::options::{engine_parts, mission_spec, store_dir, thread_pool};
use crate::engine::{self, JobSpec};
use crate::methods::{self, EvoJobOptions};
use crate::modules::{Module, ModuleSet, Provenance};
use crate::store::Store;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use sim_core::missions::{DEFAULT_ROBOTS, MissionId};
use sim_core::rng::{derive_run_seed, mix64};
use sim_core::{ControlSoftware, EvalKey, ModelParams, evaluate};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

/// The training mission of each behaviour, in behaviour-id order.
pub const TRAINING_MISSIONS: [MissionId; 6] = [
    MissionId::Exploration,
    MissionId::Stop,
    MissionId::Phototaxis,
    MissionId::AntiPhototaxis,
    MissionId::Attraction,
    MissionId::Repulsion,
];

/// Arguments of `arlequin modules`.
#[derive(Debug, clap::Args)]
pub struct ModulesArgs {
    #[command(subcommand)]
    command: ModulesCommand,
}

#[derive(Debug, clap::Subcommand)]
enum ModulesCommand {
    /// Generate a module set with EvoStick (resumable with --store).
    Generate(GenerateArgs),
    /// Each module's training objective vs Chocolate's behaviour vs random networks.
    Evidence(super::evidence::EvidenceArgs),
    /// Write each module of a set as a NEAT 1.2 genome file (exploration, stop, ...).
    ExportNeat {
        /// The module-set file.
        #[arg(long)]
        modules: PathBuf,
        /// Directory for the six genome files.
        #[arg(long)]
        dir: PathBuf,
    },
}

#[derive(Debug, clap::Args)]
struct GenerateArgs {
    /// Runs per EvoStick design (a multiple of 1000: generations of 100 x 10).
    #[arg(long, default_value_t = 20_000)]
    budget_per_design: u64,
    /// Independent designs per behaviour.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1000))]
    designs: u32,
    /// Fresh seeds on which each design's result is re-evaluated.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    reevaluations: u32,
    /// Master seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// The module-set file to write.
    #[arg(long)]
    out: PathBuf,
    /// Store directory (created or resumed; default: a temporary one).
    #[arg(long)]
    store: Option<PathBuf>,
    /// Robots of the training missions.
    #[arg(long, default_value_t = DEFAULT_ROBOTS)]
    robots: u32,
    /// Run length of the training missions, s [default: 120].
    #[arg(long)]
    duration: Option<f64>,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

/// Runs the command.
pub fn run(args: ModulesArgs) -> Result<(), CliError> {
    match args.command {
        ModulesCommand::Generate(g) => generate(g),
        ModulesCommand::Evidence(e) => super::evidence::run(e),
        ModulesCommand::ExportNeat { modules, dir } => {
            let set = ModuleSet::read(&modules).map_err(|e| CliError::usage(e.to_string()))?;
            for p in set
                .export_neat_all(&dir)
                .map_err(|e| CliError::usage(e.to_string()))?
            {
                println!("{}", p.display());
            }
            Ok(())
        }
    }
}

fn job_spec(args: &GenerateArgs, behaviour: usize, design: u32) -> Result<JobSpec, CliError> {
    let id = TRAINING_MISSIONS[behaviour];
    let duration = args
        .duration
        .unwrap_or_else(|| f64::from(id.default_duration_s()));
    Ok(JobSpec {
        method: "evostick".into(),
        mission: mission_spec(id, args.robots, duration)?,
        model: ModelParams::DESIGN,
        budget: args.budget_per_design,
        seed: mix64(args.seed ^ mix64(behaviour as u64 * 1000 + u64::from(design))),
        options: serde_json::to_value(EvoJobOptions::default())
            .map_err(|e| CliError::from(anyhow::Error::from(e)))?,
    })
}

fn generate(args: GenerateArgs) -> Result<(), CliError> {
    // Validate every job before touching the disk.
    for b in 0..6 {
        methods::optimizer(&job_spec(&args, b, 0)?).map_err(CliError::usage)?;
    }
    let (dir, temporary) = store_dir(&args.store, "modules");
    let store = Store::open(&dir).map_err(|e| CliError::usage(e.to_string()))?;
    let (runtime, evaluator) = engine_parts(args.threads)?;
    let pool = thread_pool(args.threads)?;
    let total =
        6 * u64::from(args.designs) * (args.budget_per_design + u64::from(args.reevaluations));
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:30} {pos}/{len} runs [{elapsed_precise}<{eta_precise}] {msg}",
        )
        .expect("static template"),
    );
    let cancel = AtomicBool::new(false);
    let mut modules = Vec::with_capacity(6);
    let mut done = 0u64;
    for b in 0..6 {
        let mut best: Option<(f64, ControlSoftware)> = None;
        let mut scores = Vec::new();
        for k in 0..args.designs {
            let spec = job_spec(&args, b, k)?;
            let jobs = store
                .jobs()
                .map_err(|e| CliError::from(anyhow::Error::from(e)))?;
            let job = match jobs.iter().find(|j| j.spec == spec) {
                Some(j) => j.id,
                None => store
                    .create_job(&spec)
                    .map_err(|e| CliError::from(anyhow::Error::from(e)))?,
            };
            let optimizer = methods::optimizer(&spec).map_err(CliError::usage)?;
            bar.set_message(format!(
                "{} design {} of {}",
                BEHAVIOUR_NAMES[b],
                k + 1,
                args.designs
            ));
            let outcome = runtime
                .block_on(engine::run(
                    job,
                    &spec,
                    optimizer,
                    &store,
                    &evaluator,
                    &cancel,
                    |p| {
                        bar.set_position(done + p.budget_used);
                    },
                ))
                .map_err(|e| CliError {
                    code: 1,
                    message: e.to_string(),
                })?;
            done += args.budget_per_design;
            let control = outcome
                .result
                .elites
                .first()
                .expect("a design result")
                .control
                .clone();
            // Re-evaluation on fresh seeds (a stream no design uses).
            let keys: Vec<EvalKey> = (0..args.reevaluations)
                .map(|i| EvalKey {
                    control: control.clone(),
                    mission: spec.mission,
                    model: spec.model,
                    seed: derive_run_seed(spec.seed ^ 0x4EE7_A100, u64::from(i)),
                })
                .collect();
            let results: Result<Vec<f64>, String> = pool.install(|| {
                keys.par_iter()
                    .map(|k| evaluate(k).map(|e| e.score).map_err(|e| e.to_string()))
                    .collect()
            });
            let results = results.map_err(|e| CliError {
                code: 1,
                message: e,
            })?;
            done += u64::from(args.reevaluations);
            bar.set_position(done);
            let mean = results.iter().sum::<f64>() / results.len() as f64;
            scores.push(mean);
            if best.as_ref().is_none_or(|(m, _)| mean > *m) {
                best = Some((mean, control));
            }
        }
        let (mean, control) = best.expect("at least one design");
        let ControlSoftware::Network(network) = control else {
            return Err(CliError {
                code: 1,
                message: "EvoStick returned a non-network design".into(),
            });
        };
        let provenance = Provenance {
            seed: args.seed,
            budget_per_design: args.budget_per_design,
            designs: args.designs,
            reevaluations: args.reevaluations,
            design_scores: scores,
            reevaluation_mean: mean,
            mission: TRAINING_MISSIONS[b].name().to_owned(),
        };
        tracing::info!(behaviour = BEHAVIOUR_NAMES[b], mean, "module chosen");
        modules.push(Module::new(b, &network, provenance));
    }
    bar.finish_and_clear();
    drop(store);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let set = ModuleSet::new(modules, &args.out.display().to_string()).map_err(|e| CliError {
        code: 1,
        message: e.to_string(),
    })?;
    set.write(&args.out)
        .map_err(|e| CliError::usage(e.to_string()))?;
    for m in &set.modules {
        println!(
            "{:<16} best re-evaluation mean {:>12.4}  (designs: {})",
            m.behaviour,
            m.provenance.reevaluation_mean,
            m.provenance
                .design_scores
                .iter()
                .map(|s| format!("{s:.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
