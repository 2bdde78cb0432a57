//! The `arlequin` command line: argument definitions (clap), logging set-up, dispatch, and the
//! exit-code policy (0 success, 1 failure, 2 bad input).

mod bench;
mod bench_capacity;
mod bench_design;
mod bench_floor;
mod bench_service;
mod bench_swarm;
mod bench_swarm_worker;
mod client;
mod design;
mod eval;
mod evidence;
mod experiment;
mod grammar;
mod missions;
mod model_check;
mod modules;
mod options;
mod progress;
mod render;
mod serve;
mod store;
mod target_runner;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Automatic design of control software for e-puck robot swarms (AutoMoDe in Rust).
#[derive(Debug, Parser)]
#[command(name = "arlequin", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Design control software automatically (embedded engine, resumable store).
    Design(design::DesignArgs),
    /// Run a study: designs of several methods on several missions, each assessed in the design
    /// model and in pseudo-reality (resumable, from a TOML configuration).
    Experiment(experiment::ExperimentArgs),
    /// Write the report of a study: statistics, paired tests and notched boxplots.
    Report(experiment::ReportArgs),
    /// Evaluate one control software on a mission over several seeded runs.
    Eval(eval::EvalArgs),
    /// Print a built-in grammar (chocolate, arlequin) as an irace parameter file, or as JSON.
    Grammar(grammar::GrammarArgs),
    /// Be irace's target runner: evaluate the configuration irace passes once, on the instance
    /// (a mission) with irace's seed, and print its cost (the negated score).
    TargetRunner(target_runner::TargetRunnerArgs),
    /// Generate Arlequin's neural modules with EvoStick, or export them as NEAT genomes.
    Modules(modules::ModulesArgs),
    /// List the missions.
    Missions(missions::MissionsArgs),
    /// Run one simulation and draw it: an SVG picture, and optionally an HTML replay.
    Render(render::RenderArgs),
    /// Measure simulation speed (single-threaded robot-steps per second).
    Bench(bench::BenchArgs),
    /// Check that a build simulates the same model as another (samples and their test).
    ModelCheck(model_check::ModelCheckArgs),
    /// Run the design service: jobs over gRPC, simulations on remote workers.
    Serve(serve::ServeArgs),
    /// Check that a coordinator serves (exit 0) or not (exit 1), for container health checks.
    Health(serve::HealthArgs),
    /// Submit a design job to a coordinator and print its id.
    Submit(client::SubmitArgs),
    /// Show a coordinator's jobs, or one job in detail.
    Status(client::StatusArgs),
    /// Follow a job on a coordinator until it ends (exit 0 finished, 1 failed, 3 cancelled).
    Watch(client::WatchArgs),
    /// Print the designs of a finished job on a coordinator.
    Result(client::ResultArgs),
    /// Cancel a job on a coordinator.
    Cancel(client::CancelArgs),
    /// What a coordinator accepts: missions, methods and their budgets, limits, versions.
    Rules(client::RulesArgs),
    /// Inspect a store's provenance: who produced its evaluations; purge one worker's.
    Store(store::StoreArgs),
}

/// A failure with its exit code (the library's `coordinator::failure::Failure`).
pub use coordinator::failure::Failure as CliError;

/// Entry point of the binary.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    // The service logs its lifecycle by default; one-shot commands only warnings; the target
    // runner only errors (irace reads its standard error as output too).
    init_tracing(match cli.command {
        Command::Serve(_) => "info",
        Command::TargetRunner(_) => "error",
        // Hundreds of simulated workers leave at the end of each measurement: one warning each.
        Command::Bench(ref b) if b.simulates_workers() => {
            "warn,progress=info,coordinator::service::dispatch=error"
        }
        // The periodic progress lines of a bar that stderr cannot show.
        _ => "warn,progress=info",
    });
    let result = match cli.command {
        Command::Design(a) => design::run(a),
        Command::Experiment(a) => experiment::run_experiment(a),
        Command::Report(a) => experiment::run_report(a),
        Command::Eval(a) => eval::run(a),
        Command::Grammar(a) => grammar::run(a),
        Command::TargetRunner(a) => target_runner::run(a),
        Command::Missions(a) => missions::run(a),
        Command::Modules(a) => modules::run(a),
        Command::Render(a) => render::run(a),
        Command::Bench(a) => bench::run(a),
        Command::ModelCheck(a) => model_check::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Health(a) => serve::health(a),
        Command::Submit(a) => client::submit(a),
        Command::Status(a) => client::status(a),
        Command::Watch(a) => client::watch(a),
        Command::Result(a) => client::result(a),
        Command::Cancel(a) => client::cancel(a),
        Command::Rules(a) => client::rules(a),
        Command::Store(a) => store::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", e.message);
            ExitCode::from(e.code)
        }
    }
}

fn init_tracing(default: &str) {
    let filter = tracing_subscriber::EnvFilter::try_from_env("ARLEQUIN_LOG")
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_writer(std::io::stderr)
        .try_init();
}
