//! Decoding the key/value pairs of a closed state block into a [`StateSpec`]: the value
//! syntax (finite numbers, integers truncated toward zero), the ranges, the parameters each
//! behaviour and condition requires or refuses, and the target encoding.

use super::keys::Key;
use super::{ConfigError, ErrorSite, behaviour_ids, condition_ids};
use crate::controllers::pfsm::spec::{
    ALPHA_RANGE, BEHAVIOUR_NAMES, BehaviourSpec, CONDITION_NAMES, ConditionSpec, ETA_RANGE,
    MAX_TRANSITIONS, PROBABILITY_RANGE, RWM_RANGE, StateSpec, TransitionSpec, XI_RANGE,
};

/// A key token and its value token.
#[derive(Debug, Clone, Copy)]
pub(super) struct Pair<'a> {
    pub(super) key: Key,
    /// Position of the key; the value is at `pos + 1`.
    pub(super) pos: usize,
    pub(super) key_text: &'a str,
    pub(super) value: &'a str,
}

impl Pair<'_> {
    pub(super) fn key_error(&self, message: String) -> ConfigError {
        token_error(self.pos, self.key_text, message)
    }

    pub(super) fn value_error(&self, message: String) -> ConfigError {
        ConfigError {
            site: ErrorSite::Value {
                index: self.pos + 1,
                key: self.key_text.to_owned(),
                value: self.value.to_owned(),
            },
            message,
        }
    }
}

pub(super) fn token_error(index: usize, text: &str, message: String) -> ConfigError {
    ConfigError {
        site: ErrorSite::Token {
            index,
            text: text.to_owned(),
        },
        message,
    }
}

pub(super) fn end_error(index: usize, message: String) -> ConfigError {
    ConfigError {
        site: ErrorSite::EndOfInput { index },
        message,
    }
}

/// The pairs of one state block, before decoding.
pub(super) struct StateBlock<'a> {
    pub(super) index: usize,
    pub(super) behaviour: Pair<'a>,
    pub(super) rwm: Option<Pair<'a>>,
    pub(super) att: Option<Pair<'a>>,
    pub(super) rep: Option<Pair<'a>>,
    pub(super) count: Option<Pair<'a>>,
    pub(super) transitions: Vec<TransitionBlock<'a>>,
}

/// The pairs of one transition block, before decoding.
pub(super) struct TransitionBlock<'a> {
    pub(super) index: usize,
    pub(super) target: Pair<'a>,
    pub(super) condition: Option<Pair<'a>>,
    pub(super) param: Option<Pair<'a>>,
    pub(super) weight: Option<Pair<'a>>,
}

impl<'a> StateBlock<'a> {
    pub(super) fn new(index: usize, behaviour: Pair<'a>) -> Self {
        StateBlock {
            index,
            behaviour,
            rwm: None,
            att: None,
            rep: None,
            count: None,
            transitions: Vec::new(),
        }
    }

