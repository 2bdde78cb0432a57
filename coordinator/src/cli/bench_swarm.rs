//! `arlequin bench --service --simulated-workers N1,N2,...`: the coordinator under many workers.
//! First the real run time of a simulation is measured (random Chocolate PFSMs on
//! AGGREGATION-XOR, 20 robots, one thread); then, for each N, an in-process coordinator (the
//! real Work service, dispatcher, engine and sled store) runs four concurrent synthetic jobs of
//! single-run tasks for N simulated workers: a child process (`bench_swarm_worker`) with N
//! connections of one slot each, each answering after a delay drawn from the measured times.
//! Reported per N: throughput against the ideal N / mean delay, the slots' idle gap between a
//! result and the next task (the dispatch latency), the coordinator's CPU and memory, and the
//! store's growth.

use super::CliError;
use super::bench_design::dir_size;
use super::bench_service::{CAPACITY_JOBS, SeedSweep, Workers, fail, temp_dir};
use super::bench_swarm_worker::{Plan, Summary, cpu_s, load_average, open_files_limit, rss_mb};
use coordinator::engine::{self, JobSpec};
use coordinator::methods::{MethodOptions, RacingJobOptions};
use coordinator::service::dispatch::{DispatchConfig, Dispatcher, RemoteEvaluator};
use coordinator::store::Store;
use serde::Serialize;
use sim_core::controllers::pfsm::parse_config;
use sim_core::missions::{MissionId, MissionSpec};
use sim_core::{ControlSoftware, EvalKey, ModelParams};
use std::io::Read;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tokio_util::sync::CancellationToken;

/// What `--simulated-workers` is asked to measure.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Simulated workers (= slots = connections) of each measurement.
    pub levels: Vec<u32>,
    /// Factor applied to the measured run times.
    pub delay_scale: f64,
    /// Real runs timed to get the delays.
    pub calibration_runs: u32,
    /// Runs per slot in each measurement.
    pub rounds: u32,
    /// Run length of the timed runs, s.
    pub duration_s: u32,
    /// JSON output.
    pub json: bool,
}

/// One measurement at N simulated workers.
#[derive(Debug, Serialize)]
pub struct Level {
    workers: u32,
    runs: u64,
    wall_s: f64,
    /// Runs completed per second between 10 % and 90 % of the runs (no start or end tail).
    runs_per_s: f64,
    /// workers / mean delay.
    ideal_runs_per_s: f64,
    /// runs_per_s / ideal_runs_per_s.
    efficiency: f64,
    /// Mean time a simulated worker held a task (its drawn delay plus its timer's overshoot).
    mean_hold_ms: f64,
    /// runs_per_s / (workers / mean_hold_ms): the share of the slots' time the coordinator
    /// kept them busy.
    busy_share: f64,
    /// Idle gap of a slot, from its result sent to its next task received: median and p99.
    dispatch_gap_median_ms: f64,
    dispatch_gap_p99_ms: f64,
    /// Coordinator process CPU time over wall time (2 = both cores of this machine).
    coordinator_cpu_cores: f64,
    /// Coordinator CPU time per completed run, microseconds.
    coordinator_cpu_us_per_run: f64,
    /// The simulated workers' process CPU time over the measurement's wall time.
    simulated_workers_cpu_cores: f64,
    /// The machine's load average over 1 minute when the measurement started.
    load_average: f64,
    /// Largest coordinator resident memory seen (VmRSS), MB.
    coordinator_rss_mb: f64,
    store_bytes_per_1000_evaluations: f64,
    requeued: u64,
    ignored: u64,
}

/// The whole report.
#[derive(Debug, Serialize)]
pub struct SwarmBench {
    calibration_runs: u32,
    calibration_duration_s: u32,
    measured_mean_ms: f64,
    measured_median_ms: f64,
    measured_min_ms: f64,
    measured_max_ms: f64,
    delay_scale: f64,
    mean_delay_ms: f64,
    rounds: u32,
    levels: Vec<Level>,
}

