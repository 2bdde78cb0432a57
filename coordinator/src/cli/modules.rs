//! `arlequin modules`: generate Arlequin's six neural modules with EvoStick (for each behaviour,
//! K independent designs on its training mission, each re-evaluated on R fresh seeds, the best
//! kept), and export or import a module set as NEAT 1.2 genome files. Every design is a job of
//! one store, so an interrupted generation resumes where it stopped. A generation can be split
//! by behaviour (`--behaviours`) or by design (`--design-range`), each piece written as a parts
//! file, and the parts merged into the set.

use super::CliError;
use super::options::{TrainingArgs, engine_parts, store_dir, thread_pool};
use coordinator::modules::parts::{self, DesignPart, ModuleParts};
use coordinator::modules::pipeline::{self, ModulePlan};
use coordinator::modules::{Module, ModuleSet, Provenance};
use coordinator::store::Store;
use rayon::prelude::*;
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use sim_core::missions::MissionId;
use sim_core::missions::MissionSpec;
use sim_core::{ControlSoftware, EvalKey, ModelParams, evaluate};
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

pub use coordinator::modules::pipeline::TRAINING_MISSIONS;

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
    /// Read six NEAT 1.2 genome files (e.g. modules evolved with the reference stack) into a
    /// module set, each evaluated on its training mission for the provenance.
    ImportNeat(ImportArgs),
    /// Merge the parts files of `generate --behaviours` / `--design-range` (one plan, all six
    /// behaviours, each whole or by all its designs) into a module set.
    Merge {
        /// The parts files.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// The module-set file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// Write each module of a set as a NEAT 1.2 genome file (exploration, stop, ...).
    ExportNeat {
        /// The module-set file [default: the shipped set].
        #[arg(long)]
        modules: Option<PathBuf>,
        /// Directory for the six genome files.
        #[arg(long)]
        dir: PathBuf,
    },
}

#[derive(Debug, clap::Args)]
struct ImportArgs {
    /// Directory holding the six genome files (exploration, stop, phototaxis, antiphototaxis,
    /// attraction, repulsion), NEAT 1.2 perceptrons with 25 inputs and 2 outputs.
    #[arg(long)]
    dir: PathBuf,
    /// The module-set file to write.
    #[arg(long)]
    out: PathBuf,
    /// Fresh seeds on which each module is evaluated on its training mission, for the
    /// provenance's re-evaluation mean.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    reevaluations: u32,
    /// Seed of those evaluations.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    training: TrainingArgs,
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
    /// Generate only these behaviours (comma-separated names: exploration, stop, phototaxis,
    /// anti-phototaxis, attraction, repulsion); fewer than six write a parts file for
    /// `modules merge` in place of a module set. Each module is the one the whole generation
    /// gives.
    #[arg(long, value_delimiter = ',')]
    behaviours: Vec<String>,
    /// Run only designs START..END (0-based, END excluded) of each behaviour and write them as
    /// a parts file of single designs: a behaviour too long for one sitting can be split.
    /// `modules merge` chooses each module once all its designs are there.
    #[arg(long, value_name = "START..END", value_parser = coordinator::design_range::parse)]
    design_range: Option<std::ops::Range<u32>>,
    /// The module-set file (or parts file, with --behaviours) to write.
    #[arg(long)]
    out: PathBuf,
    /// Store directory (created or resumed; default: a temporary one).
    #[arg(long)]
    store: Option<PathBuf>,
    #[command(flatten)]
    training: TrainingArgs,
}

