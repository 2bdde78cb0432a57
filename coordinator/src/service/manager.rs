//! The job manager: runs every job of the store on the shared engine with remote evaluators,
//! resumes unfinished jobs at start-up, cancels on request and publishes progress.
//!
//! A job runs as one tokio task driving [`engine::run`] exactly as `arlequin design` does, with
//! a [`RemoteEvaluator`] instead of the local one; so the same spec gives the same design.
//! Shutting down closes the dispatcher: the batch in progress ends with an evaluator error, the
//! engine flushes what it recorded and the job stays `Running` in the store, to be resumed by
//! replay at the next start.

use super::dispatch::{Dispatcher, RemoteEvaluator};
use crate::engine::{self, EngineError, JobSpec};
use crate::methods::{self, Method};
use crate::modules::ModuleSet;
use crate::modules::pipeline::{self, ModulePlan};
use crate::optimizer::{Candidate, DesignResult, Elite, Progress};
use crate::store::{Job, JobStatus, Store, StoreError};
use sim_core::ControlSoftware;
use sim_core::controllers::neural::print_network;
use std::collections::HashMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use tokio::sync::watch;
use tokio_util::task::TaskTracker;

/// A job as the service shows it: the stored job and its live progress.
#[derive(Debug, Clone, PartialEq)]
pub struct Snapshot {
    /// The stored job (spec, status, result).
    pub job: Job,
    /// The optimizer's latest counters.
    pub progress: Progress,
}

struct Live {
    cancel: Arc<AtomicBool>,
    updates: watch::Sender<Snapshot>,
}

/// Runs the jobs of one store.
pub struct JobManager {
    store: Arc<Store>,
    dispatcher: Arc<Dispatcher>,
    tracker: TaskTracker,
    live: Mutex<HashMap<u64, Live>>,
}

impl std::fmt::Debug for JobManager {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JobManager")
            .field("store", &self.store.path())
            .finish()
    }
}

impl JobManager {
    /// A manager over `store`, its job tasks tracked by `tracker`.
    pub fn new(store: Arc<Store>, dispatcher: Arc<Dispatcher>, tracker: TaskTracker) -> Arc<Self> {
        Arc::new(JobManager {
            store,
            dispatcher,
            tracker,
            live: Mutex::new(HashMap::new()),
        })
    }

    fn live(&self) -> std::sync::MutexGuard<'_, HashMap<u64, Live>> {
        self.live.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Starts every job the store holds as running (after a crash or a shutdown); returns
    /// their ids.
    pub fn resume_all(self: &Arc<Self>) -> Result<Vec<u64>, StoreError> {
        let mut resumed = Vec::new();
        let jobs = self.store.jobs()?;
        // The designs of a module generation are run by the generation, not on their own.
        let mut inner = Vec::new();
        for job in &jobs {
            if job.spec.method() == Method::Modules
                && let Ok(plan) = ModulePlan::of_job(&job.spec)
            {
                for b in 0..6 {
                    for k in 0..plan.designs {
                        inner.extend(plan.design_spec(b, k).ok());
                    }
                }
            }
        }
        for job in jobs {
            if job.status == JobStatus::Running && !inner.contains(&job.spec) {
                tracing::info!(job = job.id, "resuming");
                resumed.push(job.id);
                self.start(job);
            }
        }
        Ok(resumed)
    }

    /// Number of jobs running now.
    pub fn running(&self) -> usize {
        self.live().len()
    }

    /// Creates job `spec` and starts it. The spec must already be valid.
    pub fn submit(self: &Arc<Self>, spec: &JobSpec) -> Result<u64, StoreError> {
        let id = self.store.create_job(spec)?;
        self.store.flush()?;
        let job = self.store.job(id)?.ok_or(StoreError::JobNotFound(id))?;
        tracing::info!(job = id, method = %spec.method(), budget = spec.budget, "job submitted");
        self.start(job);
        Ok(id)
    }

    /// The job now.
    pub fn snapshot(&self, id: u64) -> Result<Option<Snapshot>, StoreError> {
        if let Some(live) = self.live().get(&id) {
            return Ok(Some(live.updates.borrow().clone()));
        }
        let Some(job) = self.store.job(id)? else {
            return Ok(None);
        };
        let progress = self.store.progress(id)?.unwrap_or(Progress {
            budget: job.spec.budget,
            ..Progress::default()
        });
        Ok(Some(Snapshot { job, progress }))
    }

    /// Every job now, in id order.
    pub fn snapshots(&self) -> Result<Vec<Snapshot>, StoreError> {
        let mut out = Vec::new();
        for job in self.store.jobs()? {
            if let Some(s) = self.snapshot(job.id)? {
                out.push(s);
            }
        }
        Ok(out)
    }

    /// Updates of job `id` while it runs (`None`: it is not running).
    pub fn subscribe(&self, id: u64) -> Option<watch::Receiver<Snapshot>> {
        self.live().get(&id).map(|l| l.updates.subscribe())
    }

    /// Whether job `id` runs with its cancellation asked for (it stops after its batch).
    pub fn is_cancelling(&self, id: u64) -> bool {
        self.live()
            .get(&id)
            .is_some_and(|l| l.cancel.load(Ordering::SeqCst))
    }

    /// The dispatcher of the jobs' runs.
    pub fn dispatcher(&self) -> &Arc<Dispatcher> {
        &self.dispatcher
    }

