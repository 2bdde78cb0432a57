//! The side files of older irace set-ups: a separate forbidden file (irace ≤ 3.x
//! `forbiddenFile`) and AutoMoDe's `dependencyFile` (dependent upper bounds before irace 3.5).

use std::collections::BTreeMap;

use super::{locate, split_top_level, strip_comment, unquote};
use crate::space::{Domain, Expr, ParamSpace, SpaceError, parse_expr};

/// Reads a forbidden file: one expression per line, `#` comments and blank lines ignored.
/// Errors name the line.
pub fn parse_forbidden_file(text: &str) -> Result<Vec<Expr>, SpaceError> {
    forbidden_lines(text).map(|v| v.into_iter().map(|(_, e)| e).collect())
}

fn forbidden_lines(text: &str) -> Result<Vec<(usize, Expr)>, SpaceError> {
    let mut out = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let content = strip_comment(raw).trim();
        if content.is_empty() {
            continue;
        }
        let e = parse_expr(content)
            .map_err(|e| SpaceError::line(n + 1, format!("forbidden expression: {e}")))?;
        out.push((n + 1, e));
    }
    Ok(out)
}

/// Adds the expressions of a forbidden file to `space.forbidden`. Errors (a syntax error, a
/// name that is not a parameter) name the line; `space` is unchanged on error.
pub fn apply_forbidden_file(space: &mut ParamSpace, text: &str) -> Result<(), SpaceError> {
    let lines = forbidden_lines(text)?;
    let before = space.forbidden.len();
    let mut forbidden_at = vec![0; before];
    let mut forbidden = space.forbidden.clone();
    for (line, e) in lines {
        forbidden_at.push(line);
        forbidden.push(e);
    }
    let rebuilt = ParamSpace::new(space.params.clone(), forbidden, space.digits)
        .map_err(|e| locate(e, &BTreeMap::new(), &forbidden_at))?;
    *space = rebuilt;
    Ok(())
}

/// Applies AutoMoDe's `dependencyFile`: lines `<name> (<lower>|<upper>)`, where
/// an empty side keeps the parameter's bound and a non-empty one replaces it by the expression
/// (bare or quoted). AutoMoDe writes only upper bounds: `N0x0 (|NumStates-2)` keeps the lower
/// bound of `N0x0` and makes its upper bound `NumStates - 2` (the inline form of irace ≥ 3.5 is
/// `i (0, NumStates-2)`). `#` comments and blank lines are ignored.
///
/// Errors name the line: an unknown or non-numeric parameter, a malformed line or bound, or a
/// space that no longer checks (for example a cycle). `space` is unchanged on error.
pub fn apply_dependency_file(space: &mut ParamSpace, text: &str) -> Result<(), SpaceError> {
    let mut params = space.params.clone();
    let mut lines: BTreeMap<String, usize> = BTreeMap::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let content = strip_comment(raw).trim();
        if content.is_empty() {
            continue;
        }
        let err = |m: String| SpaceError::line(line, m);
        let name_end = content
            .find(|c: char| c.is_whitespace() || c == '(')
            .unwrap_or(content.len());
        let name = &content[..name_end];
        let rest = content[name_end..].trim();
        let inner = rest
            .strip_prefix('(')
            .and_then(|r| r.strip_suffix(')'))
            .ok_or_else(|| {
                err(format!(
                    "expected `{name} (<lower>|<upper>)`, e.g. `N0x0 (|NumStates-2)`; found \
                     `{content}`"
                ))
            })?;
        let Some(i) = space.index(name) else {
            return Err(err(format!("`{name}` is not a parameter of the space")));
        };
        let Domain::Range { lower, upper } = &mut params[i].domain else {
            return Err(err(format!(
                "`{name}` is categorical or ordinal; only integer and real parameters have bounds"
            )));
        };
        let sides = split_top_level(inner, '|');
        if sides.len() != 2 {
            return Err(err(format!(
                "expected one `|` between the lower and the upper bound in `({inner})`"
            )));
        }
        for (which, side, bound) in [("lower", sides[0], lower), ("upper", sides[1], upper)] {
            let side = side.trim();
            if side.is_empty() {
                continue;
            }
            let text = unquote(side).unwrap_or(side);
            *bound = parse_expr(text).map_err(|e| err(format!("`{name}` {which} bound: {e}")))?;
        }
        lines.insert(name.to_owned(), line);
    }
    let rebuilt = ParamSpace::new(params, space.forbidden.clone(), space.digits)
        .map_err(|e| locate(e, &lines, &[]))?;
    *space = rebuilt;
    Ok(())
}
