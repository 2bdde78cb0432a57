//! Iterated racing over the Chocolate grammar, driven through its ask/tell interface with
//! synthetic objectives: exact budget accounting, determinism, the minimum-budget check, and that
//! racing finds what the objective rewards.

use coordinator::irace::iterated::{IteratedRacing, RacingOptions};
use coordinator::methods::chocolate_decoder;
use coordinator::optimizer::{Ask, Candidate, DesignResult, Optimizer, Task};
use coordinator::space::grammar;
use sim_core::ControlSoftware;
use sim_core::controllers::pfsm::{BehaviourSpec, FsmSpec};
use std::collections::BTreeMap;

fn fsm(c: &Candidate) -> &FsmSpec {
    match &c.control {
        ControlSoftware::Fsm(f) => f,
        other => panic!("not a PFSM: {other:?}"),
    }
}

/// Rewards one-state phototaxis machines, with seed-dependent noise.
fn objective(c: &Candidate, seed: u64) -> f64 {
    let f = fsm(c);
    let noise =
        (sim_core::rng::mix64(seed ^ c.id.wrapping_mul(0x9E37)) >> 11) as f64 / (1u64 << 53) as f64;
    let photo = matches!(f.states[0].behaviour, BehaviourSpec::Phototaxis);
    -(f.states.len() as f64 - 1.0) + if photo { 2.0 } else { 0.0 } + 0.5 * noise
}

/// Drives an optimizer to its end; returns the result and every batch asked.
fn drive(mut opt: IteratedRacing) -> (DesignResult, Vec<Vec<Task>>) {
    let mut candidates: BTreeMap<u64, Candidate> = BTreeMap::new();
    let mut batches = Vec::new();
    loop {
        match opt.ask() {
            Ask::Done(r) => return (r, batches),
            Ask::Failed(reason) => panic!("the design failed: {reason}"),
            Ask::Evaluate {
                new_candidates,
                tasks,
            } => {
                for c in new_candidates {
                    candidates.insert(c.id, c);
                }
                let scores: Vec<f64> = tasks
                    .iter()
                    .map(|t| objective(&candidates[&t.candidate], t.seed))
                    .collect();
                opt.tell(&scores);
                batches.push(tasks);
            }
        }
    }
}

fn racing(budget: u64, seed: u64, options: RacingOptions) -> IteratedRacing {
    IteratedRacing::new(
        grammar::chocolate(),
        chocolate_decoder,
        options,
        budget,
        seed,
    )
    .expect("valid design")
}

#[test]
fn the_budget_is_never_exceeded_and_every_run_is_counted() {
    for budget in [1350, 2000, 5000] {
        let (result, batches) = drive(racing(budget, 7, RacingOptions::default()));
        let told: u64 = batches.iter().map(|b| b.len() as u64).sum();
        assert!(told <= budget, "{told} runs for a budget of {budget}");
        assert_eq!(result.budget_used, told);
        // irace stops only when the rest cannot pay for another race.
        assert!(told > budget / 2, "only {told} of {budget} used");
        assert!(!result.elites.is_empty() && result.elites.len() <= 9);
        assert!(
            result
                .elites
                .iter()
                .all(|e| e.runs > 0 && e.mean_score.is_finite())
        );
    }
}

#[test]
fn a_batch_is_a_whole_race_step_on_one_seed() {
    let (_, batches) = drive(racing(2000, 3, RacingOptions::default()));
    for b in &batches {
        assert!(b.iter().all(|t| t.seed == b[0].seed), "one pair per step");
        let mut ids: Vec<u64> = b.iter().map(|t| t.candidate).collect();
        ids.dedup();
        assert_eq!(ids.len(), b.len(), "each candidate once per step");
    }
    // The first step races every first-iteration candidate.
    assert!(batches[0].len() > 9);
}

#[test]
fn the_same_seed_gives_the_same_design_and_another_seed_another() {
    let (a, batches_a) = drive(racing(3000, 42, RacingOptions::default()));
    let (b, batches_b) = drive(racing(3000, 42, RacingOptions::default()));
    assert_eq!(a, b);
    assert_eq!(batches_a, batches_b);
    let (_, batches_c) = drive(racing(3000, 43, RacingOptions::default()));
    assert_ne!(batches_a[0], batches_c[0], "other seeds, other instances");
}

#[test]
fn racing_finds_what_the_objective_rewards() {
    for options in [
        RacingOptions::default(),
        RacingOptions {
            elitist: false,
            ..RacingOptions::default()
        },
    ] {
        let (result, _) = drive(racing(6000, 5, options));
        let best = fsm(&result.elites[0].candidate);
        assert!(
            matches!(best.states[0].behaviour, BehaviourSpec::Phototaxis),
            "{}",
            result.elites[0].candidate.text
        );
        assert!(result.elites[0].mean_score > 1.5, "{:?}", result.elites[0]);
    }
}

#[test]
fn a_budget_below_the_minimum_is_refused_with_the_minimum() {
    let err = IteratedRacing::new(
        grammar::chocolate(),
        chocolate_decoder,
        RacingOptions::default(),
        1349,
        1,
    )
    .err()
    .expect("refused");
    assert!(err.contains("1350"), "{err}");
    assert!(
        IteratedRacing::new(
            grammar::chocolate(),
            chocolate_decoder,
            RacingOptions::default(),
            1350,
            1
        )
        .is_ok()
    );
}
