//! Parsing a configuration string into an [`FsmSpec`]: reading key/value pairs and checking the
//! block structure as the tokens stream in; each state block is decoded (`decode`) once it
//! closes.

use std::collections::BTreeMap;

use super::ConfigError;
use super::decode::{
    IntRule, Pair, StateBlock, TransitionBlock, count, end_error, int_value, token_error,
};
use super::keys::{KEY_FORMS, Key};
use crate::controllers::pfsm::spec::{FsmSpec, MAX_STATES, MAX_TRANSITIONS, StateSpec};

/// Parses a configuration string: its whitespace-separated tokens, as [`parse_tokens`].
///
/// The rules, and where they differ from AutoMoDe, are in the [module docs](super).
pub fn parse_config(s: &str) -> Result<FsmSpec, ConfigError> {
    let tokens: Vec<&str> = s.split_whitespace().collect();
    parse_tokens(&tokens)
}

/// Parses a configuration given as tokens (each key and each value is one token; for instance
/// the command-line arguments after `--fsm-config`).
///
/// Errors name the first offending token in reading order, or the end of the input. This never
/// panics, whatever the tokens.
pub fn parse_tokens(tokens: &[&str]) -> Result<FsmSpec, ConfigError> {
    parse_tokens_in(tokens, false)
}

/// Parses an Arlequin configuration string (see [`parse_arlequin_tokens`]).
pub fn parse_arlequin_config(s: &str) -> Result<FsmSpec, ConfigError> {
    let tokens: Vec<&str> = s.split_whitespace().collect();
    parse_arlequin_tokens(&tokens)
}

/// Parses an Arlequin configuration: the same grammar, but the states run neural modules, so
/// `--rwm{i}`, `--att{i}` and `--rep{i}` are refused; the returned states carry the id of their
/// module as a behaviour with canonical placeholder parameters (rwm 1, att 1, rep 1), which an
/// Arlequin controller never reads.
pub fn parse_arlequin_tokens(tokens: &[&str]) -> Result<FsmSpec, ConfigError> {
    parse_tokens_in(tokens, true)
}

fn parse_tokens_in(tokens: &[&str], modules: bool) -> Result<FsmSpec, ConfigError> {
    let mut parser = Parser {
        modules,
        ..Parser::default()
    };
    let mut pos = 0;
    while pos < tokens.len() {
        let pair = read_pair(tokens, pos)?;
        parser.accept(pair)?;
        pos += 2;
    }
    parser.finish(tokens.len())
}

/// Reads the key at `pos` and its value at `pos + 1`. A token is a key iff it starts with `--`.
fn read_pair<'a>(tokens: &[&'a str], pos: usize) -> Result<Pair<'a>, ConfigError> {
    let Some(&key_text) = tokens.get(pos) else {
        return Err(end_error(pos, "expected a key".to_owned()));
    };
    if !key_text.starts_with("--") {
        return Err(token_error(
            pos,
            key_text,
            "expected a key (a token starting with `--`), found a value; every key takes exactly \
             one value"
                .to_owned(),
        ));
    }
    let Some(key) = Key::parse(key_text) else {
        return Err(token_error(
            pos,
            key_text,
            format!("unknown key; the keys are {KEY_FORMS}, with plain decimal indices i and j"),
        ));
    };
    match tokens.get(pos + 1) {
        None => Err(end_error(
            pos + 1,
            format!("expected a value after `{key_text}`"),
        )),
        Some(&value) if value.starts_with("--") => Err(token_error(
            pos + 1,
            value,
            format!("expected a value after `{key_text}` (token {pos}), found a key"),
        )),
        Some(&value) => Ok(Pair {
            key,
            pos,
            key_text,
            value,
        }),
    }
}

/// The streaming structure check: which block is open, and what has been seen.
#[derive(Default)]
struct Parser<'a> {
    /// N and the `--nstates` pair, once read (it must be the first pair).
    n_states: Option<(usize, Pair<'a>)>,
    /// Every key read so far, with its position, to reject duplicates.
    seen: BTreeMap<Key, usize>,
    /// The states whose blocks have closed, decoded.
    states: Vec<StateSpec>,
    /// The open state block.
    current: Option<StateBlock<'a>>,
    /// Arlequin mode: states run modules and take no behaviour parameters.
    modules: bool,
}

