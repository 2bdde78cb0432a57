//! Building a [`ParamSpace`]: every check of a parameter list (names, labels, types, domains,
//! conditions, forbidden expressions, digits) and the hierarchy levels of

use std::collections::BTreeMap;

use super::{Domain, Expr, Param, ParamSpace, ParamType, SpaceError};

impl ParamSpace {
    /// Checks and builds a space. The checks, each failing with a message naming the parameter:
    ///
    /// * `digits` is in 1..=15;
    /// * names are non-empty, unique and made of `[._A-Za-z0-9]`; labels hold no `"`, no
    ///   backslash and no line break (the file format could not write them);
    /// * categorical and ordinal parameters have a non-empty [`Domain::Values`] without
    ///   duplicates or empty values, and no `log`; an ordinal domain whose values all look like
    ///   numbers is increasing; values hold no line break, no backslash and not both kinds
    ///   of quote;
    /// * integer and real parameters have a [`Domain::Range`] whose bounds are arithmetic
    ///   (numbers, numeric parameters, `+ - * / %%`, `min max round floor ceiling trunc
    ///   as.numeric as.integer`); constant bounds are finite, integral for integers, with
    ///   lower < upper, and positive for `log`;
    /// * every name in a condition, bound or forbidden expression is a parameter; bounds name
    ///   only integer and real parameters;
    /// * conditions and bounds have no dependency cycle (a parameter may not depend on itself).
    pub fn new(
        params: Vec<Param>,
        forbidden: Vec<Expr>,
        digits: u32,
    ) -> Result<ParamSpace, SpaceError> {
        if !(1..=15).contains(&digits) {
            return Err(SpaceError::space(format!(
                "digits = {digits}; allowed: 1 to 15 decimal places"
            )));
        }
        let mut index = BTreeMap::new();
        for (i, p) in params.iter().enumerate() {
            check_name(p)?;
            if index.insert(p.name.clone(), i).is_some() {
                return Err(SpaceError::param(
                    &p.name,
                    "defined twice; parameter names must be unique",
                ));
            }
        }
        for p in &params {
            check_param(p, &params, &index)?;
        }
        for (k, e) in forbidden.iter().enumerate() {
            for n in e.names() {
                if !index.contains_key(&n) {
                    return Err(SpaceError::Forbidden {
                        index: k,
                        expr: e.to_string(),
                        message: format!("`{n}` is not a parameter"),
                    });
                }
            }
        }
        let order = hierarchy(&params)?;
        Ok(ParamSpace {
            params,
            forbidden,
            digits,
            order,
            index,
        })
    }
}

fn check_name(p: &Param) -> Result<(), SpaceError> {
    let ok_char = |c: char| c.is_ascii_alphanumeric() || c == '.' || c == '_';
    if p.name.is_empty() || !p.name.chars().all(ok_char) {
        return Err(SpaceError::param(
            &p.name,
            "invalid name; names are made of letters, digits, `.` and `_`",
        ));
    }
    if p.label.contains(['"', '\\', '\n', '\r']) {
        return Err(SpaceError::param(
            &p.name,
            format!(
                "label {:?} holds a double quote, a backslash or a line break, which a parameter \
                 file cannot write",
                p.label
            ),
        ));
    }
    Ok(())
}

fn check_param(
    p: &Param,
    params: &[Param],
    index: &BTreeMap<String, usize>,
) -> Result<(), SpaceError> {
    let err = |m: String| Err(SpaceError::param(&p.name, m));
    if let Some(c) = &p.condition {
        for n in c.names() {
            if !index.contains_key(&n) {
                return err(format!(
                    "condition `{c}` mentions `{n}`, which is not a parameter"
                ));
            }
        }
    }
    match (&p.domain, p.ty.is_discrete()) {
        (Domain::Values(values), true) => check_values(p, values),
        (Domain::Range { lower, upper }, false) => {
            for (which, e) in [("lower", lower), ("upper", upper)] {
                check_bound(p, which, e, params, index)?;
            }
            let constant = |e: &Expr| e.names().is_empty();
            if !(constant(lower) && constant(upper)) {
                return Ok(());
            }
            let (lo, hi) = (const_value(lower), const_value(upper));
            match (lo, hi) {
                (Some(lo), Some(hi)) if lo < hi => {}
                _ => {
                    return err(format!(
                        "range ({lower}, {upper}) is empty; the lower bound must be below the \
                         upper bound"
                    ));
                }
            }
            if p.log && lo.is_some_and(|lo| lo <= 0.0) {
                return err(format!(
                    "log-scale range ({lower}, {upper}) must be positive (lower bound > 0)"
                ));
            }
            Ok(())
        }
        (Domain::Values(_), false) => err(format!(
            "type `{}` needs a range (lower, upper), not a list of values",
            p.type_code()
        )),
        (Domain::Range { .. }, true) => err(format!(
            "type `{}` needs a list of values (v1, v2, ...), not a range",
            p.type_code()
        )),
    }
}

