//! The Jobs service: submit, get, list, watch, result and cancel, over the job manager.

use super::manager::JobManager;
use super::spec::{Limits, job_info, job_spec_from_wire, result_to_wire};
use crate::methods::Method;
use crate::store::{JobStatus, StoreError};
use proto::v1;
use proto::v1::jobs_server::Jobs;
use std::pin::Pin;
use std::sync::Arc;
use tokio_stream::Stream;
use tokio_util::sync::CancellationToken;
use tonic::{Request, Response, Status};

/// The Jobs service of a coordinator.
#[derive(Debug, Clone)]
pub struct JobsService {
    manager: Arc<JobManager>,
    limits: Limits,
    shutdown: CancellationToken,
}

impl JobsService {
    /// The service; its watch streams end when `shutdown` is cancelled.
    pub fn new(manager: Arc<JobManager>, limits: Limits, shutdown: CancellationToken) -> Self {
        JobsService {
            manager,
            limits,
            shutdown,
        }
    }
}

fn internal(e: StoreError) -> Status {
    tracing::error!("store error: {e}");
    Status::internal(format!("store error: {e}"))
}

impl JobsService {
    /// The wire form of a job, with what the service knows beside the store: the workers
    /// connected, the job's queued runs, whether it waits for workers or is being cancelled.
    fn info(&self, s: &super::manager::Snapshot) -> v1::JobInfo {
        info_of(&self.manager, s)
    }
}

fn info_of(manager: &JobManager, s: &super::manager::Snapshot) -> v1::JobInfo {
    let mut info = job_info(s);
    let running = matches!(s.job.status, JobStatus::Running);
    let workers = manager.dispatcher().stats().workers;
    info.workers = u32::try_from(workers).unwrap_or(u32::MAX);
    if running {
        info.queued_runs = manager.dispatcher().queued_for(s.job.id);
        info.waiting_for_workers = workers == 0;
        if manager.is_cancelling(s.job.id) {
            info.state = v1::JobState::Cancelling as i32;
        }
    }
    info
}

fn not_found(id: u64) -> Status {
    Status::not_found(format!("job {id} not found"))
}

fn terminal(status: &JobStatus) -> bool {
    !matches!(status, JobStatus::Running)
}

type WatchStream = Pin<Box<dyn Stream<Item = Result<v1::JobEvent, Status>> + Send + 'static>>;

#[tonic::async_trait]
impl Jobs for JobsService {
    async fn submit(
        &self,
        request: Request<v1::SubmitRequest>,
    ) -> Result<Response<v1::SubmitResponse>, Status> {
        let request = request.into_inner();
        let spec = job_spec_from_wire(request.spec.as_ref(), &self.limits)?;
        if self.manager.running() >= self.limits.max_jobs {
            return Err(Status::resource_exhausted(format!(
                "{} jobs are running, the most this coordinator runs at once; retry later",
                self.limits.max_jobs
            )));
        }
        let id = self.manager.submit(&spec).map_err(internal)?;
        Ok(Response::new(v1::SubmitResponse { id }))
    }

    async fn get(&self, request: Request<v1::JobRequest>) -> Result<Response<v1::JobInfo>, Status> {
        let id = request.into_inner().id;
        let snapshot = self.manager.snapshot(id).map_err(internal)?;
        let snapshot = snapshot.ok_or_else(|| not_found(id))?;
        Ok(Response::new(self.info(&snapshot)))
    }

    async fn list(
        &self,
        _request: Request<v1::ListRequest>,
    ) -> Result<Response<v1::ListResponse>, Status> {
        let jobs = self.manager.snapshots().map_err(internal)?;
        Ok(Response::new(v1::ListResponse {
            jobs: jobs.iter().map(|j| self.info(j)).collect(),
        }))
    }

    type WatchStream = WatchStream;

    async fn watch(
        &self,
        request: Request<v1::JobRequest>,
    ) -> Result<Response<WatchStream>, Status> {
        let id = request.into_inner().id;
        let first = self.manager.snapshot(id).map_err(internal)?;
        let first = first.ok_or_else(|| not_found(id))?;
        let updates = self.manager.subscribe(id);
        let shutdown = self.shutdown.clone();
        let stream = async_stream(Arc::clone(&self.manager), first, updates, shutdown);
        Ok(Response::new(stream))
    }

