//! `arlequin watch`: follows a job's Watch stream with a progress bar (or one JSON line per
//! event) and exits with the job's final state: 0 finished, 1 failed, 3 cancelled.

use super::view::{self, JobJson};
use super::{ConnectArgs, Session, block_on, print_json};
use crate::cli::CliError;
use indicatif::{ProgressBar, ProgressStyle};
use proto::v1;

/// Exit code of a job that was cancelled.
const CANCELLED: u8 = 3;

/// Arguments of `arlequin watch`.
#[derive(Debug, clap::Args)]
pub struct WatchArgs {
    /// The job to follow. Exit code: 0 when it finishes, 1 when it fails, 3 when it is
    /// cancelled. With --json, every event is printed as one line (the job, as `status --json`).
    job: u64,
    #[command(flatten)]
    connect: ConnectArgs,
}

/// Runs `arlequin watch`.
pub fn run(args: WatchArgs) -> Result<(), CliError> {
    block_on(async {
        let session = args.connect.connect().await?;
        follow(&session, args.job, args.connect.json).await
    })
}

fn progress_bar() -> ProgressBar {
    // Hidden by indicatif when stderr is not a terminal.
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} runs [{elapsed_precise}] {msg}")
            .expect("static template"),
    );
    bar
}

/// Follows job `id` until its Watch stream ends, then reports its final state.
pub async fn follow(session: &Session, id: u64, json: bool) -> Result<(), CliError> {
    let mut client = session.client.clone();
    let mut stream = session
        .call(Some(id), client.watch(v1::JobRequest { id }))
        .await?;
    let bar = progress_bar();
    let mut last: Option<v1::JobInfo> = None;
    loop {
        match stream.message().await {
            Ok(Some(v1::JobEvent { job: Some(job) })) => {
                if json {
                    print_json(&JobJson::of(&job))?;
                } else {
                    let p = job.progress.unwrap_or_default();
                    bar.set_length(view::budget(&job));
                    bar.set_position(p.budget_used);
                    bar.set_message(view::progress_line(&p));
                }
                last = Some(job);
            }
            Ok(Some(v1::JobEvent { job: None })) => {}
            Ok(None) => break,
            Err(status) => {
                bar.finish_and_clear();
                return Err(session.error(&status, Some(id)));
            }
        }
    }
    bar.finish_and_clear();
    let ongoing = [
        v1::JobState::Running as i32,
        v1::JobState::Cancelling as i32,
    ];
    let job = match last {
        Some(job) if !ongoing.contains(&job.state) => job,
        // The stream ended without a final state: ask for it.
        _ => {
            let job = session
                .call(Some(id), client.get(v1::JobRequest { id }))
                .await?;
            if json {
                print_json(&JobJson::of(&job))?;
            }
            job
        }
    };
    if !json {
        println!("{}", view::state_line(&job));
    }
    match v1::JobState::try_from(job.state) {
        Ok(v1::JobState::Finished) => Ok(()),
        Ok(v1::JobState::Failed) => Err(CliError {
            code: 1,
            message: format!("job {id} failed: {}", job.message),
        }),
        Ok(v1::JobState::Cancelled) => Err(CliError {
            code: CANCELLED,
            message: format!("job {id} was cancelled"),
        }),
        _ => Err(CliError {
            code: 1,
            message: format!(
                "the coordinator ended the watch of job {id} while it was {}",
                view::state_name(job.state)
            ),
        }),
    }
}
