//! The recursive-descent parser of the expression language (see the
//! [module docs](super) for the grammar and R's operator precedence).

use super::lex::{Tok, Token, expr_error, lex};
use super::{BinOp, Expr, Func, MAX_DEPTH, MAX_NESTING};
use crate::space::SpaceError;

/// What the parser expects where an operand is missing, for messages.
const OPERAND: &str = "a number, a string, TRUE, FALSE, NA, a parameter name, a function call, \
                       `(`, `!` or `-`";

/// Parses an R expression of the supported subset.
///
/// Errors ([`SpaceError::Expr`]) give the 1-based column and the offending token, and list what
/// was expected. This never panics, and deep nesting is an error rather than a stack overflow
/// (see [`MAX_NESTING`] and [`MAX_DEPTH`]).
pub fn parse_expr(text: &str) -> Result<Expr, SpaceError> {
    let tokens = lex(text)?;
    let mut p = Parser {
        src: text,
        tokens,
        pos: 0,
        nesting: 0,
    };
    if p.tokens.is_empty() {
        return Err(p.error_at(0, format!("empty expression; expected {OPERAND}")));
    }
    let (e, _) = p.or()?;
    if p.pos < p.tokens.len() {
        let t = p.tokens[p.pos].clone();
        return Err(p.error_tok(
            &t,
            "unexpected token after a complete expression; expected an operator \
             (| & == != < <= > >= + - * / %% %in%) or the end",
        ));
    }
    Ok(e)
}

/// The parser state. Every level returns the expression with its tree depth.
struct Parser<'a> {
    src: &'a str,
    tokens: Vec<Token>,
    pos: usize,
    /// Current recursion depth, bounded by [`MAX_NESTING`].
    nesting: usize,
}

type Parsed = Result<(Expr, usize), SpaceError>;

