//! Running in this process: mission options checked as a person gives them, thread pools, the
//! embedded engine's runtime and evaluator, store directories and the simulation model by name.
//! Shared by the `arlequin` commands, the study and the module pipeline's front ends.

use crate::failure::Failure;
use sim_core::missions::{MAX_DURATION_S, MissionId, MissionSpec};
use sim_core::params::TICKS_PER_SECOND;

/// Builds and validates a mission spec; the error names the bad option and the allowed values.
pub fn mission_spec(id: MissionId, robots: u32, duration_s: f64) -> Result<MissionSpec, Failure> {
    let ticks = duration_s * f64::from(TICKS_PER_SECOND);
    if !ticks.is_finite() || ticks < 1.0 || (ticks - ticks.round()).abs() > 1e-6 {
        return Err(Failure::usage(format!(
            "--duration {duration_s}: must be a positive multiple of the 0.1 s control step"
        )));
    }
    if duration_s > f64::from(MAX_DURATION_S) {
        return Err(Failure::usage(format!(
            "--duration {duration_s}: at most {MAX_DURATION_S} s"
        )));
    }
    let spec = MissionSpec {
        robots,
        ticks: ticks.round() as u32,
        ..MissionSpec::new(id)
    };
    spec.validate()
        .map_err(|e| Failure::usage(format!("invalid mission options: {e}")))?;
    // A mission file's geometry must work for these robots (placement room, walls).
    spec.check_geometry().map_err(Failure::usage)?;
    Ok(spec)
}

/// Builds a rayon pool with `threads` threads (0 = all cores).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, Failure> {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Failure {
            code: 1,
            message: format!("cannot start the thread pool: {e}"),
        })
}

/// The embedded engine's pieces: a small tokio runtime (the engine itself is light) and the
/// in-process evaluator with `threads` simulation threads (0 = one per core).
pub fn engine_parts(
    threads: usize,
) -> Result<
    (
        tokio::runtime::Runtime,
        crate::evaluator::local::LocalEvaluator,
    ),
    Failure,
> {
    let internal = |message: String| Failure { code: 1, message };
    let evaluator = crate::evaluator::local::LocalEvaluator::new(threads)
        .map_err(|e| internal(e.to_string()))?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .map_err(|e| internal(format!("cannot start the runtime: {e}")))?;
    Ok((runtime, evaluator))
}

/// A store directory: the one given, or a fresh temporary one (then `true`: delete it after).
pub fn store_dir(given: &Option<std::path::PathBuf>, purpose: &str) -> (std::path::PathBuf, bool) {
    match given {
        Some(d) => (d.clone(), false),
        None => {
            let nanos = std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos());
            let name = format!("arlequin-{purpose}-{}-{nanos}", std::process::id());
            (std::env::temp_dir().join(name), true)
        }
    }
}

/// A simulation model by name (`--model`, `--assess-model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ModelName {
    /// The design model (the noise of every AutoMoDe scenario).
    Design,
    /// The assessment model: stronger noise and per-robot distortions.
    PseudoReality,
}

impl ModelName {
    /// Its parameters.
    pub fn params(self) -> sim_core::ModelParams {
        match self {
            ModelName::Design => sim_core::ModelParams::DESIGN,
            ModelName::PseudoReality => sim_core::ModelParams::PSEUDO_REALITY,
        }
    }

    /// Its name on the command line and in reports.
    pub fn name(self) -> &'static str {
        match self {
            ModelName::Design => "design",
            ModelName::PseudoReality => "pseudo-reality",
        }
    }
}
