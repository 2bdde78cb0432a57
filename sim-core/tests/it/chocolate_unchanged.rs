//! Chocolate's evaluations are unchanged by model changes that concern only the neural
//! controllers: the score bits of 96 fixed keys (six PFSMs covering every behaviour and condition,
//! on every mission, under the design model and the pseudo-reality) equal the ones recorded in
//! `chocolate_scores.txt`, which were written by model version 1 (before the gray-ground tables of
//! model version 2). Regenerate the file only for a change that is meant to change Chocolate:
//! `ARLEQUIN_RECORD_CHOCOLATE=sim-core/tests/it/chocolate_scores.txt cargo test -p sim-core --test it chocolate`.
//! The same keys on the missions added since (the Chocolate benchmark) are pinned the same way in
//! `chocolate_missions_scores.txt` (`ARLEQUIN_RECORD_CHOCOLATE_MISSIONS=...`).
//! Also: every score of these runs is one its mission's `ScoreRule` admits (the rule workers'
//! results are checked against).

use sim_core::controllers::pfsm::parse_config;
use sim_core::missions::MISSIONS;
use sim_core::{ControlSoftware, EvalKey, MissionSpec, ModelParams, evaluate};

/// Every behaviour (0-5) and every condition (0-5) at least once.
const FSMS: [&str; 6] = [
    "--nstates 2 --s0 0 --rwm0 20 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.7 --s1 1 --n1 1 --n1x0 0 --c1x0 5 --p1x0 0.05",
    "--nstates 2 --s0 4 --att0 3.5 --n0 1 --n0x0 0 --c0x0 3 --p0x0 4 --w0x0 8.2 --s1 5 --rep1 2.1 --n1 1 --n1x0 0 --c1x0 4 --p1x0 2 --w1x0 3.3",
    "--nstates 3 --s0 2 --n0 1 --n0x0 0 --c0x0 1 --p0x0 0.4 --s1 3 --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.6 --s2 0 --rwm2 80 --n2 1 --n2x0 0 --c2x0 5 --p2x0 0.1",
    "--nstates 1 --s0 0 --rwm0 50",
    "--nstates 1 --s0 4 --att0 5",
    "--nstates 4 --s0 5 --rep0 4.5 --n0 2 --n0x0 1 --c0x0 5 --p0x0 0.2 --n0x1 2 --c0x1 0 --p0x1 0.9 --s1 2 --n1 1 --n1x0 1 --c1x0 3 --p1x0 2 --w1x0 1.5 --s2 1 --n2 1 --n2x0 2 --c2x0 5 --p2x0 0.3 --s3 3 --n3 1 --n3x0 0 --c3x0 1 --p3x0 0.5",
];

/// How many of [`MISSIONS`] `chocolate_scores.txt` covers (the rest are in the second file).
const RECORDED_BY_MODEL_1: usize = 8;

fn lines(missions: &[sim_core::missions::MissionInfo]) -> Vec<String> {
    let mut out = Vec::new();
    for info in missions {
        for (f, fsm) in FSMS.iter().enumerate() {
            for (model_name, model) in [
                ("design", ModelParams::DESIGN),
                ("pseudo-reality", ModelParams::PSEUDO_REALITY),
            ] {
                let seed = 1000 + f as u64;
                let key = EvalKey {
                    control: ControlSoftware::Fsm(parse_config(fsm).unwrap()),
                    mission: MissionSpec {
                        ticks: 200,
                        ..MissionSpec::new(info.id)
                    },
                    model,
                    seed,
                };
                let e = evaluate(&key).expect("valid key");
                out.push(format!(
                    "{} fsm{f} {model_name} seed={seed} {:#018x} {}",
                    info.name,
                    e.score.to_bits(),
                    e.score
                ));
            }
        }
    }
    out
}

#[test]
fn chocolate_scores_are_those_of_model_version_1() {
    let actual = lines(&MISSIONS[..RECORDED_BY_MODEL_1]);
    if let Ok(path) = std::env::var("ARLEQUIN_RECORD_CHOCOLATE") {
        std::fs::write(&path, actual.join("\n") + "\n").unwrap();
        return;
    }
    let expected: Vec<&str> = include_str!("chocolate_scores.txt").lines().collect();
    assert_eq!(actual.len(), expected.len());
    for (a, e) in actual.iter().zip(&expected) {
        assert_eq!(a, e, "a Chocolate evaluation changed");
    }
}

#[test]
fn chocolate_scores_on_the_benchmark_missions_are_pinned() {
    let actual = lines(&MISSIONS[RECORDED_BY_MODEL_1..]);
    if let Ok(path) = std::env::var("ARLEQUIN_RECORD_CHOCOLATE_MISSIONS") {
        std::fs::write(&path, actual.join("\n") + "\n").unwrap();
        return;
    }
    let expected: Vec<&str> = include_str!("chocolate_missions_scores.txt")
        .lines()
        .collect();
    assert_eq!(actual.len(), expected.len());
    for (a, e) in actual.iter().zip(&expected) {
        assert_eq!(
            a, e,
            "a Chocolate evaluation on a benchmark mission changed"
        );
    }
}

#[test]
fn every_score_of_these_runs_is_admitted_by_its_mission_rule() {
    // The rule that a coordinator checks workers' results against must never refuse a real
    // evaluation: every key above, plus a network on every mission, under both models.
    use sim_core::controllers::neural::Network;
    use sim_core::missions::ScoreRule;
    let network = Network::new(std::array::from_fn(|i| ((i * 7) % 11) as f64 - 5.0)).unwrap();
    for info in MISSIONS {
        for control in FSMS
            .iter()
            .map(|f| ControlSoftware::Fsm(parse_config(f).unwrap()))
            .chain([ControlSoftware::Network(network.clone())])
        {
            for model in [ModelParams::DESIGN, ModelParams::PSEUDO_REALITY] {
                let key = EvalKey {
                    control: control.clone(),
                    mission: MissionSpec {
                        ticks: 200,
                        robots: 12,
                        ..MissionSpec::new(info.id)
                    },
                    model,
                    seed: 77,
                };
                let score = evaluate(&key).expect("valid key").score;
                let rule = ScoreRule::of(&key.mission);
                assert!(
                    rule.admits(score).is_ok(),
                    "{}: {score}: {rule:?}",
                    info.name
                );
            }
        }
    }
}