fn check_values(p: &Param, values: &[String]) -> Result<(), SpaceError> {
    let err = |m: String| Err(SpaceError::param(&p.name, m));
    if p.log {
        return err("log scale applies only to integer and real parameters".into());
    }
    if values.is_empty() {
        return err("empty list of values; give at least one".into());
    }
    for (k, v) in values.iter().enumerate() {
        if v.is_empty() {
            return err("empty value; values must be non-empty strings".into());
        }
        if v.contains(['\n', '\r', '\\']) || (v.contains('"') && v.contains('\'')) {
            return err(format!(
                "value {v:?} holds a line break, a backslash or both kinds of quote, which a \
                 parameter file cannot write"
            ));
        }
        if values[..k].contains(v) {
            return err(format!(
                "value `{v}` appears twice; values must be distinct"
            ));
        }
    }
    if p.ty == ParamType::Ordinal {
        let numbers: Option<Vec<f64>> = values.iter().map(|v| v.trim().parse().ok()).collect();
        if let Some(n) = numbers
            && n.windows(2).any(|w| w[0] >= w[1])
        {
            return err(format!(
                "ordinal values ({}) look numeric but are not increasing",
                values.join(", ")
            ));
        }
    }
    Ok(())
}

fn check_bound(
    p: &Param,
    which: &str,
    e: &Expr,
    params: &[Param],
    index: &BTreeMap<String, usize>,
) -> Result<(), SpaceError> {
    let err = |m: String| Err(SpaceError::param(&p.name, m));
    if !e.is_arithmetic() {
        return err(format!(
            "{which} bound `{e}` is not arithmetic; bounds may use numbers, integer and real \
             parameters, + - * / %% and min max round floor ceiling trunc as.numeric as.integer"
        ));
    }
    for n in e.names() {
        match index.get(&n).map(|&i| &params[i]) {
            None => {
                return err(format!(
                    "{which} bound `{e}` mentions `{n}`, which is not a parameter"
                ));
            }
            Some(q) if q.ty.is_discrete() => {
                return err(format!(
                    "{which} bound `{e}` mentions `{n}`, which is {}; bounds may mention only \
                     integer and real parameters",
                    if q.ty == ParamType::Categorical {
                        "categorical"
                    } else {
                        "ordinal"
                    }
                ));
            }
            Some(_) => {}
        }
    }
    if e.names().is_empty() {
        match const_value(e) {
            Some(x) if p.ty == ParamType::Integer && x.fract() != 0.0 => {
                return err(format!(
                    "{which} bound `{e}` is not an integer; integer parameters need integer bounds"
                ));
            }
            Some(_) => {}
            None => return err(format!("{which} bound `{e}` is not a finite number")),
        }
    }
    Ok(())
}

/// The value of a constant arithmetic expression, if finite.
fn const_value(e: &Expr) -> Option<f64> {
    let empty = ParamSpace {
        params: Vec::new(),
        forbidden: Vec::new(),
        digits: 4,
        order: Vec::new(),
        index: BTreeMap::new(),
    };
    e.eval(&empty, &Vec::new())
        .number()
        .filter(|x| x.is_finite())
}

/// The names that `p`'s condition and bounds mention, each once (condition first).
pub(super) fn dependency_names(p: &Param) -> Vec<String> {
    let mut out = p.condition.as_ref().map(Expr::names).unwrap_or_default();
    if let Domain::Range { lower, upper } = &p.domain {
        for n in lower.names().into_iter().chain(upper.names()) {
            if !out.contains(&n) {
                out.push(n);
            }
        }
    }
    out
}

/// The hierarchy order: ascending level, stable in file order. Errors on an undefined name or a
/// cycle (naming the parameters on it).
pub(super) fn hierarchy(params: &[Param]) -> Result<Vec<usize>, SpaceError> {
    let names: BTreeMap<&str, usize> = params
        .iter()
        .enumerate()
        .map(|(i, p)| (p.name.as_str(), i))
        .collect();
    let mut deps = Vec::with_capacity(params.len());
    for p in params {
        let mut d = Vec::new();
        for n in dependency_names(p) {
            match names.get(n.as_str()) {
                Some(&j) => d.push(j),
                None => {
                    return Err(SpaceError::param(
                        &p.name,
                        format!("depends on `{n}`, which is not a parameter"),
                    ));
                }
            }
        }
        deps.push(d);
    }
    // Iterative depth-first search: 0 = unvisited, 1 = on the stack, 2 = done.
    let mut level = vec![0usize; params.len()];
    let mut state = vec![0u8; params.len()];
    for root in 0..params.len() {
        if state[root] == 2 {
            continue;
        }
        let mut stack = vec![(root, 0usize)];
        state[root] = 1;
        while let Some(&mut (node, ref mut next)) = stack.last_mut() {
            if let Some(&d) = deps[node].get(*next) {
                *next += 1;
                match state[d] {
                    0 => {
                        state[d] = 1;
                        stack.push((d, 0));
                    }
                    1 => {
                        let from = stack.iter().position(|&(n, _)| n == d).unwrap_or(0);
                        let cycle: Vec<&str> = stack[from..]
                            .iter()
                            .map(|&(n, _)| params[n].name.as_str())
                            .chain([params[d].name.as_str()])
                            .collect();
                        return Err(SpaceError::param(
                            &params[d].name,
                            format!(
                                "dependency cycle {}; conditions and bounds may only mention \
                                 parameters that do not depend back on them",
                                cycle.join(" -> ")
                            ),
                        ));
                    }
                    _ => {}
                }
            } else {
                level[node] = 1 + deps[node].iter().map(|&d| level[d]).max().unwrap_or(0);
                state[node] = 2;
                stack.pop();
            }
        }
    }
    let mut order: Vec<usize> = (0..params.len()).collect();
    order.sort_by_key(|&i| level[i]);
    Ok(order)
}
