//! irace's parameter-file format: reading ([`parse_parameter_file`], irace 3.x and 4.x files),
//! writing ([`write_parameter_file_for`] for irace 3.x or 4.x, [`write_parameter_file`]), separate forbidden files ([`parse_forbidden_file`],
//! [`apply_forbidden_file`]) and AutoMoDe's `dependencyFile` ([`apply_dependency_file`]).
//!
//! # The format
//!
//! ```text
//! # comment
//! <name> "<label>" <type> (<domain>) [| <condition>]
//! NumStates "--nstates " i (1, 4)
//! S0        "--s0 "      c (0, 1, 2, 3, 4, 5) | as.numeric(NumStates) > 0
//! N0x0      "--n0x0 "    i (0, NumStates - 2) | as.numeric(NumConnections0) > 0
//! [forbidden]
//! <expression>
//! [global]
//! digits = 2
//! ```
//!
//! * `#` starts a comment, except inside quotes. Blank lines are ignored.
//! * Types: `c`, `o`, `i`, `r`, `i,log`, `r,log`.
//! * `c`/`o` domains list values, each quoted (`"a b"`, `'x'`) or bare (`fast`, `0.5`). `i`/`r`
//!   domains are two bounds; each is a number or an arithmetic expression of other numeric
//!   parameters (`NumStates-2`), bare or in quotes (`"NumStates-2"`, irace 3.5's form).
//! * The condition is everything after the `|` that follows the domain.
//! * `[forbidden]` lines are expressions; a configuration that makes one TRUE is rejected.
//! * `[global]` lines are `key = value`; the only key is `digits` (1..=15, default 4).
//!
//! The sections are irace 4.x syntax; irace 3.x files have none (irace 3.x refuses them) and
//! take forbidden expressions from a separate file ([`apply_forbidden_file`]). Without a
//! `[global]` section the digits default to 4, as in irace; with irace ≤ 3.x the digits were a
//! scenario option instead (set [`ParamSpace::digits`] then).

mod extra;
mod write;

use std::collections::BTreeMap;

use super::{Domain, Expr, Param, ParamSpace, ParamType, SpaceError, parse_expr};

pub use extra::{apply_dependency_file, apply_forbidden_file, parse_forbidden_file};
pub use write::{IraceVersion, write_parameter_file, write_parameter_file_for};

/// irace's default number of decimals.
pub const DEFAULT_DIGITS: u32 = 4;

#[derive(Clone, Copy, PartialEq)]
enum Section {
    Params,
    Forbidden,
    Global,
}

/// Reads a parameter file. Errors are [`SpaceError::Line`] with the 1-based line number and
/// the problem (for a problem found only once all lines are read, such as a dependency cycle
/// or an undefined name, the line of the parameter or forbidden expression concerned).
pub fn parse_parameter_file(text: &str) -> Result<ParamSpace, SpaceError> {
    let mut section = Section::Params;
    let mut params = Vec::new();
    let mut param_lines: BTreeMap<String, usize> = BTreeMap::new();
    let mut forbidden = Vec::new();
    let mut forbidden_lines = Vec::new();
    let mut digits = DEFAULT_DIGITS;
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = strip_comment(raw).trim();
        if content.is_empty() {
            continue;
        }
        if content.starts_with('[') {
            section = match content {
                "[forbidden]" => Section::Forbidden,
                "[global]" => Section::Global,
                _ => {
                    return Err(SpaceError::line(
                        line,
                        format!("unknown section `{content}`; allowed: [forbidden], [global]"),
                    ));
                }
            };
            continue;
        }
        match section {
            Section::Params => {
                let p = parse_param_line(content).map_err(|m| SpaceError::line(line, m))?;
                if let Some(first) = param_lines.insert(p.name.clone(), line) {
                    return Err(SpaceError::line(
                        line,
                        format!(
                            "parameter `{}` is already defined on line {first}; names must be \
                             unique",
                            p.name
                        ),
                    ));
                }
                params.push(p);
            }
            Section::Forbidden => {
                let e = parse_expr(content)
                    .map_err(|e| SpaceError::line(line, format!("forbidden expression: {e}")))?;
                forbidden.push(e);
                forbidden_lines.push(line);
            }
            Section::Global => {
                digits = parse_global(content).map_err(|m| SpaceError::line(line, m))?
            }
        }
    }
    ParamSpace::new(params, forbidden, digits)
        .map_err(|e| locate(e, &param_lines, &forbidden_lines))
}

