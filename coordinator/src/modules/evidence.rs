//! Whether each module does what its name says: for a behaviour, its training objective over the
//! same fresh seeds for the module, for Chocolate's hand-coded behaviour with typical parameters
//! (exploration tau 50, attraction and repulsion alpha 3) as a one-state PFSM, and for random
//! networks (one per seed, weights uniform in [-5, 5]). `arlequin modules evidence` prints it.

use super::parts::ModuleParts;
use super::pipeline::TRAINING_MISSIONS;
use crate::seeds::{self, Purpose};
use crate::stats::Summary;
use rayon::prelude::*;
use serde::Serialize;
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::parse_config;
use sim_core::controllers::pfsm::spec::BEHAVIOUR_NAMES;
use sim_core::{ControlSoftware, EvalKey, MissionSpec, ModelParams, evaluate};

/// Chocolate's behaviour `k` as a one-state PFSM, with typical parameters.
pub const CHOCOLATE: [&str; 6] = [
    "--nstates 1 --s0 0 --rwm0 50",
    "--nstates 1 --s0 1",
    "--nstates 1 --s0 2",
    "--nstates 1 --s0 3",
    "--nstates 1 --s0 4 --att0 3",
    "--nstates 1 --s0 5 --rep0 3",
];

/// One behaviour's evidence.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EvidenceRow {
    /// The behaviour.
    pub behaviour: &'static str,
    /// Its training mission (the objective).
    pub mission: &'static str,
    /// The module's objective over the seeds.
    pub module: Summary,
    /// Chocolate's behaviour's.
    pub chocolate: Summary,
    /// Random networks'.
    pub random: Summary,
}

/// The (behaviour id, module) of every whole module of a parts file, in behaviour order.
pub fn modules_of_parts(parts: &ModuleParts) -> Vec<(usize, Network)> {
    parts
        .modules
        .iter()
        .map(|m| {
            let id = BEHAVIOUR_NAMES
                .iter()
                .position(|b| *b == m.behaviour)
                .expect("validated parts hold known behaviours");
            (
                id,
                Network::from_slice(&m.weights).expect("validated weights"),
            )
        })
        .collect()
}

/// The evidence row of behaviour `behaviour` for `network`, on `mission` (its training mission
/// with the robots and duration wanted), over `n_seeds` seeds derived from `seed`, on `pool`.
pub fn evidence_row(
    behaviour: usize,
    network: Network,
    mission: MissionSpec,
    n_seeds: u32,
    seed: u64,
    pool: &rayon::ThreadPool,
) -> Result<EvidenceRow, String> {
    assert_eq!(
        mission.id, TRAINING_MISSIONS[behaviour],
        "the behaviour's mission"
    );
    let seeds: Vec<u64> = (0..n_seeds)
        .map(|i| seeds::run_seed(Purpose::Evidence, seed, u64::from(i)))
        .collect();
    let chocolate =
        ControlSoftware::Fsm(parse_config(CHOCOLATE[behaviour]).expect("valid built-in PFSM"));
    let module = ControlSoftware::Network(network);
    let random = |i: usize| {
        let mut rng = seeds::evidence_network_rng(seed, behaviour, i);
        let w: [f64; 50] = std::array::from_fn(|_| rng.uniform_range(-5.0, 5.0));
        ControlSoftware::Network(Network::new(w).expect("weights in range"))
    };
    let score = |control: ControlSoftware, seed: u64| {
        evaluate(&EvalKey {
            control,
            mission,
            model: ModelParams::DESIGN,
            seed,
        })
        .map(|e| e.score)
        .map_err(|e| e.to_string())
    };
    let run = |make: &(dyn Fn(usize) -> ControlSoftware + Sync)| -> Result<Summary, String> {
        let scores: Vec<f64> = pool.install(|| {
            seeds
                .par_iter()
                .enumerate()
                .map(|(i, &s)| score(make(i), s))
                .collect::<Result<_, String>>()
        })?;
        Summary::of(&scores).ok_or_else(|| "no seed".to_owned())
    };
    Ok(EvidenceRow {
        behaviour: BEHAVIOUR_NAMES[behaviour],
        mission: mission.id.name(),
        module: run(&|_| module.clone())?,
        chocolate: run(&|_| chocolate.clone())?,
        random: run(&random)?,
    })
}
