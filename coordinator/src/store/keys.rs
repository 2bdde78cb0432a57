//! Byte layouts of the sled keys: the canonical evaluation key and the big-endian id keys.
//!
//! # The evaluation key
//!
//! An evaluation is stored under a key that identifies it exactly and globally. The key is UTF-8 text, one `name=value` field after another, separated by single
//! spaces, in this fixed order:
//!
//! ```text
//! arlequin-eval/1 model-version=1 mission=foraging robots=5 ticks=50 arena-scale=1
//! wheel-noise-sd=0.05 proximity-noise=0.05 light-noise=0.05 ground-noise=0.05
//! rab-loss-probability=0.85 rab-range-m=0.7 seed=42 control=fsm --nstates 1 --s0 0 --rwm0 50
//! ```
//!
//! (shown wrapped; the key is one line). `arlequin-eval/1` names this layout; `model-version` is
//! [`sim_core::MODEL_VERSION`]; reals print in Rust's shortest round-trip form, which is exact and
//! injective (`-0` and `0` differ), integers in decimal. No value before `control=` contains a
//! space, and the control software comes last: `fsm ` followed by its canonical AutoMoDe
//! configuration string ([`print_config`]), which reads back to the same PFSM. So two keys are
//! equal exactly when the evaluations they name are equal, and the model version is a prefix:
//! `arlequin-eval/1 model-version=1 ` selects every evaluation of model version 1.
//!
//! The fields are read by exhaustive destructuring, so a new field in `MissionSpec`,
//! `ModelParams` or `EvalKey` is a compile error here rather than a silent collision of keys
//! that differ only in it. Only valid keys are encoded: the mission, the model and the control
//! software are validated first, because the canonical string of an invalid PFSM (a transition
//! to its own state) could equal that of a valid one.

use sim_core::controllers::pfsm::{config, print_config};
use sim_core::{ControlSoftware, EvalKey, MODEL_VERSION, MissionSpec, ModelParams};
use std::fmt::Write as _;

/// Name and version of the evaluation key layout, the first field of every key.
pub const EVAL_KEY_LAYOUT: &str = "arlequin-eval/1";

/// The canonical sled key of one evaluation (see the module documentation).
#[derive(Debug, Clone, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct StoredKey(String);

impl StoredKey {
    /// Encodes `key` for the current model version; the error says why the key is invalid.
    pub fn new(key: &EvalKey) -> Result<StoredKey, String> {
        let EvalKey {
            control,
            mission,
            model,
            seed,
        } = key;
        mission.validate()?;
        model.validate()?;
        let MissionSpec {
            id,
            robots,
            ticks,
            arena_scale,
        } = mission;
        let ModelParams {
            wheel_noise_sd,
            proximity_noise,
            light_noise,
            ground_noise,
            rab_loss_probability,
            rab_range_m,
            distortion,
        } = model;
        let mut s = String::with_capacity(256);
        // Writing to a String cannot fail.
        let _ = write!(
            s,
            "{EVAL_KEY_LAYOUT} model-version={MODEL_VERSION} mission={} robots={robots} \
             ticks={ticks} arena-scale={arena_scale} wheel-noise-sd={wheel_noise_sd} \
             proximity-noise={proximity_noise} light-noise={light_noise} \
             ground-noise={ground_noise} rab-loss-probability={rab_loss_probability} \
             rab-range-m={rab_range_m} seed={seed} control=",
            mission_field(*id)
        );
        if !distortion.is_none() {
            // Only pseudo-reality keys carry it, so design-model keys are unchanged.
            let sim_core::pseudo_reality::Distortion {
                proximity_power,
                range_power,
                wheels_power,
                wheels_max_alpha,
            } = *distortion;
            s.insert_str(
                s.len() - " control=".len(),
                &format!(
                    " distortion={proximity_power},{range_power},{wheels_power},{wheels_max_alpha}"
                ),
            );
        }
        s.push_str(&control_text(control)?);
        Ok(StoredKey(s))
    }

    /// The key as sled stores it.
    pub fn as_bytes(&self) -> &[u8] {
        self.0.as_bytes()
    }

    /// The key as text.
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// The `mission=` value of a key: a built-in mission's name, or `file:` and the SHA-256 of a
/// mission file's canonical text (the text itself travels in job specs and tasks), so two
/// definitions never share a key and built-in missions keep the keys they always had.
fn mission_field(id: sim_core::MissionId) -> String {
    match id {
        sim_core::MissionId::File(f) => format!("file:{}", f.entry().digest),
        other => other.name().to_owned(),
    }
}

/// The keys of one control software, mission and model on any seed: the canonical key with
/// the seed left out, formatted once. `key(seed)` is byte for byte [`StoredKey::new`] of the
/// same key with that seed (tested), at the cost of one concatenation; the engine keeps one per
/// candidate, so a long design formats each candidate's text once instead of once per run.
#[derive(Debug, Clone)]
pub struct KeyTemplate {
    head: String,
    tail: String,
}

impl KeyTemplate {
    /// The template of `key`'s control software, mission and model (its seed is ignored).
    pub fn new(key: &EvalKey) -> Result<KeyTemplate, String> {
        let probe = StoredKey::new(&EvalKey {
            seed: 0,
            ..key.clone()
        })?;
        // Every field before the seed is `name=value` without spaces, so the first " seed=0 "
        // is the seed field.
        let marker = " seed=0 ";
        let at = probe.0.find(marker).expect("every key has a seed field");
        Ok(KeyTemplate {
            head: probe.0[..at + " seed=".len()].to_owned(),
            tail: probe.0[at + " seed=0".len()..].to_owned(),
        })
    }

