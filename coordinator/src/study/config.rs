//! The experiment configuration file (TOML): its strict parsing, its validation (every error
//! names the key and what is allowed) and the comparison with the copy kept in the output
//! directory.
//!
//! ```toml
//! missions = ["aggregation-xor", "foraging"]
//! methods = ["chocolate", "evostick", "arlequin"]
//! designs = 10            # designs per method and mission
//! budget = 200000         # simulation runs per design
//! assessment_seeds = 20   # fresh seeds per best design, in each model
//! seed = 1
//! robots = 20             # optional (default: 20)
//! duration = 180          # optional, seconds (default: the mission's)
//! modules = "docs/modules-reduced.json"  # optional (default: the shipped set); method arlequin
//! ensemble_members = 10   # optional (default: 0, none): pseudo-reality ensemble members
//! ```

use crate::failure::Failure;
use crate::irace::iterated::TestKind;
use crate::local::mission_spec;
use crate::methods;
use serde::{Deserialize, Serialize};
use sim_core::missions::DEFAULT_ROBOTS;
use sim_core::{MISSIONS, MissionId, MissionSpec};
use std::path::{Path, PathBuf};

/// The configuration as written in the file (unknown keys are refused).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    /// Mission names (see `arlequin missions`).
    pub missions: Vec<String>,
    /// Method names: chocolate, evostick, arlequin.
    pub methods: Vec<String>,
    /// Independent designs per method and mission.
    pub designs: u32,
    /// Simulation budget of each design, in runs.
    pub budget: u64,
    /// Fresh seeds on which each best design is assessed, in each model.
    pub assessment_seeds: u32,
    /// Master seed of the experiment.
    pub seed: u64,
    /// Robots per run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robots: Option<u32>,
    /// Run length in seconds (default: the mission's).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Arlequin's module-set file (default: the shipped set).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modules: Option<PathBuf>,
    /// Members of the pseudo-reality ensemble each best design is also assessed in
    /// ([`super::ensemble`]; 0, the default, for none).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub ensemble_members: u32,
}

fn is_zero(n: &u32) -> bool {
    *n == 0
}

/// One validated mission of the experiment.
#[derive(Debug, Clone, Copy)]
pub struct Mission {
    /// Its name.
    pub name: &'static str,
    /// Its index in the mission registry ([`MISSIONS`]), used to derive the design seeds.
    pub index: usize,
    /// The mission options of every run.
    pub spec: MissionSpec,
}

/// One validated method of the experiment.
#[derive(Debug, Clone, Copy)]
pub struct Method {
    /// The method.
    pub method: methods::Method,
    /// Its name.
    pub name: &'static str,
    /// Its index in [`methods::Method::DESIGN`], used to derive the design seeds.
    pub index: usize,
}

/// A validated configuration.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The configuration as read.
    pub config: Config,
    /// The missions, in configuration order.
    pub missions: Vec<Mission>,
    /// The methods, in configuration order.
    pub methods: Vec<Method>,
    /// The modules' weights, when a method needs them and they could be read.
    pub modules: Option<Vec<Vec<f64>>>,
    /// Why Arlequin's modules could not be read. Only a run of Arlequin's cells needs them, so
    /// a part of the study without them runs before the module set exists
    /// ([`Plan::check_modules`]).
    pub modules_error: Option<String>,
}

impl Plan {
    /// Refuses to run `methods` (indices into [`Plan::methods`]) when one of them is Arlequin
    /// and its modules could not be read (exit 2, naming the `modules` key).
    pub fn check_modules(&self, methods: impl IntoIterator<Item = usize>) -> Result<(), Failure> {
        let arlequin = methods
            .into_iter()
            .any(|m| self.methods[m].method == methods::Method::Arlequin);
        match (&self.modules_error, arlequin) {
            (Some(e), true) => Err(Failure::usage(e.clone())),
            _ => Ok(()),
        }
    }
}

