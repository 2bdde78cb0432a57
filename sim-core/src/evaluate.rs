//! The one pure entry point: `evaluate(key)` runs a whole simulation and returns its score.

use crate::controllers::Controller;
use crate::controllers::arlequin::{ArlequinFsm, Modules};
use crate::controllers::neural::{Network, NeuralController};
use crate::controllers::pfsm::{FsmSpec, Pfsm};
use crate::missions::{MissionKind, MissionSpec};
use crate::observe::Observer;
use crate::params::{MODEL_VERSION, ModelParams};
use crate::pseudo_reality::Distorted;
use crate::simulation::{Diagnostics, Simulation};
use serde::{Deserialize, Serialize};

/// The control software of a run, in canonical form. (A network is stored inline: 400 bytes,
/// cloned once per robot at set-up, never on the hot path.)
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum ControlSoftware {
    /// A Chocolate PFSM.
    Fsm(FsmSpec),
    /// An EvoStick perceptron (the same network on every robot).
    Network(Network),
    /// An Arlequin PFSM (behaviour ids select modules) over six neural modules.
    Arlequin {
        /// The state machine; behaviour parameters are unused.
        fsm: FsmSpec,
        /// The modules, by behaviour id.
        modules: Box<Modules>,
    },
}

/// Everything a run depends on. Equal keys give bit-identical evaluations on any machine, thread
/// count or evaluation order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EvalKey {
    /// What runs on every robot.
    pub control: ControlSoftware,
    /// The mission and its options.
    pub mission: MissionSpec,
    /// The simulation model's noise parameters.
    pub model: ModelParams,
    /// The run's seed; every random stream of the run derives from it.
    pub seed: u64,
}

/// The outcome of one run.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Evaluation {
    /// The mission's score (to maximise).
    pub score: f64,
    /// Control steps simulated.
    pub ticks: u32,
    /// Simulation model version that produced it.
    pub model_version: u32,
    /// What was contained during the run.
    pub diagnostics: Diagnostics,
}

/// Why a key cannot be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum EvalError {
    /// The mission options are invalid.
    #[error("invalid mission options: {0}")]
    Mission(String),
    /// The model parameters are invalid.
    #[error("invalid model parameters: {0}")]
    Model(String),
    /// The control software is invalid.
    #[error("invalid control software: {0}")]
    Control(String),
    /// The robots could not be placed.
    #[error("{0}")]
    Placement(String),
}

/// Runs the simulation described by `key` to its end.
pub fn evaluate(key: &EvalKey) -> Result<Evaluation, EvalError> {
    evaluate_with(key, &mut ())
}

/// [`evaluate`] with an observer (see [`crate::observe`]); the one set-up of every run.
pub(crate) fn evaluate_with<O: Observer>(
    key: &EvalKey,
    observer: &mut O,
) -> Result<Evaluation, EvalError> {
    key.mission.validate().map_err(EvalError::Mission)?;
    key.model.validate().map_err(EvalError::Model)?;
    let n = key.mission.robots as usize;
    let mission = MissionKind::new(&key.mission, key.seed).map_err(EvalError::Mission)?;
    let ticks = key.mission.ticks;
    let (score, diagnostics) = match &key.control {
        ControlSoftware::Fsm(spec) => {
            crate::controllers::pfsm::config::validate(spec)
                .map_err(|e| EvalError::Control(e.to_string()))?;
            run(mission, vec![Pfsm::new(spec); n], key, observer)?
        }
        ControlSoftware::Arlequin { fsm, modules } => {
            crate::controllers::pfsm::config::validate(fsm)
                .map_err(|e| EvalError::Control(e.to_string()))?;
            let modules = std::sync::Arc::new((**modules).clone());
            run(
                mission,
                vec![ArlequinFsm::new(fsm, modules); n],
                key,
                observer,
            )?
        }
        ControlSoftware::Network(network) => run(
            mission,
            vec![NeuralController::new(network.clone()); n],
            key,
            observer,
        )?,
    };
    Ok(Evaluation {
        score,
        ticks,
        model_version: MODEL_VERSION,
        diagnostics,
    })
}

/// Runs one simulation of `controllers`, each seen through its robot's pseudo-reality
/// distortion when the model has one.
fn run<C: Controller, O: Observer>(
    mission: MissionKind,
    controllers: Vec<C>,
    key: &EvalKey,
    observer: &mut O,
) -> Result<(f64, Diagnostics), EvalError> {
    let d = key.model.distortion;
    if d.is_none() {
        let sim = Simulation::new(mission, controllers, key.model, key.seed)
            .map_err(EvalError::Placement)?;
        return Ok(run_to_end(sim, key.mission.ticks, observer));
    }
    let wrapped = controllers
        .into_iter()
        .enumerate()
        .map(|(i, c)| Distorted::new(c, &d, key.seed, i as u64))
        .collect();
    let sim =
        Simulation::new(mission, wrapped, key.model, key.seed).map_err(EvalError::Placement)?;
    Ok(run_to_end(sim, key.mission.ticks, observer))
}

/// The steps of a run, each shown to `observer`.
fn run_to_end<C: Controller, O: Observer>(
    mut sim: Simulation<MissionKind, C>,
    ticks: u32,
    observer: &mut O,
) -> (f64, Diagnostics) {
    observer.observe(0, &sim);
    for step in 1..=ticks {
        sim.step();
        observer.observe(step, &sim);
    }
    (sim.score(), sim.diagnostics())
}
