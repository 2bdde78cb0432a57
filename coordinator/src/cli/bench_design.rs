//! `arlequin bench --optimizer`: the design loop's own cost. A whole Chocolate design (iterated
//! racing, the job engine and the sled store) runs with the trivial evaluator, which scores a key
//! by hashing it instead of simulating; the time per run is then compared with the simulation
//! time per run of the same mission, measured in the same invocation.

use super::CliError;
use coordinator::engine::{self, JobSpec};
use coordinator::evaluator::trivial::TrivialEvaluator;
use coordinator::methods::{self, MethodOptions, RacingJobOptions};
use coordinator::store::Store;
use serde::Serialize;
use sim_core::controllers::pfsm::{Pfsm, parse_config};
use sim_core::missions::{MissionId, MissionKind, MissionSpec};
use sim_core::{ModelParams, Simulation};
use std::sync::atomic::AtomicBool;
use std::time::Instant;

/// What `bench --optimizer` measures.
#[derive(Debug, Serialize)]
pub struct OptimizerBench {
    budget: u64,
    runs_told: u64,
    design_wall_s: f64,
    overhead_us_per_run: f64,
    simulation_ms_per_run: f64,
    overhead_percent_of_simulation: f64,
    store_bytes: u64,
}

pub(super) fn dir_size(path: &std::path::Path) -> u64 {
    std::fs::read_dir(path)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| {
                    let p = e.path();
                    if p.is_dir() {
                        dir_size(&p)
                    } else {
                        e.metadata().map_or(0, |m| m.len())
                    }
                })
                .sum()
        })
        .unwrap_or(0)
}

/// Runs the measurement for a design of `budget` runs on FORAGING (20 robots, 180 s).
pub fn run(budget: u64, json: bool) -> Result<(), CliError> {
    let mission = MissionSpec::new(MissionId::Foraging);
    let spec = JobSpec {
        options: MethodOptions::Chocolate(RacingJobOptions::default()),
        mission,
        model: ModelParams::DESIGN,
        budget,
        seed: 1,
    };
    let optimizer = methods::optimizer(&spec).map_err(CliError::usage)?;
    let dir = std::env::temp_dir().join(format!("arlequin-bench-optimizer-{}", std::process::id()));
    let store = Store::open(&dir).map_err(|e| CliError::usage(e.to_string()))?;
    let job = store
        .create_job(&spec)
        .map_err(|e| CliError::from(anyhow::Error::from(e)))?;
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .map_err(|e| CliError {
            code: 1,
            message: e.to_string(),
        })?;
    let cancel = AtomicBool::new(false);
    let started = Instant::now();
    let outcome = runtime
        .block_on(engine::run(
            job,
            &spec,
            optimizer,
            &store,
            &TrivialEvaluator,
            &cancel,
            |_| {},
        ))
        .map_err(|e| CliError {
            code: 1,
            message: e.to_string(),
        })?;
    let wall = started.elapsed().as_secs_f64();
    drop(store);
    let store_bytes = dir_size(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    let told = outcome.evaluated + outcome.reused;
    // Simulation time per run of the same mission, single-threaded, median of 5 runs.
    let fsm =
        parse_config(super::bench::EXPLORATION_FSM).map_err(|e| CliError::usage(e.to_string()))?;
    let mut times = Vec::new();
    for seed in 0..5 {
        let t = Instant::now();
        let mut sim = Simulation::new(
            MissionKind::new(&mission, seed).map_err(CliError::usage)?,
            vec![Pfsm::new(&fsm); 20],
            ModelParams::DESIGN,
            seed,
        )
        .map_err(CliError::usage)?;
        sim.run(mission.ticks);
        std::hint::black_box(sim.score());
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let sim_s = times[times.len() / 2];
    let per_run = wall / told.max(1) as f64;
    let report = OptimizerBench {
        budget,
        runs_told: told,
        design_wall_s: wall,
        overhead_us_per_run: per_run * 1e6,
        simulation_ms_per_run: sim_s * 1e3,
        overhead_percent_of_simulation: 100.0 * per_run / sim_s,
        store_bytes,
    };
    if json {
        println!(
            "{}",
            serde_json::to_string(&report).map_err(|e| CliError::from(anyhow::Error::from(e)))?
        );
    } else {
        println!(
            "design of {} runs with a trivial evaluator: {:.2} s, {:.1} us per run (optimizer + engine + store)",
            report.runs_told, report.design_wall_s, report.overhead_us_per_run
        );
        println!(
            "simulation: {:.2} ms per 180-s FORAGING run (one thread); overhead {:.3} % of simulation time",
            report.simulation_ms_per_run, report.overhead_percent_of_simulation
        );
        println!(
            "store: {} bytes for {} evaluations",
            report.store_bytes, outcome.evaluated
        );
    }
    Ok(())
}
