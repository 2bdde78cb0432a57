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
