//! The design methods: from a job spec to the optimizer that runs it. This is the one place
//! that knows which grammar and which algorithm a method name stands for, so the embedded CLI and
//! the service build identical optimizers from identical specs.

use crate::engine::JobSpec;
use crate::irace::iterated::{IteratedRacing, RacingOptions};
use crate::space::{Configuration, ParamSpace, automode, grammar};
use serde::{Deserialize, Serialize};
use sim_core::ControlSoftware;
use sim_core::controllers::pfsm::print_config;

/// The method names, in the order the CLI lists them.
pub const METHODS: &[&str] = &["chocolate"];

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

/// Builds the optimizer of `spec`; the error says what is wrong and what is allowed.
pub fn optimizer(spec: &JobSpec) -> Result<IteratedRacing, String> {
    match spec.method.as_str() {
        "chocolate" => {
            let options: RacingJobOptions = serde_json::from_value(spec.options.clone())
                .map_err(|e| format!("invalid options for method chocolate: {e}"))?;
            IteratedRacing::new(
                grammar::chocolate(),
                chocolate_decoder,
                options.racing,
                spec.budget,
                spec.seed,
            )
        }
        "evostick" | "arlequin" => Err(format!(
            "method `{}` is not available yet; allowed: {}",
            spec.method,
            METHODS.join(", ")
        )),
        other => Err(format!(
            "unknown method `{other}`; allowed: {}",
            METHODS.join(", ")
        )),
    }
}
