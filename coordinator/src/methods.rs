//! The design methods: from a job spec to the optimizer that runs it. This is the one place
//! that knows which grammar and which algorithm a method name stands for, so the embedded CLI and
//! the service build identical optimizers from identical specs.

use crate::engine::JobSpec;
use crate::evo::{EvoOptions, EvoStick, Genome};
use crate::irace::iterated::{IteratedRacing, RacingOptions};
use crate::optimizer::Optimizer;
use crate::space::{Configuration, ParamSpace, automode, grammar};
use serde::{Deserialize, Serialize};
use sim_core::ControlSoftware;
use sim_core::controllers::neural::{Network, print_network};
use sim_core::controllers::pfsm::{parse_arlequin_config, print_arlequin_config, print_config};

/// The method names, in the order the CLI lists them.
pub const METHODS: &[&str] = &["chocolate", "evostick", "arlequin"];

/// Method options stored in [`JobSpec::options`] for EvoStick.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct EvoJobOptions {
    /// Evolution settings.
    pub evo: EvoOptions,
}

/// Decodes an EvoStick genome into its network and the network's canonical text.
pub fn evostick_decoder(genome: &Genome) -> (ControlSoftware, String) {
    let network = Network::new(*genome).expect("the operators keep weights finite and in [-5, 5]");
    let text = print_network(&network);
    (ControlSoftware::Network(network), text)
}

/// Method options stored in [`JobSpec::options`] for Arlequin: the racing settings and the six
/// modules' weights (part of the job's identity).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArlequinJobOptions {
    /// Iterated racing settings.
    pub racing: RacingOptions,
    /// The 50 weights of each module, by behaviour id.
    pub modules: Vec<Vec<f64>>,
}

/// Method options stored in [`JobSpec::options`] for the racing methods.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct RacingJobOptions {
    /// Iterated racing settings.
    pub racing: RacingOptions,
}

/// Decodes a configuration of the Chocolate grammar into a PFSM and its canonical string.
pub fn chocolate_decoder(
    space: &ParamSpace,
    config: &Configuration,
) -> Result<(ControlSoftware, String), String> {
    let fsm = automode::to_fsm(space, config).map_err(|e| e.to_string())?;
    let text = print_config(&fsm);
    Ok((ControlSoftware::Fsm(fsm), text))
}

/// What a design asks for, as the CLI and the service receive it.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignRequest {
    /// Method name (see [`METHODS`]).
    pub method: String,
    /// The mission.
    pub mission: sim_core::MissionSpec,
    /// Budget in runs.
    pub budget: u64,
    /// Seed of the design.
    pub seed: u64,
    /// Racing methods: non-elitist racing.
    pub non_elitist: bool,
    /// Racing methods: the statistical test (`f-test`, `t-test`, `t-test-bonferroni`,
    /// `t-test-holm`).
    pub test: String,
    /// Arlequin: the 50 weights of each of the six modules.
    pub modules: Option<Vec<Vec<f64>>>,
}

/// Names of the racing tests, as accepted by [`test_kind`].
pub const TESTS: &[&str] = &["f-test", "t-test", "t-test-bonferroni", "t-test-holm"];

/// The racing test named `name`.
pub fn test_kind(name: &str) -> Result<crate::irace::iterated::TestKind, String> {
    use crate::irace::iterated::TestKind;
    Ok(match name {
        "f-test" => TestKind::FTest,
        "t-test" => TestKind::TTest,
        "t-test-bonferroni" => TestKind::TTestBonferroni,
        "t-test-holm" => TestKind::TTestHolm,
        t => return Err(format!("test `{t}`: allowed {}", TESTS.join(", "))),
    })
}

/// The job spec of a design request, with the design model: the one construction shared by
/// `arlequin design` and the service, so that equal requests give equal specs (and results).
/// The error names the field (`method`, `test`, `modules`) and what is allowed.
pub fn job_spec(request: &DesignRequest) -> Result<JobSpec, String> {
    if !METHODS.contains(&request.method.as_str()) {
        return Err(format!(
            "method: unknown method `{}`; allowed: {}",
            request.method,
            METHODS.join(", ")
        ));
    }
    let racing = RacingOptions {
        elitist: !request.non_elitist,
        test: test_kind(&request.test).map_err(|e| format!("test: {e}"))?,
        ..RacingOptions::default()
    };
    let options = match (request.method.as_str(), &request.modules) {
        ("arlequin", None) => {
            return Err("modules: method arlequin needs a module set (six modules)".to_owned());
        }
        ("arlequin", Some(modules)) => serde_json::to_value(ArlequinJobOptions {
            racing,
            modules: modules.clone(),
        }),
        (method, Some(_)) => {
            return Err(format!(
                "modules: only method arlequin takes modules, not {method}"
            ));
        }
        ("evostick", None) => serde_json::to_value(EvoJobOptions::default()),
        (_, None) => serde_json::to_value(RacingJobOptions { racing }),
    }
    .map_err(|e| format!("options: {e}"))?;
    Ok(JobSpec {
        method: request.method.clone(),
        mission: request.mission,
        model: sim_core::ModelParams::DESIGN,
        budget: request.budget,
        seed: request.seed,
        options,
    })
}

/// The optimizer of a method, boxed so that the engine drives every method the same way.
pub type BoxedOptimizer = Box<dyn Optimizer + Send>;

/// Builds the optimizer of `spec`; the error says what is wrong and what is allowed.
pub fn optimizer(spec: &JobSpec) -> Result<BoxedOptimizer, String> {
    match spec.method.as_str() {
        "chocolate" => {
            let options: RacingJobOptions = serde_json::from_value(spec.options.clone())
                .map_err(|e| format!("invalid options for method chocolate: {e}"))?;
            let racing = IteratedRacing::new(
                grammar::chocolate(),
                chocolate_decoder,
                options.racing,
                spec.budget,
                spec.seed,
            )?;
            Ok(Box::new(racing))
        }
        "evostick" => {
            let options: EvoJobOptions = serde_json::from_value(spec.options.clone())
                .map_err(|e| format!("invalid options for method evostick: {e}"))?;
            Ok(Box::new(EvoStick::new(
                options.evo,
                evostick_decoder,
                spec.budget,
                spec.seed,
            )?))
        }
        "arlequin" => {
            let options: ArlequinJobOptions = serde_json::from_value(spec.options.clone())
                .map_err(|e| format!("invalid options for method arlequin: {e}"))?;
            let nets: Vec<Network> = options
                .modules
                .iter()
                .map(|w| Network::from_slice(w).map_err(|e| format!("invalid module: {e}")))
                .collect::<Result<_, _>>()?;
            let modules: Box<[Network; 6]> =
                Box::new(nets.try_into().map_err(|v: Vec<Network>| {
                    format!("{} modules given; Arlequin needs 6", v.len())
                })?);
            let decode = move |space: &ParamSpace, config: &Configuration| {
                let text = automode::to_automode_string(space, config);
                let fsm = parse_arlequin_config(&text).map_err(|e| e.to_string())?;
                let text = print_arlequin_config(&fsm);
                Ok((
                    ControlSoftware::Arlequin {
                        fsm,
                        modules: modules.clone(),
                    },
                    text,
                ))
            };
            let racing = IteratedRacing::new(
                grammar::arlequin(),
                decode,
                options.racing,
                spec.budget,
                spec.seed,
            )?;
            Ok(Box::new(racing))
        }
        other => Err(format!(
            "unknown method `{other}`; allowed: {}",
            METHODS.join(", ")
        )),
    }
}
