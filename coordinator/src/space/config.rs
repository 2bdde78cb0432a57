//! Checking a [`Configuration`] against its space, printing it as irace's command line, and
//! rounding reals to the space's digits.

use super::{Configuration, Domain, ParamSpace, ParamType, SpaceError, Value};

/// Rounds `x` to `digits` decimals: the decimal rounding of the exact binary value, read back.
/// Idempotent, and exact for values that print with at most `digits` decimals.
pub(super) fn round_to(x: f64, digits: u32) -> f64 {
    if !x.is_finite() {
        return x;
    }
    let y: f64 = format!("{x:.prec$}", prec = digits as usize)
        .parse()
        .unwrap_or(x);
    // Avoid `-0`, which would print as "-0".
    if y == 0.0 { 0.0 } else { y }
}

impl ParamSpace {
    /// Checks a complete configuration:
    ///
    /// * it has one entry per parameter;
    /// * a parameter has a value exactly when it is active ([`is_active`](Self::is_active) on
    ///   `config`);
    /// * categorical and ordinal values are [`Value::Text`] from the domain; integer values are
    ///   [`Value::Int`] and real values finite [`Value::Real`], within
    ///   [`bounds`](Self::bounds); reals have at most [`digits`](Self::digits) decimals
    ///   (`round_real(x) == x`).
    ///
    /// Forbidden expressions are not checked here (see [`is_forbidden`](Self::is_forbidden)).
    pub fn validate(&self, config: &Configuration) -> Result<(), SpaceError> {
        self.validate_with(config, |_| false)
    }

    /// [`validate`](Self::validate), except that the parameters for which `may_be_missing` is
    /// true may be NA even when active.
    pub(super) fn validate_with(
        &self,
        config: &Configuration,
        may_be_missing: impl Fn(usize) -> bool,
    ) -> Result<(), SpaceError> {
        if config.len() != self.params.len() {
            return Err(SpaceError::space(format!(
                "the configuration has {} values; the space has {} parameters",
                config.len(),
                self.params.len()
            )));
        }
        for (i, p) in self.params.iter().enumerate() {
            let err = |m: String| Err(SpaceError::param(&p.name, m));
            let active = self.is_active(i, config);
            let condition = p
                .condition
                .as_ref()
                .map_or_else(|| "TRUE".to_owned(), |c| c.to_string());
            let value = match (&config[i], active) {
                (None, false) => continue,
                (None, true) if may_be_missing(i) => continue,
                (Some(v), false) => {
                    return err(format!(
                        "has the value `{v}` but is inactive (its condition `{condition}` is \
                         not TRUE); inactive parameters must be NA"
                    ));
                }
                (None, true) => {
                    return err(format!(
                        "is active (its condition `{condition}` is TRUE) but has no value"
                    ));
                }
                (Some(v), true) => v,
            };
            match (&p.domain, value) {
                (Domain::Values(values), Value::Text(s)) if p.ty.is_discrete() => {
                    if !values.contains(s) {
                        return err(format!(
                            "value `{s}` is not in the domain; allowed: {}",
                            values.join(", ")
                        ));
                    }
                }
                (Domain::Range { .. }, Value::Int(_)) if p.ty == ParamType::Integer => {
                    self.check_range(i, config, value)?;
                }
                (Domain::Range { .. }, Value::Real(x)) if p.ty == ParamType::Real => {
                    if !x.is_finite() {
                        return err(format!("value `{x}` is not a finite number"));
                    }
                    if self.round_real(*x) != *x {
                        return err(format!(
                            "value `{x}` has more than {} decimals",
                            self.digits
                        ));
                    }
                    self.check_range(i, config, value)?;
                }
                _ => {
                    let want = match p.ty {
                        ParamType::Categorical | ParamType::Ordinal => "a text value",
                        ParamType::Integer => "an integer value",
                        ParamType::Real => "a real value",
                    };
                    return err(format!(
                        "value `{value}` has the wrong kind; a `{}` parameter takes {want}",
                        p.type_code()
                    ));
                }
            }
        }
        Ok(())
    }

    fn check_range(
        &self,
        i: usize,
        config: &Configuration,
        value: &Value,
    ) -> Result<(), SpaceError> {
        let p = &self.params[i];
        let x = match value {
            Value::Int(k) => *k as f64,
            Value::Real(x) => *x,
            Value::Text(_) => f64::NAN,
        };
        match self.bounds(i, config) {
            Some((lo, hi)) if lo <= x && x <= hi => Ok(()),
            Some((lo, hi)) => Err(SpaceError::param(
                &p.name,
                format!(
                    "value `{value}` is outside its range; allowed: {} to {}",
                    self.format_number(lo),
                    self.format_number(hi)
                ),
            )),
            None => Err(SpaceError::param(
                &p.name,
                "its bounds are NA (they mention an inactive parameter), so it must be NA",
            )),
        }
    }

    /// A value as irace writes it on the command line: text as is, integers in decimal, reals
    /// rounded to [`digits`](Self::digits) decimals without trailing zeros, a trailing point or
    /// an exponent (`0.5`, `3`, `0.03`).
    pub fn format_value(&self, value: &Value) -> String {
        match value {
            Value::Text(s) => s.clone(),
            Value::Int(i) => i.to_string(),
            Value::Real(x) => self.format_number(*x),
        }
    }

    /// A real number as in [`format_value`](Self::format_value).
    pub fn format_number(&self, x: f64) -> String {
        if !x.is_finite() {
            return super::expr::fmt_number(x);
        }
        let s = format!(
            "{:.prec$}",
            round_to(x, self.digits),
            prec = self.digits as usize
        );
        let s = if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            &s
        };
        if s == "-0" {
            "0".to_owned()
        } else {
            s.to_owned()
        }
    }

    /// irace's command line for `config`: for each parameter with a value, in file order, its
    /// label immediately followed by the value ([`format_value`](Self::format_value)), all
    /// joined by single spaces. With the label `"--nstates "` and the value 3 this gives
    /// `--nstates 3`. Entries past the end of `config` count as NA.
    pub fn command_line(&self, config: &Configuration) -> String {
        let parts: Vec<String> = self
            .params
            .iter()
            .zip(config)
            .filter_map(|(p, v)| {
                v.as_ref()
                    .map(|v| format!("{}{}", p.label, self.format_value(v)))
            })
            .collect();
        parts.join(" ")
    }
}
