//! The real configurations of, the parsing quirks that are accepted
//! (truncation, free order, keys anywhere in a state block) and `validate`.

use sim_core::controllers::pfsm::config::{ErrorSite, parse_tokens, validate};
use sim_core::controllers::pfsm::spec::{
    BehaviourSpec as B, ConditionSpec as C, FsmSpec, StateSpec, TransitionSpec,
};
use sim_core::controllers::pfsm::{parse_config, print_config};

fn state(behaviour: B, transitions: &[(usize, C)]) -> StateSpec {
    let transitions = transitions
        .iter()
        .map(|&(target, condition)| TransitionSpec { target, condition });
    StateSpec {
        behaviour,
        transitions: transitions.collect(),
    }
}

fn fsm(states: Vec<StateSpec>) -> FsmSpec {
    FsmSpec { states }
}

const EXAMPLE_1: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";

const EXAMPLE_2: &str = "--nstates 4 --s0 0 --rwm0 9 --n0 2 --n0x0 1 --c0x0 0 --p0x0 0.85 \
    --n0x1 1 --c0x1 3 --p0x1 4 --w0x1 10.46 --s1 2 --n1 3 --n1x0 1 --c1x0 1 --p1x0 0.38 \
    --n1x1 1 --c1x1 2 --p1x1 0.64 --n1x2 2 --c1x2 5 --p1x2 0.17 --s2 4 --att2 2.47 --n2 3 \
    --n2x0 0 --c2x0 5 --p2x0 0.19 --n2x1 1 --c2x1 5 --p2x1 0.69 --n2x2 0 --c2x2 5 --p2x2 0.86 \
    --s3 1 --n3 1 --n3x0 0 --c3x0 1 --p3x0 0.92";

const EXAMPLE_3: &str = "--nstates 4 --s0 1 --n0 3 --n0x0 1 --c0x0 3 --p0x0 9 --w0x0 13.47 \
    --n0x1 2 --c0x1 1 --p0x1 0.88 --n0x2 2 --c0x2 1 --p0x2 0.55 --s1 0 --rwm1 74 --n1 1 \
    --n1x0 1 --c1x0 5 --p1x0 0.02 --s2 2 --n2 2 --n2x0 0 --c2x0 5 --p2x0 0.06 --n2x1 0 \
    --c2x1 3 --p2x1 3 --w2x1 0.38 --s3 5 --rep3 2.87 --n3 2 --n3x0 1 --c3x0 3 --p3x0 5 \
    --w3x0 16.15 --n3x1 1 --c3x1 4 --p3x1 3 --w3x1 17.67";

