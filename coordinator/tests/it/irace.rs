//! What R irace sees of the `arlequin` binary: the parameter files of `arlequin grammar` (irace
//! 3.x syntax by default, irace 4.x's with `--irace-version 4`) and `arlequin target-runner`
//! called as irace calls a target runner.

use super::common::{arlequin, bad_input, ok};
use coordinator::space::{arlequin as arlequin_grammar, chocolate, parse_parameter_file};

#[test]
fn the_default_parameter_files_are_irace3_files() {
    for (name, space) in [("chocolate", chocolate()), ("arlequin", arlequin_grammar())] {
        let text = ok(&["grammar", name]);
        assert!(
            !text.contains("[global]") && !text.contains("[forbidden]"),
            "{text}"
        );
        assert!(text.contains("`digits = 2`"), "{text}");
        let back = parse_parameter_file(&text).unwrap();
        assert_eq!(back.params, space.params, "{name}");
        assert_eq!(ok(&["grammar", name, "--irace-version", "3"]), text);
    }
}

#[test]
fn irace4_parameter_files_round_trip() {
    for (name, space) in [("chocolate", chocolate()), ("arlequin", arlequin_grammar())] {
        let text = ok(&["grammar", name, "--irace-version", "4"]);
        assert!(text.ends_with("\n[global]\ndigits = 2\n"), "{text}");
        assert_eq!(parse_parameter_file(&text).unwrap(), space, "{name}");
    }
    let e = bad_input(&["grammar", "chocolate", "--irace-version", "4.1"]);
    assert!(e.contains("possible values: 3, 4"), "{e}");
}

/// `arlequin target-runner` with short runs and irace's arguments.
fn run(options: &[&str], irace: &[&str]) -> std::process::Output {
    let mut args = vec!["target-runner", "--robots", "5", "--duration", "10"];
    args.extend_from_slice(options);
    args.extend_from_slice(irace);
    arlequin().args(&args).output().unwrap()
}

#[test]
fn the_target_runner_prints_only_the_cost() {
    let chocolate = [
        "3",
        "1",
        "2024",
        "aggregation-xor",
        "--nstates",
        "2",
        "--s0",
        "4",
        "--att0",
        "3.5",
        "--n0",
        "1",
        "--n0x0",
        "0",
        "--c0x0",
        "5",
        "--p0x0",
        "0.25",
        "--s1",
        "0",
        "--rwm1",
        "20",
        "--n1",
        "1",
        "--n1x0",
        "0",
        "--c1x0",
        "0",
        "--p1x0",
        "0.5",
    ];
    // Arlequin: over the shipped set, whose model-version warning must not reach irace.
    let arlequin = ["1", "1", "7", "foraging", "--nstates", "1", "--s0", "2"];
    for (options, irace) in [
        (&[][..], &chocolate[..]),
        (&["--grammar", "arlequin"], &arlequin),
    ] {
        let out = run(options, irace);
        assert!(out.status.success(), "{irace:?}: {out:?}");
        assert!(
            out.stderr.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let stdout = String::from_utf8(out.stdout).unwrap();
        assert_eq!(stdout.lines().count(), 1, "{stdout}");
        let cost: f64 = stdout.trim().parse().unwrap();
        assert!(cost <= 0.0 && cost.is_finite(), "{stdout}");
        // Deterministic in the seed, like irace assumes for a repeated (instance, seed).
        assert_eq!(
            String::from_utf8(run(options, irace).stdout).unwrap(),
            stdout
        );
    }
}

#[test]
fn bad_target_runner_input_is_refused_on_stderr() {
    let cases: [(&[&str], &str); 4] = [
        (&["1", "1", "42"], "expected at least 4"),
        (
            &["1", "1", "-3", "aggregation-xor", "--nstates", "1"],
            "seed `-3`",
        ),
        (
            &[
                "1",
                "1",
                "42",
                "Instances/aggregation-xor",
                "--nstates",
                "1",
            ],
            "trainInstancesDir",
        ),
        (
            &[
                "1",
                "1",
                "42",
                "aggregation-xor",
                "--nstates",
                "1",
                "--s0",
                "9",
            ],
            "--s0",
        ),
    ];
    for (irace, needle) in cases {
        let mut args = vec!["target-runner"];
        args.extend_from_slice(irace);
        let e = bad_input(&args);
        assert!(
            e.starts_with("error: ") && e.contains(needle),
            "{irace:?}: {e}"
        );
    }
    let help = ok(&["target-runner", "--help"]);
    assert!(
        help.contains("trainInstancesDir") && help.contains("negated score"),
        "{help}"
    );
}
