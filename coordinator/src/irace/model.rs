//! irace's sampling model: one probabilistic model per elite (a probability vector for each
//! categorical parameter, a standard deviation and last value for each numerical and ordinal
//! one), its initialisation after the first race, its update before each later iteration, the
//! sampling of new configurations (uniform in the first iteration, around a parent elite after)
//! with the forbidden filter, and the soft restart.

use super::UniformSource;
use super::draw::{
    dependent_domain_sd, round_to_digits, tn_integer, tn_log_integer, tn_log_real, tn_ordinal,
    tn_real, uniform_index, uniform_integer, uniform_log_integer, uniform_log_real, uniform_real,
};
use super::model_factors::{
    INITIAL_SD_FRACTION, categorical_cap, initial_sd_numeric, initial_sd_ordinal, shrink_sd,
    soft_restart_probabilities, soft_restart_sd, update_categorical,
};
use crate::space::{Configuration, Domain, ParamSpace, ParamType, Value};

/// Tries per configuration before the forbidden filter gives up.
pub const FORBIDDEN_TRIES: usize = 100;

/// The model of one parameter for one elite.
#[derive(Debug, Clone, PartialEq)]
pub enum Entry {
    /// Probability of each value (categorical).
    Categorical(Vec<f64>),
    /// Standard deviation and last active value (integer, real). The deviation is absolute on a
    /// fixed linear domain, and a fraction of the domain width on log-scale or dependent domains.
    Numeric {
        /// Standard deviation.
        sd: f64,
        /// Last active value (irace >= 3.0 carries it when the parameter is inactive).
        value: Option<f64>,
    },
    /// Standard deviation (in levels) and last active 1-based level (ordinal).
    Ordinal {
        /// Standard deviation.
        sd: f64,
        /// Last active level, 1-based.
        level: Option<usize>,
    },
}

/// One elite's model: an entry per parameter (`None` for fixed parameters).
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Indexed like `ParamSpace::params`.
    pub entries: Vec<Option<Entry>>,
}

fn values(space: &ParamSpace, i: usize) -> &[String] {
    match &space.params[i].domain {
        Domain::Values(v) => v,
        Domain::Range { .. } => &[],
    }
}

/// Whether parameter `i` has a dependent (expression) domain.
pub fn is_dependent(space: &ParamSpace, i: usize) -> bool {
    matches!(&space.params[i].domain, Domain::Range { lower, upper } if !lower.names().is_empty() || !upper.names().is_empty())
}

fn numeric(v: &Option<Value>) -> Option<f64> {
    match v {
        Some(Value::Int(i)) => Some(*i as f64),
        Some(Value::Real(x)) => Some(*x),
        _ => None,
    }
}

fn level(space: &ParamSpace, i: usize, v: &Option<Value>) -> Option<usize> {
    match v {
        Some(Value::Text(t)) => values(space, i).iter().position(|x| x == t),
        _ => None,
    }
}

/// The initial σ of parameter `i` (irace's `init_sd_numeric` and its ordinal twin).
pub fn initial_sd(space: &ParamSpace, i: usize) -> f64 {
    let p = &space.params[i];
    match p.ty {
        ParamType::Ordinal => initial_sd_ordinal(values(space, i).len()),
        ParamType::Integer | ParamType::Real => {
            if p.log || is_dependent(space, i) {
                INITIAL_SD_FRACTION
            } else {
                let (lo, hi) = space
                    .bounds(i, &vec![None; space.params.len()])
                    .unwrap_or((0.0, 1.0));
                initial_sd_numeric(lo, hi)
            }
        }
        ParamType::Categorical => 0.0,
    }
}

impl Model {
    /// The initial model of an elite with configuration `config` (after the first race).
    pub fn initial(space: &ParamSpace, config: &Configuration) -> Model {
        let entries = (0..space.params.len())
            .map(|i| {
                if space.is_fixed(i) {
                    return None;
                }
                Some(match space.params[i].ty {
                    ParamType::Categorical => {
                        let m = values(space, i).len();
                        Entry::Categorical(vec![1.0 / m as f64; m])
                    }
                    ParamType::Ordinal => Entry::Ordinal {
                        sd: initial_sd(space, i),
                        level: level(space, i, &config[i]),
                    },
                    ParamType::Integer | ParamType::Real => Entry::Numeric {
                        sd: initial_sd(space, i),
                        value: numeric(&config[i]),
                    },
                })
            })
            .collect();
        Model { entries }
    }

