//! `arlequin eval`: N independent runs of one control software, in parallel on all cores, with
//! each run's score and the summary statistics.

use super::CliError;
use super::options::{ControlArgs, MissionArgs, ModelName, thread_pool};
use coordinator::stats::Summary;
use rayon::prelude::*;
use serde::Serialize;
use sim_core::controllers::neural::print_network;
use sim_core::controllers::pfsm::print_arlequin_config;
use sim_core::{ControlSoftware, EvalKey, MODEL_VERSION, evaluate};

/// Arguments of `arlequin eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    #[command(flatten)]
    mission: MissionArgs,
    #[command(flatten)]
    control: ControlArgs,
    /// Number of runs; run i uses a seed derived from --seed and i.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u32).range(1..=1_000_000))]
    runs: u32,
    /// Simulation model: design, or pseudo-reality (stronger noise and per-robot distortions).
    #[arg(long, value_enum, default_value_t = ModelName::Design)]
    model: ModelName,
    /// Seed of the batch of runs.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Worker threads (0 = one per core). The scores do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
}

#[derive(Debug, Serialize)]
struct Run {
    index: u32,
    seed: u64,
    score: f64,
}

#[derive(Debug, Serialize)]
struct Report {
    mission: String,
    robots: u32,
    duration_s: f64,
    /// The PFSM, canonical (absent for a network).
    #[serde(skip_serializing_if = "Option::is_none")]
    fsm: Option<String>,
    /// The network's weights, canonical (absent for a PFSM).
    #[serde(skip_serializing_if = "Option::is_none")]
    network: Option<String>,
    /// The module set of an Arlequin PFSM: the file given, or the shipped set (absent otherwise).
    #[serde(skip_serializing_if = "Option::is_none")]
    modules: Option<String>,
    seed: u64,
    model: String,
    model_version: u32,
    runs: Vec<Run>,
    summary: Summary,
}

/// Runs the command.
pub fn run(args: EvalArgs) -> Result<(), CliError> {
    let mission = args.mission.spec()?;
    let control = args.control.control_software()?;
    let model = args.model.params();
    let keys: Vec<EvalKey> = (0..args.runs)
        .map(|i| EvalKey {
            control: control.clone(),
            mission,
            model,
            seed: coordinator::seeds::eval_run_seed(args.seed, u64::from(i)),
        })
        .collect();
    let bar = super::progress::bar(
        u64::from(args.runs),
        "{spinner} {pos}/{len} runs [{elapsed_precise}<{eta_precise}] {per_sec}",
        "eval",
    );
    tracing::info!(
        runs = args.runs,
        mission = args.mission.mission,
        "evaluating"
    );
    let pool = thread_pool(args.threads)?;
    let results: Vec<_> = pool.install(|| {
        keys.par_iter()
            .map(|k| {
                let r = evaluate(k);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut runs = Vec::with_capacity(keys.len());
    for (i, (key, result)) in keys.iter().zip(results).enumerate() {
        let e = result.map_err(|e| CliError::usage(e.to_string()))?;
        runs.push(Run {
            index: i as u32,
            seed: key.seed,
            score: e.score,
        });
    }
    let scores: Vec<f64> = runs.iter().map(|r| r.score).collect();
    let summary = Summary::of(&scores).expect("at least one run");
    let report = Report {
        mission: mission.id.name().to_owned(),
        robots: mission.robots,
        duration_s: f64::from(mission.ticks) / 10.0,
        fsm: match &control {
            ControlSoftware::Fsm(f) => Some(f.to_string()),
            ControlSoftware::Arlequin { fsm, .. } => Some(print_arlequin_config(fsm)),
            _ => None,
        },
        network: match &control {
            ControlSoftware::Network(n) => Some(print_network(n)),
            _ => None,
        },
        modules: match &control {
            ControlSoftware::Arlequin { .. } => Some(args.control.modules.as_ref().map_or_else(
                || format!("{} (shipped)", coordinator::modules::shipped::PATH),
                |p| p.display().to_string(),
            )),
            _ => None,
        },
        seed: args.seed,
        model: args.model.name().to_owned(),
        model_version: MODEL_VERSION,
        runs,
        summary,
    };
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

fn print_text(r: &Report) {
    println!(
        "{}: {} robots, {} s, {} runs from seed {} ({} model v{})",
        r.mission,
        r.robots,
        r.duration_s,
        r.runs.len(),
        r.seed,
        r.model,
        r.model_version
    );
    if let Some(f) = &r.fsm {
        println!("fsm: {f}");
    }
    if let Some(m) = &r.modules {
        println!("modules: {m}");
    }
    if let Some(n) = &r.network {
        println!("network: {n}");
    }
    println!("{:>6}  {:>20}  {:>10}", "run", "seed", "score");
    for run in &r.runs {
        println!("{:>6}  {:>20}  {:>10.4}", run.index, run.seed, run.score);
    }
    let s = &r.summary;
    println!(
        "mean {:.4}  sd {:.4}  median {:.4}  q1 {:.4}  q3 {:.4}  min {:.4}  max {:.4}",
        s.mean, s.sd, s.median, s.q1, s.q3, s.min, s.max
    );
}