impl Parser<'_> {
    fn error_at(&self, byte: usize, message: String) -> SpaceError {
        expr_error(self.src, byte, message)
    }

    fn error_tok(&self, t: &Token, what: &str) -> SpaceError {
        let text = &self.src[t.start..t.end];
        self.error_at(t.start, format!("`{text}`: {what}"))
    }

    /// An error at the current token, or at the end of the text.
    fn error_here(&self, what: &str) -> SpaceError {
        match self.tokens.get(self.pos) {
            Some(t) => self.error_tok(t, what),
            None => self.error_at(self.src.len(), format!("end of expression: {what}")),
        }
    }

    fn peek_sym(&self) -> Option<&'static str> {
        match self.tokens.get(self.pos) {
            Some(Token {
                tok: Tok::Sym(s), ..
            }) => Some(s),
            _ => None,
        }
    }

    fn eat(&mut self, syms: &[&str]) -> Option<&'static str> {
        let s = self.peek_sym().filter(|s| syms.contains(s))?;
        self.pos += 1;
        Some(s)
    }

    fn expect(&mut self, sym: &str, what: &str) -> Result<(), SpaceError> {
        match self.eat(&[sym]) {
            Some(_) => Ok(()),
            None => Err(self.error_here(what)),
        }
    }

    /// Enters one level of recursion.
    fn enter(&mut self) -> Result<(), SpaceError> {
        self.nesting += 1;
        if self.nesting > MAX_NESTING {
            return Err(self.error_here(&format!(
                "expression nested too deeply (more than {MAX_NESTING} levels of parentheses, \
                 calls and prefix operators)"
            )));
        }
        Ok(())
    }

    /// Builds a binary node, checking the tree depth.
    fn join(&self, op: BinOp, (l, dl): (Expr, usize), (r, dr): (Expr, usize)) -> Parsed {
        let d = dl.max(dr) + 1;
        if d > MAX_DEPTH {
            return Err(self.error_here(&format!(
                "expression nested too deeply (more than {MAX_DEPTH} levels)"
            )));
        }
        Ok((Expr::binary(op, l, r), d))
    }

    /// A chain of left-associative operators at one level.
    fn chain(&mut self, ops: &[(&str, BinOp)], next: fn(&mut Self) -> Parsed) -> Parsed {
        let syms: Vec<&str> = ops.iter().map(|(s, _)| *s).collect();
        let mut lhs = next(self)?;
        while let Some(s) = self.eat(&syms) {
            let op = ops.iter().find(|(t, _)| *t == s).map(|(_, o)| *o);
            let rhs = next(self)?;
            lhs = self.join(op.unwrap_or(BinOp::Or), lhs, rhs)?;
        }
        Ok(lhs)
    }

    fn or(&mut self) -> Parsed {
        self.chain(&[("|", BinOp::Or), ("||", BinOp::Or)], Self::and)
    }

    fn and(&mut self) -> Parsed {
        self.chain(&[("&", BinOp::And), ("&&", BinOp::And)], Self::not)
    }

    /// `!` binds looser than comparisons: `!a == b` is `!(a == b)`.
    fn not(&mut self) -> Parsed {
        if self.eat(&["!"]).is_none() {
            return self.comparison();
        }
        self.enter()?;
        let (x, d) = self.not()?;
        self.nesting -= 1;
        Ok((Expr::Not(Box::new(x)), d + 1))
    }

    fn comparison(&mut self) -> Parsed {
        const CMP: [(&str, BinOp); 6] = [
            ("==", BinOp::Eq),
            ("!=", BinOp::Ne),
            ("<=", BinOp::Le),
            (">=", BinOp::Ge),
            ("<", BinOp::Lt),
            (">", BinOp::Gt),
        ];
        let syms = CMP.map(|(s, _)| s);
        let lhs = self.additive()?;
        let Some(s) = self.eat(&syms) else {
            return Ok(lhs);
        };
        let op = CMP.iter().find(|(t, _)| *t == s).map_or(BinOp::Eq, |c| c.1);
        let rhs = self.additive()?;
        if self.peek_sym().is_some_and(|s| syms.contains(&s)) {
            return Err(self
                .error_here("comparisons do not chain in R; add parentheses, e.g. (a == b) == c"));
        }
        self.join(op, lhs, rhs)
    }

    fn additive(&mut self) -> Parsed {
        self.chain(
            &[("+", BinOp::Add), ("-", BinOp::Sub)],
            Self::multiplicative,
        )
    }

    fn multiplicative(&mut self) -> Parsed {
        self.chain(&[("*", BinOp::Mul), ("/", BinOp::Div)], Self::special)
    }

    /// `%%` and `%in%`, left-associative, tighter than `*` and `/`.
    fn special(&mut self) -> Parsed {
        let mut lhs = self.unary()?;
        while let Some(s) = self.eat(&["%%", "%in%"]) {
            if s == "%%" {
                let rhs = self.unary()?;
                lhs = self.join(BinOp::Mod, lhs, rhs)?;
                continue;
            }
            let (set, ds) = self.set()?;
            let d = lhs.1.max(ds) + 1;
            if d > MAX_DEPTH {
                return Err(self.error_here("expression nested too deeply"));
            }
            lhs = (
                Expr::In {
                    value: Box::new(lhs.0),
                    set,
                },
                d,
            );
        }
        Ok(lhs)
    }

    /// The right operand of `%in%`: `c(...)` or a single operand.
    fn set(&mut self) -> Result<(Vec<Expr>, usize), SpaceError> {
        let is_c = matches!(self.tokens.get(self.pos), Some(Token { tok: Tok::Name(n), .. }) if n == "c")
            && matches!(
                self.tokens.get(self.pos + 1),
                Some(Token {
                    tok: Tok::Sym("("),
                    ..
                })
            );
        if is_c {
            self.pos += 2;
            return self.arguments();
        }
        let (e, d) = self.unary()?;
        Ok((vec![e], d))
    }

    fn unary(&mut self) -> Parsed {
        let Some(s) = self.eat(&["-", "+", "!"]) else {
            return self.primary();
        };
        if s == "-"
            && let Some(Token {
                tok: Tok::Num(x), ..
            }) = self.tokens.get(self.pos)
        {
            let x = -*x;
            self.pos += 1;
            return Ok((Expr::Num(x), 1));
        }
        self.enter()?;
        let result = match s {
            "-" => self.unary().map(|(x, d)| (Expr::Neg(Box::new(x)), d + 1)),
            "+" => self.unary(),
            // `!` in operand position reaches up to the next `&` or `|`, as in R.
            _ => self.not().map(|(x, d)| (Expr::Not(Box::new(x)), d + 1)),
        };
        self.nesting -= 1;
        result
    }

    fn primary(&mut self) -> Parsed {
        let Some(t) = self.tokens.get(self.pos).cloned() else {
            return Err(self.error_here(&format!("expected {OPERAND}")));
        };
        self.pos += 1;
        let atom = match &t.tok {
            Tok::Num(x) => Expr::Num(*x),
            Tok::Str(s) => Expr::Str(s.clone()),
            Tok::Quoted(n) => Expr::Param(n.clone()),
            Tok::Name(n) if self.peek_sym() == Some("(") => return self.call(&t, n),
            Tok::Name(n) => match n.as_str() {
                "TRUE" => Expr::Bool(true),
                "FALSE" => Expr::Bool(false),
                "NA" => Expr::Na,
                _ => Expr::Param(n.clone()),
            },
            Tok::Sym("(") => {
                self.enter()?;
                let inner = self.or()?;
                self.expect(")", "expected `)` to close the `(`")?;
                self.nesting -= 1;
                return Ok(inner);
            }
            Tok::Sym(_) => return Err(self.error_tok(&t, &format!("expected {OPERAND}"))),
        };
        Ok((atom, 1))
    }

    /// A call `name(args...)`; the current token is the `(`.
    fn call(&mut self, t: &Token, name: &str) -> Parsed {
        let Some(func) = Func::from_name(name) else {
            let what = if name == "c" {
                "`c(...)` is only allowed on the right of `%in%`".to_owned()
            } else {
                let names: Vec<&str> = Func::ALL.iter().map(|f| f.name()).collect();
                format!("unknown function; allowed: {}", names.join(", "))
            };
            return Err(self.error_tok(t, &what));
        };
        self.pos += 1;
        let (args, d) = self.arguments()?;
        let (lo, hi) = func.arity();
        if args.len() < lo || args.len() > hi {
            let allowed = match (lo, hi) {
                (1, 1) => "exactly 1 argument".to_owned(),
                (_, usize::MAX) => format!("at least {lo} argument"),
                _ => format!("{lo} or {hi} arguments"),
            };
            return Err(self.error_tok(
                t,
                &format!("`{name}` takes {allowed}, found {}", args.len()),
            ));
        }
        Ok((Expr::Call { func, args }, d))
    }

    /// Comma-separated expressions up to `)`; the `(` is already consumed.
    fn arguments(&mut self) -> Result<(Vec<Expr>, usize), SpaceError> {
        self.enter()?;
        let mut args = Vec::new();
        let mut depth = 1;
        if self.eat(&[")"]).is_none() {
            loop {
                let (e, d) = self.or()?;
                args.push(e);
                depth = depth.max(d + 1);
                if self.eat(&[")"]).is_some() {
                    break;
                }
                self.expect(",", "expected `,` or `)` in the argument list")?;
            }
        }
        self.nesting -= 1;
        Ok((args, depth))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> Expr {
        parse_expr(s).unwrap_or_else(|e| panic!("{s}: {e}"))
    }

    #[test]
    fn precedence_follows_r() {
        assert_eq!(p("!a == b"), Expr::Not(Box::new(p("a == b"))));
        assert_eq!(p("a & b | c"), Expr::binary(BinOp::Or, p("a & b"), p("c")));
        assert_eq!(p("a | b & c"), Expr::binary(BinOp::Or, p("a"), p("b & c")));
        assert_eq!(p("1 + 2 * 3 %% 4"), p("1 + (2 * (3 %% 4))"));
        assert_eq!(p("-x %% 2"), p("(-x) %% 2"));
        assert_eq!(p("a - b - c"), p("(a - b) - c"));
        assert_eq!(p("1 + !a == b"), p("1 + (!(a == b))"));
        assert_eq!(p("a && b || c"), p("a & b | c"));
    }

    #[test]
    fn literals_and_names() {
        assert_eq!(p("-3"), Expr::Num(-3.0));
        assert_eq!(p("- 3"), Expr::Num(-3.0));
        assert_eq!(p("-(3)"), Expr::Neg(Box::new(Expr::Num(3.0))));
        assert_eq!(p(".5"), Expr::Num(0.5));
        assert_eq!(p("2L"), Expr::Num(2.0));
        assert_eq!(p("1e-3"), Expr::Num(0.001));
        assert_eq!(p("'a\\'b'"), Expr::Str("a'b".into()));
        assert_eq!(p("\"x\""), Expr::Str("x".into()));
        assert_eq!(p("`9lives`"), Expr::param("9lives"));
        assert_eq!(p("N0x0"), Expr::param("N0x0"));
        assert_eq!(p("TRUE"), Expr::Bool(true));
        assert_eq!(p("NA"), Expr::Na);
        assert_eq!(p("x %in% 3"), p("x %in% c(3)"));
    }

    #[test]
    fn errors_name_the_column_and_token() {
        let cases = [
            ("a == b == c", 8, "do not chain"),
            ("a = 1", 3, "`=`"),
            ("foo(1)", 1, "unknown function"),
            ("c(1, 2)", 1, "only allowed on the right of `%in%`"),
            ("round(1, 2, 3)", 1, "1 or 2 arguments"),
            ("(a", 3, "expected `)`"),
            ("a +", 4, "end of expression"),
            ("'abc", 1, "unterminated string"),
            ("a %o% b", 3, "unknown operator"),
            ("1abc", 1, "malformed number"),
            ("a b", 3, "after a complete expression"),
            ("", 1, "empty expression"),
            ("a $ b", 3, "unexpected character"),
        ];
        for (text, column, needle) in cases {
            match parse_expr(text) {
                Err(SpaceError::Expr {
                    column: c, message, ..
                }) => {
                    assert_eq!(c, column, "{text}: {message}");
                    assert!(message.contains(needle), "{text}: {message}");
                }
                other => panic!("{text}: {other:?}"),
            }
        }
    }

    #[test]
    fn deep_nesting_is_an_error_not_a_crash() {
        for text in [
            "(".repeat(100_000),
            "!".repeat(100_000) + "a",
            "-".repeat(100_000) + "a",
            "1".to_owned() + &"+1".repeat(100_000),
        ] {
            assert!(parse_expr(&text).is_err());
        }
        assert!(parse_expr(&("(".repeat(50) + "1" + &")".repeat(50))).is_ok());
    }
}
