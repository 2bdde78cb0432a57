//! The capacity part of `arlequin bench --service`: a coordinator whose workers answer at once
//! (`arlequin-worker --trivial`) fed synthetic jobs of single-run tasks ([`SeedSweep`]) through
//! the real engine, dispatcher and store; `bench --simulated-workers` feeds its coordinator the
//! same jobs.

use super::CliError;
use super::bench_design::dir_size;
use super::bench_service::{fail, start_workers, temp_dir};
use coordinator::engine::{self, JobSpec};
use coordinator::methods::{MethodOptions, RacingJobOptions};
use coordinator::optimizer::{Ask, Candidate, DesignResult, Optimizer, Progress, Task};
use coordinator::service;
use coordinator::service::dispatch::{
    DispatchConfig, Dispatcher, LocalEvaluation, RemoteEvaluator,
};
use coordinator::store::Store;
use sim_core::controllers::pfsm::parse_config;
use sim_core::missions::{MissionId, MissionSpec};
use sim_core::{ControlSoftware, ModelParams};
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};
use tokio_util::sync::CancellationToken;

/// A synthetic optimizer: `batches` batches of `size` runs of one PFSM on fresh seeds.
pub(super) struct SeedSweep {
    pub(super) control: ControlSoftware,
    pub(super) first_seed: u64,
    pub(super) size: u64,
    pub(super) batches: u64,
    pub(super) asked: u64,
}

impl Optimizer for SeedSweep {
    fn ask(&mut self) -> Ask {
        if self.asked == self.batches {
            return Ask::Done(DesignResult {
                elites: Vec::new(),
                budget_used: self.size * self.batches,
            });
        }
        let first = self.asked * self.size;
        self.asked += 1;
        let new_candidates = if first == 0 {
            vec![Candidate {
                id: 0,
                control: self.control.clone(),
                text: "bench".into(),
            }]
        } else {
            Vec::new()
        };
        Ask::Evaluate {
            new_candidates,
            tasks: (first..first + self.size)
                .map(|i| Task {
                    candidate: 0,
                    seed: self.first_seed + i,
                })
                .collect(),
        }
    }
    fn tell(&mut self, _scores: &[f64]) {}
    fn progress(&self) -> Progress {
        Progress {
            budget_used: self.asked * self.size,
            budget: self.batches * self.size,
            ..Progress::default()
        }
    }
}

/// Concurrent synthetic jobs of the capacity measurement: a coordinator runs one engine task
/// per job, so several jobs record in parallel, as in a real deployment.
pub(super) const CAPACITY_JOBS: u64 = 4;

pub(super) async fn capacity(
    bin: &Path,
    workers: u32,
    fraction: f64,
) -> Result<(u64, f64, u64), CliError> {
    use proto::v1::work_server::WorkServer;
    let dir = temp_dir("capacity");
    let store = Arc::new(Store::open(&dir).map_err(fail)?);
    let fsm = parse_config("--nstates 1 --s0 1").map_err(fail)?;
    // Re-executions the coordinator makes itself answer as the instant workers do.
    let dispatcher = Dispatcher::new(DispatchConfig {
        verify_fraction: fraction,
        local: LocalEvaluation::Pseudo,
        ..DispatchConfig::default()
    });
    let shutdown = CancellationToken::new();
    let tracker = tokio_util::task::TaskTracker::new();
    let work = service::work::WorkService::new(Arc::clone(&dispatcher), shutdown.clone(), tracker);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0")
        .await
        .map_err(fail)?;
    let url = format!("http://{}", listener.local_addr().map_err(fail)?);
    let server = tokio::spawn(
        tonic::transport::Server::builder()
            .add_service(WorkServer::new(work).max_encoding_message_size(64 << 20))
            .serve_with_incoming_shutdown(
                tokio_stream::wrappers::TcpListenerStream::new(listener),
                shutdown.clone().cancelled_owned(),
            ),
    );
    let _workers = start_workers(bin, &url, workers, &["--trivial", "--slots", "4096"])?;
    tokio::time::sleep(Duration::from_millis(1500)).await;
    let started = Instant::now();
    let mut jobs = Vec::new();
    for j in 0..CAPACITY_JOBS {
        // The spec only names the job: its runs come from the seed sweep below.
        let spec = JobSpec {
            options: MethodOptions::Chocolate(RacingJobOptions::default()),
            mission: MissionSpec::new(MissionId::AggregationXor),
            model: ModelParams::DESIGN,
            budget: 200_000 / CAPACITY_JOBS,
            seed: j,
        };
        let job = store.create_job(&spec).map_err(fail)?;
        let optimizer = SeedSweep {
            control: ControlSoftware::Fsm(fsm.clone()),
            first_seed: j << 32,
            size: 10_000,
            batches: 200_000 / CAPACITY_JOBS / 10_000,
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
    let mut evaluated = 0;
    for j in jobs {
        evaluated += j.await.map_err(fail)?.map_err(fail)?;
    }
    let wall = started.elapsed().as_secs_f64();
    shutdown.cancel();
    dispatcher.close();
    let _ = server.await;
    drop(store);
    let bytes = dir_size(&dir);
    let _ = std::fs::remove_dir_all(&dir);
    Ok((evaluated, wall, bytes))
}
