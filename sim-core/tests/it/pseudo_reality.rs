//! Pseudo-reality as a model: its parameters, that it changes scores without changing the design
//! model, and that it is as deterministic as the design model.

use sim_core::controllers::pfsm::parse_config;
use sim_core::pseudo_reality::Distortion;
use sim_core::{ControlSoftware, EvalKey, MissionId, MissionSpec, ModelParams, evaluate};

fn key(model: ModelParams, seed: u64) -> EvalKey {
    let fsm = parse_config("--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.9 --s1 2 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.9")
        .unwrap();
    EvalKey {
        control: ControlSoftware::Fsm(fsm),
        mission: MissionSpec {
            ticks: 600,
            ..MissionSpec::new(MissionId::Foraging)
        },
        model,
        seed,
    }
}

#[test]
fn pseudo_reality_has_the_documented_noise_and_distortions() {
    let p = ModelParams::PSEUDO_REALITY;
    assert_eq!(
        (p.wheel_noise_sd, p.rab_loss_probability, p.light_noise),
        (0.15, 0.90, 0.9)
    );
    assert_eq!(
        (p.proximity_noise, p.ground_noise, p.rab_range_m),
        (0.05, 0.05, 0.7)
    );
    assert!(!p.distortion.is_none());
    assert!(ModelParams::DESIGN.distortion.is_none());
    assert!(
        ModelParams {
            distortion: Distortion {
                range_power: -1.0,
                ..Distortion::NONE
            },
            ..p
        }
        .validate()
        .is_err()
    );
}

#[test]
fn pseudo_reality_changes_scores_deterministically() {
    let design: Vec<f64> = (0..6)
        .map(|s| evaluate(&key(ModelParams::DESIGN, s)).unwrap().score)
        .collect();
    let pseudo: Vec<f64> = (0..6)
        .map(|s| {
            evaluate(&key(ModelParams::PSEUDO_REALITY, s))
                .unwrap()
                .score
        })
        .collect();
    assert_ne!(design, pseudo);
    let again: Vec<f64> = (0..6)
        .map(|s| {
            evaluate(&key(ModelParams::PSEUDO_REALITY, s))
                .unwrap()
                .score
        })
        .collect();
    assert_eq!(pseudo, again);
    // Only the distortion: same noise as design, distortions on, still a different outcome.
    let distorted = ModelParams {
        distortion: Distortion::PSEUDO_REALITY,
        ..ModelParams::DESIGN
    };
    let d: Vec<f64> = (0..6)
        .map(|s| evaluate(&key(distorted, s)).unwrap().score)
        .collect();
    assert_ne!(d, design);
}