/// Puts a line number on an error of [`ParamSpace::new`].
pub(super) fn locate(
    e: SpaceError,
    param_lines: &BTreeMap<String, usize>,
    forbidden_lines: &[usize],
) -> SpaceError {
    let line = match &e {
        SpaceError::Param { name, .. } => param_lines.get(name).copied(),
        SpaceError::Forbidden { index, .. } => forbidden_lines.get(*index).copied(),
        _ => None,
    };
    match line {
        Some(line) => SpaceError::line(line, e.to_string()),
        None => e,
    }
}

fn parse_global(content: &str) -> Result<u32, String> {
    let Some((key, value)) = content.split_once('=') else {
        return Err(format!(
            "`{content}` in [global]: expected `key = value`; the only key is `digits`"
        ));
    };
    let (key, value) = (key.trim(), unquote(value.trim()).unwrap_or(value.trim()));
    if key != "digits" {
        return Err(format!("unknown [global] setting `{key}`; allowed: digits"));
    }
    match value.parse::<u32>() {
        Ok(d) if (1..=15).contains(&d) => Ok(d),
        _ => Err(format!(
            "digits = `{value}`; allowed: an integer from 1 to 15"
        )),
    }
}

/// The part of `line` before a `#` that is not inside quotes.
pub(super) fn strip_comment(line: &str) -> &str {
    let mut quote: Option<char> = None;
    let mut escaped = false;
    for (k, c) in line.char_indices() {
        match quote {
            Some(_) if escaped => escaped = false,
            Some(_) if c == '\\' => escaped = true,
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if c == '#' => return &line[..k],
            None if matches!(c, '"' | '\'' | '`') => quote = Some(c),
            None => {}
        }
    }
    line
}

/// The inside of `s` if it is wholly in matching single or double quotes.
fn unquote(s: &str) -> Option<&str> {
    let q = s.chars().next().filter(|c| matches!(c, '"' | '\''))?;
    (s.len() >= 2 && s.ends_with(q)).then(|| &s[1..s.len() - 1])
}

/// Splits `s` at `sep` where it is outside quotes and parentheses.
pub(super) fn split_top_level(s: &str, sep: char) -> Vec<&str> {
    let mut parts = Vec::new();
    let (mut depth, mut quote, mut escaped, mut start) = (0i32, None, false, 0);
    for (k, c) in s.char_indices() {
        match quote {
            Some(_) if escaped => escaped = false,
            Some(_) if c == '\\' => escaped = true,
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if matches!(c, '"' | '\'' | '`') => quote = Some(c),
            None if c == '(' => depth += 1,
            None if c == ')' => depth -= 1,
            None if c == sep && depth == 0 => {
                parts.push(&s[start..k]);
                start = k + c.len_utf8();
            }
            None => {}
        }
    }
    parts.push(&s[start..]);
    parts
}

/// The byte offset of the `)` matching the `(` at the start of `s`, outside quotes.
fn matching_paren(s: &str) -> Option<usize> {
    let (mut depth, mut quote, mut escaped) = (0i32, None, false);
    for (k, c) in s.char_indices() {
        match quote {
            Some(_) if escaped => escaped = false,
            Some(_) if c == '\\' => escaped = true,
            Some(q) if c == q => quote = None,
            Some(_) => {}
            None if matches!(c, '"' | '\'' | '`') => quote = Some(c),
            None if c == '(' => depth += 1,
            None if c == ')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(k);
                }
            }
            None => {}
        }
    }
    None
}

