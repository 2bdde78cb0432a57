//! `arlequin bench --service`: the distributed service measured against the embedded engine in
//! one invocation. (1) Throughput: the same Chocolate design run embedded (rayon on every core)
//! and through a coordinator with local `arlequin-worker` processes; runs per second of each and
//! their ratio, and whether the two designs are identical. (2) Capacity: a coordinator whose
//! workers answer at once (`arlequin-worker --trivial`) fed a synthetic job of single-run tasks
//! through the real engine, dispatcher and store: runs dispatched and recorded per second, and
//! store bytes per million evaluations. Both are measured at each verification fraction asked
//! (`--verify-fraction`, default 0, 0.01 and 1): the other figures are those of the first.

use super::CliError;
use super::bench_capacity::capacity;
pub(super) use super::bench_capacity::{CAPACITY_JOBS, SeedSweep};
use coordinator::engine::{self, JobSpec};
use coordinator::evaluator::LocalEvaluator;
use coordinator::irace::iterated::TestKind;
use coordinator::methods::{self, DesignRequest, Method};
use coordinator::optimizer::DesignResult;
use coordinator::service::{self, ServeConfig};
use coordinator::store::Store;
use proto::v1;
use serde::Serialize;
use sim_core::missions::{MissionId, MissionSpec};

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tokio_util::sync::CancellationToken;

/// What `bench --service` is asked to measure.
#[derive(Debug, Clone)]
pub struct Settings {
    /// Budget of the compared design.
    pub budget: u64,
    /// Repetitions of the comparison (0: capacity only).
    pub reps: u32,
    /// Run length of the compared design's runs, s (20 robots on AGGREGATION-XOR).
    pub duration_s: u32,
    /// Worker processes.
    pub workers: u32,
    /// Slots of each worker in the design comparison.
    pub worker_slots: u32,
    /// The worker binary (default: next to this binary).
    pub bin: Option<PathBuf>,
    /// JSON output.
    pub json: bool,
    /// Verification fractions to measure (at least one).
    pub verify_fractions: Vec<f64>,
}

/// The throughput at one verification fraction.
#[derive(Debug, Serialize)]
pub struct VerifyPoint {
    verify_fraction: f64,
    median_service_runs_per_s: Option<f64>,
    capacity_runs_per_s: f64,
}

/// What `bench --service` measures (medians over the repetitions; the ratio is the median of
/// the per-repetition ratios).
#[derive(Debug, Serialize)]
pub struct ServiceBench {
    design_budget: u64,
    workers: u32,
    worker_slots: u32,
    reps: u32,
    embedded_wall_s: Vec<f64>,
    service_wall_s: Vec<f64>,
    median_embedded_runs_per_s: Option<f64>,
    median_service_runs_per_s: Option<f64>,
    median_service_over_embedded: Option<f64>,
    identical_designs: bool,
    capacity_runs: u64,
    capacity_wall_s: f64,
    capacity_runs_per_s: f64,
    store_bytes_per_million_evaluations: f64,
    verification: Vec<VerifyPoint>,
}

fn median(v: Vec<f64>) -> Option<f64> {
    (!v.is_empty()).then(|| coordinator::stats::median(&v))
}

pub(super) fn fail(message: impl std::fmt::Display) -> CliError {
    CliError {
        code: 1,
        message: message.to_string(),
    }
}

/// Kills the worker processes when dropped.
pub(super) struct Workers(pub(super) Vec<Child>);

impl Drop for Workers {
    fn drop(&mut self) {
        for c in &mut self.0 {
            let _ = c.kill();
            let _ = c.wait();
        }
    }
}

pub(super) fn start_workers(
    bin: &Path,
    url: &str,
    n: u32,
    extra: &[&str],
) -> Result<Workers, CliError> {
    let mut children = Vec::new();
    for i in 0..n {
        let child = Command::new(bin)
            .args(["--coordinator", url, "--name", &format!("bench-{i}")])
            .args(extra)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .map_err(|e| fail(format!("cannot start {}: {e}", bin.display())))?;
        children.push(child);
    }
    Ok(Workers(children))
}

