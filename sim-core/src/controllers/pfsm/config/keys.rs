//! The keys of a configuration string (`--nstates`, `--s{i}`, `--n{i}x{j}`, ...): their forms,
//! how a token is recognised as one, and how they print.

use std::fmt;

/// One key of the configuration string, with its state index `i` and transition index `j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub(super) enum Key {
    /// `--nstates`: the number of states.
    NStates,
    /// `--s{i}`: the behaviour id of state `i`.
    Behaviour(usize),
    /// `--rwm{i}`: exploration's τ.
    Rwm(usize),
    /// `--att{i}`: attraction's α.
    Att(usize),
    /// `--rep{i}`: repulsion's α.
    Rep(usize),
    /// `--n{i}`: the number of transitions of state `i`.
    Count(usize),
    /// `--n{i}x{j}`: the encoded target of transition `j`; opens its block.
    Target(usize, usize),
    /// `--c{i}x{j}`: the condition id.
    Condition(usize, usize),
    /// `--p{i}x{j}`: β or ξ.
    Param(usize, usize),
    /// `--w{i}x{j}`: η.
    Weight(usize, usize),
}

/// The key forms, for "unknown key" messages.
pub(super) const KEY_FORMS: &str = "--nstates, --s{i}, --rwm{i}, --att{i}, --rep{i}, --n{i}, \
                                    --n{i}x{j}, --c{i}x{j}, --p{i}x{j}, --w{i}x{j}";

impl Key {
    /// Recognises a key token. `None` if the token has none of the key forms; indices must be
    /// written in plain decimal, without sign or leading zeros (AutoMoDe compares the whole
    /// token with the key it looks for, so `--s00` is not `--s0`).
    pub(super) fn parse(token: &str) -> Option<Key> {
        let body = token.strip_prefix("--")?;
        if body == "nstates" {
            return Some(Key::NStates);
        }
        let name_end = body
            .find(|c: char| !c.is_ascii_lowercase())
            .unwrap_or(body.len());
        let (name, rest) = body.split_at(name_end);
        match rest.split_once('x') {
            None => {
                let i = index(rest)?;
                match name {
                    "s" => Some(Key::Behaviour(i)),
                    "rwm" => Some(Key::Rwm(i)),
                    "att" => Some(Key::Att(i)),
                    "rep" => Some(Key::Rep(i)),
                    "n" => Some(Key::Count(i)),
                    _ => None,
                }
            }
            Some((i, j)) => {
                let (i, j) = (index(i)?, index(j)?);
                match name {
                    "n" => Some(Key::Target(i, j)),
                    "c" => Some(Key::Condition(i, j)),
                    "p" => Some(Key::Param(i, j)),
                    "w" => Some(Key::Weight(i, j)),
                    _ => None,
                }
            }
        }
    }

    /// The state index `i` of the key (`None` for `--nstates`).
    pub(super) fn state(self) -> Option<usize> {
        match self {
            Key::NStates => None,
            Key::Behaviour(i) | Key::Rwm(i) | Key::Att(i) | Key::Rep(i) | Key::Count(i) => Some(i),
            Key::Target(i, _) | Key::Condition(i, _) | Key::Param(i, _) | Key::Weight(i, _) => {
                Some(i)
            }
        }
    }
}

/// A canonical decimal index: digits only, no leading zero, fits in `usize`.
fn index(digits: &str) -> Option<usize> {
    let canonical = !digits.is_empty()
        && digits.bytes().all(|b| b.is_ascii_digit())
        && (digits == "0" || !digits.starts_with('0'));
    if canonical { digits.parse().ok() } else { None }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Key::NStates => write!(f, "--nstates"),
            Key::Behaviour(i) => write!(f, "--s{i}"),
            Key::Rwm(i) => write!(f, "--rwm{i}"),
            Key::Att(i) => write!(f, "--att{i}"),
            Key::Rep(i) => write!(f, "--rep{i}"),
            Key::Count(i) => write!(f, "--n{i}"),
            Key::Target(i, j) => write!(f, "--n{i}x{j}"),
            Key::Condition(i, j) => write!(f, "--c{i}x{j}"),
            Key::Param(i, j) => write!(f, "--p{i}x{j}"),
            Key::Weight(i, j) => write!(f, "--w{i}x{j}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::Key;

    #[test]
    fn recognises_every_form_and_prints_it_back() {
        for text in [
            "--nstates",
            "--s0",
            "--rwm3",
            "--att1",
            "--rep2",
            "--n0",
            "--n3x2",
            "--c0x0",
            "--p1x3",
            "--w2x1",
            "--s17",
        ] {
            let key = Key::parse(text).unwrap_or_else(|| panic!("{text} not recognised"));
            assert_eq!(key.to_string(), text);
        }
    }

    #[test]
    fn rejects_malformed_keys() {
        for text in [
            "--",
            "-s0",
            "s0",
            "--s",
            "--s00",
            "--s-1",
            "--s+1",
            "--sx0",
            "--n0x",
            "--n0x0x0",
            "--nx0",
            "--p0",
            "--c0",
            "--w0",
            "--rwm0x0",
            "--S0",
            "--nstates0",
            "--s99999999999999999999999",
            "--s٣",
            "--x0x0",
        ] {
            assert_eq!(Key::parse(text), None, "{text}");
        }
    }
}
