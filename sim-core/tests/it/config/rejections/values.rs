//! Rejected values: unknown ids, targets past the last state, missing and inapplicable
//! parameters, out-of-range, non-numeric, non-finite and huge numbers.

use super::{base_with, check, cond};

#[test]
fn unknown_ids() {
    check(
        "--nstates 1 --s0 7",
        3,
        Some("7"),
        "unknown behaviour id 7; allowed 0..=5 (0 exploration, 1 stop",
    );
    check(
        base_with(11, "6"),
        11,
        Some("6"),
        "unknown condition id 6; allowed 0..=5 (0 black-floor",
    );
    check(base_with(3, "-1"), 3, Some("-1"), "unknown behaviour id");
    check(base_with(11, "-1"), 11, Some("-1"), "unknown condition id");
}

#[test]
fn targets_past_the_last_state() {
    check(
        base_with(9, "1"),
        9,
        Some("1"),
        "target index 1 out of range; allowed 0..=0",
    );
    check(
        base_with(9, "-1"),
        9,
        Some("-1"),
        "target index -1 out of range",
    );
    check(
        "--nstates 1 --s0 1 --n0 1 --n0x0 0 --c0x0 5 --p0x0 0.5",
        7,
        Some("0"),
        "1-state machine",
    );
}

#[test]
fn missing_parameters() {
    check("--nstates 1 --s0 0", 3, Some("0"), "needs `--rwm0`");
    check("--nstates 1 --s0 4", 3, Some("4"), "needs `--att0`");
    check("--nstates 1 --s0 5", 3, Some("5"), "needs `--rep0`");
    check(cond("--c0x0 5"), 6, Some("--n0x0"), "no `--p0x0`");
    check(cond("--p0x0 0.5"), 6, Some("--n0x0"), "no `--c0x0`");
    check(cond("--c0x0 3 --p0x0 4"), 6, Some("--n0x0"), "no `--w0x0`");
    check(cond("--c0x0 4 --p0x0 4"), 6, Some("--n0x0"), "no `--w0x0`");
}

#[test]
fn parameters_that_do_not_apply() {
    check(
        "--nstates 1 --s0 4 --att0 2 --rep0 2",
        6,
        Some("--rep0"),
        "does not apply",
    );
    check(
        "--nstates 1 --s0 1 --rwm0 2",
        4,
        Some("--rwm0"),
        "only for exploration (0)",
    );
    check(
        cond("--c0x0 0 --p0x0 0.5 --w0x0 3"),
        12,
        Some("--w0x0"),
        "does not apply",
    );
}

