//! Options shared by the commands that run simulations: mission, robots, duration, threads.

use super::CliError;
pub use coordinator::local::{ModelName, engine_parts, mission_spec, store_dir, thread_pool};
use sim_core::missions::{DEFAULT_ROBOTS, MissionId, MissionSpec};

/// Mission options as given on the command line.
#[derive(Debug, Clone, clap::Args)]
pub struct MissionArgs {
    /// Mission name (see `arlequin missions`).
    #[arg(
        long,
        required_unless_present = "mission_file",
        conflicts_with = "mission_file"
    )]
    pub mission: Option<String>,
    /// A mission file (format arlequin-mission/1; `arlequin missions --describe NAME` prints
    /// one to start from) instead of --mission.
    #[arg(long, value_name = "FILE")]
    pub mission_file: Option<std::path::PathBuf>,
    /// Number of robots [default: the mission's, 20 for every built-in mission].
    #[arg(long)]
    pub robots: Option<u32>,
    /// Run length in seconds, a multiple of the 0.1-s control step [default: the mission's: 180
    /// for aggregation-xor and foraging, 120 for the others, a file's duration_s].
    #[arg(long)]
    pub duration: Option<f64>,
}

impl MissionArgs {
    /// The mission the options name (a file is read, checked and registered).
    pub fn id(&self) -> Result<MissionId, CliError> {
        mission_id(self.mission.as_deref(), self.mission_file.as_deref())
    }

    /// The validated mission options.
    pub fn spec(&self) -> Result<MissionSpec, CliError> {
        let id = self.id()?;
        let duration = self
            .duration
            .unwrap_or_else(|| f64::from(id.default_duration_s()));
        mission_spec(id, self.robots.unwrap_or(id.default_robots()), duration)
    }
}

/// The mission of `--mission NAME` or `--mission-file FILE`; the error names the file and
/// what is wrong in it.
pub fn mission_id(
    name: Option<&str>,
    file: Option<&std::path::Path>,
) -> Result<MissionId, CliError> {
    match (name, file) {
        (_, Some(path)) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| CliError::usage(format!("--mission-file {}: {e}", path.display())))?;
            sim_core::missions::data::register(&text)
                .map(MissionId::File)
                .map_err(|e| CliError::usage(format!("--mission-file {}: {e}", path.display())))
        }
        (Some(name), None) => MissionId::from_name(name).map_err(CliError::usage),
        (None, None) => Err(CliError::usage(
            "--mission NAME or --mission-file FILE is required (see `arlequin missions`)",
        )),
    }
}

/// The control software as given on the command line (`eval`, `render`).
#[derive(Debug, Clone, clap::Args)]
pub struct ControlArgs {
    /// The PFSM as an AutoMoDe configuration string, e.g. '--nstates 1 --s0 0 --rwm0 50'.
    #[arg(
        long,
        allow_hyphen_values = true,
        required_unless_present = "network",
        conflicts_with = "network"
    )]
    pub fsm: Option<String>,
    /// An EvoStick network instead: a JSON file with `"weights": [50 numbers]` (as `design
    /// --method evostick --json` prints under `best_weights`), or a text file of 50 numbers.
    #[arg(long)]
    pub network: Option<std::path::PathBuf>,
    /// `--fsm` is an Arlequin string (no behaviour parameters; each state runs the module of its
    /// behaviour id) over the shipped module set, or --modules.
    #[arg(long, requires = "fsm")]
    pub arlequin: bool,
    /// An Arlequin module-set file (implies --arlequin).
    #[arg(long, requires = "fsm")]
    pub modules: Option<std::path::PathBuf>,
}

impl ControlArgs {
    /// The control software the options describe, validated.
    pub fn control_software(&self) -> Result<sim_core::ControlSoftware, CliError> {
        control_software(
            self.fsm.as_deref(),
            self.network.as_deref(),
            self.arlequin,
            self.modules.as_deref(),
        )
    }
}