    /// Decodes the closed block of state `self.index` of an `n`-state machine.
    pub(super) fn decode(self, n: usize, modules: bool) -> Result<StateSpec, ConfigError> {
        let i = self.index;
        let s = &self.behaviour;
        let id = int_value(
            s,
            &IntRule::ids("behaviour id", BEHAVIOUR_NAMES.len(), behaviour_ids()),
        )?;
        if modules {
            let behaviour = match id {
                0 => BehaviourSpec::Exploration { rwm: RWM_RANGE.0 },
                1 => BehaviourSpec::Stop,
                2 => BehaviourSpec::Phototaxis,
                3 => BehaviourSpec::AntiPhototaxis,
                4 => BehaviourSpec::Attraction { att: ALPHA_RANGE.0 },
                _ => BehaviourSpec::Repulsion { rep: ALPHA_RANGE.0 },
            };
            return self.finish_state(behaviour, n);
        }
        let name = BEHAVIOUR_NAMES.get(id as usize).copied().unwrap_or("?");
        for (slot, owner) in [(self.rwm, 0), (self.att, 4), (self.rep, 5)] {
            if let Some(p) = slot.filter(|_| id != owner) {
                let owner_name = BEHAVIOUR_NAMES.get(owner as usize).copied().unwrap_or("?");
                return Err(p.key_error(format!(
                    "does not apply: state {i} is {name} (`--s{i} {}` at token {}), and `{}` is \
                     only for {owner_name} ({owner})",
                    s.value, s.pos, p.key_text
                )));
            }
        }
        let required = |slot: Option<Pair<'a>>, key: &str, what: &str| {
            slot.ok_or_else(|| {
                s.value_error(format!(
                    "{name} needs `--{key}{i}` ({what}) in the block of state {i}, but there is \
                     none"
                ))
            })
        };
        let (rwm_lo, rwm_hi) = RWM_RANGE;
        let behaviour = match id {
            0 => {
                let rwm = required(
                    self.rwm,
                    "rwm",
                    &format!("an integer in {rwm_lo}..={rwm_hi}"),
                )?;
                let rwm = int_value(
                    &rwm,
                    &IntRule::range("exploration's rwm (tau)", rwm_lo, rwm_hi),
                )?;
                BehaviourSpec::Exploration { rwm }
            }
            1 => BehaviourSpec::Stop,
            2 => BehaviourSpec::Phototaxis,
            3 => BehaviourSpec::AntiPhototaxis,
            4 => {
                let att = required(self.att, "att", &real_range(ALPHA_RANGE))?;
                BehaviourSpec::Attraction {
                    att: real_value(&att, "attraction's att (alpha)", ALPHA_RANGE)?,
                }
            }
            _ => {
                let rep = required(self.rep, "rep", &real_range(ALPHA_RANGE))?;
                BehaviourSpec::Repulsion {
                    rep: real_value(&rep, "repulsion's rep (alpha)", ALPHA_RANGE)?,
                }
            }
        };
        self.finish_state(behaviour, n)
    }

    /// The transitions of the block, checked, with the decoded `behaviour`.
    fn finish_state(self, behaviour: BehaviourSpec, n: usize) -> Result<StateSpec, ConfigError> {
        let i = self.index;
        let declared = match &self.count {
            Some(c) => int_value(
                c,
                &IntRule::range("number of transitions", 0, MAX_TRANSITIONS as u32),
            )? as usize,
            None => 0,
        };
        let given = self.transitions.len();
        if let Some(extra) = self.transitions.get(declared) {
            return Err(extra.target.key_error(match &self.count {
                Some(c) => format!(
                    "state {i} has more transition blocks than the {declared} declared by \
                     `--n{i} {}` (token {})",
                    c.value, c.pos
                ),
                None => format!(
                    "state {i} has no `--n{i}`, so it takes no transitions; add `--n{i} M` \
                     (M in 1..={MAX_TRANSITIONS}) to its block"
                ),
            }));
        }
        if let Some(c) = self.count.filter(|_| given < declared) {
            return Err(c.value_error(format!(
                "state {i} declares {declared} transitions, but its block has {}; the block of \
                 transition {given} (`--n{i}x{given}`) is missing",
                count(given, "transition block")
            )));
        }
        let transitions = self
            .transitions
            .iter()
            .map(|t| t.decode(i, n))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(StateSpec {
            behaviour,
            transitions,
        })
    }
}

impl TransitionBlock<'_> {
    /// Decodes transition `self.index` of state `i` of an `n`-state machine.
    fn decode(&self, i: usize, n: usize) -> Result<TransitionSpec, ConfigError> {
        let j = self.index;
        let at = &self.target;
        if n < 2 {
            return Err(at.value_error(format!(
                "a 1-state machine has no other state to go to, so state {i} cannot have \
                 transitions"
            )));
        }
        let others: Vec<String> = (0..n).filter(|&s| s != i).map(|s| s.to_string()).collect();
        let rule = IntRule {
            what: "target index".to_owned(),
            lo: 0,
            hi: (n - 2) as u32,
            allowed: format!(
                "0..={} (an index into the states other than {i}, [{}])",
                n - 2,
                others.join(", ")
            ),
            unknown: false,
        };
        let k = int_value(at, &rule)? as usize;
        let target = if k < i { k } else { k + 1 };

        let Some(c) = self.condition else {
            return Err(at.key_error(format!(
                "transition {j} of state {i} has no `--c{i}x{j}` (condition id, {}) in its block",
                condition_ids()
            )));
        };
        let cid = int_value(
            &c,
            &IntRule::ids("condition id", CONDITION_NAMES.len(), condition_ids()),
        )?;
        let name = CONDITION_NAMES.get(cid as usize).copied().unwrap_or("?");
        let neighbour = cid == 3 || cid == 4;
        if let Some(w) = self.weight.filter(|_| !neighbour) {
            return Err(w.key_error(format!(
                "does not apply: transition {j} of state {i} is {name} (`--c{i}x{j} {}` at token \
                 {}), and `{}` (eta) is only for neighbour-count (3) and \
                 inverted-neighbour-count (4)",
                c.value, c.pos, w.key_text
            )));
        }
        let (xi_lo, xi_hi) = XI_RANGE;
        let Some(p) = self.param else {
            let what = if neighbour {
                format!("xi, an integer in {xi_lo}..={xi_hi}")
            } else {
                format!("beta, a probability in {}", real_range(PROBABILITY_RANGE))
            };
            return Err(at.key_error(format!(
                "transition {j} of state {i} ({name}) has no `--p{i}x{j}` ({what}) in its block"
            )));
        };
        let beta = |p: &Pair| real_value(p, &format!("{name}'s p (beta)"), PROBABILITY_RANGE);
        let condition = match cid {
            0 => ConditionSpec::BlackFloor { p: beta(&p)? },
            1 => ConditionSpec::GrayFloor { p: beta(&p)? },
            2 => ConditionSpec::WhiteFloor { p: beta(&p)? },
            3 | 4 => {
                let xi = int_value(
                    &p,
                    &IntRule::range(&format!("{name}'s p (xi)"), xi_lo, xi_hi),
                )?;
                let Some(w) = self.weight else {
                    return Err(at.key_error(format!(
                        "transition {j} of state {i} ({name}) has no `--w{i}x{j}` (eta, a real in \
                         {}) in its block",
                        real_range(ETA_RANGE)
                    )));
                };
                let eta = real_value(&w, &format!("{name}'s w (eta)"), ETA_RANGE)?;
                if cid == 3 {
                    ConditionSpec::NeighbourCount { xi, eta }
                } else {
                    ConditionSpec::InvertedNeighbourCount { xi, eta }
                }
            }
            _ => ConditionSpec::FixedProbability { p: beta(&p)? },
        };
        Ok(TransitionSpec { target, condition })
    }
}

