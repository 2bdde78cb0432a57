//! EvoStick's algorithm through its ask/tell interface with a synthetic objective: budget
//! accounting (generations x 100 x 10, plus the post-evaluation), shared seeds within a
//! generation, elitism, determinism, and progress towards the optimum.

use coordinator::evo::{EvoOptions, EvoStick, Genome};
use coordinator::optimizer::{Ask, Optimizer, Task};
use sim_core::ControlSoftware;
use sim_core::controllers::pfsm::parse_config;
use std::collections::BTreeMap;

fn decode(g: &Genome) -> (ControlSoftware, String) {
    let fsm = parse_config("--nstates 1 --s0 1").expect("valid");
    (ControlSoftware::Fsm(fsm), format!("{g:?}"))
}

/// Best at every weight = 2; a little seed noise.
fn objective(g: &Genome, seed: u64) -> f64 {
    let noise = (sim_core::rng::mix64(seed) >> 11) as f64 / (1u64 << 53) as f64;
    -g.iter().map(|w| (w - 2.0).powi(2)).sum::<f64>() + 0.01 * noise
}

fn genome_of(text: &str) -> Genome {
    let v: Vec<f64> = text
        .trim_matches(['[', ']'])
        .split(", ")
        .map(|x| x.parse().unwrap())
        .collect();
    v.try_into().unwrap()
}

fn drive(
    mut evo: EvoStick,
) -> (
    coordinator::optimizer::DesignResult,
    Vec<Vec<Task>>,
    Vec<f64>,
) {
    let mut genomes: BTreeMap<u64, Genome> = BTreeMap::new();
    let (mut batches, mut bests) = (Vec::new(), Vec::new());
    loop {
        match evo.ask() {
            Ask::Done(r) => return (r, batches, bests),
            Ask::Failed(reason) => panic!("the design failed: {reason}"),
            Ask::Evaluate {
                new_candidates,
                tasks,
            } => {
                for c in new_candidates {
                    genomes.insert(c.id, genome_of(&c.text));
                }
                let scores: Vec<f64> = tasks
                    .iter()
                    .map(|t| objective(&genomes[&t.candidate], t.seed))
                    .collect();
                evo.tell(&scores);
                bests.push(evo.progress().best_mean.unwrap_or(f64::NAN));
                batches.push(tasks);
            }
        }
    }
}

#[test]
fn budget_generations_and_post_evaluation_are_accounted_exactly() {
    let evo = EvoStick::new(EvoOptions::default(), decode, 20_500, 1).unwrap();
    assert_eq!(evo.generations(), 20);
    let (result, batches, _) = drive(evo);
    assert_eq!(batches.len(), 21, "20 generations and the post-evaluation");
    for b in &batches[..20] {
        assert_eq!(b.len(), 1000);
        let mut seeds: Vec<u64> = b.iter().map(|t| t.seed).collect();
        seeds.sort_unstable();
        seeds.dedup();
        assert_eq!(seeds.len(), 10, "10 seeds shared by the generation");
    }
    assert_eq!(
        batches[20].len(),
        100 * 20,
        "the last population on 20 fresh seeds"
    );
    assert_eq!(result.budget_used, 20_000);
    assert_eq!(result.elites[0].runs, 20);
    assert!(EvoStick::new(EvoOptions::default(), decode, 999, 1).is_err());
}

#[test]
fn elites_survive_and_fitness_improves() {
    let (result, batches, bests) =
        drive(EvoStick::new(EvoOptions::default(), decode, 30_000, 2).unwrap());
    // With a nearly noise-free objective, keeping the 20 best makes the best mean non-decreasing.
    for w in bests[..30].windows(2) {
        assert!(w[1] >= w[0] - 0.02, "{w:?}");
    }
    assert!(bests[29] > bests[0] + 10.0, "{} -> {}", bests[0], bests[29]);
    // The 20 elites of a generation reappear (same ids) at the head of the next.
    let ids = |b: &Vec<Task>| {
        b.iter()
            .map(|t| t.candidate)
            .step_by(10)
            .collect::<Vec<_>>()
    };
    let (g1, g2) = (ids(&batches[0]), ids(&batches[1]));
    assert!(g2[..20].iter().all(|id| g1.contains(id)));
    assert!(
        g2[20..].iter().all(|id| !g1.contains(id)),
        "80 new offspring"
    );
    assert!(result.elites[0].mean_score >= result.elites[19].mean_score);
}

#[test]
fn the_same_seed_gives_the_same_evolution() {
    let a = drive(EvoStick::new(EvoOptions::default(), decode, 5000, 9).unwrap());
    let b = drive(EvoStick::new(EvoOptions::default(), decode, 5000, 9).unwrap());
    assert_eq!(a.0, b.0);
    assert_eq!(a.1, b.1);
    let c = drive(EvoStick::new(EvoOptions::default(), decode, 5000, 10).unwrap());
    assert_ne!(a.1[0][0].seed, c.1[0][0].seed);
}
