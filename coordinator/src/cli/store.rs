//! `arlequin store`: who produced a store's evaluations (`store workers`), and the removal of
//! one producer's evaluations (`store purge`), after which a resumed job evaluates them again.

use super::CliError;
use coordinator::store::Store;
use std::path::{Path, PathBuf};

/// Arguments of `arlequin store`.
#[derive(Debug, clap::Args)]
pub struct StoreArgs {
    #[command(subcommand)]
    command: StoreCommand,
}

#[derive(Debug, clap::Subcommand)]
enum StoreCommand {
    /// List who produced the stored evaluations (worker names, `local`) with their counts.
    Workers(WorkersArgs),
    /// Remove every evaluation one worker produced, and its provenance; print how many.
    Purge(PurgeArgs),
}

/// Arguments of `arlequin store workers`.
#[derive(Debug, clap::Args)]
struct WorkersArgs {
    /// Store directory (not in use by a running coordinator).
    #[arg(long)]
    store: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

/// Arguments of `arlequin store purge`.
#[derive(Debug, clap::Args)]
struct PurgeArgs {
    /// Store directory (not in use by a running coordinator).
    #[arg(long)]
    store: PathBuf,
    /// The producer whose evaluations are removed, as `store workers` lists it.
    #[arg(long)]
    worker: String,
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
}

fn open(dir: &Path) -> Result<Store, CliError> {
    if !dir.is_dir() {
        return Err(CliError::usage(format!(
            "--store {}: no such directory",
            dir.display()
        )));
    }
    Store::open(dir).map_err(|e| CliError::usage(e.to_string()))
}

fn failed(e: impl std::fmt::Display) -> CliError {
    CliError {
        code: 1,
        message: e.to_string(),
    }
}

/// Runs `arlequin store`.
pub fn run(args: StoreArgs) -> Result<(), CliError> {
    match args.command {
        StoreCommand::Workers(a) => {
            let counts = open(&a.store)?.workers().map_err(failed)?;
            if a.json {
                println!("{}", serde_json::to_string(&counts).map_err(failed)?);
                return Ok(());
            }
            let width = counts.workers.keys().map(String::len).max().unwrap_or(0);
            for (name, n) in &counts.workers {
                println!("{name:width$}  {n}");
            }
            if counts.without_provenance > 0 {
                println!(
                    "{} evaluations have no recorded provenance (stored before it was kept)",
                    counts.without_provenance
                );
            }
            Ok(())
        }
        StoreCommand::Purge(a) => {
            let purged = open(&a.store)?.purge_worker(&a.worker).map_err(failed)?;
            if a.json {
                println!("{}", serde_json::to_string(&purged).map_err(failed)?);
            } else {
                println!(
                    "removed {} evaluations of `{}`",
                    purged.evaluations, purged.worker
                );
            }
            Ok(())
        }
    }
}