    async fn result(
        &self,
        request: Request<v1::JobRequest>,
    ) -> Result<Response<v1::JobResult>, Status> {
        let id = request.into_inner().id;
        let snapshot = self.manager.snapshot(id).map_err(internal)?;
        let job = snapshot.ok_or_else(|| not_found(id))?.job;
        match (&job.status, &job.result) {
            (JobStatus::Finished, Some(r)) => {
                let mut result = result_to_wire(id, r);
                if job.spec.method() == Method::Modules {
                    let set = self.manager.module_set(&job).await.map_err(|e| {
                        Status::internal(format!("cannot read the module set back: {e}"))
                    })?;
                    result.module_set_json = set.to_json();
                }
                Ok(Response::new(result))
            }
            (JobStatus::Failed(m), _) => {
                Err(Status::failed_precondition(format!("job {id} failed: {m}")))
            }
            (JobStatus::Cancelled, _) => Err(Status::failed_precondition(format!(
                "job {id} was cancelled; it has no result"
            ))),
            _ => Err(Status::failed_precondition(format!(
                "job {id} has not finished yet"
            ))),
        }
    }

    async fn rules(
        &self,
        _request: Request<v1::RulesRequest>,
    ) -> Result<Response<v1::RulesResponse>, Status> {
        let missions = sim_core::MISSIONS
            .iter()
            .map(|m| v1::MissionRule {
                name: m.name.to_owned(),
                description: m.description.to_owned(),
                default_duration_s: f64::from(m.default_duration_s),
                maximised: sim_core::missions::ScoreRule::of(&sim_core::MissionSpec::new(m.id))
                    .direction
                    == sim_core::missions::Direction::Maximise,
            })
            .collect();
        let methods = Method::ALL
            .iter()
            .map(|m| {
                let (minimum_budget, budget_multiple) = m.budget_rule();
                v1::MethodRule {
                    name: m.name().to_owned(),
                    minimum_budget,
                    budget_multiple,
                    fields: m.fields().iter().map(|f| (*f).to_owned()).collect(),
                }
            })
            .collect();
        Ok(Response::new(v1::RulesResponse {
            missions,
            methods,
            max_budget: self.limits.max_budget,
            max_robots: self.limits.max_robots,
            max_duration_s: self.limits.max_duration_s,
            max_jobs: u32::try_from(self.limits.max_jobs).unwrap_or(u32::MAX),
            api_version: proto::API_VERSION,
            model_version: sim_core::MODEL_VERSION,
        }))
    }

    async fn cancel(
        &self,
        request: Request<v1::JobRequest>,
    ) -> Result<Response<v1::JobInfo>, Status> {
        let id = request.into_inner().id;
        if self.manager.snapshot(id).map_err(internal)?.is_none() {
            return Err(not_found(id));
        }
        if let Some(mut updates) = self.manager.subscribe(id) {
            self.manager.cancel(id);
            // Answer with the cancelled state: wait (briefly) for the job to stop.
            let _ = tokio::time::timeout(
                std::time::Duration::from_secs(5),
                updates.wait_for(|s| terminal(&s.job.status)),
            )
            .await;
        }
        let snapshot = self.manager.snapshot(id).map_err(internal)?;
        Ok(Response::new(
            self.info(&snapshot.ok_or_else(|| not_found(id))?),
        ))
    }
}

/// The events of one watch: the job now, then every change until it is no longer running.
fn async_stream(
    manager: Arc<JobManager>,
    first: super::manager::Snapshot,
    updates: Option<tokio::sync::watch::Receiver<super::manager::Snapshot>>,
    shutdown: CancellationToken,
) -> WatchStream {
    let (tx, rx) = tokio::sync::mpsc::channel(16);
    tokio::spawn(async move {
        let event = |s: &super::manager::Snapshot| v1::JobEvent {
            job: Some(info_of(&manager, s)),
        };
        if tx.send(Ok(event(&first))).await.is_err() {
            return;
        }
        let (Some(mut updates), false) = (updates, terminal(&first.job.status)) else {
            return;
        };
        let mut last = first;
        loop {
            tokio::select! {
                _ = shutdown.cancelled() => {
                    let _ = tx.send(Err(Status::unavailable("the coordinator is shutting down"))).await;
                    return;
                }
                _ = tx.closed() => return,
                changed = updates.changed() => {
                    let now = updates.borrow_and_update().clone();
                    if now != last {
                        if tx.send(Ok(event(&now))).await.is_err() {
                            return;
                        }
                        if terminal(&now.job.status) {
                            return;
                        }
                        last = now;
                    }
                    if changed.is_err() {
                        // The job task ended: its final state is in the store.
                        if let Ok(Some(end)) = manager.snapshot(last.job.id)
                            && end != last
                        {
                            let _ = tx.send(Ok(event(&end))).await;
                        }
                        return;
                    }
                }
            }
        }
    });
    Box::pin(tokio_stream::wrappers::ReceiverStream::new(rx))
}
