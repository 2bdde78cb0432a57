//! One rejected configuration per error class: each error must name the offending token (its
//! position and text) or the end of the input, and say what is wrong. Shared inputs and the
//! checker live here; `values` covers bad values, `structure` bad keys and blocks.

mod structure;
mod values;

use sim_core::controllers::pfsm::parse_config;

/// A valid two-state base. Positions: 0 `--nstates`, 1 `2`, 2 `--s0`, 3 `4`, 4 `--att0`, 5 `5`,
/// 6 `--n0`, 7 `1`, 8 `--n0x0`, 9 `0`, 10 `--c0x0`, 11 `0`, 12 `--p0x0`, 13 `0.03`, 14 `--s1`,
/// 15 `1`.
const BASE: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";

/// BASE with token `pos` replaced by `by`.
fn base_with(pos: usize, by: &str) -> String {
    let mut tokens: Vec<&str> = BASE.split_whitespace().collect();
    tokens[pos] = by;
    tokens.join(" ")
}

/// A one-transition state 0 (stop) leading to state 1 (stop) with the given condition pairs.
fn cond(pairs: &str) -> String {
    format!("--nstates 2 --s0 1 --n0 1 --n0x0 0 {pairs} --s1 1")
}

/// A three-state machine whose state 0 (stop) holds `pairs`; states 1 and 2 are stop.
/// Positions: `pairs` starts at token 4.
fn three(pairs: &str) -> String {
    format!("--nstates 3 --s0 1 {pairs} --s1 1 --s2 1")
}

#[test]
fn base_is_valid() {
    assert!(parse_config(BASE).is_ok());
}

/// Asserts that `input` is rejected at token `pos`, naming `token` (`None`: the end of the
/// input) and saying `fragment`.
#[track_caller]
fn check(input: impl AsRef<str>, pos: usize, token: Option<&str>, fragment: &str) {
    let input = input.as_ref();
    let err = parse_config(input).expect_err(input);
    crate::config::assert_names(&err, pos, token, fragment);
}
