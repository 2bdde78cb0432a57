//! Rejected structure: misplaced keys, blocks out of order or duplicated, more or fewer blocks
//! than declared, truncated input, and empty tokens.

use sim_core::controllers::pfsm::config::parse_tokens;

use super::{BASE, check, three};

#[test]
fn misplaced_keys_and_blocks() {
    check(
        "--nstates 2 --s1 1 --s0 1",
        2,
        Some("--s1"),
        "expected `--s0` here",
    );
    check(
        "--nstates 2 --s0 1 --s0 1 --s1 1",
        4,
        Some("--s0"),
        "duplicate key; it was already given at token 2",
    );
    check(
        "--nstates 1 --s0 4 --att0 2 --att0 3",
        6,
        Some("--att0"),
        "duplicate key",
    );
    check(
        "--nstates 2 --nstates 2 --s0 1 --s1 1",
        2,
        Some("--nstates"),
        "duplicate key",
    );
    check(
        "--s0 1 --nstates 1",
        0,
        Some("--s0"),
        "must start with `--nstates N`",
    );
    check(
        "--nstates 2 --s0 1 --s2 1",
        4,
        Some("--s2"),
        "there is no state 2",
    );
    check(
        "--nstates 2 --s0 1 --rwm1 5 --s1 0",
        4,
        Some("--rwm1"),
        "sits in the block of state 0",
    );
    check(
        "--nstates 1 --rwm0 5 --s0 0",
        2,
        Some("--rwm0"),
        "no state block has started yet",
    );
    check(
        "--nstates 2 --s0 1 --n1 1 --s1 1",
        4,
        Some("--n1"),
        "block of state 1",
    );
    check(
        three("--n0 2 --n0x1 0 --c0x1 5 --p0x1 0.5 --n0x0 1 --c0x0 5 --p0x0 0.5"),
        6,
        Some("--n0x1"),
        "expected `--n0x0` here",
    );
    check(
        three("--n0 2 --n0x0 0 --c0x1 5 --p0x0 0.5 --n0x1 1 --c0x0 5 --p0x1 0.5"),
        8,
        Some("--c0x1"),
        "sits in the block of transition 0",
    );
    check(
        "--nstates 2 --s0 1 --n0 1 --c0x0 5 --n0x0 0 --p0x0 0.5 --s1 1",
        6,
        Some("--c0x0"),
        "no transition block yet",
    );
    check(
        "--nstates 2 --s0 1 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.5 --s1 1 --c0x0 5",
        14,
        Some("--c0x0"),
        "duplicate key",
    );
    check(
        "--nstates 2 --s0 1 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.5 --s1 1 --w0x0 3",
        14,
        Some("--w0x0"),
        "block of state 0, but sits in the block of state 1",
    );
}

#[test]
fn more_or_fewer_blocks_than_declared() {
    check(
        three("--n0 1 --n0x0 0 --c0x0 5 --p0x0 0.5 --n0x1 1 --c0x1 5 --p0x1 0.5"),
        12,
        Some("--n0x1"),
        "more transition blocks than the 1 declared by `--n0 1` (token 4)",
    );
    check(
        "--nstates 2 --s0 1 --n0x0 0 --c0x0 5 --p0x0 0.5 --s1 1",
        4,
        Some("--n0x0"),
        "has no `--n0`",
    );
    check(
        "--nstates 3 --s0 1 --n0 2 --n0x0 0 --c0x0 5 --p0x0 0.5 --s1 1 --s2 1",
        5,
        Some("2"),
        "declares 2 transitions, but its block has 1",
    );
    check(
        format!(
            "--nstates 2 --s0 1 --n0 4 {} --s1 1",
            (0..5)
                .map(|j| format!("--n0x{j} 0 --c0x{j} 5 --p0x{j} 0.5"))
                .collect::<Vec<_>>()
                .join(" ")
        ),
        30,
        Some("--n0x4"),
        "at most 4 transitions",
    );
    check(
        "--nstates 2 --s0 4 --att0 5",
        6,
        None,
        "declares 2 states, but the input has 1 state block; expected `--s1`",
    );
    check(
        "--nstates 3",
        2,
        None,
        "the input has no state block; expected `--s0`",
    );
}

#[test]
fn truncated_input() {
    check(
        BASE.rsplit_once(" 0.03").unwrap().0,
        13,
        None,
        "expected a value after `--p0x0`",
    );
    check(
        "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x",
        12,
        Some("--p0x"),
        "unknown key",
    );
    check("--nstates", 1, None, "expected a value after `--nstates`");
    check("", 0, None, "empty configuration");
    check(" \n\t ", 0, None, "empty configuration");
}

#[test]
fn empty_tokens_are_named_too() {
    let err = parse_tokens(&["--nstates", "1", "--s0", ""]).unwrap_err();
    crate::config::assert_names(&err, 3, Some(""), "not a number");
    let err = parse_tokens(&["--nstates", "1", "", "1"]).unwrap_err();
    crate::config::assert_names(&err, 2, Some(""), "expected a key");
}
