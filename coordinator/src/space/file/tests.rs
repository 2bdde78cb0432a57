//! Unit tests of the parameter-file reader and writer and of the side files.

use super::*;
use crate::space::{Value, chocolate};

const FULL: &str = r#"
# Every feature of the format.
algo     "--algo "   c  (fast, "slow one", 'x#y')    # a comment after a line
level    "--level="  o  (low, mid, high)
n        "-n "       i  (1, 10)
rate     "--rate "   r,log (0.001, 1)  | algo == "fast"
pop      "--pop "    i,log (2, 100)
k        "--k "      i  (0, n-2)       | n > 2 & level %in% c("mid", "high")
j        "--j "      i  ("n - 1", "max(n, 5) + 1")
[forbidden]
n == 10 & algo == "x#y"  # not this one
[global]
digits = 3
"#;

#[test]
fn a_file_with_every_feature_reads_as_expected() {
    let s = parse_parameter_file(FULL).unwrap();
    assert_eq!(s.digits, 3);
    assert_eq!(s.params.len(), 7);
    let algo = &s.params[0];
    assert_eq!(algo.label, "--algo ");
    assert_eq!(
        algo.domain,
        Domain::Values(vec!["fast".into(), "slow one".into(), "x#y".into()])
    );
    assert_eq!(s.params[1].ty, ParamType::Ordinal);
    assert_eq!(s.params[1].label, "--level=");
    assert!(s.params[3].log && s.params[3].ty == ParamType::Real);
    assert!(s.params[4].log && s.params[4].ty == ParamType::Integer);
    assert_eq!(
        s.params[5].domain,
        Domain::Range {
            lower: parse_expr("0").unwrap(),
            upper: parse_expr("n - 2").unwrap(),
        }
    );
    assert_eq!(
        s.params[6].domain,
        Domain::Range {
            lower: parse_expr("n-1").unwrap(),
            upper: parse_expr("max(n,5)+1").unwrap(),
        }
    );
    assert_eq!(
        s.params[5].condition,
        Some(parse_expr("n > 2 & level %in% c('mid', 'high')").unwrap())
    );
    assert_eq!(
        s.forbidden,
        vec![parse_expr("n == 10 & algo == 'x#y'").unwrap()]
    );
    assert_eq!(s.order()[..5], [0, 1, 2, 4, 3]);
    let c = vec![
        Some(Value::Text("x#y".into())),
        Some(Value::Text("mid".into())),
        Some(Value::Int(10)),
        None,
        Some(Value::Int(3)),
        Some(Value::Int(8)),
        Some(Value::Int(9)),
    ];
    s.validate(&c).unwrap();
    assert!(s.is_forbidden(&c));
    assert_eq!(parse_parameter_file(&write_parameter_file(&s)).unwrap(), s);
}

#[test]
fn malformed_files_name_the_line() {
    let cases = [
        (
            "a \"--a \" i (1, 3)\nb-c \"--b \" i (1, 2)",
            2,
            "name `b-c` is invalid",
        ),
        ("a --a i (1, 3)", 1, "label in double quotes"),
        ("a \"--a i (1, 3)", 1, "no closing double quote"),
        ("a \"--a \" x (1, 3)", 1, "unknown type `x`"),
        ("a \"--a \" i 1, 3", 1, "domain in parentheses"),
        ("a \"--a \" i (1, 3", 1, "no closing `)`"),
        ("a \"--a \" i (1, 2, 3)", 1, "exactly two bounds"),
        ("a \"--a \" i (1, 3) junk", 1, "`| <condition>`"),
        ("a \"--a \" i (1, 3) |", 1, "empty condition"),
        ("a \"--a \" i (1, 3) | a ==", 1, "condition"),
        ("a \"--a \" c (x, , y)", 1, "empty value"),
        ("a \"--a \" c (x y)", 1, "must be quoted"),
        (
            "\n\na \"--a \" i (1, 3)\na \"--b \" i (1, 3)",
            4,
            "already defined on line 3",
        ),
        ("a \"--a \" i (3, 1)", 1, "lower bound must be below"),
        ("a \"--a \" i (1, 3) | b > 0\n# end", 1, "not a parameter"),
        ("a \"--a \" i (1, 3)\n[params]", 2, "unknown section"),
        (
            "a \"--a \" i (1, 3)\n[forbidden]\na >",
            3,
            "forbidden expression",
        ),
        (
            "a \"--a \" i (1, 3)\n[forbidden]\nb > 1",
            3,
            "`b` is not a parameter",
        ),
        ("a \"--a \" i (1, 3)\n[global]\ndigits = 0", 3, "1 to 15"),
        (
            "a \"--a \" i (1, 3)\n[global]\nseed = 1",
            3,
            "allowed: digits",
        ),
        ("a \"--a \" i (1, 3)\n[global]\ndigits", 3, "key = value"),
        ("a \"--a \" i (1, b)\nb \"--b \" i (1, a)", 1, "cycle"),
    ];
    for (text, line, needle) in cases {
        match parse_parameter_file(text) {
            Err(e @ SpaceError::Line { line: l, .. }) => {
                assert!(l == line && e.to_string().contains(needle), "{text:?}: {e}");
            }
            other => panic!("{text:?}: {other:?}"),
        }
    }
}

