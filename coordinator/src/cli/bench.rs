//! `arlequin bench`: single-threaded simulation speed, in robot-steps per second (one robot for
//! one control step: sensing, control, physics) and milliseconds per run, for both missions, an
//! exploration-based and an attraction-based PFSM, and 20, 100 and 1000 robots (the arena scaled
//! to keep the reference density). Each figure is the median over repeated runs.

use super::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use sim_core::controllers::pfsm::{Pfsm, parse_config};
use sim_core::missions::{MAX_DURATION_S, MissionId, MissionKind, MissionSpec};
use sim_core::{ModelParams, Simulation};
use std::time::Instant;

/// Exploration-based PFSM: explore, stop on black, explore again on gray.
pub const EXPLORATION_FSM: &str = "--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.9 \
     --s1 1 --n1 1 --n1x0 0 --c1x0 1 --p1x0 0.05";
/// Attraction-based PFSM: the AutoMoDe example "attract, and stop once on black".
pub const ATTRACTION_FSM: &str =
    "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";

/// Arguments of `arlequin bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Only this mission (default: aggregation-xor and foraging).
    #[arg(long)]
    mission: Option<String>,
    /// Only this robot count (default: 20, 100 and 1000).
    #[arg(long)]
    robots: Option<u32>,
    /// Only this PFSM: `exploration` or `attraction` (default: both).
    #[arg(long)]
    fsm: Option<String>,
    /// Run length, seconds (also of the `--service` design's runs).
    #[arg(long, default_value_t = 180)]
    duration: u32,
    /// Timed runs per configuration (the median is reported).
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    reps: u32,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Measure the design loop's overhead instead: a Chocolate design with a trivial evaluator.
    #[arg(long)]
    optimizer: bool,
    /// Measure each phase of the step against its floor instead (the cheapest code for the
    /// same model on the same recorded data; --mission, default aggregation-xor; 20 robots).
    #[arg(long, conflicts_with_all = ["optimizer", "robots", "fsm"])]
    floor: bool,
    /// Budget of the `--optimizer` design.
    #[arg(long, default_value_t = 200_000)]
    budget: u64,
    /// Measure the distributed service instead: the same design embedded and through local
    /// workers, then the coordinator's capacity with instant workers (or, with
    /// --simulated-workers, the coordinator under many simulated workers).
    #[arg(long, conflicts_with = "optimizer")]
    service: bool,
    /// Budget of the `--service` design (AGGREGATION-XOR, 20 robots, runs of --duration s).
    #[arg(long, default_value_t = 1500)]
    service_budget: u64,
    /// Measure only the coordinator's capacity part of `--service`.
    #[arg(long, requires = "service")]
    capacity_only: bool,
    /// Repetitions of the `--service` design comparison (embedded and service alternate).
    #[arg(long, default_value_t = 3)]
    service_reps: u32,
    /// Worker processes of `--service`.
    #[arg(long, default_value_t = 2)]
    workers: u32,
    /// Slots of each worker in the `--service` design comparison.
    #[arg(long, default_value_t = 1)]
    worker_slots: u32,
    /// The `arlequin-worker` binary for `--service` [default: next to this binary].
    #[arg(long)]
    worker_bin: Option<std::path::PathBuf>,
    /// Measure the coordinator under many simulated workers instead, once per number in the
    /// list (e.g. 100,500,1000): that many gRPC connections of one slot each (in one child
    /// process), each answering a run after a delay drawn from real run times measured first
    /// (--calibration-runs runs of random Chocolate PFSMs, AGGREGATION-XOR, 20 robots,
    /// --duration s), for four concurrent synthetic jobs (batches of one run per worker, --rounds
    /// runs per worker in all) through the real Work service, dispatcher, engine and store. Reports throughput against the
    /// ideal (workers / mean delay), dispatch latency, the coordinator's CPU and memory, and
    /// store growth.
    #[arg(long, requires = "service", value_delimiter = ',', num_args = 1..)]
    simulated_workers: Vec<u32>,
    /// Multiply the measured run times by this factor before drawing delays (below 1: faster
    /// simulated workers, a harder push on the coordinator), 0.001 to 100.
    #[arg(long, default_value_t = 1.0, requires = "simulated_workers")]
    delay_scale: f64,
    /// Real runs timed for the simulated workers' delays.
    #[arg(long, default_value_t = 30, requires = "simulated_workers")]
    calibration_runs: u32,
    /// Runs per simulated worker in each `--simulated-workers` measurement (rounded up to a
    /// multiple of 4: each of the four jobs asks rounds / 4 batches of one run per worker).
    #[arg(long, default_value_t = 200, requires = "simulated_workers")]
    rounds: u32,
    /// Internal: run the simulated workers described by this plan file.
    #[arg(long, hide = true)]
    simulated_worker_plan: Option<std::path::PathBuf>,
    /// Verification fractions at which `--service` measures (comma-separated, each in [0, 1]).
    #[arg(long, value_delimiter = ',', default_value = "0,0.01,1")]
    verify_fraction: Vec<f64>,
}