/// Open files each connection needs in each process, and a margin for everything else.
const FILES_PER_WORKER: u64 = 1;
const FILES_MARGIN: u64 = 256;

/// Runs the measurement.
pub fn run(s: &Settings) -> Result<(), CliError> {
    let largest = u64::from(s.levels.iter().copied().max().unwrap_or(0));
    let need = largest * FILES_PER_WORKER + FILES_MARGIN;
    if let Some(limit) = open_files_limit()
        && limit < need
    {
        return Err(CliError::usage(format!(
            "--simulated-workers {largest} needs about {need} open files per process, the limit \
             is {limit}: raise it (`ulimit -n {need}`) or simulate fewer workers"
        )));
    }
    let exe = std::env::current_exe().map_err(fail)?;
    let times = calibrate(s.calibration_runs, s.duration_s)?;
    let delays_us: Vec<u64> = times
        .iter()
        .map(|t| (t * s.delay_scale * 1e6).round().max(1.0) as u64)
        .collect();
    let mean_delay = delays_us.iter().sum::<u64>() as f64 / delays_us.len() as f64 / 1e6;
    let mut sorted = times.clone();
    sorted.sort_by(f64::total_cmp);
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(fail)?;
    let mut levels = Vec::new();
    for &n in &s.levels {
        // Four jobs of rounds / 4 batches of n runs.
        let runs = CAPACITY_JOBS * u64::from(n) * u64::from(s.rounds.div_ceil(4));
        let level = runtime.block_on(measure(&exe, n, runs, &delays_us, mean_delay))?;
        if !s.json {
            print_level(&level);
        }
        levels.push(level);
    }
    let report = SwarmBench {
        calibration_runs: s.calibration_runs,
        calibration_duration_s: s.duration_s,
        measured_mean_ms: 1e3 * coordinator::stats::mean(&times),
        measured_median_ms: 1e3 * coordinator::stats::quantile_sorted(&sorted, 0.5),
        measured_min_ms: 1e3 * sorted[0],
        measured_max_ms: 1e3 * sorted[sorted.len() - 1],
        delay_scale: s.delay_scale,
        mean_delay_ms: 1e3 * mean_delay,
        rounds: s.rounds,
        levels,
    };
    if s.json {
        println!("{}", serde_json::to_string(&report).map_err(fail)?);
    } else {
        println!(
            "delays: {} real runs of {} s timed, mean {:.1} ms (median {:.1}, {:.1} to {:.1}), x {} = mean delay {:.1} ms",
            report.calibration_runs,
            report.calibration_duration_s,
            report.measured_mean_ms,
            report.measured_median_ms,
            report.measured_min_ms,
            report.measured_max_ms,
            report.delay_scale,
            report.mean_delay_ms
        );
    }
    Ok(())
}

fn print_level(l: &Level) {
    println!(
        "{} simulated workers: {} runs in {:.1} s, {:.0} runs/s of an ideal {:.0} ({:.1} %; slots busy {:.1} % of the time, held {:.1} ms a run); dispatch gap median {:.2} ms, p99 {:.2} ms; coordinator {:.2} cores ({:.0} us a run), {:.0} MB; simulated workers {:.2} cores; load {:.1}; store {:.0} kB per 1000 evaluations",
        l.workers,
        l.runs,
        l.wall_s,
        l.runs_per_s,
        l.ideal_runs_per_s,
        100.0 * l.efficiency,
        100.0 * l.busy_share,
        l.mean_hold_ms,
        l.dispatch_gap_median_ms,
        l.dispatch_gap_p99_ms,
        l.coordinator_cpu_cores,
        l.coordinator_cpu_us_per_run,
        l.coordinator_rss_mb,
        l.simulated_workers_cpu_cores,
        l.load_average,
        l.store_bytes_per_1000_evaluations / 1e3
    );
}

