//! From a job spec to the optimizer that runs it: the grammar, the decoder and the algorithm of
//! each method.

use super::MethodOptions;
use crate::engine::JobSpec;
use crate::evo::{EvoStick, Genome};
use crate::irace::iterated::IteratedRacing;
use crate::optimizer::Optimizer;
use crate::space::{Configuration, ParamSpace, automode, grammar};
use sim_core::ControlSoftware;
use sim_core::controllers::neural::{Network, print_network};
use sim_core::controllers::pfsm::{parse_arlequin_config, print_arlequin_config, print_config};

/// Decodes an EvoStick genome into its network and the network's canonical text.
pub fn evostick_decoder(genome: &Genome) -> (ControlSoftware, String) {
    let network = Network::new(*genome).expect("the operators keep weights finite and in [-5, 5]");
    let text = print_network(&network);
    (ControlSoftware::Network(network), text)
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
    match &spec.options {
        MethodOptions::Chocolate(options) => {
            let racing = IteratedRacing::new(
                grammar::chocolate(),
                chocolate_decoder,
                options.racing,
                spec.budget,
                spec.seed,
            )?;
            Ok(Box::new(racing))
        }
        MethodOptions::Evostick(options) => Ok(Box::new(EvoStick::new(
            options.evo,
            evostick_decoder,
            spec.budget,
            spec.seed,
        )?)),
        MethodOptions::Arlequin(options) => {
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
        MethodOptions::Modules(_) => Err(
            "method modules is a module generation: it runs on the pipeline, not as one optimizer"
                .to_owned(),
        ),
    }
}