    /// irace's update before iteration `j` (>= 2) towards the elite's configuration: categorical
    /// probabilities move towards its value (capped when elitist), deviations shrink by
    /// `(1/n_new)^(1/n_param)`, values become its values. Inactive parameters are left unchanged.
    pub fn update(
        &mut self,
        space: &ParamSpace,
        config: &Configuration,
        j: u64,
        n_iter: u64,
        n_new: u64,
        elitist: bool,
    ) {
        let n_param = space.non_fixed_count();
        let cap = elitist.then(|| categorical_cap(n_param));
        for (i, entry) in self.entries.iter_mut().enumerate() {
            let Some(entry) = entry else { continue };
            if config[i].is_none() {
                continue;
            }
            match entry {
                Entry::Categorical(p) => {
                    if let Some(l) = level(space, i, &config[i]) {
                        update_categorical(p, l, j, n_iter, cap);
                    }
                }
                Entry::Numeric { sd, value } => {
                    *sd = shrink_sd(*sd, n_new, n_param);
                    *value = numeric(&config[i]);
                }
                Entry::Ordinal { sd, level: l } => {
                    *sd = shrink_sd(*sd, n_new, n_param);
                    *l = level(space, i, &config[i]).map(|x| x + 1);
                }
            }
        }
    }

    /// The soft restart of the model: probabilities flattened towards their maximum,
    /// deviations widened (undoing about two shrink steps, capped at the second iteration's).
    pub fn soft_restart(&mut self, space: &ParamSpace, n_new: u64) {
        let n_param = space.non_fixed_count();
        for (i, entry) in self.entries.iter_mut().enumerate() {
            match entry {
                Some(Entry::Categorical(p)) => soft_restart_probabilities(p),
                Some(Entry::Numeric { sd, .. }) | Some(Entry::Ordinal { sd, .. }) => {
                    *sd = soft_restart_sd(*sd, initial_sd(space, i), n_new, n_param);
                }
                None => {}
            }
        }
    }
}

/// Draws a configuration: uniformly (`model = None`, the first iteration) or around a parent's
/// model, parameter by parameter in hierarchy order; reals are rounded to the space's digits.
pub fn sample<U: UniformSource + ?Sized>(
    space: &ParamSpace,
    model: Option<&Model>,
    src: &mut U,
) -> Configuration {
    let n = space.params.len();
    let mut config: Configuration = vec![None; n];
    for i in space.order() {
        if !space.is_active(i, &config) {
            continue;
        }
        let p = &space.params[i];
        if space.is_fixed(i) {
            config[i] = values(space, i).first().map(|v| Value::Text(v.clone()));
            continue;
        }
        let entry = model.and_then(|m| m.entries[i].as_ref());
        config[i] = match p.ty {
            ParamType::Categorical => {
                let vals = values(space, i);
                let k = match entry {
                    Some(Entry::Categorical(probs)) => draw_index(probs, src),
                    _ => uniform_index(vals.len(), src),
                };
                Some(Value::Text(vals[k].clone()))
            }
            ParamType::Ordinal => {
                let vals = values(space, i);
                let k = match entry {
                    Some(Entry::Ordinal { sd, level: Some(l) }) => {
                        tn_ordinal(*l, *sd, vals.len(), src) - 1
                    }
                    _ => uniform_index(vals.len(), src),
                };
                Some(Value::Text(vals[k].clone()))
            }
            ParamType::Integer | ParamType::Real => {
                let Some((lo, hi)) = space.bounds(i, &config) else {
                    continue;
                };
                let mean = match entry {
                    Some(Entry::Numeric { sd, value: Some(v) }) => Some((*sd, *v)),
                    _ => None,
                };
                let sd = mean.map(|(sd, _)| {
                    if is_dependent(space, i) {
                        dependent_domain_sd(lo, hi, sd)
                    } else {
                        Some(sd)
                    }
                });
                Some(draw_numeric(space, i, lo, hi, mean.map(|m| m.1), sd, src))
            }
        };
    }
    config
}

