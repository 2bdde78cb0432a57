//! Unit tests of the data model: construction checks, hierarchy, activity, bounds, validation
//! and the command line.

use super::*;

fn range(lo: &str, hi: &str) -> Domain {
    Domain::Range {
        lower: parse_expr(lo).unwrap(),
        upper: parse_expr(hi).unwrap(),
    }
}

fn p(name: &str, ty: ParamType, domain: Domain, condition: &str) -> Param {
    Param {
        name: name.into(),
        label: format!("--{} ", name.to_lowercase()),
        ty,
        log: false,
        domain,
        condition: (!condition.is_empty()).then(|| parse_expr(condition).unwrap()),
    }
}

fn vals(v: &[&str]) -> Domain {
    Domain::Values(v.iter().map(|s| s.to_string()).collect())
}

use ParamType::{Categorical as C, Integer as I, Ordinal as O, Real as R};

/// A small space: n i (1, 3); mode c (a, b) | n > 1; x r (0, n) | mode == "b"; k i (0, n - 1).
fn small() -> ParamSpace {
    ParamSpace::new(
        vec![
            p("n", I, range("1", "3"), ""),
            p("mode", C, vals(&["a", "b"]), "n > 1"),
            p("x", R, range("0", "n"), "mode == \"b\""),
            p("k", I, range("0", "n - 1"), ""),
        ],
        vec![parse_expr("n == 3 & k == 0").unwrap()],
        2,
    )
    .unwrap()
}

#[test]
fn construction_errors_name_the_parameter_and_what_is_allowed() {
    let ok = || p("a", I, range("1", "3"), "");
    let cases: Vec<(Vec<Param>, &str, &str)> = vec![
        (
            vec![p("a-b", I, range("1", "3"), "")],
            "a-b",
            "letters, digits",
        ),
        (vec![ok(), ok()], "a", "unique"),
        (
            vec![Param {
                label: "x\"y".into(),
                ..ok()
            }],
            "a",
            "double quote",
        ),
        (vec![p("a", C, range("1", "3"), "")], "a", "list of values"),
        (vec![p("a", I, vals(&["1"]), "")], "a", "needs a range"),
        (vec![p("a", C, vals(&[]), "")], "a", "at least one"),
        (
            vec![p("a", C, vals(&["x", "y", "x"]), "")],
            "a",
            "appears twice",
        ),
        (
            vec![p("a", O, vals(&["1", "3", "2"]), "")],
            "a",
            "not increasing",
        ),
        (
            vec![p("a", I, range("3", "3"), "")],
            "a",
            "lower bound must be below",
        ),
        (
            vec![p("a", I, range("1", "2.5"), "")],
            "a",
            "integer bounds",
        ),
        (
            vec![Param {
                log: true,
                ..p("a", R, range("0", "1"), "")
            }],
            "a",
            "positive",
        ),
        (
            vec![Param {
                log: true,
                ..p("a", C, vals(&["x"]), "")
            }],
            "a",
            "log scale",
        ),
        (
            vec![p("a", I, range("1", "3"), "b > 1")],
            "a",
            "`b`, which is not a parameter",
        ),
        (
            vec![p("a", I, range("1", "b"), "")],
            "a",
            "`b`, which is not a parameter",
        ),
        (
            vec![
                p("c", C, vals(&["1", "2"]), ""),
                p("a", I, range("0", "c"), ""),
            ],
            "a",
            "only integer and real",
        ),
        (
            vec![ok(), p("b", I, range("0", "a == 1"), "")],
            "b",
            "not arithmetic",
        ),
        (
            vec![
                p("a", I, range("1", "3"), "b > 1"),
                p("b", I, range("1", "3"), "a > 1"),
            ],
            "a",
            "cycle a -> b -> a",
        ),
        (
            vec![p("a", I, range("1", "a + 1"), "")],
            "a",
            "cycle a -> a",
        ),
    ];
    for (params, name, needle) in cases {
        let e = ParamSpace::new(params.clone(), Vec::new(), 4).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(&e, SpaceError::Param { name: n, .. } if n == name) && text.contains(needle),
            "{params:?}: {text}"
        );
    }
    let e = ParamSpace::new(vec![ok()], Vec::new(), 0).unwrap_err();
    assert!(e.to_string().contains("1 to 15"), "{e}");
    let e = ParamSpace::new(vec![ok()], vec![parse_expr("z > 1").unwrap()], 4).unwrap_err();
    assert!(matches!(e, SpaceError::Forbidden { index: 0, .. }), "{e}");
}