#[test]
fn out_of_range_values() {
    check(
        base_with(1, "0"),
        1,
        Some("0"),
        "number of states 0 out of range; allowed 1..=4",
    );
    check(
        base_with(1, "5"),
        1,
        Some("5"),
        "number of states 5 out of range",
    );
    check(base_with(1, "-2"), 1, Some("-2"), "out of range");
    check(
        "--nstates 1 --s0 0 --rwm0 0",
        5,
        Some("0"),
        "rwm (tau) 0 out of range; allowed 1..=100",
    );
    check(
        "--nstates 1 --s0 0 --rwm0 101",
        5,
        Some("101"),
        "allowed 1..=100",
    );
    check(
        "--nstates 1 --s0 0 --rwm0 -5",
        5,
        Some("-5"),
        "allowed 1..=100",
    );
    check(
        "--nstates 1 --s0 0 --rwm0 0.9",
        5,
        Some("0.9"),
        "0 (`0.9` truncated toward zero) out of range",
    );
    check(
        base_with(5, "0.99"),
        5,
        Some("0.99"),
        "att (alpha) 0.99 out of range; allowed [1, 5]",
    );
    check(base_with(5, "5.01"), 5, Some("5.01"), "allowed [1, 5]");
    check(base_with(5, "-1"), 5, Some("-1"), "allowed [1, 5]");
    check(
        "--nstates 1 --s0 5 --rep0 0",
        5,
        Some("0"),
        "rep (alpha) 0 out of range",
    );
    check(
        "--nstates 1 --s0 5 --rep0 6",
        5,
        Some("6"),
        "allowed [1, 5]",
    );
    check(
        base_with(7, "5"),
        7,
        Some("5"),
        "number of transitions 5 out of range; allowed 0..=4",
    );
    check(
        base_with(7, "-1"),
        7,
        Some("-1"),
        "number of transitions -1 out of range",
    );
    check(
        base_with(13, "-0.01"),
        13,
        Some("-0.01"),
        "p (beta) -0.01 out of range; allowed [0, 1]",
    );
    check(base_with(13, "1.01"), 13, Some("1.01"), "allowed [0, 1]");
    check(
        cond("--c0x0 3 --p0x0 0 --w0x0 1"),
        11,
        Some("0"),
        "p (xi) 0 out of range; allowed 1..=10",
    );
    check(
        cond("--c0x0 4 --p0x0 11 --w0x0 1"),
        11,
        Some("11"),
        "allowed 1..=10",
    );
    check(
        cond("--c0x0 3 --p0x0 -3 --w0x0 1"),
        11,
        Some("-3"),
        "allowed 1..=10",
    );
    check(
        cond("--c0x0 3 --p0x0 5 --w0x0 -0.5"),
        13,
        Some("-0.5"),
        "w (eta) -0.5 out of range; allowed [0, 20]",
    );
    check(
        cond("--c0x0 4 --p0x0 5 --w0x0 20.5"),
        13,
        Some("20.5"),
        "allowed [0, 20]",
    );
}

#[test]
fn garbage_and_non_finite_numbers() {
    check(
        "--nstates 2 --s0 banana",
        3,
        Some("banana"),
        "not a number; behaviour id takes an integer in 0..=5",
    );
    check(
        "--nstates 1 --s0 1 hello",
        4,
        Some("hello"),
        "expected a key",
    );
    check("--nstates 1 --s0 1 5", 4, Some("5"), "expected a key");
    check(
        "--nstates 1 --s0 --n0 0",
        3,
        Some("--n0"),
        "expected a value after `--s0` (token 2), found a key",
    );
    check("hello", 0, Some("hello"), "expected a key");
    check(
        "--nstates 1 --s0 1 --frobnicate 3",
        4,
        Some("--frobnicate"),
        "unknown key; the keys are --nstates, --s{i}",
    );
    check(
        "--robots 21 --nstates 1 --s0 1",
        0,
        Some("--robots"),
        "unknown key",
    );
    check("--nstates 1 --s00 1", 2, Some("--s00"), "unknown key");
    check(
        "--nstates 1 --s0 4 --att0 nan",
        5,
        Some("nan"),
        "not a finite number; attraction's att (alpha) takes a real in [1, 5]",
    );
    check(
        "--nstates 1 --s0 4 --att0 inf",
        5,
        Some("inf"),
        "not a finite number",
    );
    check(
        base_with(13, "1e999"),
        13,
        Some("1e999"),
        "not a finite number",
    );
    check(
        base_with(13, "-inf"),
        13,
        Some("-inf"),
        "not a finite number",
    );
    check(base_with(1, "NaN"), 1, Some("NaN"), "not a finite number");
    check(base_with(13, "0,5"), 13, Some("0,5"), "not a number");
}

#[test]
fn huge_numbers() {
    check(
        base_with(1, "99999999999999999999"),
        1,
        Some("99999999999999999999"),
        "out of range",
    );
    check(
        "--nstates 1 --s0 0 --rwm0 1e300",
        5,
        Some("1e300"),
        "out of range; allowed 1..=100",
    );
    check(
        cond("--c0x0 3 --p0x0 1e300 --w0x0 1"),
        11,
        Some("1e300"),
        "out of range; allowed 1..=10",
    );
    check(base_with(9, "-1e300"), 9, Some("-1e300"), "out of range");
    check(
        base_with(11, "4294967296"),
        11,
        Some("4294967296"),
        "unknown condition id",
    );
    check(base_with(5, "1e300"), 5, Some("1e300"), "out of range");
}