    /// Cancels job `id` if it runs; returns whether it was running.
    pub fn cancel(&self, id: u64) -> bool {
        let running = match self.live().get(&id) {
            Some(l) => {
                l.cancel.store(true, Ordering::SeqCst);
                true
            }
            None => false,
        };
        if running {
            self.dispatcher.abort_job(id);
        }
        running
    }

    fn start(self: &Arc<Self>, job: Job) {
        let id = job.id;
        let progress = self.store.progress(id).ok().flatten().unwrap_or(Progress {
            budget: job.spec.budget,
            ..Progress::default()
        });
        let (updates, _) = watch::channel(Snapshot {
            job: job.clone(),
            progress,
        });
        let cancel = Arc::new(AtomicBool::new(false));
        self.live().insert(
            id,
            Live {
                cancel: Arc::clone(&cancel),
                updates: updates.clone(),
            },
        );
        let manager = Arc::clone(self);
        self.tracker.spawn(async move {
            let outcome = manager.drive(&job, &cancel, &updates).await;
            let cancelled = cancel.load(Ordering::SeqCst);
            // engine::run records a design job's status itself; a module generation runs many
            // designs, so its own status is recorded here, by the same rule.
            let status = match &outcome {
                Ok(()) => None,
                Err(e) => {
                    let status = engine::status_after(e, cancelled);
                    match &status {
                        Some(JobStatus::Failed(_)) => tracing::error!(job = id, "job failed: {e}"),
                        Some(_) => {}
                        None => tracing::warn!(job = id, "job interrupted (resumable): {e}"),
                    }
                    status.filter(|_| job.spec.method() == Method::Modules)
                }
            };
            if let Some(status) = status
                && let Err(e) = manager.store.set_status(id, &status)
            {
                tracing::warn!(job = id, "cannot record the job's status: {e}");
            }
            if let Err(e) = manager.store.flush_async().await {
                tracing::warn!(job = id, "cannot flush the store: {e}");
            }
            // Publish the final state (the stored job and its last progress, as Get and Result
            // read them), then forget the job.
            let live = manager.live().remove(&id);
            if let Some(live) = live
                && let Ok(Some(job)) = manager.store.job(id)
            {
                let progress = manager.store.progress(id).ok().flatten();
                live.updates.send_modify(|s| {
                    s.job = job;
                    if let Some(p) = progress {
                        s.progress = p;
                    }
                });
            }
        });
    }

    async fn drive(
        &self,
        job: &Job,
        cancel: &AtomicBool,
        updates: &watch::Sender<Snapshot>,
    ) -> Result<(), EngineError> {
        if job.spec.method() == Method::Modules {
            return self.generate_modules(job, cancel, updates).await;
        }
        let optimizer = methods::optimizer(&job.spec).map_err(EngineError::InvalidSpec)?;
        let evaluator = RemoteEvaluator::new(Arc::clone(&self.dispatcher), job.id);
        engine::run(
            job.id,
            &job.spec,
            optimizer,
            &self.store,
            &evaluator,
            cancel,
            |p: &Progress| updates.send_modify(|s| s.progress = p.clone()),
        )
        .await
        .map(|outcome| {
            tracing::info!(
                job = job.id,
                simulated = outcome.evaluated,
                reused = outcome.reused,
                "job finished"
            );
        })
    }

    /// A module generation: the pipeline on the remote evaluator (its designs are jobs of the
    /// store, run under this job's share of the workers); the result lists the six modules.
    async fn generate_modules(
        &self,
        job: &Job,
        cancel: &AtomicBool,
        updates: &watch::Sender<Snapshot>,
    ) -> Result<(), EngineError> {
        let plan = ModulePlan::of_job(&job.spec).map_err(EngineError::InvalidSpec)?;
        let evaluator = RemoteEvaluator::new(Arc::clone(&self.dispatcher), job.id);
        let total = plan.total_runs();
        let set = pipeline::generate(&plan, &self.store, &evaluator, cancel, |p| {
            updates.send_modify(|s| {
                s.progress = Progress {
                    budget_used: p.runs,
                    budget: total,
                    iteration: p.behaviour as u32 + 1,
                    step: p.design + 1,
                    alive: 0,
                    best_mean: None,
                }
            });
        })
        .await?;
        let result = module_result(&set, total);
        self.store.finish_job(job.id, &result)?;
        self.store.flush_async().await?;
        tracing::info!(job = job.id, "module generation finished");
        Ok(())
    }

    /// The module set of a finished module generation, read back from the store.
    pub async fn module_set(&self, job: &Job) -> Result<ModuleSet, EngineError> {
        let plan = ModulePlan::of_job(&job.spec).map_err(EngineError::InvalidSpec)?;
        let never = AtomicBool::new(false);
        pipeline::generate(&plan, &self.store, &pipeline::StoreOnly, &never, |_| {}).await
    }
}

/// The design result of a module generation: its six modules, by behaviour id.
fn module_result(set: &ModuleSet, total: u64) -> DesignResult {
    DesignResult {
        elites: set
            .modules
            .iter()
            .enumerate()
            .map(|(b, m)| {
                let network = set.network(b);
                Elite {
                    candidate: Candidate {
                        id: b as u64,
                        text: format!("{}: {}", m.behaviour, print_network(&network)),
                        control: ControlSoftware::Network(network),
                    },
                    mean_score: m.provenance.reevaluation_mean,
                    runs: u64::from(m.provenance.reevaluations),
                }
            })
            .collect(),
        budget_used: total,
    }
}
