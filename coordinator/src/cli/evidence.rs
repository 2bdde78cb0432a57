//! `arlequin modules evidence`: whether each module does what its name says. For each behaviour,
//! its training objective over the same fresh seeds for the generated module, Chocolate's
//! hand-coded behaviour with typical parameters (exploration tau 50, attraction and repulsion
//! alpha 3) as a one-state PFSM, and random networks (one per seed, weights uniform in [-5, 5]);
//! printed as a Markdown table (or JSON).

use super::CliError;
use super::modules::TRAINING_MISSIONS;
use super::options::{mission_spec, thread_pool};
use crate::seeds::{self, Purpose};
use crate::summary::Summary;
use rayon::prelude::*;
use serde::Serialize;
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::parse_config;
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use sim_core::missions::DEFAULT_ROBOTS;
use sim_core::{ControlSoftware, EvalKey, ModelParams, evaluate};
use std::path::PathBuf;

/// Chocolate's behaviour `k` as a one-state PFSM, with typical parameters.
const CHOCOLATE: [&str; 6] = [
    "--nstates 1 --s0 0 --rwm0 50",
    "--nstates 1 --s0 1",
    "--nstates 1 --s0 2",
    "--nstates 1 --s0 3",
    "--nstates 1 --s0 4 --att0 3",
    "--nstates 1 --s0 5 --rep0 3",
];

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
    /// Robots of the training missions.
    #[arg(long, default_value_t = DEFAULT_ROBOTS)]
    robots: u32,
    /// Run length, s [default: the training missions' 120].
    #[arg(long)]
    duration: Option<f64>,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print JSON instead of a Markdown table.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Row {
    behaviour: &'static str,
    mission: &'static str,
    module: Summary,
    chocolate: Summary,
    random: Summary,
}

/// Runs the command.
pub fn run(args: EvidenceArgs) -> Result<(), CliError> {
    let usage = |e: crate::modules::ModuleError| CliError::usage(e.to_string());
    // (behaviour id, module) of each row.
    let modules: Vec<(usize, Network)> = match &args.parts {
        Some(path) => {
            let parts = crate::module_parts::ModuleParts::read(path).map_err(usage)?;
            if parts.modules.is_empty() {
                return Err(CliError::usage(format!(
                    "--parts {}: holds single designs only, no module; merge the designs first",
                    path.display()
                )));
            }
            parts
                .modules
                .iter()
                .map(|m| {
                    let id = BEHAVIOUR_NAMES
                        .iter()
                        .position(|b| *b == m.behaviour)
                        .expect("validated parts hold known behaviours");
                    let network = Network::from_slice(&m.weights).expect("validated weights");
                    (id, network)
                })
                .collect()
        }
        None => {
            let set =
                crate::default_modules::read_or_default(args.modules.as_deref()).map_err(usage)?;
            (0..BEHAVIOUR_NAMES.len())
                .map(|b| (b, set.network(b)))
                .collect()
        }
    };
    let pool = thread_pool(args.threads)?;
    let mut rows = Vec::new();
    for (b, network) in modules {
        let id = TRAINING_MISSIONS[b];
        let duration = args
            .duration
            .unwrap_or_else(|| f64::from(id.default_duration_s()));
        let mission = mission_spec(id, args.robots, duration)?;
        let seeds: Vec<u64> = (0..args.seeds)
            .map(|i| seeds::run_seed(Purpose::Evidence, args.seed, u64::from(i)))
            .collect();
        let chocolate =
            ControlSoftware::Fsm(parse_config(CHOCOLATE[b]).expect("valid built-in PFSM"));
        let module = ControlSoftware::Network(network);
        let random = |i: usize| {
            let mut rng = seeds::evidence_network_rng(args.seed, b, i);
            let w: [f64; 50] = std::array::from_fn(|_| rng.uniform_range(-5.0, 5.0));
            ControlSoftware::Network(Network::new(w).expect("weights in range"))
        };
        let score = |control: ControlSoftware, seed: u64| {
            evaluate(&EvalKey {
                control,
                mission,
                model: ModelParams::DESIGN,
                seed,
            })
            .map(|e| e.score)
            .map_err(|e| e.to_string())
        };
        let run = |make: &(dyn Fn(usize) -> ControlSoftware + Sync)| -> Result<Summary, CliError> {
            let scores: Result<Vec<f64>, String> = pool.install(|| {
                seeds
                    .par_iter()
                    .enumerate()
                    .map(|(i, &s)| score(make(i), s))
                    .collect()
            });
            let scores = scores.map_err(|e| CliError {
                code: 1,
                message: e,
            })?;
            Ok(Summary::of(&scores).expect("at least one seed"))
        };
        rows.push(Row {
            behaviour: BEHAVIOUR_NAMES[b],
            mission: id.name(),
            module: run(&|_| module.clone())?,
            chocolate: run(&|_| chocolate.clone())?,
            random: run(&random)?,
        });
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
