//! An experiment's designs as jobs of a coordinator (`arlequin experiment --coordinator URL`):
//! every design not yet finished in the experiment's store is submitted once (its job id kept
//! in `DIR/remote-jobs.json`, so that re-running the command follows the same jobs instead of
//! submitting them again), followed until it finishes, and its result written into the
//! experiment's store as a finished job of the same spec. The assessments then run as in an
//! embedded experiment, in this process, on the results read from the store. A part of a study
//! (`--design-range`, `--cells`) submits only the designs of its selection.

use crate::cli::CliError;
use crate::cli::client::{ConnectArgs, Session};
use coordinator::engine::JobSpec;
use coordinator::optimizer::DesignResult;
use coordinator::service::spec::{job_spec_to_wire, result_from_wire};
use coordinator::store::{JobStatus, Store};
use coordinator::study::config::{self, Plan};
use coordinator::study::results::write_atomic;
use coordinator::study::select::Selection;
use coordinator::study::{RemoteDesigns, StudyProgress};
use proto::v1;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;
use tonic::Code;

/// The file of the experiment's directory that maps designs to coordinator jobs.
pub const JOBS_FILE: &str = "remote-jobs.json";
/// Interval between two polls of the unfinished jobs.
const POLL: Duration = Duration::from_millis(500);

/// How to reach the coordinator (`arlequin experiment --coordinator URL ...`).
#[derive(Debug, Clone, clap::Args)]
pub struct RemoteArgs {
    /// Run the designs as jobs of the coordinator at this URL (http://HOST:PORT, or
    /// https://HOST:PORT with --ca-cert) instead of in this process; the assessments still run
    /// here. Without it the whole experiment runs embedded.
    #[arg(long, value_name = "URL")]
    pub coordinator: Option<String>,
    /// Access token of the coordinator.
    #[arg(
        long,
        env = "ARLEQUIN_TOKEN",
        hide_env_values = true,
        value_name = "T",
        requires = "coordinator"
    )]
    pub token: Option<String>,
    /// File holding the coordinator's access token.
    #[arg(long, value_name = "FILE", requires = "coordinator")]
    pub token_file: Option<std::path::PathBuf>,
    /// PEM certificate of the authority that signed the coordinator's TLS certificate.
    #[arg(long, value_name = "FILE", requires = "coordinator")]
    pub ca_cert: Option<std::path::PathBuf>,
    /// Name the coordinator's certificate must carry, if not the URL's host.
    #[arg(long, value_name = "NAME", requires = "ca_cert")]
    pub tls_domain: Option<String>,
}

/// `DIR/remote-jobs.json`: for each coordinator URL, the job of each design (by cell name).
#[derive(Debug, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JobsFile {
    /// URL -> cell ("method/mission/design") -> job id.
    coordinators: BTreeMap<String, BTreeMap<String, u64>>,
}

/// One design that still needs its result.
struct Pending {
    cell: String,
    spec: JobSpec,
    wire: v1::JobSpec,
    /// Its job on the coordinator, once submitted.
    job: Option<u64>,
    /// Runs used so far (for the progress bar).
    used: u64,
}

/// Runs every design of `selection` that `store` does not hold finished on the coordinator,
/// and stores each result. Returns the number of designs fetched from the coordinator.
impl RemoteDesigns for RemoteArgs {
    fn run_designs(
        &self,
        plan: &Plan,
        selection: &Selection,
        dir: &Path,
        store: &Store,
        runtime: &tokio::runtime::Runtime,
        bar: &dyn StudyProgress,
        cancel: &AtomicBool,
    ) -> Result<usize, CliError> {
        run_designs(plan, selection, dir, store, self, runtime, bar, cancel)
    }
}

#[allow(clippy::too_many_arguments)]
fn run_designs(
    plan: &Plan,
    selection: &Selection,
    dir: &Path,
    store: &Store,
    remote: &RemoteArgs,
    runtime: &tokio::runtime::Runtime,
    bar: &dyn StudyProgress,
    cancel: &AtomicBool,
) -> Result<usize, CliError> {
    let Some(url) = &remote.coordinator else {
        return Ok(0);
    };
    let store_err = |e: coordinator::store::StoreError| CliError::from(anyhow::Error::from(e));
    let jobs = store.jobs().map_err(store_err)?;
    let finished = |spec: &JobSpec| {
        jobs.iter()
            .any(|j| j.spec == *spec && j.status == JobStatus::Finished && j.result.is_some())
    };
    let path = dir.join(JOBS_FILE);
    let mut file = read_jobs_file(&path)?;
    let known = file.coordinators.entry(url.clone()).or_default();
    let mut pending = Vec::new();
    for (k, mission) in plan.missions.iter().enumerate() {
        for (m, method) in plan.methods.iter().enumerate() {
            for d in 0..plan.config.designs {
                if !selection.contains(k, m, d) {
                    continue;
                }
                let spec = config::job_spec(plan, method, mission, d)?;
                if finished(&spec) {
                    continue;
                }
                let cell = format!("{}/{}/{d}", method.name, mission.name);
                pending.push(Pending {
                    job: known.get(&cell).copied(),
                    wire: job_spec_to_wire(&spec),
                    spec,
                    cell,
                    used: 0,
                });
            }
        }
    }
    if pending.is_empty() {
        return Ok(0);
    }
    let connect = ConnectArgs::to_coordinator(
        url,
        remote.token.clone(),
        remote.token_file.clone(),
        remote.ca_cert.clone(),
        remote.tls_domain.clone(),
    );
    let fetched = pending.len();
    let cells = selection.len();
    let already = (cells - fetched) as u64 * plan.config.budget;
    bar.set_message(&format!("{fetched} designs on {url}"));
    runtime.block_on(async {
        let session = connect.connect().await?;
        follow_all(
            &session,
            &mut pending,
            &mut file,
            &path,
            store,
            bar,
            cancel,
            already,
        )
        .await
    })?;
    Ok(fetched)
}