/// The options of the module-training missions (`modules generate`, `import-neat`, `evidence`).
#[derive(Debug, Clone, clap::Args)]
pub struct TrainingArgs {
    /// Robots of the training missions.
    #[arg(long, default_value_t = DEFAULT_ROBOTS)]
    pub robots: u32,
    /// Run length of the training missions, s [default: 120].
    #[arg(long)]
    pub duration: Option<f64>,
    /// Worker threads (0 = one per core). The results do not depend on it.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

impl TrainingArgs {
    /// The spec of training mission `id` with these robots and duration, checked.
    pub fn mission(&self, id: MissionId) -> Result<MissionSpec, CliError> {
        let duration = self
            .duration
            .unwrap_or_else(|| f64::from(id.default_duration_s()));
        mission_spec(id, self.robots, duration)
    }
}

/// The control software of `--fsm TEXT [--arlequin] [--modules FILE]` (a Chocolate PFSM, or an
/// Arlequin PFSM over a module set: `--modules`, or the shipped one for `--arlequin` alone) or
/// `--network FILE`, validated; shared by `eval` and `render`.
pub fn control_software(
    fsm: Option<&str>,
    network: Option<&std::path::Path>,
    arlequin: bool,
    modules: Option<&std::path::Path>,
) -> Result<sim_core::ControlSoftware, CliError> {
    match (fsm, network) {
        (Some(text), _) => pfsm_control(text, arlequin || modules.is_some(), modules, "--fsm"),
        (None, Some(path)) => Ok(sim_core::ControlSoftware::Network(read_network(path)?)),
        (None, None) => Err(CliError::usage("give --fsm or --network")),
    }
}

/// The PFSM of the AutoMoDe configuration string `text`, validated: a Chocolate PFSM, or an
/// Arlequin PFSM over the module set of `modules` (the shipped set when `None`). Errors are bad
/// input that start with `what` (how the command names the string).
pub fn pfsm_control(
    text: &str,
    arlequin: bool,
    modules: Option<&std::path::Path>,
    what: &str,
) -> Result<sim_core::ControlSoftware, CliError> {
    use sim_core::ControlSoftware;
    use sim_core::controllers::pfsm::{parse_arlequin_config, parse_config};
    let fsm_error =
        |e: sim_core::controllers::pfsm::ConfigError| CliError::usage(format!("{what}: {e}"));
    let control = if arlequin {
        let set = coordinator::modules::shipped::read_or_default(modules)
            .map_err(|e| CliError::usage(e.to_string()))?;
        ControlSoftware::Arlequin {
            fsm: parse_arlequin_config(text).map_err(fsm_error)?,
            modules: Box::new(std::array::from_fn(|k| set.network(k))),
        }
    } else {
        ControlSoftware::Fsm(parse_config(text).map_err(fsm_error)?)
    };
    if let ControlSoftware::Fsm(fsm) | ControlSoftware::Arlequin { fsm, .. } = &control {
        sim_core::controllers::pfsm::config::validate(fsm)
            .map_err(|e| CliError::usage(format!("{what}: {e}")))?;
    }
    Ok(control)
}

/// Reads a network file: JSON with a `weights` array (or `best_weights`), or 50 numbers as text.
pub fn read_network(
    path: &std::path::Path,
) -> Result<sim_core::controllers::neural::Network, CliError> {
    use sim_core::controllers::neural::{Network, parse_network};
    let bad = |e: String| CliError::usage(format!("--network {}: {e}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| bad(e.to_string()))?;
    if text.trim_start().starts_with('{') {
        let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let weights = v
            .get("weights")
            .or_else(|| v.get("best_weights"))
            .ok_or_else(|| bad("no `weights` array".into()))?;
        let weights: Vec<f64> =
            serde_json::from_value(weights.clone()).map_err(|e| bad(e.to_string()))?;
        Network::from_slice(&weights).map_err(|e| bad(e.to_string()))
    } else {
        parse_network(&text).map_err(bad)
    }
}
