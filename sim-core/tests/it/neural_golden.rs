//! Golden score bits of neural evaluations (an EvoStick network, an Arlequin PFSM over six
//! modules) under model version 2, whose gray ground inputs are real e-puck readings (model version 1
//! gave 0.1, -184.109..., 3 and 0.15 on the same keys). A change to
//! these values is a change of the neural model: bump `sim_core::MODEL_VERSION` and renew them.

use sim_core::controllers::neural::Network;
use sim_core::controllers::pfsm::parse_config;
use sim_core::{
    ControlSoftware, EvalKey, MODEL_VERSION, MissionId, MissionSpec, ModelParams, evaluate,
};

/// A fixed network that reads every input, the ground ones with large weights.
fn network(shift: f64) -> Network {
    let weights = std::array::from_fn(|i| {
        let w = 4.0 * ((i as f64) * 0.7 + shift).sin();
        if i % 25 >= 16 && i % 25 <= 18 {
            4.9 * w.signum()
        } else {
            w
        }
    });
    Network::new(weights).unwrap()
}

fn key(control: ControlSoftware, mission: MissionId, seconds: u32, seed: u64) -> EvalKey {
    EvalKey {
        control,
        mission: MissionSpec {
            ticks: seconds * 10,
            ..MissionSpec::new(mission)
        },
        model: ModelParams::DESIGN,
        seed,
    }
}

#[test]
fn neural_golden_scores_are_unchanged() {
    let arlequin = ControlSoftware::Arlequin {
        fsm: parse_config(
            "--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.6 --s1 4 --att1 1 --n1 1 --n1x0 0 --c1x0 1 --p1x0 0.3",
        )
        .unwrap(),
        modules: Box::new(std::array::from_fn(|b| network(b as f64))),
    };
    let golden: [(EvalKey, u64); 4] = [
        (
            key(
                ControlSoftware::Network(network(0.0)),
                MissionId::AggregationXor,
                60,
                42,
            ),
            0x3fa9_9999_9999_999a,
        ), // 0.05
        (
            key(
                ControlSoftware::Network(network(1.5)),
                MissionId::Stop,
                30,
                7,
            ),
            0xc06c_f39c_fb13_f567,
        ), // -231.61... cm
        (
            key(
                ControlSoftware::Network(network(2.5)),
                MissionId::Foraging,
                60,
                3,
            ),
            0x3ff0_0000_0000_0000,
        ), // 1 delivery
        (
            key(arlequin, MissionId::AggregationXor, 60, 11),
            0x3fc3_3333_3333_3333,
        ), // 0.15
    ];
    assert_eq!(
        MODEL_VERSION, 2,
        "renew the neural golden values with the model version"
    );
    let actual: Vec<String> = golden
        .iter()
        .map(|(k, _)| {
            let e = evaluate(k).expect("valid key");
            format!("{:#018x} ({})", e.score.to_bits(), e.score)
        })
        .collect();
    let expected: Vec<String> = golden
        .iter()
        .map(|(_, bits)| format!("{bits:#018x} ({})", f64::from_bits(*bits)))
        .collect();
    assert_eq!(
        actual, expected,
        "neural golden scores changed: a model change"
    );
}