/// One measured configuration.
#[derive(Debug, Serialize)]
pub struct Row {
    mission: &'static str,
    fsm: &'static str,
    robots: u32,
    duration_s: u32,
    reps: u32,
    /// Median wall time of one run, ms.
    median_ms_per_run: f64,
    /// Robot-steps per second at that median.
    robot_steps_per_s: f64,
    /// Nanoseconds per robot-step at that median.
    ns_per_robot_step: f64,
}

impl BenchArgs {
    /// Whether this is `--simulated-workers` or its child process.
    pub fn simulates_workers(&self) -> bool {
        !self.simulated_workers.is_empty() || self.simulated_worker_plan.is_some()
    }
}

/// Runs the command.
pub fn run(args: BenchArgs) -> Result<(), CliError> {
    if args.optimizer {
        return super::bench_design::run(args.budget, args.json);
    }
    if args.floor {
        return super::bench_floor::run(
            args.mission.as_deref(),
            args.duration,
            args.reps,
            args.json,
        );
    }
    if let Some(plan) = &args.simulated_worker_plan {
        return super::bench_swarm_worker::run(plan);
    }
    if !args.simulated_workers.is_empty() {
        return simulated(&args);
    }
    if args.service {
        if args.workers == 0 {
            return Err(CliError::usage("--workers must be at least 1"));
        }
        if !(1..=4096).contains(&args.worker_slots) {
            return Err(CliError::usage("--worker-slots: allowed 1 to 4096"));
        }
        return super::bench_service::run(&super::bench_service::Settings {
            budget: args.service_budget,
            reps: if args.capacity_only {
                0
            } else {
                args.service_reps
            },
            duration_s: args.duration,
            workers: args.workers,
            worker_slots: args.worker_slots,
            bin: args.worker_bin.clone(),
            json: args.json,
            verify_fractions: args
                .verify_fraction
                .iter()
                .map(|&f| super::serve::verify_fraction(f))
                .collect::<Result<_, _>>()?,
        });
    }
    let missions: Vec<MissionId> = match &args.mission {
        Some(m) => vec![MissionId::from_name(m).map_err(CliError::usage)?],
        // The design missions; the training missions are benchmarked on request.
        None => vec![MissionId::AggregationXor, MissionId::Foraging],
    };
    let robots = match args.robots {
        Some(0) => return Err(CliError::usage("--robots must be at least 1")),
        Some(n) => vec![n],
        None => vec![20, 100, 1000],
    };
    if args.duration == 0 || args.duration > MAX_DURATION_S {
        return Err(CliError::usage(format!(
            "--duration {}: allowed 1..={MAX_DURATION_S} s",
            args.duration
        )));
    }
    let all = [
        ("exploration", EXPLORATION_FSM),
        ("attraction", ATTRACTION_FSM),
    ];
    let fsms: Vec<_> = match &args.fsm {
        Some(f) => match all.iter().find(|(name, _)| name == f) {
            Some(x) => vec![*x],
            None => {
                return Err(CliError::usage(format!(
                    "--fsm {f}: allowed exploration, attraction"
                )));
            }
        },
        None => all.to_vec(),
    };
    let total = (missions.len() * fsms.len() * robots.len()) as u64 * u64::from(args.reps);
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} timed runs {msg}")
            .expect("static template"),
    );
    let mut rows = Vec::new();
    for &m in &missions {
        for &(fsm_name, fsm) in &fsms {
            let spec = parse_config(fsm).map_err(|e| CliError::usage(e.to_string()))?;
            for &n in &robots {
                bar.set_message(format!("{} {fsm_name} {n}", m.name()));
                let mission = MissionSpec {
                    ticks: args.duration * 10,
                    ..MissionSpec::new(m)
                }
                .with_density_of_reference(n);
                mission.validate().map_err(CliError::usage)?;
                let mut times = Vec::new();
                for rep in 0..args.reps {
                    let seed = coordinator::seeds::bench_seed(u64::from(rep));
                    let controllers = vec![Pfsm::new(&spec); n as usize];
                    let start = Instant::now();
                    let mut sim = Simulation::new(
                        MissionKind::new(&mission, seed).map_err(CliError::usage)?,
                        controllers,
                        ModelParams::DESIGN,
                        seed,
                    )
                    .map_err(CliError::usage)?;
                    sim.run(mission.ticks);
                    std::hint::black_box(sim.score());
                    times.push(start.elapsed().as_secs_f64());
                    bar.inc(1);
                }
                times.sort_by(f64::total_cmp);
                let median = coordinator::stats::quantile_sorted(&times, 0.5);
                let steps = f64::from(n) * f64::from(mission.ticks);
                rows.push(Row {
                    mission: m.name(),
                    fsm: fsm_name,
                    robots: n,
                    duration_s: args.duration,
                    reps: args.reps,
                    median_ms_per_run: median * 1e3,
                    robot_steps_per_s: steps / median,
                    ns_per_robot_step: median * 1e9 / steps,
                });
            }
        }
    }
    bar.finish_and_clear();
    if args.json {
        let out = serde_json::json!({ "threads": 1, "rows": rows });
        println!("{out}");
    } else {
        println!(
            "{:<16} {:<12} {:>7} {:>12} {:>16} {:>10}",
            "mission", "fsm", "robots", "ms/run", "robot-steps/s", "ns/step"
        );
        for r in &rows {
            println!(
                "{:<16} {:<12} {:>7} {:>12.2} {:>16.0} {:>10.1}",
                r.mission,
                r.fsm,
                r.robots,
                r.median_ms_per_run,
                r.robot_steps_per_s,
                r.ns_per_robot_step
            );
        }
    }
    Ok(())
}

