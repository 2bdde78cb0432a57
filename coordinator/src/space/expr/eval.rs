//! Evaluating an expression on a (partial) configuration with R's three-valued logic (the
//! rules are on [`EvalValue`]).

use super::{BinOp, Expr, Func};
use crate::space::{Configuration, ParamSpace, Value};

/// The value of an expression.
///
/// Values are numbers, strings, logicals or NA. The rules follow R on single values:
///
/// * A parameter that is inactive or not yet set is NA. Categorical and ordinal values are
///   strings; integer and real values are numbers.
/// * NA propagates through arithmetic, comparisons, `!` and the functions (except `is.na`).
///   `&` is FALSE if either side is FALSE, else NA if either side is NA; `|` is TRUE if either
///   side is TRUE, else NA if either side is NA. `x %in% c(...)` is never NA: NA matches NA.
/// * Comparisons are numeric when both sides are numbers or logicals; when one side is a
///   string, the other is converted to a string as R's `as.character` would (`4` to `"4"`,
///   `TRUE` to `"TRUE"`) and the strings are compared (by byte order for `<`, where R would use
///   the locale's collation). `%in%` matches the same way.
/// * Arithmetic turns logicals into 0/1; a string operand (an error in R) gives NA, and so does a
///   NaN result (`0/0`, `x %% 0`). `as.numeric("4")` is 4, `as.numeric("a")` is NA.
/// * In a logical context (`&`, `|`, `!`, a condition) a number is TRUE when non-zero, and the
///   strings `"TRUE"`/`"true"`/`"T"`/`"True"` and their FALSE counterparts are logicals; other
///   strings are NA.
#[derive(Debug, Clone, PartialEq)]
pub enum EvalValue {
    /// A number.
    Num(f64),
    /// A string (the value of a categorical or ordinal parameter, or a literal).
    Text(String),
    /// A logical.
    Bool(bool),
    /// R's NA: unknown, or an inactive parameter.
    Na,
}

impl EvalValue {
    /// The value as a logical, as R's `as.logical` (`None` for NA).
    pub fn truth(&self) -> Option<bool> {
        match self {
            EvalValue::Bool(b) => Some(*b),
            EvalValue::Num(x) if x.is_nan() => None,
            EvalValue::Num(x) => Some(*x != 0.0),
            EvalValue::Text(s) => match s.as_str() {
                "TRUE" | "true" | "T" | "True" => Some(true),
                "FALSE" | "false" | "F" | "False" => Some(false),
                _ => None,
            },
            EvalValue::Na => None,
        }
    }

    /// The value as a number, as R's `as.numeric` (`None` for NA or a non-numeric string).
    pub fn number(&self) -> Option<f64> {
        match self {
            EvalValue::Num(x) if x.is_nan() => None,
            EvalValue::Num(x) => Some(*x),
            EvalValue::Bool(b) => Some(f64::from(u8::from(*b))),
            EvalValue::Text(s) => parse_r_number(s),
            EvalValue::Na => None,
        }
    }

    /// The value as R's `as.character` would write it (`None` for NA).
    fn text(&self) -> Option<String> {
        match self {
            EvalValue::Text(s) => Some(s.clone()),
            EvalValue::Bool(b) => Some(if *b { "TRUE" } else { "FALSE" }.to_owned()),
            EvalValue::Num(x) if x.is_nan() => None,
            EvalValue::Num(x) => Some(r_character(*x)),
            EvalValue::Na => None,
        }
    }

    /// A number for arithmetic: strings (an R error) and NA give `None`.
    fn arith(&self) -> Option<f64> {
        match self {
            EvalValue::Text(_) => None,
            other => other.number(),
        }
    }
}

/// `as.numeric` of a string: surrounding blanks allowed, `Inf`/`-Inf` recognised.
fn parse_r_number(s: &str) -> Option<f64> {
    let t = s.trim();
    match t {
        "Inf" | "+Inf" => Some(f64::INFINITY),
        "-Inf" => Some(f64::NEG_INFINITY),
        _ if t
            .chars()
            .any(|c| c.is_ascii_alphabetic() && c != 'e' && c != 'E') =>
        {
            None
        }
        _ => t.parse::<f64>().ok().filter(|x| x.is_finite()),
    }
}

/// A number as R's `as.character` writes it: 15 significant digits, integers without a point.
fn r_character(x: f64) -> String {
    if x.is_infinite() {
        return if x > 0.0 { "Inf" } else { "-Inf" }.to_owned();
    }
    if x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let rounded: f64 = format!("{x:.14e}").parse().unwrap_or(x);
    format!("{rounded}")
}

fn num(x: f64) -> EvalValue {
    if x.is_nan() {
        EvalValue::Na
    } else {
        EvalValue::Num(x)
    }
}

