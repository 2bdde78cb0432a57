//! `arlequin submit`, `status`, `result` and `cancel`: one call each to the coordinator's Jobs
//! service (two for `result`), printed as text or JSON.

use super::view::{self, JobJson};
use super::{ConnectArgs, block_on, print_json};
use crate::cli::CliError;
use coordinator::design_report::DesignReport;
use coordinator::irace::iterated::TestKind;
use coordinator::methods::Method;
use proto::v1;
use std::path::PathBuf;
use tonic::Code;

/// Arguments of `arlequin submit`.
#[derive(Debug, clap::Args)]
pub struct SubmitArgs {
    /// Design method: chocolate, evostick or arlequin (over --modules); or modules, the
    /// generation of Arlequin's six neural modules (--budget is then per EvoStick design).
    #[arg(long, value_enum)]
    method: Method,
    /// Mission name (see `arlequin missions`); not for --method modules.
    #[arg(long, default_value = "", conflicts_with = "mission_file")]
    mission: String,
    /// A mission file (format arlequin-mission/1; see `arlequin missions --describe NAME`)
    /// instead of --mission; its text is sent with the job.
    #[arg(long, value_name = "FILE")]
    mission_file: Option<PathBuf>,
    /// Number of robots [default: the mission's, 20 for every built-in mission].
    #[arg(long, default_value_t = 0, hide_default_value = true)]
    robots: u32,
    /// Run length in seconds, a multiple of the 0.1-s control step [default: the mission's: 180
    /// for aggregation-xor and foraging, 120 for the module-training missions].
    #[arg(long)]
    duration: Option<f64>,
    /// Simulation budget (runs); for --method modules, the budget of each EvoStick design.
    #[arg(long)]
    budget: u64,
    /// --method modules: EvoStick designs per behaviour [default: 10].
    #[arg(long)]
    designs: Option<u32>,
    /// --method modules: fresh seeds of each re-evaluation [default: 20].
    #[arg(long)]
    reevaluations: Option<u32>,
    /// Seed of the design.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Arlequin's module-set file (from `arlequin modules generate`); its six networks are sent
    /// [default: the shipped set].
    #[arg(long, value_name = "FILE")]
    modules: Option<PathBuf>,
    /// Non-elitist racing (irace 1.x behaviour; racing methods only).
    #[arg(long)]
    non_elitist: bool,
    /// Statistical test of the races [default: the coordinator's, f-test].
    #[arg(long, value_enum, value_name = "T")]
    test: Option<TestKind>,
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
    /// A module generation: write its module set (the file `arlequin modules generate` writes).
    #[arg(long, value_name = "FILE")]
    modules_out: Option<PathBuf>,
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
        // Arlequin without --modules sends the shipped module set.
        let modules = if self.modules.is_some() || self.method == Method::Arlequin {
            coordinator::modules::shipped::weights_or_default(self.modules.as_deref())
                .map_err(|e| CliError::usage(e.to_string()))?
                .into_iter()
                .map(|weights| v1::Network { weights })
                .collect()
        } else {
            Vec::new()
        };
        let generation = self.method == Method::Modules;
        let mission_file = match &self.mission_file {
            Some(path) => std::fs::read_to_string(path)
                .map_err(|e| CliError::usage(format!("--mission-file {}: {e}", path.display())))?,
            None => String::new(),
        };
        if generation != (self.mission.is_empty() && mission_file.is_empty()) {
            return Err(CliError::usage(if generation {
                "--method modules trains each behaviour on its own mission: no --mission"
            } else {
                "--mission or --mission-file is required (see `arlequin missions`)"
            }));
        }
        if !generation && (self.designs.is_some() || self.reevaluations.is_some()) {
            return Err(CliError::usage(
                "--designs and --reevaluations are for --method modules only",
            ));
        }
        Ok(v1::JobSpec {
            method: self.method.name().to_owned(),
            mission: self.mission.clone(),
            mission_file,
            robots: self.robots,
            duration_s: self.duration.unwrap_or(0.0),
            budget: self.budget,
            seed: self.seed,
            non_elitist: self.non_elitist,
            test: self.test.map_or_else(String::new, |t| t.name().to_owned()),
            modules,
            designs: self.designs.unwrap_or(0),
            reevaluations: self.reevaluations.unwrap_or(0),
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
        if let Some(path) = &args.modules_out {
            if result.module_set_json.is_empty() {
                return Err(CliError::usage(format!(
                    "--modules-out: job {id} is not a module generation"
                )));
            }
            let set = coordinator::modules::ModuleSet::from_json(&result.module_set_json)
                .map_err(|e| CliError::from(anyhow::anyhow!("job {id}: {e}")))?;
            set.write(path)
                .map_err(|e| CliError::usage(e.to_string()))?;
        }
        let report = DesignReport::from_wire(&job, &result);
        if args.connect.json {
            print_json(&report)
        } else {
            view::print_result(&report);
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
