//! `arlequin experiment` (a study: several design methods on several missions, each design
//! assessed in the design model and in pseudo-reality, resumable) and `arlequin report` (its
//! statistics, paired tests, notched boxplots, Markdown and HTML).
//!
//! Design `d` (from 0) of method `m` on mission `k` has the seed
//! `mix64(S ^ mix64((m << 48) | (k << 32) | d))`, where `S` is the configuration's `seed`, `m`
//! the method's index in `chocolate, evostick, arlequin`, `k` the mission's index in the mission
//! registry (`arlequin missions`: aggregation-xor 0, foraging 1) and `mix64` the SplitMix64
//! finaliser. A design's seeds therefore depend neither on the order of the configuration's
//! lists nor on the other methods and missions of the study; which is why a study can run in
//! parts (`--design-range`, `--cells`, `--part`), in different directories or on different
//! machines, and `arlequin experiment merge` joins the parts into the `results.json` of the
//! whole study, byte for byte.

mod compare;
mod ensemble;
mod ensemble_plot;
mod plot;
mod remote;
mod report;

use super::CliError;
use coordinator::study::parts::{self, Part};
use coordinator::study::select::{self, Cell, Selection};
use coordinator::study::{config, results, run};
use std::ops::Range;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `arlequin experiment`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    command: Option<ExperimentCommand>,
    /// The experiment's TOML file: missions, methods, designs (per method and mission),
    /// budget, assessment_seeds, seed, and optionally robots, duration, modules.
    #[arg(long, required = true)]
    config: Option<PathBuf>,
    /// Output directory: its store (`store/`), a copy of the configuration and
    /// `results.json` (or, for a part, the parts file). Re-running the same command resumes;
    /// another configuration is refused.
    #[arg(long, required = true)]
    out: Option<PathBuf>,
    /// Run only designs START..END (0-based, END excluded) of each cell: a part of the study,
    /// written as a parts file instead of results.json; `experiment merge` joins the parts.
    #[arg(long, value_name = "START..END", value_parser = coordinator::design_range::parse)]
    design_range: Option<Range<u32>>,
    /// Run only these cells (comma-separated MISSION:METHOD, such as foraging:chocolate): a
    /// part of the study, as with --design-range.
    #[arg(long, value_name = "MISSION:METHOD", value_delimiter = ',', value_parser = select::parse_cell)]
    cells: Vec<Cell>,
    /// The parts file to write [default with --design-range or --cells:
    /// OUT/parts/designs-START-END.json, with `.MISSION.METHOD+...` before `.json` for some
    /// cells]. Alone, it writes the whole study as one part.
    #[arg(long, value_name = "FILE")]
    part: Option<PathBuf>,
    /// Worker threads (0 = one per core). The results do not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Print one JSON object instead of text.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    remote: remote::RemoteArgs,
}

#[derive(Debug, clap::Subcommand)]
enum ExperimentCommand {
    /// Merge the parts files of a study into the results.json of the whole study.
    ///
    /// The parts are written by `experiment --design-range/--cells/--part`; the merged
    /// results.json holds the same bytes as an unsplit run's. Parts of different
    /// configurations, doubled designs and missing designs are refused by name.
    Merge(MergeArgs),
}

/// Arguments of `arlequin experiment merge`.
#[derive(Debug, clap::Args)]
struct MergeArgs {
    /// The parts files, in any order.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// The study directory to write `results.json` into (created if needed; if it holds a
    /// study's config.toml, the parts must be of that configuration). `arlequin report DIR`
    /// then reports the whole study.
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
}

/// Arguments of `arlequin report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// The directory of an experiment (holding `results.json`); the report is written there.
    dir: PathBuf,
    /// Print the statistics as one JSON object instead of the list of files written.
    #[arg(long)]
    json: bool,
    /// Also compare the cells (mission and method) this study shares with the study in OTHER,
    /// design by design on the same seeds (for instance one study run with two module sets),
    /// written as `comparison-<OTHER's name>.md`; refused unless the shared designs have the
    /// same seeds.
    #[arg(long, value_name = "OTHER")]
    compare: Option<PathBuf>,
}

/// Runs `arlequin experiment` (or `arlequin experiment merge`).
pub fn run_experiment(args: ExperimentArgs) -> Result<(), CliError> {
    if let Some(ExperimentCommand::Merge(m)) = &args.command {
        return merge(&m.parts, &m.out);
    }
    let (Some(config_file), Some(out)) = (&args.config, &args.out) else {
        return Err(CliError::usage(
            "experiment needs --config FILE and --out DIR",
        ));
    };
    let (plan, text) = config::load(config_file)?;
    let output = if args.design_range.is_some() || !args.cells.is_empty() || args.part.is_some() {
        let selection = Selection::new(&plan, args.design_range.clone(), &args.cells)?;
        let path = match &args.part {
            Some(p) => p.clone(),
            None => parts::default_path(out, &plan, &selection),
        };
        run::Output::Part { selection, path }
    } else {
        run::Output::Results
    };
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
    let outcome = run::run(
        &plan,
        &text,
        out,
        args.threads,
        &output,
        remote,
        &bar,
        &cancel,
    )?;
    let written = &outcome.written;
    if args.json {
        let key = match output {
            run::Output::Results => "results",
            run::Output::Part { .. } => "part",
        };
        let value = serde_json::json!({
            key: written,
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
        let kind = match output {
            run::Output::Results => "",
            run::Output::Part { .. } => {
                " (a parts file; `arlequin experiment merge` joins the parts into results.json)"
            }
        };
        println!(
            "{} designs ({} already finished{remote}), {} runs simulated now, {:.1} s: {}{kind}",
            outcome.designs,
            outcome.designs_resumed,
            outcome.simulated_now,
            started.elapsed().as_secs_f64(),
            written.display()
        );
    }
    Ok(())
}

/// Runs `arlequin experiment merge`.
fn merge(files: &[PathBuf], out: &Path) -> Result<(), CliError> {
    let parts = files
        .iter()
        .map(|f| Part::read(f).map(|p| (f.display().to_string(), p)))
        .collect::<Result<Vec<_>, _>>()?;
    let results = parts::merge(&parts)?;
    let copy = out.join("config.toml");
    match std::fs::read_to_string(&copy) {
        Ok(previous) => config::check_same(&previous, &results.config, out)?,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(e) => return Err(CliError::usage(format!("{}: {e}", copy.display()))),
    }
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::usage(format!("--out {}: {e}", out.display())))?;
    let path = out.join("results.json");
    results.write(&path)?;
    println!(
        "{} parts, {} designs: {}",
        parts.len(),
        results.designs.len(),
        path.display()
    );
    Ok(())
}

/// Runs `arlequin report`.
pub fn run_report(args: ReportArgs) -> Result<(), CliError> {
    let results = results::Results::read(&args.dir.join("results.json"))?;
    // The comparison first: a refused one writes nothing.
    let comparison = match &args.compare {
        Some(other_dir) => {
            let other = results::Results::read(&other_dir.join("results.json"))?;
            Some(compare::of(&args.dir, &results, other_dir, &other)?)
        }
        None => None,
    };
    let report = report::Report::of(&results);
    let mut written = report::write(&report, &results, &args.dir)?;
    written.extend(plot::write_all(&report, &args.dir)?);
    if let Some(c) = &comparison {
        written.push(compare::write(c, &args.dir)?);
    }
    if args.json {
        let mut value = serde_json::json!({ "files": written, "report": report });
        if let Some(c) = comparison {
            value["comparison"] = serde_json::json!(c);
        }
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
