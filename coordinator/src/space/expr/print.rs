//! Printing expressions back as R ([`Expr`]'s `Display`), with the fewest parentheses that
//! keep the tree.

use std::fmt;

use super::Expr;

impl Expr {
    /// Binding strength of the node when printed: 1 `|`, 2 `&`, 3 `!`, 4 comparisons, 5 `+ -`,
    /// 6 `* /`, 7 `%% %in%`, 8 unary minus (and negative literals), 9 atoms and calls.
    fn precedence(&self) -> u8 {
        match self {
            Expr::Binary { op, .. } => op.precedence(),
            Expr::Not(_) => 3,
            Expr::In { .. } => 7,
            Expr::Neg(_) => 8,
            Expr::Num(x) if x.is_sign_negative() => 8,
            _ => 9,
        }
    }

    /// Prints `self`, in parentheses if it binds looser than `min`.
    fn fmt_at(&self, f: &mut fmt::Formatter<'_>, min: u8) -> fmt::Result {
        if self.precedence() < min {
            write!(f, "({self})")
        } else {
            write!(f, "{self}")
        }
    }
}

/// Writes `x` as an R number literal that parses back to exactly `x`.
pub fn fmt_number(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_owned()
    } else if x.is_infinite() {
        if x > 0.0 { "Inf" } else { "-Inf" }.to_owned()
    } else {
        // Rust's shortest round-trip form never uses an exponent.
        format!("{x}")
    }
}

/// Whether `name` can be written without backticks in R (a letter, or a dot not followed by a
/// digit, first; not a reserved word).
fn is_plain_name(name: &str) -> bool {
    const RESERVED: [&str; 18] = [
        "if",
        "else",
        "repeat",
        "while",
        "function",
        "for",
        "in",
        "next",
        "break",
        "TRUE",
        "FALSE",
        "NULL",
        "Inf",
        "NaN",
        "NA",
        "NA_integer_",
        "NA_real_",
        "NA_character_",
    ];
    let mut chars = name.chars();
    let first_ok = match chars.next() {
        Some(c) if c.is_ascii_alphabetic() => true,
        Some('.') => !name[1..].starts_with(|c: char| c.is_ascii_digit()),
        _ => false,
    };
    first_ok
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '_')
        && !RESERVED.contains(&name)
}

/// Writes `s` as a double-quoted R string literal.
fn fmt_string(f: &mut fmt::Formatter<'_>, s: &str) -> fmt::Result {
    f.write_str("\"")?;
    for c in s.chars() {
        match c {
            '"' => f.write_str("\\\"")?,
            '\\' => f.write_str("\\\\")?,
            '\n' => f.write_str("\\n")?,
            '\t' => f.write_str("\\t")?,
            '\r' => f.write_str("\\r")?,
            c => write!(f, "{c}")?,
        }
    }
    f.write_str("\"")
}

fn fmt_list(f: &mut fmt::Formatter<'_>, items: &[Expr]) -> fmt::Result {
    for (k, e) in items.iter().enumerate() {
        if k > 0 {
            f.write_str(", ")?;
        }
        write!(f, "{e}")?;
    }
    Ok(())
}

impl fmt::Display for Expr {
    /// Writes the expression as R, with spaces around binary operators and the fewest
    /// parentheses that keep its structure (`as.numeric(S0) == 4 & !(x | y)`).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Expr::Num(x) => f.write_str(&fmt_number(*x)),
            Expr::Str(s) => fmt_string(f, s),
            Expr::Bool(true) => f.write_str("TRUE"),
            Expr::Bool(false) => f.write_str("FALSE"),
            Expr::Na => f.write_str("NA"),
            Expr::Param(n) if is_plain_name(n) => f.write_str(n),
            Expr::Param(n) => write!(f, "`{n}`"),
            Expr::Not(x) => {
                f.write_str("!")?;
                x.fmt_at(f, 3)
            }
            Expr::Neg(x) => {
                f.write_str("-")?;
                // `-(5)`: without parentheses the parser would fold `-5` into a literal.
                let min = if matches!(**x, Expr::Num(_)) { 10 } else { 8 };
                x.fmt_at(f, min)
            }
            Expr::Binary { op, lhs, rhs } => {
                let p = op.precedence();
                // Left-associative: the left operand may bind as loosely as the operator.
                // Comparisons do not chain, so both their operands must bind tighter.
                let left_min = if op.is_comparison() { p + 1 } else { p };
                lhs.fmt_at(f, left_min)?;
                write!(f, " {} ", op.symbol())?;
                rhs.fmt_at(f, p + 1)
            }
            Expr::In { value, set } => {
                value.fmt_at(f, 7)?;
                f.write_str(" %in% c(")?;
                fmt_list(f, set)?;
                f.write_str(")")
            }
            Expr::Call { func, args } => {
                write!(f, "{}(", func.name())?;
                fmt_list(f, args)?;
                f.write_str(")")
            }
        }
    }
}