/// Wall times of `runs` real runs (one thread), s: random Chocolate PFSMs (seeded) on
/// AGGREGATION-XOR, 20 robots, `duration_s` s.
fn calibrate(runs: u32, duration_s: u32) -> Result<Vec<f64>, CliError> {
    let space = coordinator::space::grammar::chocolate();
    let mission = MissionSpec {
        ticks: duration_s * sim_core::params::TICKS_PER_SECOND,
        ..MissionSpec::new(MissionId::AggregationXor)
    };
    mission.validate().map_err(CliError::usage)?;
    let bar = super::progress::bar(u64::from(runs), super::progress::RUNS, "timing real runs");
    bar.set_message("timing real runs for the delays");
    let mut times = Vec::new();
    for i in 0..u64::from(runs) {
        let mut rng = coordinator::seeds::bench_rng(i);
        let mut src = || rng.uniform();
        let config =
            coordinator::irace::model::sample_allowed(&space, None, &mut src).map_err(fail)?;
        let fsm = coordinator::space::automode::to_fsm(&space, &config).map_err(fail)?;
        let key = EvalKey {
            control: ControlSoftware::Fsm(fsm),
            mission,
            model: ModelParams::DESIGN,
            seed: coordinator::seeds::bench_seed(i),
        };
        let started = Instant::now();
        std::hint::black_box(sim_core::evaluate(&key).map_err(fail)?);
        times.push(started.elapsed().as_secs_f64());
        bar.inc(1);
    }
    bar.finish_and_clear();
    Ok(times)
}