fn worker_bin(given: Option<PathBuf>) -> Result<PathBuf, CliError> {
    let bin = match given {
        Some(b) => b,
        None => std::env::current_exe()
            .map_err(fail)?
            .with_file_name("arlequin-worker"),
    };
    if !bin.exists() {
        return Err(CliError::usage(format!(
            "worker binary {} not found (build it with `cargo build --release`, or pass --worker-bin)",
            bin.display()
        )));
    }
    Ok(bin)
}

/// Runs both measurements.
pub fn run(settings: &Settings) -> Result<(), CliError> {
    let bin = worker_bin(settings.bin.clone())?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(fail)?;
    let spec = methods::job_spec(&DesignRequest {
        method: Method::Chocolate,
        mission: MissionSpec {
            ticks: settings.duration_s * sim_core::params::TICKS_PER_SECOND,
            ..MissionSpec::new(MissionId::AggregationXor)
        },
        budget: settings.budget,
        seed: 1,
        non_elitist: false,
        test: TestKind::FTest,
        modules: None,
    })
    .map_err(CliError::usage)?;
    methods::optimizer(&spec).map_err(CliError::usage)?;
    let (mut embedded_wall, mut service_wall, mut ratios) = (Vec::new(), Vec::new(), Vec::new());
    let mut identical = true;
    let mut used = 0.0;
    let fractions = &settings.verify_fractions;
    let mut walls_at: Vec<Vec<f64>> = vec![Vec::new(); fractions.len()];
    for _ in 0..settings.reps {
        let (embedded, e_wall) = runtime.block_on(embedded_design(&spec))?;
        used = embedded.budget_used as f64;
        embedded_wall.push(e_wall);
        for (i, &fraction) in fractions.iter().enumerate() {
            let (served, s_wall) = runtime.block_on(service_design(
                &spec,
                &bin,
                (settings.workers, settings.worker_slots),
                fraction,
            ))?;
            identical &= served == embedded_summary(&embedded);
            if i == 0 {
                ratios.push(e_wall / s_wall);
                service_wall.push(s_wall);
            }
            walls_at[i].push(s_wall);
        }
    }
    let mut verification = Vec::new();
    let mut first = None;
    for (&fraction, walls) in fractions.iter().zip(walls_at) {
        let (runs, wall, bytes) = runtime.block_on(capacity(&bin, settings.workers, fraction))?;
        verification.push(VerifyPoint {
            verify_fraction: fraction,
            median_service_runs_per_s: median(walls).map(|w| used / w),
            capacity_runs_per_s: runs as f64 / wall,
        });
        first.get_or_insert((runs, wall, bytes));
    }
    let (capacity_runs, capacity_wall, store_bytes) =
        first.ok_or_else(|| CliError::usage("--verify-fraction: give at least one"))?;
    let report = ServiceBench {
        design_budget: settings.budget,
        workers: settings.workers,
        worker_slots: settings.worker_slots,
        reps: settings.reps,
        median_embedded_runs_per_s: median(embedded_wall.clone()).map(|w| used / w),
        median_service_runs_per_s: median(service_wall.clone()).map(|w| used / w),
        median_service_over_embedded: median(ratios),
        embedded_wall_s: embedded_wall,
        service_wall_s: service_wall,
        identical_designs: identical,
        capacity_runs,
        capacity_wall_s: capacity_wall,
        capacity_runs_per_s: capacity_runs as f64 / capacity_wall,
        store_bytes_per_million_evaluations: store_bytes as f64 * 1e6 / capacity_runs as f64,
        verification,
    };
    if settings.json {
        println!("{}", serde_json::to_string(&report).map_err(fail)?);
        return Ok(());
    }
    if let (Some(e), Some(s), Some(r)) = (
        report.median_embedded_runs_per_s,
        report.median_service_runs_per_s,
        report.median_service_over_embedded,
    ) {
        println!(
            "design of {} runs, medians of {}: embedded {e:.1} runs/s, service with {} workers of {} slots {s:.1} runs/s: {:.1} % of embedded; identical designs: {}",
            report.design_budget,
            report.reps,
            report.workers,
            report.worker_slots,
            100.0 * r,
            report.identical_designs
        );
    }
    println!(
        "capacity with instant workers: {} runs in {:.2} s = {:.0} runs/s dispatched and recorded; store {:.0} MB per million evaluations",
        report.capacity_runs,
        report.capacity_wall_s,
        report.capacity_runs_per_s,
        report.store_bytes_per_million_evaluations / 1e6
    );
    for p in &report.verification {
        let design = p
            .median_service_runs_per_s
            .map_or(String::new(), |r| format!("design {r:.1} runs/s, "));
        println!(
            "verify fraction {}: {design}capacity {:.0} runs/s",
            p.verify_fraction, p.capacity_runs_per_s
        );
    }
    Ok(())
}

