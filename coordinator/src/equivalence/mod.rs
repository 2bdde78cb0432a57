//! The model-equivalence check: whether a numerically different simulation model is statistically
//! the same model as the one it replaces. A *sample* runs a fixed set of random control software
//! (Chocolate PFSMs drawn from the Chocolate grammar and EvoStick perceptrons with weights drawn
//! from U(-5, 5)) on each mission over many seeds, and keeps every score; [`compare`] tests two
//! samples of the same control software made by two builds.
//!
//! The control software depends only on `controllers_seed`; the run seeds only on `runs_seed`.
//! Two samples to compare must share the first and differ in the second: the test assumes two
//! independent samples per cell, and two models that agree to the bit would otherwise give
//! differences of exactly zero, which no chance process gives.

pub mod compare;

use crate::seeds::{self, Purpose};
use crate::space::{automode, grammar};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::parse_config;
use sim_core::missions::{MissionId, MissionSpec};
use sim_core::{ControlSoftware, EvalKey, ModelParams, evaluate};

pub use compare::{CellCheck, Comparison, compare};

/// The value of a sample file's `format` field.
pub const FORMAT: &str = "arlequin-model-sample";
/// The only `version` this build reads and writes.
pub const VERSION: u32 = 1;

/// What a sample runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SampleSpec {
    /// Random Chocolate PFSMs.
    pub pfsms: u32,
    /// Random EvoStick perceptrons.
    pub networks: u32,
    /// Runs per control software and mission.
    pub seeds: u32,
    /// Missions, by name, at their default robots and duration unless overridden.
    pub missions: Vec<String>,
    /// Run length, s (`None`: each mission's default).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<u32>,
    /// Seed of the control software.
    pub controllers_seed: u64,
    /// Seed of the runs.
    pub runs_seed: u64,
}

/// The scores of one control software on one mission.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Index in [`Sample::controllers`].
    pub controller: u32,
    /// Mission name.
    pub mission: String,
    /// One score per run seed, in seed order.
    pub scores: Vec<f64>,
}

/// A sample file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// The simulation model version of the build that made it.
    pub model_version: u32,
    /// The build's package version.
    pub build: String,
    /// What was run.
    pub spec: SampleSpec,
    /// The control software: AutoMoDe configuration strings of PFSMs, then canonical texts of
    /// networks.
    pub controllers: Vec<String>,
    /// Every (control software, mission) cell: control software first, then mission.
    pub cells: Vec<Cell>,
}

/// The mission specs of `spec`, checked.
pub fn missions(spec: &SampleSpec) -> Result<Vec<MissionSpec>, String> {
    if spec.missions.is_empty() {
        return Err("no mission: give at least one".to_owned());
    }
    spec.missions
        .iter()
        .map(|name| {
            let id = MissionId::from_name(name)?;
            let mut m = MissionSpec::new(id);
            if let Some(s) = spec.duration_s {
                m.ticks = s * sim_core::params::TICKS_PER_SECOND;
            }
            m.validate().map_err(|e| format!("mission {name}: {e}"))?;
            Ok(m)
        })
        .collect()
}

/// The control software of `spec`: `pfsms` PFSMs, then `networks` networks, each drawn from
/// its own generator (so adding networks does not change the PFSMs).
pub fn controllers(spec: &SampleSpec) -> Result<Vec<ControlSoftware>, String> {
    let space = grammar::chocolate();
    let mut out = Vec::new();
    for i in 0..u64::from(spec.pfsms) {
        let mut rng = seeds::equivalence_rng(spec.controllers_seed, i);
        let mut src = || rng.uniform();
        let config = crate::irace::model::sample_allowed(&space, None, &mut src)?;
        let fsm = automode::to_fsm(&space, &config).map_err(|e| e.to_string())?;
        out.push(ControlSoftware::Fsm(fsm));
    }
    for i in 0..u64::from(spec.networks) {
        let mut rng = seeds::equivalence_rng(spec.controllers_seed, (1 << 32) + i);
        let w: [f64; 50] = std::array::from_fn(|_| rng.uniform_range(-5.0, 5.0));
        out.push(ControlSoftware::Network(
            Network::new(w).map_err(|e| e.to_string())?,
        ));
    }
    Ok(out)
}

/// The text that names a control software in a sample file.
fn text_of(control: &ControlSoftware) -> String {
    match control {
        ControlSoftware::Fsm(f) => f.to_string(),
        ControlSoftware::Network(n) => sim_core::controllers::neural::print_network(n),
        ControlSoftware::Arlequin { fsm, .. } => fsm.to_string(),
    }
}