#[test]
fn documented_examples_decode_and_print_back() {
    let cases = [
        (
            EXAMPLE_1,
            fsm(vec![
                state(
                    B::Attraction { att: 5.0 },
                    &[(1, C::BlackFloor { p: 0.03 })],
                ),
                state(B::Stop, &[]),
            ]),
        ),
        (
            EXAMPLE_2,
            fsm(vec![
                state(
                    B::Exploration { rwm: 9 },
                    &[
                        (2, C::BlackFloor { p: 0.85 }),
                        (2, C::NeighbourCount { xi: 4, eta: 10.46 }),
                    ],
                ),
                state(
                    B::Phototaxis,
                    &[
                        (2, C::GrayFloor { p: 0.38 }),
                        (2, C::WhiteFloor { p: 0.64 }),
                        (3, C::FixedProbability { p: 0.17 }),
                    ],
                ),
                state(
                    B::Attraction { att: 2.47 },
                    &[
                        (0, C::FixedProbability { p: 0.19 }),
                        (1, C::FixedProbability { p: 0.69 }),
                        (0, C::FixedProbability { p: 0.86 }),
                    ],
                ),
                state(B::Stop, &[(0, C::GrayFloor { p: 0.92 })]),
            ]),
        ),
        (
            EXAMPLE_3,
            fsm(vec![
                state(
                    B::Stop,
                    &[
                        (2, C::NeighbourCount { xi: 9, eta: 13.47 }),
                        (3, C::GrayFloor { p: 0.88 }),
                        (3, C::GrayFloor { p: 0.55 }),
                    ],
                ),
                state(
                    B::Exploration { rwm: 74 },
                    &[(2, C::FixedProbability { p: 0.02 })],
                ),
                state(
                    B::Phototaxis,
                    &[
                        (0, C::FixedProbability { p: 0.06 }),
                        (0, C::NeighbourCount { xi: 3, eta: 0.38 }),
                    ],
                ),
                state(
                    B::Repulsion { rep: 2.87 },
                    &[
                        (1, C::NeighbourCount { xi: 5, eta: 16.15 }),
                        (1, C::InvertedNeighbourCount { xi: 3, eta: 17.67 }),
                    ],
                ),
            ]),
        ),
    ];
    for (text, expected) in cases {
        let parsed = parse_config(text).unwrap_or_else(|e| panic!("{text}: {e}"));
        assert_eq!(parsed, expected, "{text}");
        assert_eq!(validate(&parsed), Ok(()));
        let canonical = text.split_whitespace().collect::<Vec<_>>().join(" ");
        assert_eq!(print_config(&parsed), canonical);
        assert_eq!(parsed.to_string(), canonical);
        assert_eq!(canonical.parse::<FsmSpec>(), Ok(expected));
    }
}

#[test]
fn stale_example_with_a_target_past_the_last_state_is_rejected() {
    let stale = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 1 --c0x0 0 --p0x0 0.03 --s1 1";
    let err = parse_config(stale).unwrap_err();
    super::assert_names(
        &err,
        9,
        Some("1"),
        "target index 1 out of range; allowed 0..=0",
    );
    assert!(err.to_string().contains("value of `--n0x0`"), "{err}");
}

#[test]
fn integers_are_truncated_toward_zero_and_reals_kept() {
    let text = "--nstates 2.9 --s0 0.5 --rwm0 9.9 --n0 1.99 --n0x0 0.7 --c0x0 3.2 --p0x0 4.7 \
                --w0x0 2.5 --s1 4 --att1 2.47 --n1 1 --n1x0 -0.5 --c1x0 5 --p1x0 1e-1";
    let expected = fsm(vec![
        state(
            B::Exploration { rwm: 9 },
            &[(1, C::NeighbourCount { xi: 4, eta: 2.5 })],
        ),
        state(
            B::Attraction { att: 2.47 },
            &[(0, C::FixedProbability { p: 0.1 })],
        ),
    ]);
    assert_eq!(parse_config(text), Ok(expected));
    assert_eq!(
        parse_config("--nstates 1 --s0 0 --rwm0 1e1").map(|f| f.states[0].behaviour),
        Ok(B::Exploration { rwm: 10 })
    );
}

#[test]
fn free_order_inside_blocks_and_behaviour_keys_anywhere_in_the_state_block() {
    let text = "--nstates 3 --s0 0 --n0x0 1 --p0x0 0.5 --c0x0 5 --rwm0 7 --n0x1 0 --w0x1 3 \
                --c0x1 4 --p0x1 2 --n0 2 --s1 1 --s2 5 --n2 1 --rep2 1 --n2x0 0 --c2x0 2 --p2x0 1";
    let expected = fsm(vec![
        state(
            B::Exploration { rwm: 7 },
            &[
                (2, C::FixedProbability { p: 0.5 }),
                (1, C::InvertedNeighbourCount { xi: 2, eta: 3.0 }),
            ],
        ),
        state(B::Stop, &[]),
        state(B::Repulsion { rep: 1.0 }, &[(0, C::WhiteFloor { p: 1.0 })]),
    ]);
    let parsed = parse_config(text);
    assert_eq!(parsed, Ok(expected.clone()));
    assert_eq!(
        print_config(&expected),
        "--nstates 3 --s0 0 --rwm0 7 --n0 2 --n0x0 1 --c0x0 5 --p0x0 0.5 --n0x1 0 --c0x1 4 \
         --p0x1 2 --w0x1 3 --s1 1 --s2 5 --rep2 1 --n2 1 --n2x0 0 --c2x0 2 --p2x0 1"
    );
}

