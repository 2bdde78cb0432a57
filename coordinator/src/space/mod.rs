//! irace parameter spaces: parameters with types, domains and activation conditions, forbidden
//! configurations, the hierarchy order, and the built-in Chocolate and Arlequin grammars.
//!
//! This follows irace's parameter-file format and sampling hierarchy, and AutoMoDe's grammar and
//! configuration string. A [`ParamSpace`] is built (and fully checked) by [`ParamSpace::new`], read from
//! irace's parameter-file format by [`parse_parameter_file`], or taken from [`chocolate`] and
//! [`arlequin`]. A [`Configuration`] gives each parameter a [`Value`] or `None` (NA: inactive).
//!
//! * [`expr`]: the R expression subset of conditions, forbidden expressions and dependent
//!   domains, with R's three-valued evaluation.
//! * [`file`](mod@file): reading and writing parameter files (also forbidden files and AutoMoDe's
//!   `dependencyFile`).
//! * [`grammar`]: the Chocolate and Arlequin grammars, generated.
//! * [`automode`]: configurations to and from AutoMoDe PFSMs and configuration strings.
//!
//! The fields of [`ParamSpace`] are public for reading. The hierarchy order and the name index
//! are computed once by [`ParamSpace::new`]: to change a space, take its parts and build a new
//! one.

pub mod automode;
mod build;
mod config;
mod error;
pub mod expr;
pub mod file;
pub mod grammar;

use std::collections::BTreeMap;
use std::fmt;

pub use automode::{from_fsm, to_automode_string, to_fsm};
pub use error::SpaceError;
pub use expr::{EvalValue, Expr, parse_expr};
pub use file::{
    IraceVersion, apply_dependency_file, apply_forbidden_file, parse_forbidden_file,
    parse_parameter_file, write_parameter_file, write_parameter_file_for,
};
pub use grammar::{arlequin, chocolate};

/// The type of a parameter (irace's `c`, `o`, `i` and `r`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// `c`: one of unordered string values.
    Categorical,
    /// `o`: one of ordered string values.
    Ordinal,
    /// `i`: an integer in a closed range.
    Integer,
    /// `r`: a real number in a closed range, with at most [`ParamSpace::digits`] decimals.
    Real,
}

impl ParamType {
    /// Whether values are [`Value::Text`] from a [`Domain::Values`] list.
    pub fn is_discrete(self) -> bool {
        matches!(self, ParamType::Categorical | ParamType::Ordinal)
    }
}

/// The domain of a parameter.
#[derive(Debug, Clone, PartialEq)]
pub enum Domain {
    /// The values of a categorical or ordinal parameter, in file order.
    Values(Vec<String>),
    /// The closed range of an integer or real parameter. Each bound is a constant or an
    /// arithmetic expression of other numeric parameters (a dependent domain).
    Range {
        /// The lower bound.
        lower: Expr,
        /// The upper bound.
        upper: Expr,
    },
}

/// One parameter (one line of a parameter file).
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Unique name, from `[._A-Za-z0-9]+`.
    pub name: String,
    /// The switch written before the value on the command line (`"--nstates "`).
    pub label: String,
    /// The type.
    pub ty: ParamType,
    /// Sampled on a log scale (`i,log`, `r,log`); only for integer and real parameters.
    pub log: bool,
    /// The domain.
    pub domain: Domain,
    /// The activation condition; `None` means always active.
    pub condition: Option<Expr>,
}

impl Param {
    /// The type as written in a parameter file: `c`, `o`, `i`, `r`, `i,log` or `r,log`.
    pub fn type_code(&self) -> &'static str {
        match (self.ty, self.log) {
            (ParamType::Categorical, _) => "c",
            (ParamType::Ordinal, _) => "o",
            (ParamType::Integer, false) => "i",
            (ParamType::Integer, true) => "i,log",
            (ParamType::Real, false) => "r",
            (ParamType::Real, true) => "r,log",
        }
    }
}

/// A value of a parameter. Categorical and ordinal values are [`Value::Text`].
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A categorical or ordinal value.
    Text(String),
    /// An integer value.
    Int(i64),
    /// A real value.
    Real(f64),
}

impl fmt::Display for Value {
    /// Text as is, integers in decimal, reals in Rust's shortest round-trip form (see
    /// [`ParamSpace::format_value`] for the command-line form).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Text(s) => f.write_str(s),
            Value::Int(i) => write!(f, "{i}"),
            Value::Real(x) => write!(f, "{x}"),
        }
    }
}

