//! The Arlequin module-set file: the six neural behaviour modules (one EvoStick perceptron per
//! Chocolate behaviour, in behaviour-id order) with the provenance of their design, as a versioned
//! JSON document, and the export/import of single modules as NEAT 1.2 genome files named like the
//! reference `gen/` files.
//!
//! ```json
//! { "format": "arlequin-modules", "version": 1,
//!   "modules": [ { "behaviour": "exploration", "weights": [50 numbers],
//!                  "provenance": { "seed": 1, "budget_per_design": 200000, "designs": 2,
//!                                  "reevaluations": 20, "design_scores": [3010.5, 2987.0],
//!                                  "reevaluation_mean": 2995.25, "mission": "exploration" } },
//!                ... stop, phototaxis, anti-phototaxis, attraction, repulsion ] }
//! ```
//! Unknown fields are refused at every level; a `version` other than 1 is refused before the
//! rest of the document is read. Weights are in the order of [`Network`]: `weights[o * 25 + i]`
//! links input `i` to output `o`.

use serde::{Deserialize, Serialize};
use sim_core::MissionId;
use sim_core::controllers::neural::{NeatError, Network, NetworkError};
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use std::path::Path;

mod neat;

/// The value of the `format` field.
pub const FORMAT: &str = "arlequin-modules";
/// The only `version` this build reads and writes.
pub const VERSION: u64 = 1;
/// Number of modules in a set: one per behaviour.
pub const N_MODULES: usize = BEHAVIOUR_NAMES.len();
/// The NEAT genome file name of each behaviour, by id, as in the reference `gen/` directory.
pub const NEAT_FILE_NAMES: [&str; N_MODULES] = [
    "exploration",
    "stop",
    "phototaxis",
    "antiphototaxis",
    "attraction",
    "repulsion",
];

/// A complete module set: the document of the module-set file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModuleSet {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u64,
    /// The six modules, module `k` holding behaviour `k` (see [`BEHAVIOUR_NAMES`]).
    pub modules: Vec<Module>,
}

/// One behaviour module.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Module {
    /// The behaviour's name: `exploration`, `stop`, `phototaxis`, `anti-phototaxis`,
    /// `attraction` or `repulsion`.
    pub behaviour: String,
    /// The 50 network weights, finite and in [-5, 5], in [`Network`] order.
    pub weights: Vec<f64>,
    /// How the module was designed.
    pub provenance: Provenance,
}

/// How a module was designed: independent EvoStick designs, the best re-evaluated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Provenance {
    /// The master seed of the designs.
    pub seed: u64,
    /// Simulation runs spent by each design.
    pub budget_per_design: u64,
    /// Number of independent designs.
    pub designs: u32,
    /// Runs used to re-evaluate the chosen design.
    pub reevaluations: u32,
    /// The final score of each design (`designs` finite numbers).
    pub design_scores: Vec<f64>,
    /// The mean score of the chosen design over its re-evaluations (finite).
    pub reevaluation_mean: f64,
    /// The mission (objective) the module was designed on, by its command-line name.
    pub mission: String,
    /// The simulation model version the designs ran on. Absent in sets written before model
    /// version 2, whose modules are of model 1.
    #[serde(default = "crate::modules::pipeline::model_version_before_the_field")]
    pub model_version: u32,
}

/// Why a module set cannot be read, written, exported or imported. Every message names the file
/// (or `<json>` for [`ModuleSet::from_json`]), the field and what is allowed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ModuleError {
    /// The file cannot be read or written.
    #[error("{file}: {source}")]
    Io {
        /// The file.
        file: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The text is not JSON, or does not have the fields and types of a module set (serde's
    /// message names the field, the allowed fields or type, and the line and column).
    #[error("{file}: not a valid {FORMAT} document: {source}")]
    Json {
        /// The file.
        file: String,
        /// The JSON error.
        source: serde_json::Error,
    },
    /// A `version` other than [`VERSION`].
    #[error(
        "{file}: field `version`: version {found} is not supported; this build reads version {VERSION} only"
    )]
    Version {
        /// The file.
        file: String,
        /// The version found, as JSON text.
        found: String,
    },
    /// A field with a value that is not allowed.
    #[error("{file}: field `{field}`: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// The field's path, such as `modules[2].weights[17]`.
        field: String,
        /// The value found and what is allowed.
        message: String,
    },
    /// A NEAT genome file that is not a 25-input/2-output perceptron.
    #[error("{file}: {source}")]
    Neat {
        /// The file.
        file: String,
        /// What is wrong, with its line.
        source: NeatError,
    },
}

