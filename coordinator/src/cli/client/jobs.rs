//! `arlequin submit`, `status`, `result` and `cancel`: one call each to the coordinator's Jobs
//! service (two for `result`), printed as text or JSON.

use super::view::{self, JobJson, ResultJson};
use super::{ConnectArgs, block_on, print_json};
use crate::cli::CliError;
use crate::cli::options::MissionArgs;
use proto::v1;
use std::path::PathBuf;
use tonic::Code;

/// Arguments of `arlequin submit`.
#[derive(Debug, clap::Args)]
pub struct SubmitArgs {
    /// Design method: chocolate, evostick or arlequin (which needs --modules).
    #[arg(long)]
    method: String,
    #[command(flatten)]
    mission: MissionArgs,
    /// Simulation budget (runs).
    #[arg(long)]
    budget: u64,
    /// Seed of the design.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Arlequin's module-set file (from `arlequin modules generate`); its six networks are sent.
    #[arg(long, value_name = "FILE")]
    modules: Option<PathBuf>,
    /// Non-elitist racing (irace 1.x behaviour; racing methods only).
    #[arg(long)]
    non_elitist: bool,
    /// Statistical test of the races: f-test, t-test, t-test-bonferroni, t-test-holm
    /// [default: the coordinator's, f-test].
    #[arg(long, value_name = "T")]
    test: Option<String>,
    /// Then follow the job as `arlequin watch` does.
    #[arg(long)]
    watch: bool,
    #[command(flatten)]
    connect: ConnectArgs,
}

/// Arguments of `arlequin status`.
#[derive(Debug, clap::Args)]
pub struct StatusArgs {
    /// The job to describe [default: a table of every job].
    job: Option<u64>,
    #[command(flatten)]
    connect: ConnectArgs,
}

/// Arguments of `arlequin result`.
#[derive(Debug, clap::Args)]
pub struct ResultArgs {
    /// The finished job.
    job: u64,
    #[command(flatten)]
    connect: ConnectArgs,
}

/// Arguments of `arlequin cancel`.
#[derive(Debug, clap::Args)]
pub struct CancelArgs {
    /// The job to stop (after its current batch; it keeps everything evaluated).
    job: u64,
    #[command(flatten)]
    connect: ConnectArgs,
}

impl SubmitArgs {
    /// The job spec the flags describe.
    fn spec(&self) -> Result<v1::JobSpec, CliError> {
        let modules = match &self.modules {
            Some(path) => crate::modules::ModuleSet::read(path)
                .map_err(|e| CliError::usage(e.to_string()))?
                .modules
                .iter()
                .map(|m| v1::Network {
                    weights: m.weights.clone(),
                })
                .collect(),
            None if self.method == "arlequin" => {
                return Err(CliError::usage(
                    "--method arlequin needs --modules FILE (a module set from `arlequin modules generate`)",
                ));
            }
            None => Vec::new(),
        };
        Ok(v1::JobSpec {
            method: self.method.clone(),
            mission: self.mission.mission.clone(),
            robots: self.mission.robots,
            duration_s: self.mission.duration.unwrap_or(0.0),
            budget: self.budget,
            seed: self.seed,
            non_elitist: self.non_elitist,
            test: self.test.clone().unwrap_or_default(),
            modules,
        })
    }
}

/// Runs `arlequin submit`.
pub fn submit(args: SubmitArgs) -> Result<(), CliError> {
    let spec = args.spec()?;
    block_on(async {
        let session = args.connect.connect().await?;
        let request = v1::SubmitRequest { spec: Some(spec) };
        let id = session
            .call(None, session.client.clone().submit(request))
            .await?
            .id;
        if args.connect.json {
            print_json(&serde_json::json!({ "id": id }))?;
        } else {
            println!("{id}");
        }
        if args.watch {
            super::watch::follow(&session, id, args.connect.json).await
        } else {
            Ok(())
        }
    })
}

/// Runs `arlequin status`.
pub fn status(args: StatusArgs) -> Result<(), CliError> {
    block_on(async {
        let session = args.connect.connect().await?;
        let mut client = session.client.clone();
        match args.job {
            Some(id) => {
                let job = session
                    .call(Some(id), client.get(v1::JobRequest { id }))
                    .await?;
                if args.connect.json {
                    print_json(&JobJson::of(&job))
                } else {
                    view::print_job(&job);
                    Ok(())
                }
            }
            None => {
                let jobs = session
                    .call(None, client.list(v1::ListRequest {}))
                    .await?
                    .jobs;
                if args.connect.json {
                    print_json(&jobs.iter().map(JobJson::of).collect::<Vec<_>>())
                } else {
                    view::print_table(&jobs);
                    Ok(())
                }
            }
        }
    })
}

/// Runs `arlequin result`.
pub fn result(args: ResultArgs) -> Result<(), CliError> {
    let id = args.job;
    block_on(async {
        let session = args.connect.connect().await?;
        let mut client = session.client.clone();
        let result = match session
            .try_call(client.result(v1::JobRequest { id }))
            .await?
        {
            Ok(r) => r,
            Err(s) if s.code() == Code::FailedPrecondition => {
                return Err(CliError {
                    code: 1,
                    message: format!(
                        "job {id} has no result yet: {} (`arlequin watch {id}` follows it)",
                        s.message()
                    ),
                });
            }
            Err(s) => return Err(session.error(&s, Some(id))),
        };
        let job = session
            .call(Some(id), client.get(v1::JobRequest { id }))
            .await?;
        let report = ResultJson::of(&job, &result);
        if args.connect.json {
            print_json(&report)
        } else {
            report.print_text();
            Ok(())
        }
    })
}

/// Runs `arlequin cancel`.
pub fn cancel(args: CancelArgs) -> Result<(), CliError> {
    let id = args.job;
    block_on(async {
        let session = args.connect.connect().await?;
        let job = session
            .call(
                Some(id),
                session.client.clone().cancel(v1::JobRequest { id }),
            )
            .await?;
        if args.connect.json {
            print_json(&JobJson::of(&job))
        } else {
            println!("{}", view::state_line(&job));
            Ok(())
        }
    })
}
