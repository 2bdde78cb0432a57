//! `arlequin rules`: what a coordinator accepts (its missions, the methods with their budgets and
//! fields, its limits, its API and model versions), from its Rules call.

use super::{ConnectArgs, block_on, print_json};
use crate::cli::CliError;
use proto::v1;
use serde::Serialize;

/// Arguments of `arlequin rules`.
#[derive(Debug, clap::Args)]
pub struct RulesArgs {
    #[command(flatten)]
    connect: ConnectArgs,
}

#[derive(Debug, Serialize)]
struct RulesJson {
    missions: Vec<MissionJson>,
    methods: Vec<MethodJson>,
    max_budget: u64,
    max_robots: u32,
    max_duration_s: f64,
    max_jobs: u32,
    api_version: u32,
    model_version: u32,
}

#[derive(Debug, Serialize)]
struct MissionJson {
    name: String,
    description: String,
    default_duration_s: f64,
    maximised: bool,
}

#[derive(Debug, Serialize)]
struct MethodJson {
    name: String,
    minimum_budget: u64,
    budget_multiple: u64,
    fields: Vec<String>,
}

fn json_of(r: v1::RulesResponse) -> RulesJson {
    RulesJson {
        missions: (r.missions.into_iter())
            .map(|m| MissionJson {
                name: m.name,
                description: m.description,
                default_duration_s: m.default_duration_s,
                maximised: m.maximised,
            })
            .collect(),
        methods: (r.methods.into_iter())
            .map(|m| MethodJson {
                name: m.name,
                minimum_budget: m.minimum_budget,
                budget_multiple: m.budget_multiple,
                fields: m.fields,
            })
            .collect(),
        max_budget: r.max_budget,
        max_robots: r.max_robots,
        max_duration_s: r.max_duration_s,
        max_jobs: r.max_jobs,
        api_version: r.api_version,
        model_version: r.model_version,
    }
}

fn print_text(r: &RulesJson) {
    println!("missions:");
    for m in &r.missions {
        let sense = if m.maximised {
            "maximised"
        } else {
            "minimised"
        };
        println!(
            "  {:<16} {:>5} s  {sense}  {}",
            m.name, m.default_duration_s, m.description
        );
    }
    println!("methods:");
    for m in &r.methods {
        let step = if m.budget_multiple > 1 {
            format!(", a multiple of {}", m.budget_multiple)
        } else {
            String::new()
        };
        println!(
            "  {:<10} budget at least {}{step}; fields: {}",
            m.name,
            m.minimum_budget,
            m.fields.join(", ")
        );
    }
    println!(
        "limits: budget at most {} runs, {} robots, {} s per run, {} jobs at once",
        r.max_budget, r.max_robots, r.max_duration_s, r.max_jobs
    );
    println!(
        "API version {}, simulation model version {}",
        r.api_version, r.model_version
    );
}

/// Runs `arlequin rules`.
pub fn rules(args: RulesArgs) -> Result<(), CliError> {
    block_on(async {
        let session = args.connect.connect().await?;
        let rules = session
            .call(None, session.client.clone().rules(v1::RulesRequest {}))
            .await?;
        let rules = json_of(rules);
        if args.connect.json {
            print_json(&rules)
        } else {
            print_text(&rules);
            Ok(())
        }
    })
}
