//! `evaluate` is a pure function of its key: bit-identical evaluations when repeated, on 1, 2 or
//! 4 threads, in any order; seeds matter; and golden score bits of three fixed keys.

use sim_core::controllers::pfsm::parse_config;
use sim_core::rng::{Rng, Stream};
use sim_core::{
    ControlSoftware, EvalKey, Evaluation, MODEL_VERSION, MissionId, MissionSpec, ModelParams,
    evaluate,
};

/// Attract, and stop once on black.
const ATTRACTION: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";
/// Explore; on black go to the light; on white explore again (a forager).
const FORAGER: &str = "--nstates 2 --s0 0 --rwm0 50 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.9 --s1 2 \
     --n1 1 --n1x0 0 --c1x0 2 --p1x0 0.9";

fn key(mission: MissionId, fsm: &str, seconds: u32, seed: u64) -> EvalKey {
    EvalKey {
        control: ControlSoftware::Fsm(parse_config(fsm).unwrap()),
        mission: MissionSpec {
            ticks: seconds * 10,
            ..MissionSpec::new(mission)
        },
        model: ModelParams::DESIGN,
        seed,
    }
}

/// Both missions x both FSMs x three seeds, 30-45 s each.
fn keys() -> Vec<EvalKey> {
    let mut out = Vec::new();
    for mission in [MissionId::AggregationXor, MissionId::Foraging] {
        for (f, fsm) in [ATTRACTION, FORAGER].into_iter().enumerate() {
            for seed in [1, 2, 0xDEAD_BEEF] {
                out.push(key(mission, fsm, 30 + 15 * f as u32, seed));
            }
        }
    }
    out
}

fn eval(k: &EvalKey) -> Evaluation {
    evaluate(k).expect("valid key")
}

/// Asserts bit-identity (the whole struct, and the score's bits so that -0.0 and NaN count).
fn assert_same(a: &Evaluation, b: &Evaluation, what: &str) {
    assert_eq!(
        a.score.to_bits(),
        b.score.to_bits(),
        "{what}: {a:?} vs {b:?}"
    );
    assert_eq!(a, b, "{what}");
}

#[test]
fn evaluation_is_bit_identical_when_repeated() {
    for (i, k) in keys().iter().enumerate() {
        let a = eval(k);
        let b = eval(k);
        assert_same(&a, &b, &format!("key {i}"));
        assert_eq!(a.ticks, k.mission.ticks);
        assert_eq!(a.model_version, MODEL_VERSION);
        assert!(a.score.is_finite() && a.score >= 0.0, "{a:?}");
        // A clone of the key is the same key.
        let c: EvalKey = k.clone();
        assert_same(&a, &eval(&c), &format!("key {i} cloned"));
    }
}

#[test]
fn evaluation_does_not_depend_on_threads_or_order() {
    let keys = keys();
    let sequential: Vec<Evaluation> = keys.iter().map(eval).collect();

    let reversed: Vec<Evaluation> = keys.iter().rev().map(eval).collect();
    for (i, e) in reversed.iter().rev().enumerate() {
        assert_same(&sequential[i], e, &format!("reverse order, key {i}"));
    }

    for threads in [1usize, 2, 4] {
        let results: Vec<Vec<(usize, Evaluation)>> = std::thread::scope(|scope| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let keys = &keys;
                    scope.spawn(move || {
                        // Every thread evaluates every key, each in its own shuffled order.
                        let mut order: Vec<usize> = (0..keys.len()).collect();
                        let mut rng =
                            Rng::stream(threads as u64 * 100 + t as u64, Stream::Placement, 9);
                        rng.shuffle(&mut order);
                        order
                            .into_iter()
                            .map(|i| (i, eval(&keys[i])))
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        let mut seen = vec![0usize; keys.len()];
        for per_thread in &results {
            for (i, e) in per_thread {
                assert_same(&sequential[*i], e, &format!("{threads} threads, key {i}"));
                seen[*i] += 1;
            }
        }
        assert!(
            seen.iter().all(|&n| n == threads),
            "{threads} threads: {seen:?}"
        );
    }
}

#[test]
fn seeds_change_the_outcome() {
    for mission in [MissionId::AggregationXor, MissionId::Foraging] {
        let mut most_distinct = 0;
        for fsm in [ATTRACTION, FORAGER] {
            let scores: Vec<u64> = (0..8)
                .map(|seed| eval(&key(mission, fsm, 45, seed)).score.to_bits())
                .collect();
            let mut distinct = scores.clone();
            distinct.sort_unstable();
            distinct.dedup();
            most_distinct = most_distinct.max(distinct.len());
        }
        // The runs of a mission are not all alike: placement and noise follow the seed.
        assert!(
            most_distinct >= 3,
            "{mission:?}: {most_distinct} distinct scores"
        );
    }
}

#[test]
fn golden_scores_are_unchanged() {
    // Exact score bits of three fixed keys under the design model. A change to any of these
    // values is a change of the simulation model: it requires bumping `sim_core::MODEL_VERSION`
    // (so that stored evaluations are not reused) and then updating these constants. Recorded
    // with MODEL_VERSION 1 as first released (no store held evaluations of earlier drafts); kept
    // by version 2, which changed only the neural controllers.
    let golden: [(EvalKey, u64); 3] = [
        (
            key(MissionId::AggregationXor, ATTRACTION, 60, 42),
            0x3fd6_6666_6666_6666, // 0.35 = 7 / 20
        ),
        (
            key(MissionId::Foraging, FORAGER, 60, 7),
            0x4018_0000_0000_0000, // 6 deliveries
        ),
        (
            EvalKey {
                mission: MissionSpec {
                    ticks: 300,
                    ..MissionSpec::new(MissionId::AggregationXor).with_density_of_reference(40)
                },
                ..key(MissionId::AggregationXor, FORAGER, 30, 2024)
            },
            0x3fb9_9999_9999_999a, // 0.1 = 4 / 40
        ),
    ];
    assert_eq!(
        MODEL_VERSION, 2,
        "update the golden values with the model version"
    );
    let actual: Vec<String> = golden
        .iter()
        .map(|(k, _)| {
            let e = eval(k);
            format!("{:#018x} ({})", e.score.to_bits(), e.score)
        })
        .collect();
    let expected: Vec<String> = golden
        .iter()
        .map(|(_, bits)| format!("{bits:#018x} ({})", f64::from_bits(*bits)))
        .collect();
    assert_eq!(actual, expected, "golden scores changed: a model change");
}
