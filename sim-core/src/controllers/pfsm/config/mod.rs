//! The AutoMoDe configuration string of a Chocolate PFSM (`--nstates 2 --s0 4 --att0 5 ...`):
//! the error type, the public parse/print/validate API and the `FromStr`/`Display` impls.
//!
//! # The string
//!
//! A configuration is a whitespace-separated list of tokens in which every key and every value is
//! its own token. It starts with `--nstates N`; then come N *state
//! blocks*, in order. The block of state `i` runs from the token `--s{i}` up to `--s{i+1}` (the
//! last one to the end of the input) and holds the behaviour parameter (`--rwm{i}`, `--att{i}` or
//! `--rep{i}`), the transition count `--n{i}` and the *transition blocks*. The block of
//! transition `j` runs from `--n{i}x{j}` up to `--n{i}x{j+1}` (the last one to the end of the
//! state block) and holds `--c{i}x{j}`, `--p{i}x{j}` and, for the neighbour-count conditions,
//! `--w{i}x{j}`. Inside a block the order of the keys is free. The behaviour keys and `--n{i}`
//! may sit anywhere in the state block, even after or between transition blocks, because
//! AutoMoDe looks them up in the whole state block; only the `--c`/`--p`/`--w` keys of a
//! transition are tied to their transition block.
//!
//! `--n{i}x{j}` does not give the target state directly but an index `k` into the *other*
//! states, in increasing order: the target is `k` if `k < i` and `k + 1` otherwise, so
//! `k` ranges over `0..=N-2` and a transition can never lead back to its origin. The parsed
//! [`TransitionSpec::target`](super::spec::TransitionSpec::target) holds the resolved state.
//!
//! # Differences from AutoMoDe
//!
//! * **Strictness.** AutoMoDe silently ignores keys it does not look for: unknown keys, repeated
//!   keys (it reads the first), keys of another state or transition sitting in the wrong block,
//!   parameters that do not apply to the chosen behaviour or condition. This parser rejects all
//!   of them, to catch typos and truncated strings. In particular the hardware keys
//!   `--robots/--rabsi/--rabar` that some AutoMoDe branches prefix must be stripped first.
//!   Missing required keys (a behaviour parameter, `--c{i}x{j}`, `--p{i}x{j}`, a needed
//!   `--w{i}x{j}`), too few or too many state or transition blocks and targets past the last
//!   state are errors too, as they are (or should be) in AutoMoDe.
//! * **Integers are truncated.** AutoMoDe reads integers with `atoi` or through casts of a
//!   `strtod` value to an 8-bit or 32-bit integer, so `--rwm0 9.9` means 9 and `--p0x1 4.7`
//!   for a neighbour-count condition means ξ = 4. This parser does the same: every integer
//!   parameter (`--nstates`, `--s`, `--rwm`, `--n`, `--n{i}x{j}`, `--c`, and `--p` as ξ) accepts
//!   any finite decimal number (Rust's `f64` syntax, so also `1e1` = 10, unlike `atoi`) and
//!   truncates it toward zero (so `-0.5` becomes 0) before the range check. Huge values give a
//!   range error, never an overflow.
//! * **Numbers must be finite.** `nan`, `inf` and values that overflow to infinity (`1e999`) are
//!   rejected, as is any token that is not a number.
//! * Real parameters (`--att`, `--rep`, `--p` as β, `--w`) are stored exactly as parsed: the
//!   truncation of α to an integer happens when the behaviour runs, not here.
//!
//! The printer writes the canonical form (see [`print_config`]), which this parser reads back to
//! the same [`FsmSpec`].

mod decode;
mod keys;
mod parse;
mod print;
mod validate;

use std::fmt;

use super::spec::{BEHAVIOUR_NAMES, CONDITION_NAMES, FsmSpec};

pub use parse::{parse_arlequin_config, parse_arlequin_tokens, parse_config, parse_tokens};
pub use print::{print_arlequin_config, print_config};
pub use validate::validate;