#[test]
fn hierarchy_is_by_level_then_file_order() {
    let s = ParamSpace::new(
        vec![
            p("child", I, range("0", "top"), "mid > 0"),
            p("mid", I, range("0", "3"), "top > 1"),
            p("top", I, range("1", "3"), ""),
            p("free", R, range("0", "1"), ""),
        ],
        Vec::new(),
        4,
    )
    .unwrap();
    assert_eq!(s.order(), vec![2, 3, 1, 0]);
    assert_eq!(s.dependencies(0), vec![1, 2]);
    assert_eq!(small().order(), vec![0, 1, 3, 2]);
}

#[test]
fn activity_and_bounds_follow_na_rules() {
    let s = small();
    let mut c: Configuration = vec![None; 4];
    assert!(
        !s.is_active(1, &c),
        "n is NA, so n > 1 is NA, hence inactive"
    );
    assert_eq!(s.bounds(3, &c), None);
    assert_eq!(s.bounds(0, &c), Some((1.0, 3.0)));
    assert_eq!(s.bounds(1, &c), None, "categorical");
    c[0] = Some(Value::Int(2));
    assert!(s.is_active(1, &c));
    assert!(!s.is_active(2, &c), "mode is NA");
    assert_eq!(s.bounds(3, &c), Some((0.0, 1.0)));
    assert_eq!(s.bounds(2, &c), Some((0.0, 2.0)));
    c[1] = Some(Value::Text("b".into()));
    assert!(s.is_active(2, &c));
    assert!(s.is_active(3, &c));
    c[3] = Some(Value::Int(0));
    assert!(!s.is_forbidden(&c));
    c[0] = Some(Value::Int(3));
    assert!(s.is_forbidden(&c));
    c[0] = None;
    assert!(!s.is_forbidden(&c), "NA is not forbidden");
}

#[test]
fn integer_bounds_are_truncated() {
    let s = ParamSpace::new(
        vec![
            p("x", R, range("0", "10"), ""),
            p("k", I, range("0", "x / 4"), ""),
        ],
        Vec::new(),
        2,
    )
    .unwrap();
    let c = vec![Some(Value::Real(7.0)), None];
    assert_eq!(s.bounds(1, &c), Some((0.0, 1.0)));
}

#[test]
fn validate_reports_every_kind_of_problem() {
    let s = small();
    let good = vec![
        Some(Value::Int(2)),
        Some(Value::Text("b".into())),
        Some(Value::Real(1.25)),
        Some(Value::Int(1)),
    ];
    s.validate(&good).unwrap();
    let with = |k: usize, v: Option<Value>| {
        let mut c = good.clone();
        c[k] = v;
        c
    };
    let cases = [
        (with(0, Some(Value::Int(4))), "n", "allowed: 1 to 3"),
        (
            with(0, Some(Value::Real(2.0))),
            "n",
            "takes an integer value",
        ),
        (
            with(1, Some(Value::Text("c".into()))),
            "mode",
            "allowed: a, b",
        ),
        (
            with(2, Some(Value::Real(1.255))),
            "x",
            "more than 2 decimals",
        ),
        (with(2, Some(Value::Real(2.5))), "x", "allowed: 0 to 2"),
        (with(2, None), "x", "active"),
        (with(1, Some(Value::Text("a".into()))), "x", "inactive"),
        (with(3, Some(Value::Int(2))), "k", "allowed: 0 to 1"),
    ];
    for (c, name, needle) in cases {
        let e = s.validate(&c).unwrap_err();
        let text = e.to_string();
        assert!(
            matches!(&e, SpaceError::Param { name: n, .. } if n == name) && text.contains(needle),
            "{c:?}: {text}"
        );
    }
    assert!(s.validate(&good[..3].to_vec()).is_err());
}

#[test]
fn command_line_is_labels_and_values_in_file_order() {
    let s = small();
    let c = vec![
        Some(Value::Int(2)),
        Some(Value::Text("b".into())),
        Some(Value::Real(1.5)),
        Some(Value::Int(0)),
    ];
    assert_eq!(s.command_line(&c), "--n 2 --mode b --x 1.5 --k 0");
    assert_eq!(
        s.command_line(&vec![Some(Value::Int(1)), None, None, None]),
        "--n 1"
    );
    assert_eq!(s.format_number(0.10), "0.1");
    assert_eq!(s.format_number(3.0), "3");
    assert_eq!(s.format_number(-0.001), "0");
    assert_eq!(s.format_number(1e-2), "0.01");
    assert_eq!(s.format_number(123456789.125), "123456789.12");
    assert_eq!(s.round_real(0.125), 0.12);
    assert_eq!(s.round_real(0.675), 0.68);
    assert_eq!(s.round_real(2.0 / 3.0), 0.67);
    assert_eq!(s.round_real(-0.004), 0.0);
    assert!(s.round_real(-0.004).is_sign_positive());
}
