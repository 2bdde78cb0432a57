//! Property tests: printed valid machines parse back to themselves, and random or mutated token
//! sequences never make the parser panic or produce an error that names no token.

use proptest::prelude::*;
use sim_core::controllers::pfsm::config::{parse_tokens, validate};
use sim_core::controllers::pfsm::spec::{
    ALPHA_RANGE, BehaviourSpec, ConditionSpec, ETA_RANGE, FsmSpec, PROBABILITY_RANGE, RWM_RANGE,
    StateSpec, TransitionSpec, XI_RANGE,
};
use sim_core::controllers::pfsm::{parse_config, print_config};

/// A real in `[lo, hi]`: a bound, a 2-decimal value (as irace writes them) or any real.
fn real((lo, hi): (f64, f64)) -> BoxedStrategy<f64> {
    let (a, b) = ((lo * 100.0) as i64, (hi * 100.0) as i64);
    prop_oneof![
        Just(lo),
        Just(hi),
        (a..=b).prop_map(|c| c as f64 / 100.0),
        lo..=hi,
    ]
    .boxed()
}

fn behaviour() -> impl Strategy<Value = BehaviourSpec> {
    prop_oneof![
        (RWM_RANGE.0..=RWM_RANGE.1).prop_map(|rwm| BehaviourSpec::Exploration { rwm }),
        Just(BehaviourSpec::Stop),
        Just(BehaviourSpec::Phototaxis),
        Just(BehaviourSpec::AntiPhototaxis),
        real(ALPHA_RANGE).prop_map(|att| BehaviourSpec::Attraction { att }),
        real(ALPHA_RANGE).prop_map(|rep| BehaviourSpec::Repulsion { rep }),
    ]
}

fn condition() -> impl Strategy<Value = ConditionSpec> {
    let xi = XI_RANGE.0..=XI_RANGE.1;
    prop_oneof![
        real(PROBABILITY_RANGE).prop_map(|p| ConditionSpec::BlackFloor { p }),
        real(PROBABILITY_RANGE).prop_map(|p| ConditionSpec::GrayFloor { p }),
        real(PROBABILITY_RANGE).prop_map(|p| ConditionSpec::WhiteFloor { p }),
        (xi.clone(), real(ETA_RANGE))
            .prop_map(|(xi, eta)| ConditionSpec::NeighbourCount { xi, eta }),
        (xi, real(ETA_RANGE))
            .prop_map(|(xi, eta)| ConditionSpec::InvertedNeighbourCount { xi, eta }),
        real(PROBABILITY_RANGE).prop_map(|p| ConditionSpec::FixedProbability { p }),
    ]
}

/// A valid machine: 1 to 4 states, up to 4 transitions each (none with one state), each target
/// drawn as an index `k` into the other states.
fn fsm() -> impl Strategy<Value = FsmSpec> {
    (1usize..=4).prop_flat_map(|n| {
        let max_transitions = if n == 1 { 0 } else { 4 };
        let transition = (0..n.max(2) - 1, condition());
        let state = (
            behaviour(),
            prop::collection::vec(transition, 0..=max_transitions),
        );
        prop::collection::vec(state, n).prop_map(|states| FsmSpec {
            states: states
                .into_iter()
                .enumerate()
                .map(|(i, (behaviour, ts))| StateSpec {
                    behaviour,
                    transitions: ts
                        .into_iter()
                        .map(|(k, condition)| TransitionSpec {
                            target: if k < i { k } else { k + 1 },
                            condition,
                        })
                        .collect(),
                })
                .collect(),
        })
    })
}

/// A token of any kind: keys of every form with small indices, numbers of every kind, garbage.
fn token() -> impl Strategy<Value = String> {
    let key = prop_oneof![
        Just("--nstates".to_owned()),
        (
            prop::sample::select(vec!["s", "rwm", "att", "rep", "n"]),
            0..6usize
        )
            .prop_map(|(k, i)| format!("--{k}{i}")),
        (
            prop::sample::select(vec!["n", "c", "p", "w"]),
            0..6usize,
            0..6usize
        )
            .prop_map(|(k, i, j)| format!("--{k}{i}x{j}")),
    ];
    let number = prop_oneof![
        (-5i64..25).prop_map(|v| v.to_string()),
        (-2.0f64..25.0).prop_map(|v| format!("{v:.2}")),
        any::<f64>().prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "nan",
            "NaN",
            "inf",
            "-inf",
            "1e999",
            "-1e999",
            "1e300",
            "99999999999999999999",
            "4294967296",
            "-0",
            "0.5",
            "1e1",
            "1e-3",
            "+3",
            ".5",
            "5.",
        ])
        .prop_map(str::to_owned),
    ];
    let garbage = prop::sample::select(vec![
        "", "-", "--", "--s", "--p0x", "--robots", "foo", "x", "0,5", "--s00", "--n0x0x0", "é",
    ])
    .prop_map(str::to_owned);
    prop_oneof![4 => key, 4 => number, 1 => garbage]
}

/// What must hold whatever the input: no panic (the call returns), errors name a token or the
/// end of the input, and successes are valid machines that print and parse back.
fn check_any(tokens: &[&str]) -> Result<(), TestCaseError> {
    match parse_tokens(tokens) {
        Ok(spec) => {
            prop_assert_eq!(validate(&spec), Ok(()));
            prop_assert_eq!(parse_config(&print_config(&spec)), Ok(spec));
        }
        Err(err) => prop_assert!(super::is_well_formed(&err), "badly formed error: {}", err),
    }
    Ok(())
}

proptest! {
    #[test]
    fn printed_valid_machines_parse_back(spec in fsm()) {
        prop_assert_eq!(validate(&spec), Ok(()));
        let printed = print_config(&spec);
        let parsed = parse_config(&printed);
        prop_assert_eq!(parsed.as_ref(), Ok(&spec), "{}", printed);
        if let Ok(parsed) = parsed {
            prop_assert_eq!(print_config(&parsed), printed);
        }
    }

    #[test]
    fn random_tokens_never_panic(
        tokens in prop::collection::vec(token(), 0..40),
        start in any::<bool>(),
    ) {
        let mut tokens = tokens;
        if start {
            // Get past the first check more often.
            tokens.splice(0..0, ["--nstates".to_owned(), "2".to_owned(), "--s0".to_owned()]);
        }
        let refs: Vec<&str> = tokens.iter().map(String::as_str).collect();
        check_any(&refs)?;
        check_any(&tokens.join(" ").split_whitespace().collect::<Vec<_>>())?;
    }

    #[test]
    fn mutated_valid_strings_never_panic(
        spec in fsm(),
        kind in 0..5u8,
        a in any::<prop::sample::Index>(),
        b in any::<prop::sample::Index>(),
        replacement in token(),
    ) {
        let printed = print_config(&spec);
        let mut tokens: Vec<&str> = printed.split_whitespace().collect();
        let (i, j) = (a.index(tokens.len()), b.index(tokens.len()));
        match kind {
            0 => { tokens.remove(i); }
            1 => tokens.insert(i, tokens[i]),
            2 => tokens.swap(i, j),
            3 => tokens[i] = &replacement,
            _ => tokens.truncate(i),
        }
        check_any(&tokens)?;
    }
}