/// Checks the `--simulated-workers` flags and runs that measurement.
fn simulated(args: &BenchArgs) -> Result<(), CliError> {
    if let Some(n) = args
        .simulated_workers
        .iter()
        .find(|n| !(1..=20_000).contains(*n))
    {
        return Err(CliError::usage(format!(
            "--simulated-workers {n}: each number must be 1 to 20000"
        )));
    }
    if !(0.001..=100.0).contains(&args.delay_scale) {
        return Err(CliError::usage(format!(
            "--delay-scale {}: allowed 0.001 to 100",
            args.delay_scale
        )));
    }
    if !(1..=1000).contains(&args.calibration_runs) {
        return Err(CliError::usage("--calibration-runs: allowed 1 to 1000"));
    }
    if !(1..=10_000).contains(&args.rounds) {
        return Err(CliError::usage("--rounds: allowed 1 to 10000"));
    }
    if args.duration == 0 || args.duration > MAX_DURATION_S {
        return Err(CliError::usage(format!(
            "--duration {}: allowed 1..={MAX_DURATION_S} s",
            args.duration
        )));
    }
    super::bench_swarm::run(&super::bench_swarm::Settings {
        levels: args.simulated_workers.clone(),
        delay_scale: args.delay_scale,
        calibration_runs: args.calibration_runs,
        rounds: args.rounds,
        duration_s: args.duration,
        json: args.json,
    })
}
