//! `arlequin missions`: the mission registry, one line per mission; `--describe NAME` prints a
//! mission's file (the format a user's `--mission-file` takes).

use super::CliError;
use sim_core::missions::{Direction, MISSIONS, MissionId, MissionSpec, ScoreRule};

/// Arguments of `arlequin missions`.
#[derive(Debug, clap::Args)]
pub struct MissionsArgs {
    /// Print this mission's file (format arlequin-mission/1), a starting point for your own
    /// `--mission-file`. The module-training missions are written in Rust and have none.
    #[arg(long, value_name = "NAME")]
    describe: Option<String>,
    /// Print a JSON array instead of text.
    #[arg(long)]
    json: bool,
}

fn direction(id: MissionId) -> &'static str {
    match ScoreRule::of(&MissionSpec::new(id)).direction {
        Direction::Maximise => "maximise",
        Direction::Minimise => "minimise",
    }
}

/// Runs the command.
pub fn run(args: MissionsArgs) -> Result<(), CliError> {
    if let Some(name) = &args.describe {
        let id = MissionId::from_name(name).map_err(CliError::usage)?;
        let text = id.file_text().ok_or_else(|| {
            CliError::usage(format!(
                "mission `{name}` is a module-training mission written in Rust: it has no file; \
                 these have one: {}",
                MISSIONS
                    .iter()
                    .filter(|m| m.id.file_text().is_some())
                    .map(|m| m.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        if args.json {
            let j = serde_json::json!({"name": name, "file": text});
            println!("{j}");
        } else {
            print!("{text}");
        }
        return Ok(());
    }
    if args.json {
        let list: Vec<_> = MISSIONS
            .iter()
            .map(|m| {
                serde_json::json!({
                    "name": m.name,
                    "description": m.description,
                    "direction": direction(m.id),
                    "default_duration_s": m.default_duration_s,
                    "file": m.id.file_text().is_some(),
                })
            })
            .collect();
        println!("{}", serde_json::Value::Array(list));
    } else {
        let width = MISSIONS.iter().map(|m| m.name.len()).max().unwrap_or(0);
        for m in MISSIONS {
            let better = match direction(m.id) {
                "minimise" => "min",
                _ => "max",
            };
            println!(
                "{:width$}  {:>3} s  {better}  {}",
                m.name, m.default_duration_s, m.description
            );
        }
    }
    Ok(())
}