/// Parses the text of a configuration file; unknown keys and wrong types are errors (exit 2).
/// The message names the key (from the line of the error) when there is one.
pub fn parse(text: &str, origin: &str) -> Result<Config, Failure> {
    toml::from_str(text).map_err(|e| {
        let message = e.message().trim_end().replace('\n', " ");
        let place = e.span().map(|span| {
            let start = span.start.min(text.len());
            let line_no = text[..start].matches('\n').count() + 1;
            let line_start = text[..start].rfind('\n').map_or(0, |i| i + 1);
            let line = text[line_start..].lines().next().unwrap_or("");
            (
                line_no,
                line.split_once('=').map(|(k, _)| k.trim().to_owned()),
            )
        });
        Failure::usage(match place {
            Some((line, Some(key))) if !key.is_empty() && !message.contains(&key) => {
                format!("{origin} line {line}: {key}: {message}")
            }
            Some((line, _)) => format!("{origin} line {line}: {message}"),
            None => format!("{origin}: {message}"),
        })
    })
}

/// Reads and validates the configuration file `path`.
pub fn load(path: &Path) -> Result<(Plan, String), Failure> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| Failure::usage(format!("--config {}: {e}", path.display())))?;
    let config = parse(&text, &path.display().to_string())?;
    Ok((validate(config)?, text))
}

fn key_error(key: &str, message: impl std::fmt::Display) -> Failure {
    Failure::usage(format!("{key}: {message}"))
}

/// Checks every key; the error names the key and what is allowed.
pub fn validate(config: Config) -> Result<Plan, Failure> {
    if config.missions.is_empty() {
        return Err(key_error("missions", "must name at least one mission"));
    }
    if config.methods.is_empty() {
        return Err(key_error("methods", "must name at least one method"));
    }
    if config.designs == 0 {
        return Err(key_error("designs", "must be at least 1"));
    }
    if config.assessment_seeds == 0 {
        return Err(key_error("assessment_seeds", "must be at least 1"));
    }
    if config.budget == 0 {
        return Err(key_error("budget", "must be at least 1"));
    }
    if config.ensemble_members > super::ensemble::MAX_MEMBERS {
        return Err(key_error(
            "ensemble_members",
            format!(
                "{} is more than {}",
                config.ensemble_members,
                super::ensemble::MAX_MEMBERS
            ),
        ));
    }
    let robots = config.robots.unwrap_or(DEFAULT_ROBOTS);
    let mut missions = Vec::new();
    for name in &config.missions {
        let index = MISSIONS
            .iter()
            .position(|m| m.name == name)
            .ok_or_else(|| {
                let names: Vec<&str> = MISSIONS.iter().map(|m| m.name).collect();
                key_error(
                    "missions",
                    format!("unknown mission `{name}`; allowed: {}", names.join(", ")),
                )
            })?;
        if missions.iter().any(|m: &Mission| m.index == index) {
            return Err(key_error("missions", format!("`{name}` is listed twice")));
        }
        let id = MissionId::from_name(name).map_err(|e| key_error("missions", e))?;
        let duration = config
            .duration
            .unwrap_or_else(|| f64::from(id.default_duration_s()));
        let spec = mission_spec(id, robots, duration).map_err(|e| {
            key_error(
                "robots/duration",
                e.message.replace("--duration", "duration"),
            )
        })?;
        missions.push(Mission {
            name: MISSIONS[index].name,
            index,
            spec,
        });
    }
    let mut list = Vec::new();
    for name in &config.methods {
        let method =
            methods::Method::design_from_name(name).map_err(|e| key_error("methods", e))?;
        let index = methods::Method::DESIGN
            .iter()
            .position(|m| *m == method)
            .expect("a design method");
        if list.iter().any(|m: &Method| m.index == index) {
            return Err(key_error("methods", format!("`{name}` is listed twice")));
        }
        list.push(Method {
            method,
            name: method.name(),
            index,
        });
    }
    let (modules, modules_error) = if list.iter().any(|m| m.method == methods::Method::Arlequin) {
        // A path is relative to the current directory; none means the shipped set.
        match crate::modules::shipped::weights_or_default(config.modules.as_deref()) {
            Ok(weights) => (Some(weights), None),
            Err(e) => (None, Some(key_error("modules", e).message)),
        }
    } else {
        (None, None)
    };
    let plan = Plan {
        config,
        missions,
        methods: list,
        modules,
        modules_error,
    };
    check_budget(&plan)?;
    Ok(plan)
}