/// One measurement: a coordinator, `n` simulated workers and `runs` runs.
async fn measure(
    exe: &std::path::Path,
    n: u32,
    runs: u64,
    delays_us: &[u64],
    mean_delay: f64,
) -> Result<Level, CliError> {
    use proto::v1::work_server::WorkServer;
    let dir = temp_dir(&format!("swarm-{n}"));
    let _ = std::fs::remove_dir_all(&dir);
    let store = Arc::new(Store::open(&dir).map_err(fail)?);
    let dispatcher = Dispatcher::new(DispatchConfig::default());
    let shutdown = CancellationToken::new();
    let tracker = tokio_util::task::TaskTracker::new();
    let work = coordinator::service::work::WorkService::new(
        Arc::clone(&dispatcher),
        shutdown.clone(),
        tracker,
    );
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .map_err(fail)?;
    let url = format!("http://{}", listener.local_addr().map_err(fail)?);
    let server = tokio::spawn(
        tonic::transport::Server::builder()
            .add_service(WorkServer::new(work))
            .serve_with_incoming_shutdown(
                tokio_stream::wrappers::TcpListenerStream::new(listener),
                shutdown.clone().cancelled_owned(),
            ),
    );
    tokio::spawn(Arc::clone(&dispatcher).watch_leases(shutdown.clone()));
    let plan_path = dir.with_extension("plan.json");
    let plan = Plan {
        url,
        connections: n,
        delays_us: delays_us.to_vec(),
    };
    std::fs::write(&plan_path, serde_json::to_vec(&plan).map_err(fail)?).map_err(fail)?;
    let child = Command::new(exe)
        .args(["bench", "--simulated-worker-plan"])
        .arg(&plan_path)
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .map_err(|e| fail(format!("cannot start the simulated workers: {e}")))?;
    let mut children = Workers(vec![child]);
    let connect_by = Instant::now() + Duration::from_secs(60 + u64::from(n) / 10);
    while dispatcher.stats().workers < u64::from(n) {
        if Instant::now() > connect_by {
            return Err(fail(format!(
                "only {} of {n} simulated workers connected in time",
                dispatcher.stats().workers
            )));
        }
        if let Ok(Some(status)) = children.0[0].try_wait() {
            return Err(fail(format!(
                "the simulated workers exited early: {status}"
            )));
        }
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let bar = super::progress::bar(runs, super::progress::RUNS, "simulated workers");
    bar.set_message(format!("{n} simulated workers"));
    let fsm = parse_config("--nstates 1 --s0 1").map_err(fail)?;
    let load_average = load_average();
    let (cpu0, started) = (cpu_s(), Instant::now());
    let mut jobs = Vec::new();
    // Each job asks batches of n runs (one per worker), as a design asks a race step at a
    // time: at most 4 n runs are queued, and each job waits for its batch's slowest run while
    // the other jobs keep the slots busy.
    let batches = runs / (CAPACITY_JOBS * u64::from(n));
    for j in 0..CAPACITY_JOBS {
        let spec = JobSpec {
            options: MethodOptions::Chocolate(RacingJobOptions::default()),
            mission: MissionSpec::new(MissionId::AggregationXor),
            model: ModelParams::DESIGN,
            budget: batches * u64::from(n),
            seed: j,
        };
        let job = store.create_job(&spec).map_err(fail)?;
        let optimizer = SeedSweep {
            control: ControlSoftware::Fsm(fsm.clone()),
            first_seed: j << 40,
            size: u64::from(n),
            batches,
            asked: 0,
        };
        let evaluator = RemoteEvaluator::new(Arc::clone(&dispatcher), job);
        let store = Arc::clone(&store);
        jobs.push(tokio::spawn(async move {
            let cancel = AtomicBool::new(false);
            engine::run(job, &spec, optimizer, &store, &evaluator, &cancel, |_| {})
                .await
                .map(|o| o.evaluated)
        }));
    }
    // Sample completions and memory until every job is done.
    let (mut t10, mut t90, mut rss) = (None, None, rss_mb());
    while !jobs.iter().all(|j| j.is_finished()) {
        tokio::time::sleep(Duration::from_millis(20)).await;
        let done = dispatcher.stats().completed;
        let t = started.elapsed().as_secs_f64();
        if t10.is_none() && done * 10 >= runs {
            t10 = Some((t, done));
        }
        if t90.is_none() && done * 10 >= runs * 9 {
            t90 = Some((t, done));
        }
        rss = rss.max(rss_mb());
        bar.set_position(done);
    }
    let mut evaluated = 0;
    for j in jobs {
        evaluated += j.await.map_err(fail)?.map_err(fail)?;
    }
    let wall = started.elapsed().as_secs_f64();
    let cpu = cpu_s() - cpu0;
    bar.finish_and_clear();
    let stats = dispatcher.stats();
    shutdown.cancel();
    dispatcher.close();
    let _ = server.await;
    let mut out = String::new();
    if let Some(mut stdout) = children.0[0].stdout.take() {
        stdout.read_to_string(&mut out).map_err(fail)?;
    }
    drop(children);
    let summary: Summary = serde_json::from_str(out.trim())
        .map_err(|e| fail(format!("the simulated workers' summary is unreadable: {e}")))?;
    if let Some(e) = summary.errors.first() {
        return Err(fail(format!("a simulated worker failed: {e}")));
    }
    drop(store);
    let bytes = dir_size(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_file(&plan_path);
    let runs_per_s = match (t10, t90) {
        (Some((a, da)), Some((b, db))) if b > a => (db - da) as f64 / (b - a),
        _ => evaluated as f64 / wall,
    };
    let ideal = f64::from(n) / mean_delay;
    Ok(Level {
        workers: n,
        runs: evaluated,
        wall_s: wall,
        runs_per_s,
        ideal_runs_per_s: ideal,
        efficiency: runs_per_s / ideal,
        mean_hold_ms: summary.hold_mean_ms,
        busy_share: runs_per_s * summary.hold_mean_ms / 1e3 / f64::from(n),
        dispatch_gap_median_ms: summary.gap_median_ms,
        dispatch_gap_p99_ms: summary.gap_p99_ms,
        coordinator_cpu_cores: cpu / wall,
        coordinator_cpu_us_per_run: cpu * 1e6 / evaluated.max(1) as f64,
        simulated_workers_cpu_cores: summary.cpu_s / wall,
        load_average,
        coordinator_rss_mb: rss,
        store_bytes_per_1000_evaluations: bytes as f64 * 1e3 / evaluated.max(1) as f64,
        requeued: stats.requeued,
        ignored: stats.ignored,
    })
}
