//! `arlequin experiment` (a study: several design methods on several missions, each design
//! assessed in the design model and in pseudo-reality, resumable) and `arlequin report` (its
//! statistics, paired tests, notched boxplots, Markdown and HTML).
//!
//! Design `d` (from 0) of method `m` on mission `k` has the seed
//! `mix64(S ^ mix64((m << 48) | (k << 32) | d))`, where `S` is the configuration's `seed`, `m`
//! the method's index in `chocolate, evostick, arlequin`, `k` the mission's index in the mission
//! registry (`arlequin missions`: aggregation-xor 0, foraging 1) and `mix64` the SplitMix64
//! finaliser. A design's seeds therefore depend neither on the order of the configuration's
//! lists nor on the other methods and missions of the study.

mod ensemble;
mod ensemble_plot;
mod plot;
mod remote;
mod report;

use super::CliError;
use coordinator::study::{config, results, run};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `arlequin experiment`.
#[derive(Debug, clap::Args)]
pub struct ExperimentArgs {
    /// The experiment's TOML file: missions, methods, designs (per method and mission),
    /// budget, assessment_seeds, seed, and optionally robots, duration, modules.
    #[arg(long)]
    config: PathBuf,
    /// Output directory: its store (`store/`), a copy of the configuration and
    /// `results.json`. Re-running the same command resumes; another configuration is refused.
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (0 = one per core). The results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    remote: remote::RemoteArgs,
}

/// Arguments of `arlequin report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The directory of an experiment (holding `results.json`); the report is written there.
    dir: PathBuf,
    /// Print the statistics as one JSON object instead of the list of files written.
    #[arg(long)]
    json: bool,
}

/// Runs `arlequin experiment`.
pub fn run_experiment(args: ExperimentArgs) -> Result<(), CliError> {
    let (plan, text) = config::load(&args.config)?;
    let started = std::time::Instant::now();
    let bar = Bar(crate::cli::progress::bar(
        0,
        crate::cli::progress::RUNS,
        "experiment",
    ));
    // Ctrl-C: stop after the current batch with everything flushed.
    let cancel = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&cancel);
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build();
        if let Ok(rt) = runtime
            && rt.block_on(tokio::signal::ctrl_c()).is_ok()
        {
            flag.store(true, Ordering::SeqCst);
        }
    });
    let remote = args.remote.coordinator.is_some().then_some(&args.remote);
    let remote = remote.map(|r| r as &dyn coordinator::study::RemoteDesigns);
    let outcome = run::run(&plan, &text, &args.out, args.threads, remote, &bar, &cancel)?;
    let results = args.out.join("results.json");
    if args.json {
        let value = serde_json::json!({
            "results": results,
            "designs": outcome.designs,
            "designs_resumed": outcome.designs_resumed,
            "designs_remote": outcome.designs_remote,
            "simulated_now": outcome.simulated_now,
            "wall_time_s": started.elapsed().as_secs_f64(),
        });
        println!("{value}");
    } else {
        let remote = match &args.remote.coordinator {
            Some(url) => format!(", {} run on {url}", outcome.designs_remote),
            None => String::new(),
        };
        println!(
            "{} designs ({} already finished{remote}), {} runs simulated now, {:.1} s: {}",
            outcome.designs,
            outcome.designs_resumed,
            outcome.simulated_now,
            started.elapsed().as_secs_f64(),
            results.display()
        );
    }
    Ok(())
}

/// Runs `arlequin report`.
pub fn run_report(args: ReportArgs) -> Result<(), CliError> {
    let results = results::Results::read(&args.dir.join("results.json"))?;
    let report = report::Report::of(&results);
    let mut written = report::write(&report, &results, &args.dir)?;
    written.extend(plot::write_all(&report, &args.dir)?);
    if args.json {
        let value = serde_json::json!({ "files": written, "report": report });
        println!("{value}");
    } else {
        for f in &written {
            println!("{}", f.display());
        }
    }
    Ok(())
}

/// The study's progress as a progress bar.
struct Bar(indicatif::ProgressBar);

impl coordinator::study::StudyProgress for Bar {
    fn set_length(&self, runs: u64) {
        self.0.set_length(runs);
    }
    fn set_position(&self, runs: u64) {
        self.0.set_position(runs);
    }
    fn inc(&self, runs: u64) {
        self.0.inc(runs);
    }
    fn set_message(&self, text: &str) {
        self.0.set_message(text.to_owned());
    }
    fn finish(&self) {
        self.0.finish_and_clear();
    }
}
