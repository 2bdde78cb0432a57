//! Integration tests of `coordinator::space` through its public API: the built-in grammars and
//! their hierarchy, parameter files (round trip, every feature, malformed files), and random
//! Chocolate configurations through `validate`, `to_fsm`/`from_fsm` and AutoMoDe's configuration
//! string. The expressions are tested in `space_expr.rs`.

use coordinator::space::{
    Configuration, Domain, Expr, ParamSpace, ParamType, SpaceError, Value, arlequin, chocolate,
    from_fsm, parse_expr, parse_parameter_file, to_automode_string, to_fsm, write_parameter_file,
};
use sim_core::controllers::pfsm::{parse_config, print_config};
use sim_core::rng::{Rng, Stream};

// ---------------------------------------------------------------- grammars and hierarchy

#[test]
fn grammar_sizes_match_the_spec() {
    let c = chocolate();
    assert_eq!(c.params.len(), 133);
    assert_eq!((0..133).filter(|&i| c.is_fixed(i)).count(), 0);
    assert_eq!(c.non_fixed_count(), 133);
    assert_eq!(c.digits, 2);
    let a = arlequin();
    assert_eq!(a.params.len(), 121);
    assert_eq!(a.non_fixed_count(), 121);
    assert!(
        a.params
            .iter()
            .all(|p| !["RWM", "ATT", "REP"].iter().any(|b| p.name.starts_with(b)))
    );
}

#[test]
fn hierarchy_order_puts_every_parameter_after_its_dependencies() {
    for space in [chocolate(), arlequin()] {
        let order = space.order();
        assert_eq!(order[0], space.index("NumStates").unwrap());
        let mut sorted = order.clone();
        sorted.sort_unstable();
        assert_eq!(sorted, (0..space.params.len()).collect::<Vec<_>>());
        let position = |i: usize| order.iter().position(|&k| k == i).unwrap();
        for (i, p) in space.params.iter().enumerate() {
            let mut names = p.condition.as_ref().map(Expr::names).unwrap_or_default();
            if let Domain::Range { lower, upper } = &p.domain {
                names.extend(lower.names());
                names.extend(upper.names());
            }
            for n in names {
                let d = space.index(&n).unwrap();
                assert!(position(d) < position(i), "{} before {n}", p.name);
            }
        }
    }
}

// ---------------------------------------------------------------- parameter files

#[test]
fn written_grammars_parse_back_equal() {
    for space in [chocolate(), arlequin()] {
        let text = write_parameter_file(&space);
        assert_eq!(parse_parameter_file(&text).unwrap(), space);
    }
}

/// AutoMoDe-style lines (irace 3.5 quoted dependent domain) mixed with every other feature.
const HAND_WRITTEN: &str = r#"## A hand-written irace parameter file
NumStates  "--nstates "  i   (1,4)
S0         "--s0 "       c   (0,1,2,3,4,5)            | as.numeric(NumStates)>0
N0x0       "--n0x0 "     i   (0,"NumStates-2")        | as.numeric(NumStates)>1
N0x1       "--n0x1 "     i   (0, NumStates-2)         | as.numeric(NumStates)>2 && S0 != "1"
mode       "--mode="     c   ("a b", 'c', plain)      # trailing comment
size       "--size "     o   (small, medium, large)   | mode %in% c("a b", "c")
lr         "--lr "       r,log (0.0001, 0.5)
batch      "--batch "    i,log (1, 1024)              | !mode == 'plain'

[forbidden]
as.numeric(S0) == 5 & NumStates == 1
[global]
digits = 3
"#;

#[test]
fn a_hand_written_file_parses_as_expected() {
    let s = parse_parameter_file(HAND_WRITTEN).unwrap();
    assert_eq!(s.digits, 3);
    let names: Vec<&str> = s.params.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "NumStates",
            "S0",
            "N0x0",
            "N0x1",
            "mode",
            "size",
            "lr",
            "batch"
        ]
    );
    let dependent = Domain::Range {
        lower: Expr::Num(0.0),
        upper: parse_expr("NumStates - 2").unwrap(),
    };
    assert_eq!(s.params[2].domain, dependent);
    assert_eq!(s.params[3].domain, dependent);
    assert_eq!(
        s.params[4].domain,
        Domain::Values(vec!["a b".into(), "c".into(), "plain".into()])
    );
    assert_eq!(s.params[4].label, "--mode=");
    assert_eq!(
        (s.params[5].ty, s.params[5].log),
        (ParamType::Ordinal, false)
    );
    assert_eq!((s.params[6].ty, s.params[6].log), (ParamType::Real, true));
    assert_eq!(
        (s.params[7].ty, s.params[7].log),
        (ParamType::Integer, true)
    );
    assert_eq!(
        s.params[7].condition,
        Some(Expr::Not(Box::new(parse_expr("mode == 'plain'").unwrap())))
    );
    assert_eq!(s.forbidden.len(), 1);
    assert_eq!(s.non_fixed_count(), 8);
    let mut c: Configuration = vec![None; 8];
    c[0] = Some(Value::Int(1));
    c[1] = Some(Value::Text("5".into()));
    assert!(s.is_forbidden(&c));
    assert!(!s.is_active(2, &c), "N0x0 needs NumStates > 1");
    assert_eq!(parse_parameter_file(&write_parameter_file(&s)).unwrap(), s);
}