/// An invalid configuration string (or an invalid [`FsmSpec`], from [`validate`]).
///
/// Its `Display` reads `<where>: <what is wrong and what is allowed>`, e.g.
/// ``token 6 `7` (value of `--s0`): unknown behaviour id 7; allowed 0..=5 (0 exploration, ...)``
/// or ``token 12 (end of input): expected a value after `--p0x0` ``. It is meant to be printed
/// verbatim on a command line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{site}: {message}")]
pub struct ConfigError {
    /// Where the problem is.
    pub site: ErrorSite,
    /// What is wrong, and what would be allowed.
    pub message: String,
}

impl ConfigError {
    /// The 0-based position of the offending token (the token count for an error at the end of
    /// the input); `None` for an error found by [`validate`].
    pub fn position(&self) -> Option<usize> {
        match self.site {
            ErrorSite::Token { index, .. }
            | ErrorSite::Value { index, .. }
            | ErrorSite::EndOfInput { index } => Some(index),
            ErrorSite::Spec { .. } => None,
        }
    }

    /// The text of the offending token (the value for a bad value), if there is one.
    pub fn token(&self) -> Option<&str> {
        match &self.site {
            ErrorSite::Token { text, .. } => Some(text),
            ErrorSite::Value { value, .. } => Some(value),
            ErrorSite::EndOfInput { .. } | ErrorSite::Spec { .. } => None,
        }
    }
}

/// Where a [`ConfigError`] lies.
#[derive(Debug, Clone, PartialEq)]
pub enum ErrorSite {
    /// A token read as a key, or a token found where a key or a value was expected.
    Token {
        /// 0-based position of the token.
        index: usize,
        /// The token.
        text: String,
    },
    /// The value token of a key.
    Value {
        /// 0-based position of the value token (its key is at `index - 1`).
        index: usize,
        /// The key the value belongs to.
        key: String,
        /// The value token.
        value: String,
    },
    /// The end of the input, where something more was expected.
    EndOfInput {
        /// The number of tokens (the position of the missing token).
        index: usize,
    },
    /// A part of an [`FsmSpec`] checked by [`validate`].
    Spec {
        /// The state, if the problem is in one state.
        state: Option<usize>,
        /// The transition of that state, if the problem is in one transition.
        transition: Option<usize>,
    },
}

impl fmt::Display for ErrorSite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ErrorSite::Token { index, text } => write!(f, "token {index} `{text}`"),
            ErrorSite::Value { index, key, value } => {
                write!(f, "token {index} `{value}` (value of `{key}`)")
            }
            ErrorSite::EndOfInput { index } => write!(f, "token {index} (end of input)"),
            ErrorSite::Spec { state: None, .. } => write!(f, "the machine"),
            ErrorSite::Spec {
                state: Some(i),
                transition: None,
            } => write!(f, "state {i}"),
            ErrorSite::Spec {
                state: Some(i),
                transition: Some(j),
            } => {
                write!(f, "state {i}, transition {j}")
            }
        }
    }
}

impl std::str::FromStr for FsmSpec {
    type Err = ConfigError;

    /// Parses a configuration string, as [`parse_config`].
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        parse_config(s)
    }
}

impl fmt::Display for FsmSpec {
    /// Writes the canonical configuration string, as [`print_config`].
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&print_config(self))
    }
}

/// `0..=5 (0 exploration, 1 stop, ...)`: the allowed behaviour ids, for messages.
fn behaviour_ids() -> String {
    id_list(&BEHAVIOUR_NAMES)
}

/// `0..=5 (0 black-floor, ...)`: the allowed condition ids, for messages.
fn condition_ids() -> String {
    id_list(&CONDITION_NAMES)
}

fn id_list(names: &[&str]) -> String {
    let list: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(id, n)| format!("{id} {n}"))
        .collect();
    format!(
        "0..={} ({})",
        names.len().saturating_sub(1),
        list.join(", ")
    )
}