#[test]
fn explicit_zero_transitions_and_token_slices_are_accepted() {
    let expected = fsm(vec![state(B::AntiPhototaxis, &[])]);
    assert_eq!(
        parse_config(" --nstates 1\n\t--s0 3  --n0 0 "),
        Ok(expected.clone())
    );
    assert_eq!(
        parse_tokens(&["--nstates", "1", "--s0", "3"]),
        Ok(expected.clone())
    );
    assert_eq!(print_config(&expected), "--nstates 1 --s0 3");
}

#[test]
fn validate_rejects_bad_specs_built_in_code() {
    let ok = parse_config(EXAMPLE_2).unwrap();
    assert_eq!(validate(&ok), Ok(()));
    let edit = |f: &dyn Fn(&mut FsmSpec)| {
        let mut s = ok.clone();
        f(&mut s);
        s
    };
    let cases: Vec<(FsmSpec, Option<usize>, Option<usize>, &str)> = vec![
        (fsm(vec![]), None, None, "has 0 states"),
        (
            edit(&|s| s.states.push(state(B::Stop, &[]))),
            None,
            None,
            "has 5 states",
        ),
        (
            edit(&|s| s.states[0].transitions[1].target = 0),
            Some(0),
            Some(1),
            "origin state",
        ),
        (
            edit(&|s| s.states[1].transitions[0].target = 4),
            Some(1),
            Some(0),
            "does not exist",
        ),
        (
            edit(&|s| {
                s.states[3].transitions = vec![
                    TransitionSpec {
                        target: 0,
                        condition: C::FixedProbability { p: 0.5 }
                    };
                    5
                ]
            }),
            Some(3),
            None,
            "has 5 transitions",
        ),
        (
            edit(&|s| s.states[0].behaviour = B::Exploration { rwm: 0 }),
            Some(0),
            None,
            "rwm (tau) 0 out of range",
        ),
        (
            edit(&|s| s.states[2].behaviour = B::Attraction { att: f64::NAN }),
            Some(2),
            None,
            "att (alpha) NaN",
        ),
        (
            edit(&|s| s.states[2].behaviour = B::Repulsion { rep: 5.5 }),
            Some(2),
            None,
            "allowed [1, 5]",
        ),
        (
            edit(&|s| s.states[1].transitions[2].condition = C::FixedProbability { p: 1.5 }),
            Some(1),
            Some(2),
            "p (beta) 1.5",
        ),
        (
            edit(&|s| s.states[0].transitions[1].condition = C::NeighbourCount { xi: 0, eta: 1.0 }),
            Some(0),
            Some(1),
            "p (xi) 0",
        ),
        (
            edit(&|s| {
                s.states[0].transitions[1].condition = C::InvertedNeighbourCount {
                    xi: 3,
                    eta: f64::INFINITY,
                }
            }),
            Some(0),
            Some(1),
            "w (eta) inf",
        ),
    ];
    for (spec, state, transition, fragment) in cases {
        let err = validate(&spec).unwrap_err();
        assert_eq!(err.site, ErrorSite::Spec { state, transition }, "{err}");
        assert_eq!(err.position(), None);
        assert!(
            err.to_string().contains(fragment),
            "`{fragment}` not in: {err}"
        );
    }
    let err = validate(&edit(&|s| s.states[0].transitions[1].target = 0)).unwrap_err();
    assert!(
        err.to_string().starts_with("state 0, transition 1: "),
        "{err}"
    );
}