impl<'a> Parser<'a> {
    fn accept(&mut self, pair: Pair<'a>) -> Result<(), ConfigError> {
        if self.modules && matches!(pair.key, Key::Rwm(_) | Key::Att(_) | Key::Rep(_)) {
            return Err(pair.key_error(
                "an Arlequin configuration takes no behaviour parameters: its states run neural \
                 modules (0 exploration .. 5 repulsion)"
                    .to_owned(),
            ));
        }
        if let Some(first) = self.seen.insert(pair.key, pair.pos) {
            return Err(pair.key_error(format!(
                "duplicate key; it was already given at token {first}"
            )));
        }
        let Some((n, nstates)) = self.n_states else {
            if pair.key != Key::NStates {
                return Err(pair.key_error(format!(
                    "the configuration must start with `--nstates N` (N in 1..={MAX_STATES})"
                )));
            }
            let n = int_value(
                &pair,
                &IntRule::range("number of states", 1, MAX_STATES as u32),
            )?;
            self.n_states = Some((n as usize, pair));
            return Ok(());
        };
        let Some(i) = pair.key.state() else {
            // `--nstates` again: already caught as a duplicate.
            return Err(pair.key_error("`--nstates` must appear once, first".to_owned()));
        };
        if i >= n {
            return Err(pair.key_error(format!(
                "there is no state {i}: `--nstates {}` (token {}) gives states 0..={}",
                nstates.value,
                nstates.pos,
                n - 1
            )));
        }
        if let Key::Behaviour(i) = pair.key {
            let expected = self.states.len() + usize::from(self.current.is_some());
            if i != expected {
                return Err(pair.key_error(format!(
                    "state blocks must come in order 0, 1, ...; expected `--s{expected}` here"
                )));
            }
            if let Some(block) = self.current.take() {
                self.states.push(block.decode(n, self.modules)?);
            }
            self.current = Some(StateBlock::new(i, pair));
            return Ok(());
        }
        match &mut self.current {
            Some(block) if block.index == i => block.accept(pair),
            Some(block) => Err(pair.key_error(format!(
                "this key belongs in the block of state {i}, but sits in the block of state {} \
                 (opened by `--s{}` at token {})",
                block.index, block.index, block.behaviour.pos
            ))),
            None => Err(pair.key_error(format!(
                "this key belongs in the block of state {i}, after `--s{i}`, but no state block \
                 has started yet"
            ))),
        }
    }

    fn finish(mut self, len: usize) -> Result<FsmSpec, ConfigError> {
        let Some((n, nstates)) = self.n_states else {
            return Err(end_error(
                len,
                format!("empty configuration; expected `--nstates N` (N in 1..={MAX_STATES})"),
            ));
        };
        if let Some(block) = self.current.take() {
            self.states.push(block.decode(n, self.modules)?);
        }
        let m = self.states.len();
        if m < n {
            return Err(end_error(
                len,
                format!(
                    "`--nstates {}` (token {}) declares {n} states, but the input has {}; \
                     expected `--s{m}`",
                    nstates.value,
                    nstates.pos,
                    count(m, "state block")
                ),
            ));
        }
        Ok(FsmSpec {
            states: self.states,
        })
    }
}

impl<'a> StateBlock<'a> {
    /// Files a pair of this state (not `--s{i}` itself) into its slot. The caller has checked
    /// that the key is new and belongs to this state.
    fn accept(&mut self, pair: Pair<'a>) -> Result<(), ConfigError> {
        let slot = match pair.key {
            Key::Rwm(_) => &mut self.rwm,
            Key::Att(_) => &mut self.att,
            Key::Rep(_) => &mut self.rep,
            Key::Count(_) => &mut self.count,
            Key::Target(i, j) => {
                if j >= MAX_TRANSITIONS {
                    return Err(pair.key_error(format!(
                        "there is no transition {j}: a state has at most {MAX_TRANSITIONS} \
                         transitions (`--n{i}x0` to `--n{i}x{}`)",
                        MAX_TRANSITIONS - 1
                    )));
                }
                let expected = self.transitions.len();
                if j != expected {
                    return Err(pair.key_error(format!(
                        "transition blocks must come in order 0, 1, ...; expected \
                         `--n{i}x{expected}` here"
                    )));
                }
                self.transitions.push(TransitionBlock {
                    index: j,
                    target: pair,
                    condition: None,
                    param: None,
                    weight: None,
                });
                return Ok(());
            }
            Key::Condition(i, j) | Key::Param(i, j) | Key::Weight(i, j) => {
                let block = match self.transitions.last_mut() {
                    Some(block) if block.index == j => block,
                    Some(block) => {
                        return Err(pair.key_error(format!(
                            "this key belongs in the block of transition {j} of state {i}, but \
                             sits in the block of transition {} (opened by `--n{i}x{}` at token \
                             {})",
                            block.index, block.index, block.target.pos
                        )));
                    }
                    None => {
                        return Err(pair.key_error(format!(
                            "this key belongs in the block of transition {j} of state {i}, after \
                             `--n{i}x{j}`, but state {i} has no transition block yet"
                        )));
                    }
                };
                match pair.key {
                    Key::Condition(..) => &mut block.condition,
                    Key::Param(..) => &mut block.param,
                    _ => &mut block.weight,
                }
            }
            // Handled by `Parser::accept`, never sent here.
            Key::NStates | Key::Behaviour(_) => return Ok(()),
        };
        *slot = Some(pair);
        Ok(())
    }
}