pub(crate) fn invalid(
    file: &str,
    field: impl Into<String>,
    message: impl Into<String>,
) -> ModuleError {
    ModuleError::Invalid {
        file: file.to_owned(),
        field: field.into(),
        message: message.into(),
    }
}

/// The file's name (for errors) and its text.
pub(crate) fn read_text(path: &Path) -> Result<(String, String), ModuleError> {
    let file = path.display().to_string();
    match std::fs::read_to_string(path) {
        Ok(text) => Ok((file, text)),
        Err(source) => Err(ModuleError::Io { file, source }),
    }
}

pub(crate) fn behaviour_list() -> String {
    BEHAVIOUR_NAMES.join(", ")
}

impl Module {
    /// The module of behaviour `behaviour_id` (0..6) running `network`.
    ///
    /// # Panics
    /// If `behaviour_id >= 6`.
    pub fn new(behaviour_id: usize, network: &Network, provenance: Provenance) -> Module {
        Module {
            behaviour: BEHAVIOUR_NAMES[behaviour_id].to_owned(),
            weights: network.weights().to_vec(),
            provenance,
        }
    }
}

impl ModuleSet {
    /// The set of `modules` (module `k` holding behaviour `k`), validated as by
    /// [`ModuleSet::validate`]; `origin` names the source in errors.
    pub fn new(modules: Vec<Module>, origin: &str) -> Result<ModuleSet, ModuleError> {
        let set = ModuleSet {
            format: FORMAT.to_owned(),
            version: VERSION,
            modules,
        };
        set.validate(origin)?;
        Ok(set)
    }

    /// Reads and validates the module-set file at `path`.
    pub fn read(path: impl AsRef<Path>) -> Result<ModuleSet, ModuleError> {
        let (file, text) = read_text(path.as_ref())?;
        ModuleSet::parse(&text, &file)
    }

    /// Validates the set and writes it to `path` (pretty JSON, exact round-trip floats).
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), ModuleError> {
        let path = path.as_ref();
        let file = path.display().to_string();
        self.validate(&file)?;
        std::fs::write(path, self.to_json() + "\n")
            .map_err(|source| ModuleError::Io { file, source })
    }

    /// Reads and validates a module-set document; errors name the file `<json>`.
    pub fn from_json(text: &str) -> Result<ModuleSet, ModuleError> {
        ModuleSet::parse(text, "<json>")
    }

    /// The document as pretty JSON. It does not validate: [`ModuleSet::write`] does.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a module set always serializes")
    }

    fn parse(text: &str, file: &str) -> Result<ModuleSet, ModuleError> {
        let json = |source| ModuleError::Json {
            file: file.to_owned(),
            source,
        };
        // Format and version first, so that a newer document is refused by its version and not by
        // the fields it added.
        let value: serde_json::Value = serde_json::from_str(text).map_err(json)?;
        let Some(object) = value.as_object() else {
            return Err(invalid(file, "(document)", "must be a JSON object"));
        };
        match object.get("format") {
            Some(serde_json::Value::String(f)) if f == FORMAT => {}
            other => {
                let found = other.map_or("nothing".to_owned(), |v| v.to_string());
                return Err(invalid(
                    file,
                    "format",
                    format!("must be \"{FORMAT}\", found {found}"),
                ));
            }
        }
        match object.get("version") {
            Some(v) if v.as_u64() == Some(VERSION) => {}
            Some(v) if v.is_number() => {
                return Err(ModuleError::Version {
                    file: file.to_owned(),
                    found: v.to_string(),
                });
            }
            other => {
                let found = other.map_or("nothing".to_owned(), |v| v.to_string());
                let message = format!("must be the integer {VERSION}, found {found}");
                return Err(invalid(file, "version", message));
            }
        }
        let set: ModuleSet = serde_json::from_str(text).map_err(json)?;
        set.validate(file)?;
        Ok(set)
    }

    /// The distinct simulation model versions its modules were trained under, ascending.
    pub fn model_versions(&self) -> Vec<u32> {
        let mut v: Vec<u32> = self
            .modules
            .iter()
            .map(|m| m.provenance.model_version)
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Checks the set: format and version; exactly six modules, module `k` holding behaviour `k`;
    /// 50 finite weights in [-5, 5] per module; `design_scores` holding `designs` finite numbers;
    /// a finite `reevaluation_mean`; a known `mission`. `file` names the source in errors.
    pub fn validate(&self, file: &str) -> Result<(), ModuleError> {
        if self.format != FORMAT {
            let message = format!("must be \"{FORMAT}\", found \"{}\"", self.format);
            return Err(invalid(file, "format", message));
        }
        if self.version != VERSION {
            return Err(ModuleError::Version {
                file: file.to_owned(),
                found: self.version.to_string(),
            });
        }
        if self.modules.len() != N_MODULES {
            let message = format!(
                "must hold exactly {N_MODULES} modules, one per behaviour in id order ({}), found {}",
                behaviour_list(),
                self.modules.len()
            );
            return Err(invalid(file, "modules", message));
        }
        for (k, module) in self.modules.iter().enumerate() {
            module.validate_as(k, k, file)?;
        }
        Ok(())
    }

    /// The network of behaviour `behaviour_id` (0 exploration ... 5 repulsion).
    ///
    /// # Panics
    /// If `behaviour_id >= 6`, or if the set no longer passes [`ModuleSet::validate`] (a set from
    /// [`ModuleSet::read`], [`ModuleSet::from_json`], [`ModuleSet::new`] or
    /// [`ModuleSet::import_neat`] always does, unless its fields were changed since).
    pub fn network(&self, behaviour_id: usize) -> Network {
        assert!(behaviour_id < N_MODULES, "no behaviour {behaviour_id}");
        Network::from_slice(&self.modules[behaviour_id].weights)
            .unwrap_or_else(|e| panic!("module {behaviour_id} is not a valid network: {e}"))
    }
}

