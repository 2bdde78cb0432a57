//! Conversions between wire messages and sim-core types: evaluation keys and evaluations.
//!
//! Every conversion is exact: reals travel as IEEE doubles, a PFSM as its canonical AutoMoDe
//! string (which parses back to the same PFSM), a network as its 50 weights. Decoding validates
//! what it reads and names the offending field, so a malformed message is refused at the
//! boundary instead of reaching a simulation.

use crate::v1;
use sim_core::controllers::neural::Network;
use sim_core::controllers::neural::network::N_WEIGHTS;
use sim_core::controllers::pfsm::{
    parse_arlequin_config, parse_config, print_arlequin_config, print_config,
};
use sim_core::pseudo_reality::Distortion;
use sim_core::{ControlSoftware, EvalKey, Evaluation, MissionId, MissionSpec, ModelParams};

/// Encodes an evaluation key.
pub fn key_to_wire(key: &EvalKey) -> v1::EvalKey {
    v1::EvalKey {
        control: Some(control_to_wire(&key.control)),
        mission: Some(mission_to_wire(&key.mission)),
        model: Some(model_to_wire(&key.model)),
        seed: key.seed,
    }
}

/// Decodes and validates an evaluation key; the error names the field.
pub fn key_from_wire(key: &v1::EvalKey) -> Result<EvalKey, String> {
    let control = key.control.as_ref().ok_or("key.control is missing")?;
    let mission = key.mission.as_ref().ok_or("key.mission is missing")?;
    let model = key.model.as_ref().ok_or("key.model is missing")?;
    Ok(EvalKey {
        control: control_from_wire(control).map_err(|e| format!("key.control: {e}"))?,
        mission: mission_from_wire(mission).map_err(|e| format!("key.mission: {e}"))?,
        model: model_from_wire(model).map_err(|e| format!("key.model: {e}"))?,
        seed: key.seed,
    })
}

/// Encodes a network.
pub fn network_to_wire(network: &Network) -> v1::Network {
    v1::Network {
        weights: network.weights().to_vec(),
    }
}

/// Decodes a network: exactly 50 finite weights in [-5, 5].
pub fn network_from_wire(network: &v1::Network) -> Result<Network, String> {
    let weights: [f64; N_WEIGHTS] = network.weights.as_slice().try_into().map_err(|_| {
        format!(
            "weights: {} values, a network has exactly {N_WEIGHTS}",
            network.weights.len()
        )
    })?;
    Network::new(weights).map_err(|e| format!("weights: {e}"))
}

/// Encodes control software.
pub fn control_to_wire(control: &ControlSoftware) -> v1::ControlSoftware {
    use v1::control_software::Kind;
    let kind = match control {
        ControlSoftware::Fsm(fsm) => Kind::Fsm(print_config(fsm)),
        ControlSoftware::Network(n) => Kind::Network(network_to_wire(n)),
        ControlSoftware::Arlequin { fsm, modules } => Kind::Arlequin(v1::ArlequinControl {
            fsm: print_arlequin_config(fsm),
            modules: modules.iter().map(network_to_wire).collect(),
        }),
    };
    v1::ControlSoftware { kind: Some(kind) }
}

/// Decodes and validates control software.
pub fn control_from_wire(control: &v1::ControlSoftware) -> Result<ControlSoftware, String> {
    use v1::control_software::Kind;
    match control.kind.as_ref().ok_or("kind is missing")? {
        Kind::Fsm(s) => parse_config(s)
            .map(ControlSoftware::Fsm)
            .map_err(|e| format!("fsm: {e}")),
        Kind::Network(n) => network_from_wire(n)
            .map(ControlSoftware::Network)
            .map_err(|e| format!("network.{e}")),
        Kind::Arlequin(a) => {
            let fsm = parse_arlequin_config(&a.fsm).map_err(|e| format!("arlequin.fsm: {e}"))?;
            let modules = modules_from_wire(&a.modules).map_err(|e| format!("arlequin.{e}"))?;
            Ok(ControlSoftware::Arlequin {
                fsm,
                modules: Box::new(modules),
            })
        }
    }
}

/// Decodes the six modules of an Arlequin PFSM.
pub fn modules_from_wire(modules: &[v1::Network]) -> Result<[Network; 6], String> {
    if modules.len() != 6 {
        return Err(format!(
            "modules: {} networks, Arlequin needs exactly 6 (one per behaviour)",
            modules.len()
        ));
    }
    let mut out = Vec::with_capacity(6);
    for (i, m) in modules.iter().enumerate() {
        out.push(network_from_wire(m).map_err(|e| format!("modules[{i}].{e}"))?);
    }
    Ok(out.try_into().expect("six networks"))
}

/// Encodes a mission (a mission file with its canonical text).
pub fn mission_to_wire(mission: &MissionSpec) -> v1::Mission {
    let file = match mission.id {
        MissionId::File(_) => mission.id.file_text().unwrap_or_default().to_owned(),
        _ => String::new(),
    };
    v1::Mission {
        id: mission.id.name().to_owned(),
        robots: mission.robots,
        ticks: mission.ticks,
        arena_scale: mission.arena_scale,
        file,
    }
}

/// The mission a wire name and file name: the file when there is one (registered in this
/// process; its name must equal `id` when `id` is given), else the built-in mission `id`.
pub fn mission_id_from_wire(id: &str, file: &str) -> Result<MissionId, String> {
    if file.is_empty() {
        return MissionId::from_name(id).map_err(|e| format!("id: {e}"));
    }
    let m = sim_core::missions::data::register(file)
        .map(MissionId::File)
        .map_err(|e| format!("file: {e}"))?;
    if !id.is_empty() && id != m.name() {
        return Err(format!(
            "id: `{id}` is not the mission file's name `{}`",
            m.name()
        ));
    }
    Ok(m)
}

