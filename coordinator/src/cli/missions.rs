//! `arlequin missions`: the mission registry, one line per mission.

use super::CliError;
use sim_core::MISSIONS;

/// Arguments of `arlequin missions`.
#[derive(Debug, clap::Args)]
pub struct MissionsArgs {
    /// Print a JSON array instead of text.
    #[arg(long)]
    json: bool,
}

/// Runs the command.
pub fn run(args: MissionsArgs) -> Result<(), CliError> {
    if args.json {
        let list: Vec<_> = MISSIONS
            .iter()
            .map(|m| serde_json::json!({"name": m.name, "description": m.description}))
            .collect();
        println!("{}", serde_json::Value::Array(list));
    } else {
        let width = MISSIONS.iter().map(|m| m.name.len()).max().unwrap_or(0);
        for m in MISSIONS {
            println!("{:width$}  {}", m.name, m.description);
        }
    }
    Ok(())
}