/// One value per parameter, indexed like [`ParamSpace::params`]; `None` is NA (inactive).
pub type Configuration = Vec<Option<Value>>;

/// A checked parameter space.
#[derive(Clone)]
pub struct ParamSpace {
    /// The parameters, in file order (the order of switches on the command line).
    pub params: Vec<Param>,
    /// Forbidden expressions: a configuration that makes any of them TRUE is rejected.
    pub forbidden: Vec<Expr>,
    /// Decimal places of real values (1..=15; irace's default is 4, AutoMoDe uses 2).
    pub digits: u32,
    /// The hierarchy order (computed by `new`).
    order: Vec<usize>,
    /// Name to index (computed by `new`).
    index: BTreeMap<String, usize>,
}

impl PartialEq for ParamSpace {
    fn eq(&self, other: &Self) -> bool {
        self.params == other.params
            && self.forbidden == other.forbidden
            && self.digits == other.digits
    }
}

impl fmt::Debug for ParamSpace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ParamSpace")
            .field("params", &self.params)
            .field("forbidden", &self.forbidden)
            .field("digits", &self.digits)
            .finish_non_exhaustive()
    }
}

impl ParamSpace {
    /// The indices of all parameters in hierarchy order: level 1 for a parameter
    /// whose condition and bounds mention no parameter, else 1 + the highest level of those it
    /// mentions; ascending level, ties in file order. Sampling in this order sees every
    /// parameter a condition or bound depends on before it is needed.
    pub fn order(&self) -> Vec<usize> {
        if self.order.len() == self.params.len() {
            self.order.clone()
        } else {
            build::hierarchy(&self.params).unwrap_or_else(|_| (0..self.params.len()).collect())
        }
    }

    /// The index of the parameter called `name`.
    pub fn index(&self, name: &str) -> Option<usize> {
        match self.index.get(name) {
            Some(&i) if self.params.get(i).is_some_and(|p| p.name == name) => Some(i),
            _ => self.params.iter().position(|p| p.name == name),
        }
    }

    /// The parameters that parameter `i`'s condition and bounds mention, each once.
    pub fn dependencies(&self, i: usize) -> Vec<usize> {
        build::dependency_names(&self.params[i])
            .iter()
            .filter_map(|n| self.index(n))
            .collect()
    }

    /// Whether parameter `i` is fixed: categorical or ordinal with a single value.
    pub fn is_fixed(&self, i: usize) -> bool {
        let p = &self.params[i];
        p.ty.is_discrete() && matches!(&p.domain, Domain::Values(v) if v.len() == 1)
    }

    /// The number of parameters that are not fixed (irace's `N_param`).
    pub fn non_fixed_count(&self) -> usize {
        (0..self.params.len())
            .filter(|&i| !self.is_fixed(i))
            .count()
    }

    /// Whether parameter `i` is active in `partial`: it has no condition, or its condition is
    /// TRUE there. NA counts as FALSE, so a parameter whose condition mentions an inactive
    /// (or not yet set) parameter is inactive.
    pub fn is_active(&self, i: usize, partial: &Configuration) -> bool {
        match &self.params[i].condition {
            None => true,
            Some(c) => c.eval(self, partial).truth() == Some(true),
        }
    }

    /// The bounds of numeric parameter `i` evaluated on `partial`, truncated toward zero for
    /// integer parameters. `None` for categorical and ordinal parameters, and when a bound is
    /// NA (it mentions an inactive or unset parameter): the parameter is then NA
    ///. A badly written dependent domain may give `lower > upper`; no value is valid then.
    pub fn bounds(&self, i: usize, partial: &Configuration) -> Option<(f64, f64)> {
        let p = &self.params[i];
        let Domain::Range { lower, upper } = &p.domain else {
            return None;
        };
        let lo = lower.eval(self, partial).number()?;
        let hi = upper.eval(self, partial).number()?;
        if p.ty == ParamType::Integer {
            Some((lo.trunc(), hi.trunc()))
        } else {
            Some((lo, hi))
        }
    }

    /// Whether any forbidden expression is TRUE on `config` (NA is not forbidden).
    pub fn is_forbidden(&self, config: &Configuration) -> bool {
        self.forbidden
            .iter()
            .any(|e| e.eval(self, config).truth() == Some(true))
    }

    /// Rounds `x` to [`digits`](Self::digits) decimal places (to the nearest, on the exact
    /// binary value;). Non-finite values are returned unchanged.
    pub fn round_real(&self, x: f64) -> f64 {
        config::round_to(x, self.digits)
    }
}

#[cfg(test)]
mod tests;