/// Runs the command.
pub fn run(args: ModulesArgs) -> Result<(), CliError> {
    match args.command {
        ModulesCommand::Generate(g) => generate(g),
        ModulesCommand::ImportNeat(i) => import(i),
        ModulesCommand::Evidence(e) => super::evidence::run(e),
        ModulesCommand::Merge { parts, out } => merge(&parts, &out),
        ModulesCommand::ExportNeat { modules, dir } => {
            let set = coordinator::modules::shipped::read_or_default(modules.as_deref())
                .map_err(|e| CliError::usage(e.to_string()))?;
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

fn plan(args: &GenerateArgs) -> Result<ModulePlan, CliError> {
    // The training missions share robots and duration; exploration's checks them.
    let mission = args.training.mission(MissionId::Exploration)?;
    let plan = ModulePlan {
        budget_per_design: args.budget_per_design,
        designs: args.designs,
        reevaluations: args.reevaluations,
        seed: args.seed,
        robots: mission.robots,
        ticks: mission.ticks,
        model_version: sim_core::MODEL_VERSION,
    };
    plan.validate().map_err(CliError::usage)?;
    Ok(plan)
}

/// The behaviour ids of `--behaviours` (all six when empty), in id order.
fn behaviour_ids(names: &[String]) -> Result<Vec<usize>, CliError> {
    if names.is_empty() {
        return Ok((0..BEHAVIOUR_NAMES.len()).collect());
    }
    let mut ids = Vec::new();
    for name in names {
        let id = BEHAVIOUR_NAMES
            .iter()
            .position(|b| b == name)
            .ok_or_else(|| {
                CliError::usage(format!(
                    "--behaviours: unknown behaviour \"{name}\"; allowed: {}",
                    BEHAVIOUR_NAMES.join(", ")
                ))
            })?;
        if ids.contains(&id) {
            return Err(CliError::usage(format!(
                "--behaviours: \"{name}\" is given twice"
            )));
        }
        ids.push(id);
    }
    ids.sort_unstable();
    Ok(ids)
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError {
        code: 1,
        message: e.to_string(),
    }
}

fn generate(args: GenerateArgs) -> Result<(), CliError> {
    // Validate every job before touching the disk.
    let plan = plan(&args)?;
    let behaviours = behaviour_ids(&args.behaviours)?;
    let (dir, temporary) = store_dir(&args.store, "modules");
    let store = Store::open(&dir).map_err(|e| CliError::usage(e.to_string()))?;
    let (runtime, evaluator) = engine_parts(args.training.threads)?;
    if let Some(range) = &args.design_range {
        let what = format!("--designs {}", plan.designs);
        coordinator::design_range::check_within(range, plan.designs, "the plan", &what)
            .map_err(CliError::usage)?;
    }
    let designs = args.design_range.clone().unwrap_or(0..plan.designs);
    let per_design = plan.runs_per_design() + u64::from(plan.reevaluations);
    let total = per_design * u64::from(designs.end - designs.start) * behaviours.len() as u64;
    let bar = super::progress::bar(total, super::progress::RUNS, "modules");
    let cancel = AtomicBool::new(false);
    let outcome = runtime.block_on(pipeline::generate_designs(
        &plan,
        &behaviours,
        designs.clone(),
        &store,
        &evaluator,
        &cancel,
        |p| {
            bar.set_position(p.runs);
            bar.set_message(format!(
                "{} design {} of {}",
                BEHAVIOUR_NAMES[p.behaviour],
                p.design + 1,
                plan.designs
            ));
        },
    ));
    bar.finish_and_clear();
    drop(store);
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    let outcomes = outcome.map_err(failed)?;
    let origin = args.out.display().to_string();
    if args.design_range.is_some() {
        for o in &outcomes {
            println!(
                "{:<16} design {:>3}  re-evaluation mean {:>12.4}",
                BEHAVIOUR_NAMES[o.behaviour], o.design, o.reevaluation_mean
            );
        }
        let designs = outcomes.iter().map(DesignPart::of).collect();
        let parts = ModuleParts::new(plan, Vec::new(), designs, &origin).map_err(failed)?;
        parts
            .write(&args.out)
            .map_err(|e| CliError::usage(e.to_string()))?;
        println!(
            "wrote {} (parts file: {} designs; `arlequin modules merge` builds the set)",
            args.out.display(),
            outcomes.len()
        );
        return Ok(());
    }
    let modules = pipeline::modules_of(&plan, &behaviours, &outcomes);
    for m in &modules {
        tracing::info!(behaviour = %m.behaviour, mean = m.provenance.reevaluation_mean, "module chosen");
    }
    print_modules(&modules);
    if behaviours.len() == BEHAVIOUR_NAMES.len() {
        let set = ModuleSet::new(modules, &origin).map_err(failed)?;
        set.write(&args.out)
            .map_err(|e| CliError::usage(e.to_string()))?;
        println!("wrote {}", args.out.display());
    } else {
        let parts = ModuleParts::new(plan, modules, Vec::new(), &origin).map_err(failed)?;
        parts
            .write(&args.out)
            .map_err(|e| CliError::usage(e.to_string()))?;
        println!(
            "wrote {} (parts file: {} of 6 behaviours; `arlequin modules merge` builds the set)",
            args.out.display(),
            behaviours.len()
        );
    }
    Ok(())
}

fn print_modules(modules: &[Module]) {
    for m in modules {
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
}

fn merge(files: &[PathBuf], out: &std::path::Path) -> Result<(), CliError> {
    let parts = files
        .iter()
        .map(|f| ModuleParts::read(f).map(|p| (f.display().to_string(), p)))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| CliError::usage(e.to_string()))?;
    let set = parts::merge(&parts).map_err(|e| CliError::usage(e.to_string()))?;
    set.write(out).map_err(|e| CliError::usage(e.to_string()))?;
    print_modules(&set.modules);
    println!("wrote {}", out.display());
    Ok(())
}

fn import(args: ImportArgs) -> Result<(), CliError> {
    // Checks robots and duration once (every training mission takes the same options).
    let template = args.training.mission(MissionId::Exploration)?;
    let placeholder = |b: usize| Provenance {
        seed: args.seed,
        budget_per_design: 0,
        designs: 0,
        reevaluations: args.reevaluations,
        design_scores: Vec::new(),
        reevaluation_mean: 0.0,
        mission: TRAINING_MISSIONS[b].name().to_owned(),
        model_version: sim_core::MODEL_VERSION,
    };
    let mut set = ModuleSet::import_neat(&args.dir, std::array::from_fn(placeholder))
        .map_err(|e| CliError::usage(e.to_string()))?;
    let pool = thread_pool(args.training.threads)?;
    for (b, module) in set.modules.iter_mut().enumerate() {
        let mission = MissionSpec {
            robots: template.robots,
            ticks: template.ticks,
            ..MissionSpec::new(TRAINING_MISSIONS[b])
        };
        let network =
            Network::from_slice(&module.weights).map_err(|e| CliError::usage(e.to_string()))?;
        let scores: Result<Vec<f64>, String> = pool.install(|| {
            (0..args.reevaluations)
                .into_par_iter()
                .map(|i| {
                    let key = EvalKey {
                        control: ControlSoftware::Network(network.clone()),
                        mission,
                        model: ModelParams::DESIGN,
                        seed: coordinator::seeds::run_seed(
                            coordinator::seeds::Purpose::ImportReevaluation,
                            args.seed,
                            u64::from(i),
                        ),
                    };
                    evaluate(&key).map(|e| e.score).map_err(|e| e.to_string())
                })
                .collect()
        });
        let scores = scores.map_err(|e| CliError {
            code: 1,
            message: e,
        })?;
        module.provenance.reevaluation_mean = scores.iter().sum::<f64>() / scores.len() as f64;
    }
    let set = ModuleSet::new(set.modules, &args.out.display().to_string())
        .map_err(|e| CliError::usage(e.to_string()))?;
    set.write(&args.out)
        .map_err(|e| CliError::usage(e.to_string()))?;
    for m in &set.modules {
        println!(
            "{:<16} mean over {} runs on {}: {:.4}",
            m.behaviour,
            m.provenance.reevaluations,
            m.provenance.mission,
            m.provenance.reevaluation_mean
        );
    }
    println!("wrote {}", args.out.display());
    Ok(())
}