/// Checks that a sample file's control software is what its spec draws (a file edited by hand,
/// or made by a build that draws them differently, cannot be compared).
pub fn check_controllers(sample: &Sample) -> Result<(), String> {
    let expected: Vec<String> = controllers(&sample.spec)?.iter().map(text_of).collect();
    if expected != sample.controllers {
        return Err(
            "its control software is not the one its spec draws (controllers_seed, pfsms, \
             networks)"
                .to_owned(),
        );
    }
    // A PFSM text must parse back, so that a reader can run it.
    for t in &sample.controllers[..sample.spec.pfsms as usize] {
        parse_config(t).map_err(|e| format!("PFSM `{t}`: {e}"))?;
    }
    Ok(())
}

/// Seed `i` of cell `cell` (control software first, then mission). Every cell has its own seeds:
/// with seeds shared across cells, the runs of one seed would share their initial placement, and
/// the cells' differences would be correlated, which the test of [`compare`] does not allow.
fn run_seed(runs_seed: u64, cell: usize, i: u64) -> u64 {
    seeds::run_seed(Purpose::Equivalence, runs_seed, ((cell as u64) << 32) | i)
}

/// Runs the sample on `pool`; `tick` is called once per run done.
pub fn run(
    spec: &SampleSpec,
    pool: &rayon::ThreadPool,
    tick: &(dyn Fn() + Sync),
) -> Result<Sample, String> {
    if spec.seeds < 2 {
        return Err(format!(
            "seeds = {}: at least 2 runs per cell are needed for a standard deviation",
            spec.seeds
        ));
    }
    let missions = missions(spec)?;
    let controls = controllers(spec)?;
    let mut jobs = Vec::new();
    for (c, control) in controls.iter().enumerate() {
        for (m, mission) in missions.iter().enumerate() {
            for i in 0..u64::from(spec.seeds) {
                jobs.push((
                    c,
                    m,
                    EvalKey {
                        control: control.clone(),
                        mission: *mission,
                        model: ModelParams::DESIGN,
                        seed: run_seed(spec.runs_seed, c * missions.len() + m, i),
                    },
                ));
            }
        }
    }
    let scores: Vec<f64> = pool.install(|| {
        jobs.par_iter()
            .map(|(_, _, key)| {
                let e = evaluate(key).map_err(|e| e.to_string());
                tick();
                e.map(|e| e.score)
            })
            .collect::<Result<_, String>>()
    })?;
    let per_cell = spec.seeds as usize;
    let cells = jobs
        .chunks(per_cell)
        .zip(scores.chunks(per_cell))
        .map(|(j, s)| Cell {
            controller: j[0].0 as u32,
            mission: spec.missions[j[0].1].clone(),
            scores: s.to_vec(),
        })
        .collect();
    Ok(Sample {
        format: FORMAT.to_owned(),
        version: VERSION,
        model_version: sim_core::MODEL_VERSION,
        build: env!("CARGO_PKG_VERSION").to_owned(),
        spec: spec.clone(),
        controllers: controls.iter().map(text_of).collect(),
        cells,
    })
}

impl Sample {
    /// Reads and checks a sample file; the error names the file and what is wrong.
    pub fn read(path: &std::path::Path) -> Result<Sample, String> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
        let s: Sample = serde_json::from_str(&text)
            .map_err(|e| format!("{}: not a model sample: {e}", path.display()))?;
        let bad = |what: String| format!("{}: {what}", path.display());
        if s.format != FORMAT || s.version != VERSION {
            return Err(bad(format!(
                "format {} version {} (this build reads {FORMAT} version {VERSION})",
                s.format, s.version
            )));
        }
        let n = (s.spec.pfsms + s.spec.networks) as usize;
        if s.controllers.len() != n || s.cells.len() != n * s.spec.missions.len() {
            return Err(bad(format!(
                "{} control software and {} cells do not match its spec ({n} and {})",
                s.controllers.len(),
                s.cells.len(),
                n * s.spec.missions.len()
            )));
        }
        for (k, cell) in s.cells.iter().enumerate() {
            let (c, m) = (k / s.spec.missions.len(), k % s.spec.missions.len());
            if cell.controller as usize != c
                || cell.mission != s.spec.missions[m]
                || cell.scores.len() != s.spec.seeds as usize
                || cell.scores.iter().any(|x| !x.is_finite())
            {
                return Err(bad(format!(
                    "cell {k} is not control software {c} on {} with {} finite scores",
                    s.spec.missions[m], s.spec.seeds
                )));
            }
        }
        check_controllers(&s).map_err(bad)?;
        Ok(s)
    }
}