    /// The stored key of the run on `seed`.
    pub fn key(&self, seed: u64) -> StoredKey {
        let mut s = String::with_capacity(self.head.len() + 20 + self.tail.len());
        s.push_str(&self.head);
        let _ = write!(s, "{seed}");
        s.push_str(&self.tail);
        StoredKey(s)
    }
}

/// The prefix shared by every evaluation key of model version `model_version`.
pub fn model_version_prefix(model_version: u32) -> String {
    format!("{EVAL_KEY_LAYOUT} model-version={model_version} ")
}

/// The canonical text of a control software, tagged with its kind (`fsm <config>`); the
/// software is validated first.
pub fn control_text(control: &ControlSoftware) -> Result<String, String> {
    match control {
        ControlSoftware::Fsm(spec) => {
            config::validate(spec).map_err(|e| e.to_string())?;
            Ok(format!("fsm {}", print_config(spec)))
        }
        ControlSoftware::Arlequin { fsm, modules } => {
            config::validate(fsm).map_err(|e| e.to_string())?;
            let nets: Vec<String> = modules
                .iter()
                .map(sim_core::controllers::neural::print_network)
                .collect();
            Ok(format!(
                "arlequin {} modules {}",
                sim_core::controllers::pfsm::print_arlequin_config(fsm),
                nets.join(" | ")
            ))
        }
        ControlSoftware::Network(n) => Ok(format!(
            "network {}",
            sim_core::controllers::neural::print_network(n)
        )),
    }
}

/// The sled key of a job: its id, big-endian so that keys sort by id.
pub fn job_key(job: u64) -> [u8; 8] {
    job.to_be_bytes()
}

/// The sled key of a candidate: job id then candidate id, both big-endian, so that a job's
/// candidates are one contiguous range (prefix [`job_key`]) in id order.
pub fn candidate_key(job: u64, candidate: u64) -> [u8; 16] {
    let mut k = [0; 16];
    k[..8].copy_from_slice(&job.to_be_bytes());
    k[8..].copy_from_slice(&candidate.to_be_bytes());
    k
}

/// Reads a big-endian `u64` id key back.
pub fn read_id(bytes: &[u8]) -> Option<u64> {
    Some(u64::from_be_bytes(bytes.get(..8)?.try_into().ok()?))
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim_core::MissionId;
    use sim_core::controllers::pfsm::parse_config;

    fn key(config: &str, seed: u64) -> EvalKey {
        EvalKey {
            control: ControlSoftware::Fsm(parse_config(config).unwrap()),
            mission: MissionSpec {
                ticks: 50,
                robots: 5,
                ..MissionSpec::new(MissionId::Foraging)
            },
            model: ModelParams::DESIGN,
            seed,
        }
    }

    #[test]
    fn layout_is_the_documented_one() {
        let k = StoredKey::new(&key("--nstates 1 --s0 0 --rwm0 50", 42)).unwrap();
        assert_eq!(
            k.as_str(),
            format!(
                "arlequin-eval/1 model-version={MODEL_VERSION} mission=foraging robots=5 \
                 ticks=50 arena-scale=1 wheel-noise-sd=0.05 proximity-noise=0.05 \
                 light-noise=0.05 ground-noise=0.05 rab-loss-probability=0.85 \
                 rab-range-m=0.7 seed=42 control=fsm --nstates 1 --s0 0 --rwm0 50"
            )
        );
        assert!(k.as_str().starts_with(&model_version_prefix(MODEL_VERSION)));
    }

    #[test]
    fn keys_differ_when_any_field_differs() {
        let base = key("--nstates 1 --s0 0 --rwm0 50", 1);
        let enc = |k: &EvalKey| StoredKey::new(k).unwrap();
        assert_eq!(enc(&base), enc(&base.clone()));
        let mut other = base.clone();
        other.seed = 2;
        assert_ne!(enc(&base), enc(&other));
        let mut other = base.clone();
        other.model.rab_range_m = 0.7000000000000001;
        assert_ne!(enc(&base), enc(&other));
        let mut other = base.clone();
        other.mission.robots = 6;
        assert_ne!(enc(&base), enc(&other));
        assert_ne!(enc(&base), enc(&key("--nstates 1 --s0 0 --rwm0 51", 1)));
    }

    #[test]
    fn invalid_keys_are_refused() {
        let mut k = key("--nstates 1 --s0 0 --rwm0 50", 1);
        k.model.wheel_noise_sd = f64::NAN;
        assert!(StoredKey::new(&k).is_err());
        let mut k = key("--nstates 1 --s0 0 --rwm0 50", 1);
        k.mission.robots = 0;
        assert!(StoredKey::new(&k).is_err());
    }

    #[test]
    fn id_keys_sort_and_read_back() {
        assert!(job_key(1) < job_key(256));
        assert!(candidate_key(1, 300) < candidate_key(2, 0));
        assert_eq!(read_id(&job_key(77)), Some(77));
        assert_eq!(read_id(&candidate_key(5, 9)[8..]), Some(9));
    }
}
