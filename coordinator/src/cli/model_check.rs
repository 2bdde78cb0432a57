//! `arlequin model-check`: whether a numerically different build simulates the same model.
//! `sample` runs random control software on many seeds with this build and writes every score;
//! `compare OLD NEW` applies the equivalence test of `coordinator::equivalence::compare` to two
//! samples (the old build's and the new build's, made with different `--runs-seed`) and exits 1
//! when the models differ.

use super::CliError;
use coordinator::equivalence::{self, Sample, SampleSpec};
use std::path::PathBuf;

/// Arguments of `arlequin model-check`.
#[derive(Debug, clap::Args)]
pub struct ModelCheckArgs {
    #[command(subcommand)]
    command: ModelCheckCommand,
}

#[derive(Debug, clap::Subcommand)]
enum ModelCheckCommand {
    /// Run random Chocolate PFSMs and EvoStick perceptrons on each mission with this build and
    /// write every score (a JSON sample file).
    Sample(SampleArgs),
    /// Test whether two samples (old build, new build) come from the same model; exit 1 if not.
    Compare(CompareArgs),
}

#[derive(Debug, clap::Args)]
struct SampleArgs {
    /// The sample file to write.
    #[arg(long)]
    out: PathBuf,
    /// Random Chocolate PFSMs (drawn from the Chocolate grammar as irace's first iteration does).
    #[arg(long, default_value_t = 200, value_parser = clap::value_parser!(u32).range(0..=100_000))]
    pfsms: u32,
    /// Random EvoStick perceptrons (weights uniform in [-5, 5]).
    #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(0..=100_000))]
    networks: u32,
    /// Runs per control software and mission.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(2..=100_000))]
    seeds: u32,
    /// Missions (comma-separated).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "aggregation-xor,foraging"
    )]
    missions: Vec<String>,
    /// Run length, s [default: each mission's].
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=3600))]
    duration: Option<u32>,
    /// Seed of the control software (the same for the two samples to compare).
    #[arg(long, default_value_t = 1)]
    controllers_seed: u64,
    /// Seed of the runs (different for the two samples to compare).
    #[arg(long, default_value_t = 1)]
    runs_seed: u64,
    /// Worker threads (0 = one per core). The sample does not depend on it.
    #[arg(long, default_value_t = 0)]
    threads: usize,
}

#[derive(Debug, clap::Args)]
struct CompareArgs {
    /// The old build's sample.
    old: PathBuf,
    /// The new build's sample.
    new: PathBuf,
    /// Print the whole comparison (every cell) as one JSON object.
    #[arg(long)]
    json: bool,
}

/// Runs `arlequin model-check`.
pub fn run(args: ModelCheckArgs) -> Result<(), CliError> {
    match args.command {
        ModelCheckCommand::Sample(a) => sample(a),
        ModelCheckCommand::Compare(a) => compare(a),
    }
}

fn sample(a: SampleArgs) -> Result<(), CliError> {
    let spec = SampleSpec {
        pfsms: a.pfsms,
        networks: a.networks,
        seeds: a.seeds,
        missions: a.missions,
        duration_s: a.duration,
        controllers_seed: a.controllers_seed,
        runs_seed: a.runs_seed,
    };
    if spec.pfsms + spec.networks == 0 {
        return Err(CliError::usage(
            "--pfsms 0 --networks 0: nothing to run; give at least one",
        ));
    }
    equivalence::missions(&spec).map_err(CliError::usage)?;
    let pool = coordinator::local::thread_pool(a.threads)?;
    let runs =
        u64::from(spec.pfsms + spec.networks) * spec.missions.len() as u64 * u64::from(spec.seeds);
    let bar = super::progress::bar(runs, super::progress::RUNS, "model sample");
    let started = std::time::Instant::now();
    let sample = equivalence::run(&spec, &pool, &|| bar.inc(1)).map_err(CliError::run)?;
    bar.finish_and_clear();
    let text = serde_json::to_string(&sample).map_err(|e| CliError::run(e.to_string()))?;
    coordinator::study::results::write_atomic(&a.out, &text)?;
    let wall = started.elapsed().as_secs_f64();
    println!(
        "{runs} runs (model version {}) in {wall:.1} s, {:.1} runs/s: {}",
        sample.model_version,
        runs as f64 / wall,
        a.out.display()
    );
    Ok(())
}

fn compare(a: CompareArgs) -> Result<(), CliError> {
    let old = Sample::read(&a.old).map_err(CliError::usage)?;
    let new = Sample::read(&a.new).map_err(CliError::usage)?;
    let c = equivalence::compare(&old, &new).map_err(CliError::usage)?;
    if a.json {
        let text = serde_json::to_string(&c).map_err(|e| CliError::run(e.to_string()))?;
        println!("{text}");
    } else {
        let tested = c.cells.len() - c.constant;
        println!(
            "models {} -> {}: {} cells ({} constant on both sides), {} beyond 3 se + floor \
             (worst at {:.2} of its bound)",
            c.model_versions.0,
            c.model_versions.1,
            c.cells.len(),
            c.constant,
            c.failing,
            c.worst_ratio
        );
        println!(
            "permutation p-values of {tested} cells: Kolmogorov-Smirnov D = {:.4}, p = {:.3}; \
             {} with p < 0.05 (expected {:.1}), binomial p = {:.3}",
            c.ks_d,
            c.ks_p,
            c.beyond_5_percent,
            0.05 * tested as f64,
            c.binomial_p
        );
        for cell in c.cells.iter().filter(|c| c.fails) {
            println!(
                "  fails: control software {} on {}: {:.4} -> {:.4} (se {:.4})",
                cell.controller, cell.mission, cell.mean_old, cell.mean_new, cell.se
            );
        }
        println!(
            "{}",
            if c.equivalent {
                "equivalent: no cell beyond its bound, neither test rejects at 0.01"
            } else {
                "NOT equivalent"
            }
        );
    }
    if c.equivalent {
        Ok(())
    } else {
        Err(CliError {
            code: 1,
            message: "the two samples do not come from the same model".to_owned(),
        })
    }
}