/// Whether two non-NA values match as `==` or `%in%` would.
fn same(a: &EvalValue, b: &EvalValue) -> Option<bool> {
    compare(a, b).map(|o| o == std::cmp::Ordering::Equal)
}

/// Orders two values: numerically if both are numbers or logicals, else as strings.
fn compare(a: &EvalValue, b: &EvalValue) -> Option<std::cmp::Ordering> {
    let textual = matches!(a, EvalValue::Text(_)) || matches!(b, EvalValue::Text(_));
    if textual {
        Some(a.text()?.cmp(&b.text()?))
    } else {
        a.number()?.partial_cmp(&b.number()?)
    }
}

/// R's `%%`: the result has the sign of the divisor.
fn r_mod(x: f64, y: f64) -> f64 {
    x - (x / y).floor() * y
}

/// R's `round(x, digits)`, with halves to even at 0 digits.
fn r_round(x: f64, digits: f64) -> f64 {
    if digits == 0.0 {
        return x.round_ties_even();
    }
    let d = digits.trunc().clamp(-308.0, 308.0) as i32;
    if d > 0 {
        format!("{x:.prec$}", prec = d as usize)
            .parse()
            .unwrap_or(x)
    } else {
        let scale = 10f64.powi(-d);
        (x / scale).round_ties_even() * scale
    }
}

impl Expr {
    /// Evaluates the expression on `config` (indexed like `space.params`; unset and
    /// out-of-range entries are NA). See [`EvalValue`] for the rules.
    pub fn eval(&self, space: &ParamSpace, config: &Configuration) -> EvalValue {
        match self {
            Expr::Num(x) => num(*x),
            Expr::Str(s) => EvalValue::Text(s.clone()),
            Expr::Bool(b) => EvalValue::Bool(*b),
            Expr::Na => EvalValue::Na,
            Expr::Param(name) => {
                let value = space
                    .index(name)
                    .and_then(|i| config.get(i))
                    .and_then(|v| v.as_ref());
                match value {
                    Some(Value::Text(s)) => EvalValue::Text(s.clone()),
                    Some(Value::Int(i)) => EvalValue::Num(*i as f64),
                    Some(Value::Real(x)) => num(*x),
                    None => EvalValue::Na,
                }
            }
            Expr::Not(x) => match x.eval(space, config).truth() {
                Some(b) => EvalValue::Bool(!b),
                None => EvalValue::Na,
            },
            Expr::Neg(x) => match x.eval(space, config).arith() {
                Some(v) => num(-v),
                None => EvalValue::Na,
            },
            Expr::Binary { op, lhs, rhs } => {
                let a = lhs.eval(space, config);
                let b = rhs.eval(space, config);
                binary(*op, &a, &b)
            }
            Expr::In { value, set } => {
                let v = value.eval(space, config);
                let found = set.iter().any(|e| {
                    let w = e.eval(space, config);
                    match (&v, &w) {
                        (EvalValue::Na, EvalValue::Na) => true,
                        (EvalValue::Na, _) | (_, EvalValue::Na) => false,
                        _ => same(&v, &w).unwrap_or(false),
                    }
                });
                EvalValue::Bool(found)
            }
            Expr::Call { func, args } => {
                let vals: Vec<EvalValue> = args.iter().map(|a| a.eval(space, config)).collect();
                call(*func, &vals)
            }
        }
    }
}

fn binary(op: BinOp, a: &EvalValue, b: &EvalValue) -> EvalValue {
    use std::cmp::Ordering::{Equal, Greater, Less};
    match op {
        BinOp::And => match (a.truth(), b.truth()) {
            (Some(false), _) | (_, Some(false)) => EvalValue::Bool(false),
            (Some(true), Some(true)) => EvalValue::Bool(true),
            _ => EvalValue::Na,
        },
        BinOp::Or => match (a.truth(), b.truth()) {
            (Some(true), _) | (_, Some(true)) => EvalValue::Bool(true),
            (Some(false), Some(false)) => EvalValue::Bool(false),
            _ => EvalValue::Na,
        },
        _ if op.is_comparison() => {
            let Some(ord) = compare(a, b) else {
                return EvalValue::Na;
            };
            EvalValue::Bool(match op {
                BinOp::Eq => ord == Equal,
                BinOp::Ne => ord != Equal,
                BinOp::Lt => ord == Less,
                BinOp::Le => ord != Greater,
                BinOp::Gt => ord == Greater,
                _ => ord != Less,
            })
        }
        _ => {
            let (Some(x), Some(y)) = (a.arith(), b.arith()) else {
                return EvalValue::Na;
            };
            num(match op {
                BinOp::Add => x + y,
                BinOp::Sub => x - y,
                BinOp::Mul => x * y,
                BinOp::Div => x / y,
                _ => r_mod(x, y),
            })
        }
    }
}