#[test]
fn malformed_files_give_an_error_naming_the_line() {
    let cases = [
        (
            "a \"--a \" i (1, 3)\n\nb \"--b\" q (1, 3)",
            3,
            "unknown type `q`",
        ),
        ("a \"--a \" c (x, x)", 1, "appears twice"),
        ("a \"--a \" i (1.5, 3)", 1, "integer bounds"),
        ("a \"--a \" r,log (0, 3)", 1, "positive"),
        (
            "a \"--a \" i (1, 3) | b == 1\nb \"--b \" i (1, 3) | a == 1",
            1,
            "cycle",
        ),
        ("# c\na \"--a \" i (1, 3) | a ==", 2, "condition"),
        (
            "a \"--a \" c (x) | TRUE\n[forbidden]\nx ==== 1",
            3,
            "forbidden",
        ),
        (
            "a \"--a \" c (x)\nb \"--b \" i (0, a)",
            2,
            "only integer and real",
        ),
    ];
    for (text, line, needle) in cases {
        let e = parse_parameter_file(text).unwrap_err();
        let message = e.to_string();
        assert!(
            matches!(e, SpaceError::Line { line: l, .. } if l == line) && message.contains(needle),
            "{text:?}: {message}"
        );
    }
}

// ---------------------------------------------------------------- random configurations

/// irace's uniform sampling, for tests: every active parameter in hierarchy
/// order, uniformly within its (dependent) bounds.
fn sample(space: &ParamSpace, rng: &mut Rng) -> Configuration {
    let mut c: Configuration = vec![None; space.params.len()];
    for i in space.order() {
        if !space.is_active(i, &c) {
            continue;
        }
        let p = &space.params[i];
        c[i] = match &p.domain {
            Domain::Values(v) => {
                let k = ((rng.uniform() * v.len() as f64) as usize).min(v.len() - 1);
                Some(Value::Text(v[k].clone()))
            }
            Domain::Range { .. } => space.bounds(i, &c).map(|(lo, hi)| match p.ty {
                ParamType::Integer => {
                    Value::Int((lo + rng.uniform() * (hi - lo + 1.0)).floor().min(hi) as i64)
                }
                _ => Value::Real(space.round_real(lo + rng.uniform() * (hi - lo))),
            }),
        };
    }
    c
}

#[test]
fn random_chocolate_configurations_convert_to_machines_and_back() {
    let space = chocolate();
    let mut rng = Rng::stream(2024, Stream::Model, 0);
    let mut states_seen = [0usize; 5];
    let mut conditions_seen = [0usize; 6];
    for _ in 0..3000 {
        let c = sample(&space, &mut rng);
        space.validate(&c).unwrap_or_else(|e| panic!("{e}: {c:?}"));
        assert!(!space.is_forbidden(&c));
        let fsm = to_fsm(&space, &c).unwrap_or_else(|e| panic!("{e}"));
        states_seen[fsm.states.len()] += 1;
        for t in fsm.states.iter().flat_map(|s| &s.transitions) {
            conditions_seen[t.condition.id() as usize] += 1;
        }
        assert_eq!(from_fsm(&space, &fsm).unwrap(), c);
        // The grammar's file order is print_config's canonical key order, so the strings are
        // exactly equal, not merely equal up to the order of keys inside a state block.
        let line = space.command_line(&c);
        assert_eq!(print_config(&parse_config(&line).unwrap()), line);
    }
    assert!(states_seen[1..].iter().all(|&n| n > 500), "{states_seen:?}");
    assert!(
        conditions_seen.iter().all(|&n| n > 500),
        "{conditions_seen:?}"
    );
}

#[test]
fn random_arlequin_configurations_validate_and_carry_no_behaviour_parameters() {
    let space = arlequin();
    let mut rng = Rng::stream(7, Stream::Model, 0);
    for _ in 0..500 {
        let c = sample(&space, &mut rng);
        space.validate(&c).unwrap();
        let line = to_automode_string(&space, &c);
        assert_eq!(line, space.command_line(&c));
        assert!(!line.contains("--rwm") && !line.contains("--att") && !line.contains("--rep"));
    }
}

#[test]
fn the_real_aggregation_example_converts_both_ways() {
    let text = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";
    let space = chocolate();
    let fsm = parse_config(text).unwrap();
    let c = from_fsm(&space, &fsm).unwrap();
    let at = |n: &str| c[space.index(n).unwrap()].clone();
    assert_eq!(at("NumStates"), Some(Value::Int(2)));
    assert_eq!(at("ATT0"), Some(Value::Real(5.0)));
    assert_eq!(at("P0x0"), Some(Value::Real(0.03)));
    assert_eq!(at("S1"), Some(Value::Text("1".into())));
    assert_eq!(at("NumConnections1"), None, "state 1 is terminal");
    assert_eq!(space.command_line(&c), text);
    assert_eq!(to_fsm(&space, &c).unwrap(), fsm);
}

#[test]
fn the_hardware_example_is_in_the_grammar() {
    let text = "--nstates 4 --s0 1 --n0 3 --n0x0 1 --c0x0 3 --p0x0 9 --w0x0 13.47 --n0x1 2 --c0x1 1 \
                --p0x1 0.88 --n0x2 2 --c0x2 1 --p0x2 0.55 --s1 0 --rwm1 74 --n1 1 --n1x0 1 --c1x0 5 \
                --p1x0 0.02 --s2 2 --n2 2 --n2x0 0 --c2x0 5 --p2x0 0.06 --n2x1 0 --c2x1 3 --p2x1 3 \
                --w2x1 0.38 --s3 5 --rep3 2.87 --n3 2 --n3x0 1 --c3x0 3 --p3x0 5 --w3x0 16.15 \
                --n3x1 1 --c3x1 4 --p3x1 3 --w3x1 17.67";
    let space = chocolate();
    let fsm = parse_config(text).unwrap();
    let c = from_fsm(&space, &fsm).unwrap();
    space.validate(&c).unwrap();
    assert_eq!(
        space.command_line(&c),
        text.split_whitespace().collect::<Vec<_>>().join(" ")
    );
    assert_eq!(to_fsm(&space, &c).unwrap(), fsm);
}
