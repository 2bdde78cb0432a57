//! `arlequin modules evidence`: the rows of `coordinator::modules::evidence` for a module set or
//! a parts file, printed as a Markdown table (or JSON).

use super::CliError;
use super::modules::TRAINING_MISSIONS;
use super::options::{TrainingArgs, thread_pool};
use coordinator::modules::evidence::{EvidenceRow, evidence_row, modules_of_parts};
use coordinator::stats::Summary;
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use std::path::PathBuf;

/// Arguments of `arlequin modules evidence`.
#[derive(Debug, clap::Args)]
pub struct EvidenceArgs {
    /// The module-set file [default: the shipped set].
    #[arg(long)]
    modules: Option<PathBuf>,
    /// A parts file of `modules generate --behaviours` instead: rows for its whole modules only,
    /// the same rows the merged set gives.
    #[arg(long, conflicts_with = "modules")]
    parts: Option<PathBuf>,
    /// Seeds per row.
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    seeds: u32,
    /// Seed of the seeds.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    training: TrainingArgs,
    /// Print JSON instead of a Markdown table.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: EvidenceArgs) -> Result<(), CliError> {
    let usage = |e: coordinator::modules::ModuleError| CliError::usage(e.to_string());
    // (behaviour id, module) of each row.
    let modules: Vec<(usize, Network)> = match &args.parts {
        Some(path) => {
            let parts = coordinator::modules::parts::ModuleParts::read(path).map_err(usage)?;
            if parts.modules.is_empty() {
                return Err(CliError::usage(format!(
                    "--parts {}: holds single designs only, no module; merge the designs first",
                    path.display()
                )));
            }
            modules_of_parts(&parts)
        }
        None => {
            let set = coordinator::modules::shipped::read_or_default(args.modules.as_deref())
                .map_err(usage)?;
            (0..BEHAVIOUR_NAMES.len())
                .map(|b| (b, set.network(b)))
                .collect()
        }
    };
    let pool = thread_pool(args.training.threads)?;
    let mut rows: Vec<EvidenceRow> = Vec::new();
    for (b, network) in modules {
        let id = TRAINING_MISSIONS[b];
        let mission = args.training.mission(id)?;
        let row = evidence_row(b, network, mission, args.seeds, args.seed, &pool)
            .map_err(|message| CliError { code: 1, message })?;
        rows.push(row);
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&rows).map_err(|e| CliError::from(anyhow::Error::from(e)))?
        );
        return Ok(());
    }
    println!(
        "| behaviour | objective (mission) | generated module | Chocolate behaviour | random networks |"
    );
    println!("|---|---|---|---|---|");
    let cell = |s: &Summary| format!("{:.2} (sd {:.2}, median {:.2})", s.mean, s.sd, s.median);
    for r in &rows {
        println!(
            "| {} | {} | {} | {} | {} |",
            r.behaviour,
            r.mission,
            cell(&r.module),
            cell(&r.chocolate),
            cell(&r.random)
        );
    }
    println!();
    println!(
        "{} seeds per cell; higher is better for every objective.",
        args.seeds
    );
    Ok(())
}