impl Module {
    /// Checks the module found at `modules[index]` of a document, which must hold behaviour
    /// `behaviour_id` (see [`ModuleSet::validate`]).
    pub(crate) fn validate_as(
        &self,
        behaviour_id: usize,
        index: usize,
        file: &str,
    ) -> Result<(), ModuleError> {
        let field = |name: &str| format!("modules[{index}].{name}");
        let expected = BEHAVIOUR_NAMES[behaviour_id];
        if self.behaviour != expected {
            let found = &self.behaviour;
            let message = match BEHAVIOUR_NAMES.iter().position(|b| b == found) {
                Some(id) => format!(
                    "found \"{found}\" (behaviour {id}) where \"{expected}\" was expected; modules must list each behaviour once, in id order: {}",
                    behaviour_list()
                ),
                None => format!(
                    "unknown behaviour \"{found}\"; allowed, in this order: {}",
                    behaviour_list()
                ),
            };
            return Err(invalid(file, field("behaviour"), message));
        }
        if let Err(e) = Network::from_slice(&self.weights) {
            let name = match e {
                NetworkError::NonFinite { index, .. } | NetworkError::OutOfRange { index, .. } => {
                    format!("weights[{index}]")
                }
                _ => "weights".to_owned(),
            };
            let message = format!("{e}; a module has 50 finite weights in [-5, 5]");
            return Err(invalid(file, field(&name), message));
        }
        let p = &self.provenance;
        let field = |name: &str| format!("modules[{index}].provenance.{name}");
        if p.design_scores.len() != p.designs as usize {
            let message = format!(
                "holds {} scores but `designs` is {}; it must hold one score per design",
                p.design_scores.len(),
                p.designs
            );
            return Err(invalid(file, field("design_scores"), message));
        }
        if let Some(i) = p.design_scores.iter().position(|s| !s.is_finite()) {
            let message = format!(
                "{} is not allowed; scores must be finite",
                p.design_scores[i]
            );
            return Err(invalid(
                file,
                field(&format!("design_scores[{i}]")),
                message,
            ));
        }
        if !p.reevaluation_mean.is_finite() {
            let message = format!("{} is not allowed; it must be finite", p.reevaluation_mean);
            return Err(invalid(file, field("reevaluation_mean"), message));
        }
        MissionId::from_name(&p.mission).map_err(|e| invalid(file, field("mission"), e))?;
        Ok(())
    }
}