/// How to read and check an integer value.
pub(super) struct IntRule {
    /// What the value is, e.g. "exploration's rwm (tau)".
    pub(super) what: String,
    pub(super) lo: u32,
    pub(super) hi: u32,
    /// The allowed values, e.g. "1..=100" or "0..=5 (0 exploration, ...)".
    pub(super) allowed: String,
    /// Whether an out-of-range value is an unknown id rather than a bad quantity.
    pub(super) unknown: bool,
}

impl IntRule {
    pub(super) fn range(what: &str, lo: u32, hi: u32) -> Self {
        IntRule {
            what: what.to_owned(),
            lo,
            hi,
            allowed: format!("{lo}..={hi}"),
            unknown: false,
        }
    }

    pub(super) fn ids(what: &str, count: usize, allowed: String) -> Self {
        let hi = count.saturating_sub(1) as u32;
        IntRule {
            what: what.to_owned(),
            lo: 0,
            hi,
            allowed,
            unknown: true,
        }
    }
}

/// Reads an integer the AutoMoDe way: any finite number, truncated toward zero, then checked
/// against the rule's range (so huge values are range errors, not overflows).
pub(super) fn int_value(pair: &Pair, rule: &IntRule) -> Result<u32, ConfigError> {
    let takes = format!("{} takes an integer in {}", rule.what, rule.allowed);
    let v = number(pair, &takes)?;
    let t = v.trunc();
    if t < f64::from(rule.lo) || t > f64::from(rule.hi) {
        let shown = if v.fract() == 0.0 {
            pair.value.to_owned()
        } else {
            // |v| < 2^52 here, so the cast is exact.
            format!("{} (`{}` truncated toward zero)", t as i64, pair.value)
        };
        let problem = if rule.unknown {
            format!("unknown {} {shown}", rule.what)
        } else {
            format!("{} {shown} out of range", rule.what)
        };
        return Err(pair.value_error(format!("{problem}; allowed {}", rule.allowed)));
    }
    Ok(t as u32)
}

/// Reads a real and checks it against the inclusive `range`.
fn real_value(pair: &Pair, what: &str, range: (f64, f64)) -> Result<f64, ConfigError> {
    let allowed = real_range(range);
    let v = number(pair, &format!("{what} takes a real in {allowed}"))?;
    if !(range.0..=range.1).contains(&v) {
        return Err(pair.value_error(format!(
            "{what} {} out of range; allowed {allowed}",
            pair.value
        )));
    }
    Ok(v)
}

/// `[lo, hi]`.
fn real_range((lo, hi): (f64, f64)) -> String {
    format!("[{lo}, {hi}]")
}

/// Reads a finite number with Rust's `f64` syntax.
fn number(pair: &Pair, takes: &str) -> Result<f64, ConfigError> {
    match pair.value.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(pair.value_error(format!("not a finite number; {takes}"))),
        Err(_) => Err(pair.value_error(format!("not a number; {takes}"))),
    }
}

/// `no thing`, `1 thing`, `2 things`.
pub(super) fn count(n: usize, thing: &str) -> String {
    match n {
        0 => format!("no {thing}"),
        1 => format!("1 {thing}"),
        _ => format!("{n} {thing}s"),
    }
}