fn call(func: Func, vals: &[EvalValue]) -> EvalValue {
    if func == Func::IsNa {
        return EvalValue::Bool(matches!(vals.first(), None | Some(EvalValue::Na)));
    }
    let first = vals.first().cloned().unwrap_or(EvalValue::Na);
    match func {
        Func::AsNumeric => first.number().map_or(EvalValue::Na, num),
        Func::AsInteger => first
            .number()
            .filter(|x| x.abs() < 2_147_483_648.0)
            .map_or(EvalValue::Na, |x| num(x.trunc())),
        Func::Min | Func::Max => {
            let mut acc: Option<f64> = None;
            for v in vals {
                let Some(x) = v.arith() else {
                    return EvalValue::Na;
                };
                acc = Some(match acc {
                    None => x,
                    Some(a) if func == Func::Min => a.min(x),
                    Some(a) => a.max(x),
                });
            }
            acc.map_or(EvalValue::Na, num)
        }
        Func::Round => {
            let digits = match vals.get(1) {
                None => 0.0,
                Some(d) => match d.arith() {
                    Some(d) => d,
                    None => return EvalValue::Na,
                },
            };
            first
                .arith()
                .map_or(EvalValue::Na, |x| num(r_round(x, digits)))
        }
        Func::Floor => first.arith().map_or(EvalValue::Na, |x| num(x.floor())),
        Func::Ceiling => first.arith().map_or(EvalValue::Na, |x| num(x.ceil())),
        _ => first.arith().map_or(EvalValue::Na, |x| num(x.trunc())),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::space::parse_expr;

    fn ev(s: &str) -> EvalValue {
        let space = ParamSpace::new(Vec::new(), Vec::new(), 4).unwrap();
        parse_expr(s).unwrap().eval(&space, &Vec::new())
    }

    #[test]
    fn three_valued_logic() {
        assert_eq!(ev("NA & FALSE"), EvalValue::Bool(false));
        assert_eq!(ev("NA & TRUE"), EvalValue::Na);
        assert_eq!(ev("NA | TRUE"), EvalValue::Bool(true));
        assert_eq!(ev("NA | FALSE"), EvalValue::Na);
        assert_eq!(ev("!NA"), EvalValue::Na);
        assert_eq!(ev("NA == 1"), EvalValue::Na);
        assert_eq!(ev("NA %in% c(1, NA)"), EvalValue::Bool(true));
        assert_eq!(ev("NA %in% c(1, 2)"), EvalValue::Bool(false));
        assert_eq!(ev("is.na(NA + 1)"), EvalValue::Bool(true));
    }

    #[test]
    fn coercions_follow_r() {
        assert_eq!(ev("'4' == 4"), EvalValue::Bool(true));
        assert_eq!(ev("'10' < 9"), EvalValue::Bool(true)); // string comparison
        assert_eq!(ev("as.numeric('10') < 9"), EvalValue::Bool(false));
        assert_eq!(ev("as.numeric('x')"), EvalValue::Na);
        assert_eq!(ev("as.integer('3.7')"), EvalValue::Num(3.0));
        assert_eq!(ev("TRUE + TRUE"), EvalValue::Num(2.0));
        assert_eq!(ev("'a' + 1"), EvalValue::Na);
        assert_eq!(ev("'0' %in% c(0, 1)"), EvalValue::Bool(true));
        assert_eq!(ev("0.5 == '0.5'"), EvalValue::Bool(true));
        assert_eq!(ev("TRUE == 'TRUE'"), EvalValue::Bool(true));
    }

    #[test]
    fn arithmetic_follows_r() {
        assert_eq!(ev("-7 %% 3"), EvalValue::Num(2.0));
        assert_eq!(ev("7 %% -3"), EvalValue::Num(-2.0));
        assert_eq!(ev("5 %% 0"), EvalValue::Na);
        assert_eq!(ev("round(2.5)"), EvalValue::Num(2.0));
        assert_eq!(ev("round(3.5)"), EvalValue::Num(4.0));
        assert_eq!(ev("round(1.23456, 2)"), EvalValue::Num(1.23));
        assert_eq!(ev("round(1234, -2)"), EvalValue::Num(1200.0));
        assert_eq!(ev("min(3, 1, 2) + max(1, 5)"), EvalValue::Num(6.0));
        assert_eq!(
            ev("floor(-1.5) + ceiling(1.2) + trunc(-1.7)"),
            EvalValue::Num(-1.0)
        );
        assert_eq!(ev("1 / 0"), EvalValue::Num(f64::INFINITY));
    }

    #[test]
    fn r_character_matches_r() {
        assert_eq!(r_character(4.0), "4");
        assert_eq!(r_character(0.5), "0.5");
        assert_eq!(r_character(1.0 / 3.0), "0.333333333333333");
        assert_eq!(r_character(-2.0), "-2");
    }
}