/// Reads one parameter line (comment already removed, trimmed, non-empty).
fn parse_param_line(s: &str) -> Result<Param, String> {
    let name_end = s
        .find(|c: char| c.is_whitespace() || c == '"')
        .unwrap_or(s.len());
    let name = &s[..name_end];
    if !name
        .chars()
        .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '_')
    {
        return Err(format!(
            "parameter name `{name}` is invalid; names are made of letters, digits, `.` and `_`"
        ));
    }
    let rest = s[name_end..].trim_start();
    let Some(after_quote) = rest.strip_prefix('"') else {
        return Err(format!(
            "parameter `{name}`: expected the label in double quotes after the name, found `{}`",
            first_word(rest)
        ));
    };
    let Some(close) = after_quote.find('"') else {
        return Err(format!(
            "parameter `{name}`: the label has no closing double quote"
        ));
    };
    let label = &after_quote[..close];
    let rest = after_quote[close + 1..].trim_start();
    let type_end = rest
        .find(|c: char| c.is_whitespace() || c == '(')
        .unwrap_or(rest.len());
    let (ty, log) = match &rest[..type_end] {
        "c" => (ParamType::Categorical, false),
        "o" => (ParamType::Ordinal, false),
        "i" => (ParamType::Integer, false),
        "r" => (ParamType::Real, false),
        "i,log" => (ParamType::Integer, true),
        "r,log" => (ParamType::Real, true),
        other => {
            return Err(format!(
                "parameter `{name}`: unknown type `{other}`; allowed: c, o, i, r, i,log, r,log"
            ));
        }
    };
    let rest = rest[type_end..].trim_start();
    if !rest.starts_with('(') {
        return Err(format!(
            "parameter `{name}`: expected the domain in parentheses after the type, found `{}`",
            first_word(rest)
        ));
    }
    let Some(close) = matching_paren(rest) else {
        return Err(format!("parameter `{name}`: the domain has no closing `)`"));
    };
    let domain_text = &rest[1..close];
    let domain = if ty.is_discrete() {
        Domain::Values(parse_values(name, domain_text)?)
    } else {
        parse_range(name, domain_text)?
    };
    let rest = rest[close + 1..].trim();
    let condition = if rest.is_empty() {
        None
    } else if let Some(c) = rest.strip_prefix('|') {
        if c.trim().is_empty() {
            return Err(format!("parameter `{name}`: empty condition after `|`"));
        }
        Some(parse_expr(c.trim()).map_err(|e| format!("parameter `{name}`: condition: {e}"))?)
    } else {
        return Err(format!(
            "parameter `{name}`: expected `| <condition>` or the end of the line after the \
             domain, found `{}`",
            first_word(rest)
        ));
    };
    Ok(Param {
        name: name.to_owned(),
        label: label.to_owned(),
        ty,
        log,
        domain,
        condition,
    })
}

fn first_word(s: &str) -> &str {
    if s.is_empty() {
        return "the end of the line";
    }
    s.split_whitespace().next().unwrap_or(s)
}

fn parse_values(name: &str, text: &str) -> Result<Vec<String>, String> {
    let mut values = Vec::new();
    for item in split_top_level(text, ',') {
        let item = item.trim();
        let value = match unquote(item) {
            Some(inner) => inner,
            None if item.is_empty() => {
                return Err(format!(
                    "parameter `{name}`: empty value in ({text}); values are separated by commas"
                ));
            }
            None if item.contains(|c: char| c.is_whitespace() || "\"'()`".contains(c)) => {
                return Err(format!(
                    "parameter `{name}`: value `{item}` must be quoted (it holds a space, a quote \
                     or a parenthesis)"
                ));
            }
            None => item,
        };
        values.push(value.to_owned());
    }
    Ok(values)
}

fn parse_range(name: &str, text: &str) -> Result<Domain, String> {
    let items = split_top_level(text, ',');
    if items.len() != 2 {
        return Err(format!(
            "parameter `{name}`: a range needs exactly two bounds (lower, upper), found {} in \
             ({text})",
            items.len()
        ));
    }
    let bound = |which: &str, item: &str| -> Result<Expr, String> {
        let item = item.trim();
        let inner = unquote(item).unwrap_or(item);
        parse_expr(inner).map_err(|e| format!("parameter `{name}`: {which} bound: {e}"))
    };
    Ok(Domain::Range {
        lower: bound("lower", items[0])?,
        upper: bound("upper", items[1])?,
    })
}

#[cfg(test)]
mod tests;