fn draw_numeric<U: UniformSource + ?Sized>(
    space: &ParamSpace,
    i: usize,
    lo: f64,
    hi: f64,
    mean: Option<f64>,
    sd: Option<Option<f64>>,
    src: &mut U,
) -> Value {
    let p = &space.params[i];
    let integer = p.ty == ParamType::Integer;
    match (mean, sd) {
        (Some(_), Some(None)) => {
            // A dependent domain too narrow for a deviation: its lower bound.
            if integer {
                Value::Int(lo as i64)
            } else {
                Value::Real(round_to_digits(lo, space.digits))
            }
        }
        (Some(mu), Some(Some(sd))) => {
            if integer {
                let (lo, hi, mu) = (lo as i64, hi as i64, mu.round() as i64);
                Value::Int(if p.log {
                    tn_log_integer(mu, sd, lo, hi, src)
                } else {
                    tn_integer(mu, sd, lo, hi, src)
                })
            } else {
                let x = if p.log {
                    tn_log_real(mu, sd, lo, hi, src)
                } else {
                    tn_real(mu, sd, lo, hi, src)
                };
                Value::Real(round_to_digits(x, space.digits).clamp(lo, hi))
            }
        }
        _ => {
            if integer {
                let (lo, hi) = (lo as i64, hi as i64);
                Value::Int(if p.log {
                    uniform_log_integer(lo, hi, src)
                } else {
                    uniform_integer(lo, hi, src)
                })
            } else {
                let x = if p.log {
                    uniform_log_real(lo, hi, src)
                } else {
                    uniform_real(lo, hi, src)
                };
                Value::Real(round_to_digits(x, space.digits).clamp(lo, hi))
            }
        }
    }
}

fn draw_index<U: UniformSource + ?Sized>(probs: &[f64], src: &mut U) -> usize {
    let total: f64 = probs.iter().sum();
    let mut u = src.uniform() * total;
    for (k, p) in probs.iter().enumerate() {
        if u < *p {
            return k;
        }
        u -= p;
    }
    probs.iter().rposition(|p| *p > 0.0).unwrap_or(0)
}

/// [`sample`] with irace's forbidden filter: redraws a forbidden configuration up to
/// [`FORBIDDEN_TRIES`] times, then fails (the constraints are too strict).
pub fn sample_allowed<U: UniformSource + ?Sized>(
    space: &ParamSpace,
    model: Option<&Model>,
    src: &mut U,
) -> Result<Configuration, String> {
    for _ in 0..FORBIDDEN_TRIES {
        let c = sample(space, model, src);
        if !space.is_forbidden(&c) {
            return Ok(c);
        }
    }
    Err(format!(
        "no allowed configuration in {FORBIDDEN_TRIES} draws: the forbidden expressions are too strict"
    ))
}

/// irace's similarity of two configurations for the soft restart: identical categorical and
/// ordinal values, and numerical values both inactive or within `threshold` of each other
/// relative to the domain width (each configuration's own width for dependent domains).
pub fn similar(space: &ParamSpace, a: &Configuration, b: &Configuration, threshold: f64) -> bool {
    (0..space.params.len()).all(|i| {
        if space.is_fixed(i) {
            return true;
        }
        match (&a[i], &b[i]) {
            (None, None) => true,
            (Some(Value::Text(x)), Some(Value::Text(y))) => x == y,
            (Some(x), Some(y)) => {
                let (x, y) = (
                    numeric(&Some(x.clone())).unwrap_or(f64::NAN),
                    numeric(&Some(y.clone())).unwrap_or(f64::NAN),
                );
                let unit = |v: f64, c: &Configuration| match space.bounds(i, c) {
                    Some((lo, hi)) if hi > lo => (v - lo) / (hi - lo),
                    _ => v,
                };
                (unit(x, a) - unit(y, b)).abs() <= threshold
            }
            _ => false,
        }
    })
}
