//! Integration tests of `coordinator::space`'s expressions through its public API: precedence,
//! R's NA logic, coercions, and property tests of the printer and of the expression and
//! parameter-file parsers.

use coordinator::space::expr::{BinOp, Func};
use coordinator::space::{
    Configuration, EvalValue, Expr, Value, chocolate, parse_expr, parse_parameter_file,
};
use proptest::prelude::*;

/// Evaluates `text` with `NumStates` and `S0` set (Chocolate grammar).
fn eval_with(text: &str, num_states: Option<i64>, s0: Option<&str>) -> EvalValue {
    let space = chocolate();
    let mut c: Configuration = vec![None; space.params.len()];
    c[space.index("NumStates").unwrap()] = num_states.map(Value::Int);
    c[space.index("S0").unwrap()] = s0.map(|s| Value::Text(s.into()));
    parse_expr(text).unwrap().eval(&space, &c)
}

fn eval(text: &str) -> EvalValue {
    eval_with(text, Some(4), Some("4"))
}

#[test]
fn precedence_is_r_s() {
    assert_eq!(
        parse_expr("!a == b").unwrap(),
        parse_expr("!(a == b)").unwrap()
    );
    assert_eq!(
        parse_expr("a & b | c").unwrap(),
        parse_expr("(a & b) | c").unwrap()
    );
    assert_eq!(eval("!NumStates == 4"), EvalValue::Bool(false));
    assert_eq!(eval("FALSE & TRUE | TRUE"), EvalValue::Bool(true));
    assert_eq!(eval("TRUE | TRUE & FALSE"), EvalValue::Bool(true));
    assert_eq!(eval("2 + 3 * 4 %% 3"), EvalValue::Num(5.0));
}

#[test]
fn na_follows_r_three_valued_logic() {
    assert_eq!(eval("NA & FALSE"), EvalValue::Bool(false));
    assert_eq!(eval("NA | TRUE"), EvalValue::Bool(true));
    assert_eq!(eval("NA & TRUE"), EvalValue::Na);
    assert_eq!(eval("NA | FALSE"), EvalValue::Na);
    assert_eq!(
        eval_with("as.numeric(S0) == 4", Some(4), None),
        EvalValue::Na
    );
    assert_eq!(
        eval_with("NumStates > 1 & S0 == 4", Some(1), None),
        EvalValue::Bool(false)
    );
    assert_eq!(eval_with("NumStates - 2", None, None), EvalValue::Na);
}

#[test]
fn in_and_as_numeric_work_on_categorical_values() {
    assert_eq!(
        eval("as.numeric(S0) %in% c(0, 1, 2, 5)"),
        EvalValue::Bool(false)
    );
    assert_eq!(eval("as.numeric(S0) %in% c(3, 4)"), EvalValue::Bool(true));
    assert_eq!(eval("S0 %in% c('4')"), EvalValue::Bool(true));
    assert_eq!(eval("as.numeric(S0) == 4"), EvalValue::Bool(true));
    assert_eq!(eval("as.numeric(S0) + 1"), EvalValue::Num(5.0));
    assert_eq!(
        eval("S0 == 4"),
        EvalValue::Bool(true),
        "4 is compared as \"4\""
    );
    assert_eq!(
        eval("S0 > 10"),
        EvalValue::Bool(true),
        "\"4\" > \"10\" as strings, as in R"
    );
    assert_eq!(eval("as.numeric(S0) > 10"), EvalValue::Bool(false));
}

#[test]
fn arithmetic_bounds_evaluate() {
    assert_eq!(eval("NumStates-2"), EvalValue::Num(2.0));
    assert_eq!(eval("min(NumStates, 3) + max(1, 2)"), EvalValue::Num(5.0));
    assert_eq!(eval("round(NumStates / 3)"), EvalValue::Num(1.0));
    assert_eq!(eval("round(2.5) + round(0.125, 2)"), EvalValue::Num(2.12));
    assert_eq!(
        eval("floor(NumStates / 3) + ceiling(NumStates / 3) + trunc(-1.5)"),
        EvalValue::Num(2.0)
    );
    let space = chocolate();
    let mut c: Configuration = vec![None; space.params.len()];
    c[0] = Some(Value::Int(3));
    assert_eq!(
        space.bounds(space.index("N2x1").unwrap(), &c),
        Some((0.0, 1.0))
    );
}

fn leaf() -> impl Strategy<Value = Expr> {
    let names = vec![
        "a", "S0", "N0x0", "x.y", ".w", "_z", "TRUE", "9lives", "in", "min",
    ];
    prop_oneof![
        (-2000i32..2000, 0i32..4).prop_map(|(m, d)| Expr::Num(f64::from(m) / 10f64.powi(d))),
        "[a-z '\"\\\\#\n\t%]{0,4}".prop_map(Expr::Str),
        any::<bool>().prop_map(Expr::Bool),
        Just(Expr::Na),
        prop::sample::select(names).prop_map(Expr::param),
    ]
}

fn expression() -> impl Strategy<Value = Expr> {
    leaf().prop_recursive(5, 48, 3, |inner| {
        prop_oneof![
            inner.clone().prop_map(|e| Expr::Not(Box::new(e))),
            inner.clone().prop_map(|e| Expr::Neg(Box::new(e))),
            (
                prop::sample::select(BinOp::ALL.to_vec()),
                inner.clone(),
                inner.clone()
            )
                .prop_map(|(op, l, r)| Expr::binary(op, l, r)),
            (inner.clone(), prop::collection::vec(inner.clone(), 0..3)).prop_map(|(v, set)| {
                Expr::In {
                    value: Box::new(v),
                    set,
                }
            }),
            (
                prop::sample::select(Func::ALL.to_vec()),
                prop::collection::vec(inner, 1..3)
            )
                .prop_map(|(func, mut args)| {
                    args.truncate(func.arity().1);
                    Expr::Call { func, args }
                }),
        ]
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn printed_expressions_parse_back_to_the_same_tree(e in expression()) {
        let text = e.to_string();
        let back = parse_expr(&text).map_err(|err| TestCaseError::fail(format!("{text}: {err}")))?;
        prop_assert_eq!(back, e, "{}", text);
    }

    #[test]
    fn the_parser_never_panics_on_random_strings(s in any::<String>()) {
        let _ = parse_expr(&s);
    }

    #[test]
    fn the_parser_never_panics_on_near_expressions(
        s in "[a-z0-9 ()!&|=<>%+*/,.'\"`\\\\-]{0,60}"
    ) {
        if let Ok(e) = parse_expr(&s) {
            prop_assert_eq!(parse_expr(&e.to_string()).ok(), Some(e));
        }
    }

    #[test]
    fn the_file_reader_never_panics(s in "[a-z0-9 ()\"'|,#\\[\\]=\n-]{0,80}") {
        let _ = parse_parameter_file(&s);
    }
}