#[test]
fn written_files_read_back_equal() {
    let s = chocolate();
    let text = write_parameter_file(&s);
    let line = text.lines().find(|l| l.starts_with("N0x0 ")).unwrap();
    assert!(
        line.contains("\"--n0x0 \"") && line.contains(" i (0, NumStates - 2) "),
        "{line}"
    );
    assert!(
        line.ends_with("| as.numeric(NumConnections0) > 0"),
        "{line}"
    );
    assert_eq!(parse_parameter_file(&text).unwrap(), s);
    let v = Param {
        name: "v".into(),
        label: "".into(),
        ty: ParamType::Categorical,
        log: false,
        domain: Domain::Values(vec![
            "a b".into(),
            "it's".into(),
            "say \"hi\"".into(),
            "#".into(),
        ]),
        condition: None,
    };
    let w = Param {
        name: "w".into(),
        label: "--w=".into(),
        condition: Some(parse_expr("'#' != v | v == \"say \\\"hi\\\"\"").unwrap()),
        ..v.clone()
    };
    let odd = ParamSpace::new(vec![v, w], vec![parse_expr("v == \"a b\"").unwrap()], 7).unwrap();
    assert_eq!(
        parse_parameter_file(&write_parameter_file(&odd)).unwrap(),
        odd
    );
}

#[test]
fn strip_comment_respects_quotes() {
    assert_eq!(strip_comment("a # b"), "a ");
    assert_eq!(strip_comment("a \"#\" # b"), "a \"#\" ");
    assert_eq!(strip_comment("a '\\'#' # b"), "a '\\'#' ");
}

#[test]
fn dependency_files_replace_the_upper_bound() {
    let mut s = parse_parameter_file(
        "NumStates \"--nstates \" i (1, 4)\nN0x0 \"--n0x0 \" i (0, 3) | NumStates > 1\n",
    )
    .unwrap();
    apply_dependency_file(
        &mut s,
        "# AutoMoDe depend_config.txt\nN0x0 (|NumStates-2)\n",
    )
    .unwrap();
    assert_eq!(
        s.params[1].domain,
        Domain::Range {
            lower: parse_expr("0").unwrap(),
            upper: parse_expr("NumStates - 2").unwrap(),
        }
    );
    assert_eq!(s.order(), vec![0, 1]);
    apply_dependency_file(&mut s, "N0x0 (\"NumStates - 3\"|)").unwrap();
    assert_eq!(
        s.params[1].domain,
        Domain::Range {
            lower: parse_expr("NumStates - 3").unwrap(),
            upper: parse_expr("NumStates - 2").unwrap(),
        }
    );
    let before = s.clone();
    for (text, needle) in [
        ("\nX (|1)", "line 2: `X` is not a parameter"),
        ("N0x0 |NumStates", "expected `N0x0 (<lower>|<upper>)`"),
        ("N0x0 (NumStates)", "one `|`"),
        ("N0x0 (|NumStates +)", "upper bound"),
        (
            "NumStates (|N0x0)",
            "line 1: parameter `NumStates`: dependency cycle",
        ),
    ] {
        let e = apply_dependency_file(&mut s, text).unwrap_err().to_string();
        assert!(e.contains(needle), "{text}: {e}");
        assert_eq!(s, before);
    }
}

#[test]
fn forbidden_files_add_expressions() {
    let mut s = parse_parameter_file("a \"--a \" i (1, 3)").unwrap();
    assert_eq!(parse_forbidden_file("# x\n\na == 1\n").unwrap().len(), 1);
    apply_forbidden_file(&mut s, "a == 1 # one\na == 2").unwrap();
    assert_eq!(s.forbidden.len(), 2);
    let e = apply_forbidden_file(&mut s, "a == 3\n\nb == 1").unwrap_err();
    assert!(e.to_string().starts_with("line 3:"), "{e}");
    assert_eq!(s.forbidden.len(), 2);
    let e = parse_forbidden_file("a ==").unwrap_err();
    assert!(
        e.to_string().starts_with("line 1: forbidden expression"),
        "{e}"
    );
}

#[test]
fn irace3_files_have_no_sections_and_say_where_digits_and_forbidden_go() {
    let s = chocolate();
    let text = write_parameter_file_for(&s, IraceVersion::Irace3);
    assert!(
        !text.lines().any(|l| l.trim_start().starts_with('[')),
        "{text}"
    );
    assert!(text.contains("`digits = 2`"), "{text}");
    assert_eq!(text.matches("forbiddenFile").count(), 0, "{text}");
    // Read back, only the digits differ: irace 3.x takes them from the scenario.
    let back = parse_parameter_file(&text).unwrap();
    assert_eq!(back.digits, DEFAULT_DIGITS);
    assert_eq!(back.params, s.params);
    assert_eq!(IraceVersion::default(), IraceVersion::Irace3);

    let f = parse_parameter_file(FULL).unwrap();
    let text = write_parameter_file_for(&f, IraceVersion::Irace3);
    assert!(text.contains("forbiddenFile"), "{text}");
    let back = parse_parameter_file(&text).unwrap();
    assert!(back.forbidden.is_empty());
    assert_eq!(back.params, f.params);
    // The commented expressions are a forbidden file once uncommented.
    let listed: String = text
        .lines()
        .filter_map(|l| l.strip_prefix("#   "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert_eq!(parse_forbidden_file(&listed).unwrap(), f.forbidden);
}

#[test]
fn irace4_files_round_trip() {
    for s in [chocolate(), parse_parameter_file(FULL).unwrap()] {
        let text = write_parameter_file_for(&s, IraceVersion::Irace4);
        assert!(text.contains("\n[global]\ndigits = "), "{text}");
        assert_eq!(text, write_parameter_file(&s));
        assert_eq!(parse_parameter_file(&text).unwrap(), s);
    }
}