/// Decodes and validates a mission.
pub fn mission_from_wire(mission: &v1::Mission) -> Result<MissionSpec, String> {
    let spec = MissionSpec {
        id: mission_id_from_wire(&mission.id, &mission.file)?,
        robots: mission.robots,
        ticks: mission.ticks,
        arena_scale: mission.arena_scale,
    };
    spec.validate()?;
    Ok(spec)
}

/// Encodes a model (the distortion only when there is one).
pub fn model_to_wire(model: &ModelParams) -> v1::Model {
    let d = model.distortion;
    v1::Model {
        wheel_noise_sd: model.wheel_noise_sd,
        proximity_noise: model.proximity_noise,
        light_noise: model.light_noise,
        ground_noise: model.ground_noise,
        rab_loss_probability: model.rab_loss_probability,
        rab_range_m: model.rab_range_m,
        distortion: (!d.is_none()).then_some(v1::Distortion {
            proximity_power: d.proximity_power,
            range_power: d.range_power,
            wheels_power: d.wheels_power,
            wheels_max_alpha: d.wheels_max_alpha,
        }),
    }
}

/// Decodes and validates a model.
pub fn model_from_wire(model: &v1::Model) -> Result<ModelParams, String> {
    let distortion = model
        .distortion
        .as_ref()
        .map_or(Distortion::NONE, |d| Distortion {
            proximity_power: d.proximity_power,
            range_power: d.range_power,
            wheels_power: d.wheels_power,
            wheels_max_alpha: d.wheels_max_alpha,
        });
    let params = ModelParams {
        wheel_noise_sd: model.wheel_noise_sd,
        proximity_noise: model.proximity_noise,
        light_noise: model.light_noise,
        ground_noise: model.ground_noise,
        rab_loss_probability: model.rab_loss_probability,
        rab_range_m: model.rab_range_m,
        distortion,
    };
    params.validate()?;
    Ok(params)
}

/// Encodes an evaluation.
pub fn evaluation_to_wire(e: &Evaluation) -> v1::Evaluation {
    v1::Evaluation {
        score: e.score,
        ticks: e.ticks,
        model_version: e.model_version,
        non_finite_commands: e.diagnostics.non_finite_commands,
    }
}

/// Decodes an evaluation; refuses a score that is not finite.
pub fn evaluation_from_wire(e: &v1::Evaluation) -> Result<Evaluation, String> {
    if !e.score.is_finite() {
        return Err(format!("evaluation.score = {} is not finite", e.score));
    }
    Ok(Evaluation {
        score: e.score,
        ticks: e.ticks,
        model_version: e.model_version,
        diagnostics: sim_core::simulation::Diagnostics {
            non_finite_commands: e.non_finite_commands,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim_core::controllers::pfsm::parse_config;

    fn fsm() -> ControlSoftware {
        ControlSoftware::Fsm(
            parse_config("--nstates 2 --s0 4 --att0 3.17 --n0 1 --n0x0 0 --c0x0 4 --p0x0 7 --w0x0 11.41 --s1 1")
                .unwrap(),
        )
    }

    #[test]
    fn keys_round_trip_exactly() {
        let weights: [f64; N_WEIGHTS] = std::array::from_fn(|i| (i as f64 * 0.37).sin() * 4.9);
        let network = Network::new(weights).unwrap();
        let controls = [
            fsm(),
            ControlSoftware::Network(network.clone()),
            ControlSoftware::Arlequin {
                fsm: parse_arlequin_config("--nstates 1 --s0 3").unwrap(),
                modules: Box::new(std::array::from_fn(|_| network.clone())),
            },
        ];
        for control in controls {
            for model in [ModelParams::DESIGN, ModelParams::PSEUDO_REALITY] {
                let key = EvalKey {
                    control: control.clone(),
                    mission: MissionSpec::new(MissionId::Foraging),
                    model,
                    seed: u64::MAX - 3,
                };
                assert_eq!(key_from_wire(&key_to_wire(&key)).unwrap(), key);
            }
        }
    }

    #[test]
    fn malformed_keys_name_the_field() {
        let key = EvalKey {
            control: fsm(),
            mission: MissionSpec::new(MissionId::AggregationXor),
            model: ModelParams::DESIGN,
            seed: 1,
        };
        let mut wire = key_to_wire(&key);
        wire.mission.as_mut().unwrap().robots = 0;
        assert!(key_from_wire(&wire).unwrap_err().contains("key.mission"));
        let mut wire = key_to_wire(&key);
        wire.mission.as_mut().unwrap().id = "dance".into();
        assert!(
            key_from_wire(&wire)
                .unwrap_err()
                .contains("key.mission: id")
        );
        let mut wire = key_to_wire(&key);
        wire.model.as_mut().unwrap().rab_range_m = f64::NAN;
        assert!(key_from_wire(&wire).unwrap_err().contains("rab_range_m"));
        let mut wire = key_to_wire(&key);
        wire.control = Some(v1::ControlSoftware {
            kind: Some(v1::control_software::Kind::Network(v1::Network {
                weights: vec![0.0; 49],
            })),
        });
        assert!(
            key_from_wire(&wire)
                .unwrap_err()
                .contains("key.control: network.weights: 49 values")
        );
        let mut wire = key_to_wire(&key);
        wire.control = None;
        assert_eq!(key_from_wire(&wire).unwrap_err(), "key.control is missing");
    }

    #[test]
    fn non_finite_scores_are_refused() {
        let e = v1::Evaluation {
            score: f64::INFINITY,
            ..Default::default()
        };
        assert!(evaluation_from_wire(&e).unwrap_err().contains("not finite"));
    }
}