/// The runs of one EvoStick generation: EvoStick's budget must be a multiple of it.
pub fn evostick_generation() -> u64 {
    methods::Method::Evostick.budget_rule().1
}

/// Checks the budget against every method: EvoStick needs whole generations, the racing
/// methods at least irace's minimum for their grammar.
fn check_budget(plan: &Plan) -> Result<(), Failure> {
    let budget = plan.config.budget;
    for method in &plan.methods {
        if method.method == methods::Method::Evostick
            && !budget.is_multiple_of(evostick_generation())
        {
            return Err(key_error(
                "budget",
                format!(
                    "{budget} is not a multiple of {} (one EvoStick generation); method evostick needs whole generations",
                    evostick_generation()
                ),
            ));
        }
        if plan.modules_error.is_some() && method.method == methods::Method::Arlequin {
            // Checked when its modules can be read (Plan::check_modules refuses it until then).
            continue;
        }
        let spec = job_spec(plan, method, &plan.missions[0], 0)?;
        methods::optimizer(&spec)
            .map_err(|e| key_error("budget", format!("method {}: {e}", method.name)))?;
    }
    Ok(())
}

/// The job spec of design `design` of a cell.
pub fn job_spec(
    plan: &Plan,
    method: &Method,
    mission: &Mission,
    design: u32,
) -> Result<crate::engine::JobSpec, Failure> {
    methods::job_spec(&methods::DesignRequest {
        method: method.method,
        mission: mission.spec,
        budget: plan.config.budget,
        seed: crate::seeds::study_design_seed(
            plan.config.seed,
            method.index,
            mission.index,
            design,
        ),
        non_elitist: false,
        test: TestKind::FTest,
        modules: if method.method == methods::Method::Arlequin {
            plan.modules.clone()
        } else {
            None
        },
    })
    .map_err(Failure::usage)
}

/// Refuses a configuration that differs from the one `dir` was started with; the error names
/// the keys that differ.
pub fn check_same(previous_text: &str, config: &Config, dir: &Path) -> Result<(), Failure> {
    let file = dir.join("config.toml");
    let previous = parse(previous_text, &file.display().to_string())?;
    if previous == *config {
        return Ok(());
    }
    let differ = differing_keys(&previous, config)?;
    Err(Failure::usage(format!(
        "{} holds an experiment with a different configuration (keys differing: {}; see {}); use another --out, or the same configuration to resume",
        dir.display(),
        differ.join(", "),
        file.display()
    )))
}

/// The keys whose values differ between two configurations, in alphabetical order.
pub fn differing_keys(a: &Config, b: &Config) -> Result<Vec<String>, Failure> {
    let a = toml::Table::try_from(a).map_err(|e| Failure::run(e.to_string()))?;
    let b = toml::Table::try_from(b).map_err(|e| Failure::run(e.to_string()))?;
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    Ok(keys
        .into_iter()
        .filter(|k| a.get(*k) != b.get(*k))
        .cloned()
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_keys_are_named() {
        let e = parse(
            "missions = [\"foraging\"]\nmethods = [\"chocolate\"]\ndesigns = 1\nbudget = 2000\nassessment_seeds = 1\nseed = 1\ncolour = 3\n",
            "x.toml",
        )
        .unwrap_err();
        assert_eq!(e.code, 2);
        assert!(e.message.contains("colour"), "{}", e.message);
    }
}