/// Submits, follows and stores every pending design until none is left.
#[allow(clippy::too_many_arguments)]
async fn follow_all(
    session: &Session,
    pending: &mut Vec<Pending>,
    file: &mut JobsFile,
    path: &Path,
    store: &Store,
    bar: &dyn StudyProgress,
    cancel: &AtomicBool,
    mut stored_runs: u64,
) -> Result<(), CliError> {
    let budget = |p: &Pending| p.spec.budget;
    while !pending.is_empty() {
        if cancel.load(Ordering::SeqCst) {
            return Err(coordinator::study::run::interrupted());
        }
        // Submit what is not yet submitted, until the coordinator says it runs enough jobs.
        for p in pending.iter_mut().filter(|p| p.job.is_none()) {
            let request = v1::SubmitRequest {
                spec: Some(p.wire.clone()),
            };
            match session
                .try_call(session.client.clone().submit(request))
                .await?
            {
                Ok(answer) => {
                    p.job = Some(answer.id);
                    let url = session.url.clone();
                    file.coordinators
                        .entry(url)
                        .or_default()
                        .insert(p.cell.clone(), answer.id);
                    write_jobs_file(path, file)?;
                }
                Err(status) if status.code() == Code::ResourceExhausted => {
                    tracing::info!(
                        design = %p.cell,
                        answer = status.message(),
                        "the coordinator has no room for another job; waiting for room"
                    );
                    break;
                }
                Err(status) => return Err(session.error(&status, None)),
            }
        }
        let mut k = 0;
        while k < pending.len() {
            let Some(id) = pending[k].job else {
                k += 1;
                continue;
            };
            let request = v1::JobRequest { id };
            let info = match session
                .try_call(session.client.clone().get(request))
                .await?
            {
                Ok(info) => info,
                // The coordinator lost the job (another store): submit the design again.
                Err(status) if status.code() == Code::NotFound => {
                    tracing::warn!(job = id, cell = %pending[k].cell, "job not found; submitting the design again");
                    pending[k].job = None;
                    k += 1;
                    continue;
                }
                Err(status) => return Err(session.error(&status, Some(id))),
            };
            if info.spec.as_ref() != Some(&pending[k].wire) {
                tracing::warn!(job = id, cell = %pending[k].cell, "job is another design; submitting the design again");
                pending[k].job = None;
                k += 1;
                continue;
            }
            let p = &mut pending[k];
            p.used = info.progress.map_or(0, |pr| pr.budget_used.min(budget(p)));
            match v1::JobState::try_from(info.state).unwrap_or(v1::JobState::Unspecified) {
                v1::JobState::Finished => {
                    let request = v1::JobRequest { id };
                    let result = session
                        .call(Some(id), session.client.clone().result(request))
                        .await?;
                    let result = result_from_wire(&p.spec, &result).map_err(|e| CliError {
                        code: 1,
                        message: format!("job {id} on {} ({}): {e}", session.url, p.cell),
                    })?;
                    store_result(store, &p.spec, &result)?;
                    stored_runs += budget(p);
                    pending.remove(k);
                }
                v1::JobState::Running => k += 1,
                state => {
                    return Err(CliError {
                        code: 1,
                        message: format!(
                            "job {id} on {} ({}) is {}{}; remove it from {} to submit the \
                             design again",
                            session.url,
                            p.cell,
                            crate::cli::client::state_name(state as i32),
                            if info.message.is_empty() {
                                String::new()
                            } else {
                                format!(": {}", info.message)
                            },
                            path.display()
                        ),
                    });
                }
            }
        }
        bar.set_position(stored_runs + pending.iter().map(|p| p.used).sum::<u64>());
        if !pending.is_empty() {
            tokio::time::sleep(POLL).await;
        }
    }
    Ok(())
}

/// Records `result` as the result of a finished job of `spec` in the experiment's store.
fn store_result(store: &Store, spec: &JobSpec, result: &DesignResult) -> Result<(), CliError> {
    let store_err = |e: coordinator::store::StoreError| CliError::from(anyhow::Error::from(e));
    let jobs = store.jobs().map_err(store_err)?;
    let id = match jobs.iter().find(|j| j.spec == *spec) {
        Some(j) => j.id,
        None => store.create_job(spec).map_err(store_err)?,
    };
    store.finish_job(id, result).map_err(store_err)?;
    store.flush().map_err(store_err)
}

fn read_jobs_file(path: &Path) -> Result<JobsFile, CliError> {
    match std::fs::read_to_string(path) {
        Ok(text) => serde_json::from_str(&text).map_err(|e| {
            CliError::usage(format!(
                "{}: {e} (delete the file to submit every unfinished design again)",
                path.display()
            ))
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(JobsFile::default()),
        Err(e) => Err(CliError {
            code: 1,
            message: format!("cannot read {}: {e}", path.display()),
        }),
    }
}

fn write_jobs_file(path: &Path, file: &JobsFile) -> Result<(), CliError> {
    let text =
        serde_json::to_string_pretty(file).map_err(|e| CliError::from(anyhow::anyhow!(e)))?;
    write_atomic(path, &text)
}