pub(super) fn temp_dir(what: &str) -> PathBuf {
    std::env::temp_dir().join(format!("arlequin-bench-{what}-{}", std::process::id()))
}

/// (best text, best mean, runs of the best, budget used): what both designs must agree on.
type DesignSummary = (String, f64, u64, u64);

fn embedded_summary(r: &DesignResult) -> DesignSummary {
    (
        r.best()
            .map(|e| e.candidate.text.clone())
            .unwrap_or_default(),
        r.best().map_or(f64::NAN, |e| e.mean_score),
        r.best().map_or(0, |e| e.runs),
        r.budget_used,
    )
}

async fn embedded_design(spec: &JobSpec) -> Result<(DesignResult, f64), CliError> {
    let dir = temp_dir("embedded");
    let store = Store::open(&dir).map_err(fail)?;
    let job = store.create_job(spec).map_err(fail)?;
    let evaluator = LocalEvaluator::new(0).map_err(fail)?;
    let optimizer = methods::optimizer(spec).map_err(CliError::usage)?;
    let started = Instant::now();
    let cancel = AtomicBool::new(false);
    let outcome = engine::run(job, spec, optimizer, &store, &evaluator, &cancel, |_| {}).await;
    let wall = started.elapsed().as_secs_f64();
    drop(store);
    let _ = std::fs::remove_dir_all(&dir);
    Ok((outcome.map_err(fail)?.result, wall))
}

async fn service_design(
    spec: &JobSpec,
    bin: &Path,
    (workers, slots): (u32, u32),
    verify_fraction: f64,
) -> Result<(DesignSummary, f64), CliError> {
    let dir = temp_dir("service");
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .map_err(fail)?;
    let url = format!("http://{}", listener.local_addr().map_err(fail)?);
    let shutdown = CancellationToken::new();
    let mut config = ServeConfig::new(dir.clone());
    config.dispatch.verify_fraction = verify_fraction;
    let server = tokio::spawn(service::serve(config, listener, shutdown.clone()));
    let slots = slots.to_string();
    let _workers = start_workers(bin, &url, workers, &["--slots", &slots])?;
    // Let the workers connect before the clock starts.
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let mut client = v1::jobs_client::JobsClient::connect(url.clone())
        .await
        .map_err(fail)?;
    let started = Instant::now();
    let wire = service::spec::job_spec_to_wire(spec);
    let id = client
        .submit(v1::SubmitRequest { spec: Some(wire) })
        .await
        .map_err(|s| fail(s.message()))?
        .into_inner()
        .id;
    let mut events = client
        .watch(v1::JobRequest { id })
        .await
        .map_err(|s| fail(s.message()))?
        .into_inner();
    while let Some(_event) = events.message().await.map_err(|s| fail(s.message()))? {}
    let wall = started.elapsed().as_secs_f64();
    let result = client
        .result(v1::JobRequest { id })
        .await
        .map_err(|s| fail(s.message()))?
        .into_inner();
    shutdown.cancel();
    let _ = server.await;
    let _ = std::fs::remove_dir_all(&dir);
    let best = result.elites.first().cloned().unwrap_or_default();
    Ok((
        (best.text, best.mean_score, best.runs, result.budget_used),
        wall,
    ))
}
