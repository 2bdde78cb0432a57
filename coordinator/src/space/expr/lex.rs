//! The tokenizer of the expression language: numbers, strings, names, backticked names and
//! operators, with byte offsets for error messages.

use crate::space::SpaceError;

/// Operators and punctuation, longest first so that `==` wins over `=`-like prefixes.
const SYMBOLS: [&str; 20] = [
    "%in%", "==", "!=", "<=", ">=", "&&", "||", "%%", "<", ">", "&", "|", "!", "+", "-", "*", "/",
    "(", ")", ",",
];

#[derive(Debug, Clone, PartialEq)]
pub(super) enum Tok {
    Num(f64),
    Str(String),
    /// A bare name (maybe a function name or a keyword such as TRUE).
    Name(String),
    /// A name in backticks: always a parameter.
    Quoted(String),
    Sym(&'static str),
}

#[derive(Debug, Clone)]
pub(super) struct Token {
    /// The token.
    pub(super) tok: Tok,
    /// Byte offset of the token's start in the source.
    pub(super) start: usize,
    /// Byte offset just past the token.
    pub(super) end: usize,
}

pub(super) fn expr_error(src: &str, byte: usize, message: String) -> SpaceError {
    SpaceError::Expr {
        text: src.to_owned(),
        column: src[..byte].chars().count() + 1,
        message,
    }
}

fn is_name_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '.' || c == '_'
}

/// Splits `src` into tokens.
pub(super) fn lex(src: &str) -> Result<Vec<Token>, SpaceError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < src.len() {
        let rest = &src[i..];
        let c = rest.chars().next().unwrap_or(' ');
        let digit_after = |k: usize| bytes.get(i + k).is_some_and(u8::is_ascii_digit);
        let (tok, len) = if c.is_whitespace() {
            i += c.len_utf8();
            continue;
        } else if c.is_ascii_digit() || (c == '.' && digit_after(1)) {
            lex_number(src, i)?
        } else if c.is_ascii_alphabetic() || c == '.' || c == '_' {
            let len = rest.find(|c| !is_name_char(c)).unwrap_or(rest.len());
            let name = &rest[..len];
            let tok = if name == "Inf" {
                Tok::Num(f64::INFINITY)
            } else {
                Tok::Name(name.to_owned())
            };
            (tok, len)
        } else if c == '`' {
            let Some(close) = rest[1..].find('`') else {
                return Err(expr_error(
                    src,
                    i,
                    "unterminated `` ` ``-quoted name".into(),
                ));
            };
            if close == 0 {
                return Err(expr_error(src, i, "empty ``-quoted name".into()));
            }
            (Tok::Quoted(rest[1..=close].to_owned()), close + 2)
        } else if c == '"' || c == '\'' {
            lex_string(src, i, c)?
        } else if let Some(sym) = SYMBOLS.iter().find(|s| rest.starts_with(**s)) {
            (Tok::Sym(sym), sym.len())
        } else {
            let what = if c == '=' {
                "`=` (assignment or a named argument) is not supported; compare with `==`".into()
            } else if c == '%' {
                let op: String = rest.chars().take(8).collect();
                format!("unknown operator starting `{op}`; allowed: %% and %in%")
            } else {
                format!(
                    "unexpected character `{c}`; allowed: numbers, quoted strings, names, \
                     `(`, `)`, `,` and the operators | || & && ! == != < <= > >= + - * / %% %in%"
                )
            };
            return Err(expr_error(src, i, what));
        };
        out.push(Token {
            tok,
            start: i,
            end: i + len,
        });
        i += len;
    }
    Ok(out)
}

/// An R number: `12`, `1.5`, `.5`, `1.`, `1e-3`, `2L`.
fn lex_number(src: &str, start: usize) -> Result<(Tok, usize), SpaceError> {
    let b = src.as_bytes();
    let digits = |mut k: usize| {
        while b.get(k).is_some_and(u8::is_ascii_digit) {
            k += 1;
        }
        k
    };
    let mut k = digits(start);
    if b.get(k) == Some(&b'.') {
        k = digits(k + 1);
    }
    if matches!(b.get(k), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(k + 1), Some(b'+' | b'-')));
        if b.get(k + 1 + sign).is_some_and(u8::is_ascii_digit) {
            k = digits(k + 1 + sign);
        }
    }
    let number = &src[start..k];
    if b.get(k) == Some(&b'L') {
        k += 1;
    }
    if src[k..].starts_with(is_name_char) {
        let end = src[k..]
            .find(|c| !is_name_char(c))
            .map_or(src.len(), |n| k + n);
        return Err(expr_error(
            src,
            start,
            format!(
                "malformed number `{}`; numbers are written like 3, 0.5, .5, 1e-3 or 2L",
                &src[start..end]
            ),
        ));
    }
    match number.parse::<f64>() {
        Ok(x) => Ok((Tok::Num(x), k - start)),
        Err(_) => Err(expr_error(
            src,
            start,
            format!("malformed number `{number}`"),
        )),
    }
}

/// A string in `quote`s, with R's common escapes.
fn lex_string(src: &str, start: usize, quote: char) -> Result<(Tok, usize), SpaceError> {
    let mut out = String::new();
    let mut chars = src[start + 1..].char_indices();
    while let Some((k, c)) = chars.next() {
        if c == quote {
            return Ok((Tok::Str(out), k + 2));
        }
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next().map(|(_, e)| e) {
            Some('n') => out.push('\n'),
            Some('t') => out.push('\t'),
            Some('r') => out.push('\r'),
            Some('0') => out.push('\0'),
            Some(e @ ('\\' | '"' | '\'' | '`')) => out.push(e),
            Some(e) => {
                return Err(expr_error(
                    src,
                    start + 1 + k,
                    format!(
                        "unknown escape `\\{e}` in a string; allowed: \\\\ \\\" \\' \\n \\t \\r \\0"
                    ),
                ));
            }
            None => break,
        }
    }
    Err(expr_error(
        src,
        start,
        format!("unterminated string (no closing {quote})"),
    ))
}
