//! The `arlequin` binary end to end: help texts, `missions`, `eval` (JSON report, thread-count
//! independence), `bench`, and the exit code 2 with a precise message for every kind of bad input.

use super::common::{arlequin, bad_input, json, ok};

/// Attract, and stop once on black.
const FSM: &str = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 1";

/// `arlequin eval` on AGGREGATION-XOR with the given extra arguments.
fn eval_args<'a>(extra: &[&'a str]) -> Vec<&'a str> {
    let mut v = vec![
        "eval",
        "--mission",
        "aggregation-xor",
        "--fsm",
        FSM,
        "--runs",
        "4",
        "--seed",
        "3",
        "--duration",
        "20",
        "--json",
    ];
    v.extend_from_slice(extra);
    v
}

#[test]
fn help_succeeds_for_the_binary_and_every_subcommand() {
    let top = ok(&["--help"]);
    for sub in ["eval", "missions", "bench"] {
        assert!(top.contains(sub), "top-level help lacks `{sub}`: {top}");
        let help = ok(&[sub, "--help"]);
        assert!(help.contains("Usage"), "{sub} --help: {help}");
    }
    assert!(ok(&["eval", "--help"]).contains("--fsm"));
    assert!(ok(&["bench", "--help"]).contains("--reps"));
    assert!(ok(&["--version"]).contains(env!("CARGO_PKG_VERSION")));
    // No subcommand is a usage error.
    let e = bad_input(&[]);
    assert!(e.contains("Usage"), "{e}");
}

#[test]
fn missions_lists_every_mission_as_text_and_json() {
    let text = ok(&["missions"]);
    let names: Vec<&str> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        names,
        [
            "aggregation-xor",
            "foraging",
            "exploration",
            "stop",
            "phototaxis",
            "anti-phototaxis",
            "attraction",
            "repulsion",
            "aac",
            "cfa",
            "cfa-fixed",
            "lcn",
            "sca",
            "spc"
        ],
        "{text}"
    );

    let list = json(&ok(&["missions", "--json"]));
    let list = list.as_array().expect("a JSON array");
    let names: Vec<&str> = list.iter().map(|m| m["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "aggregation-xor",
            "foraging",
            "exploration",
            "stop",
            "phototaxis",
            "anti-phototaxis",
            "attraction",
            "repulsion",
            "aac",
            "cfa",
            "cfa-fixed",
            "lcn",
            "sca",
            "spc"
        ]
    );
    for m in list {
        assert!(!m["description"].as_str().unwrap().is_empty(), "{m}");
        let minimised = m["name"] == "spc";
        assert_eq!(
            m["direction"],
            if minimised { "minimise" } else { "maximise" },
            "{m}"
        );
    }
    // A mission's file, printed by --describe, is a valid --mission-file.
    let text = ok(&["missions", "--describe", "spc"]);
    assert!(text.contains("direction = \"minimise\""), "{text}");
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("my-spc.toml");
    std::fs::write(&file, text.replace("name = \"spc\"", "name = \"my-spc\"")).unwrap();
    let path = file.to_str().unwrap();
    let mine = json(&ok(&[
        "eval",
        "--mission-file",
        path,
        "--fsm",
        "--nstates 1 --s0 0 --rwm0 50",
        "--runs",
        "2",
        "--duration",
        "5",
        "--json",
    ]));
    let builtin = json(&ok(&[
        "eval",
        "--mission",
        "spc",
        "--fsm",
        "--nstates 1 --s0 0 --rwm0 50",
        "--runs",
        "2",
        "--duration",
        "5",
        "--json",
    ]));
    assert_eq!(mine["mission"], "my-spc");
    assert_eq!(
        mine["runs"], builtin["runs"],
        "the same definition scores the same"
    );
    // Training missions have no file; a broken file names its line.
    let e = bad_input(&["missions", "--describe", "stop"]);
    assert!(e.contains("no file"), "{e}");
    std::fs::write(&file, "format = \"arlequin-mission/1\"\nname = 3\n").unwrap();
    let e = bad_input(&[
        "eval",
        "--mission-file",
        path,
        "--fsm",
        "--nstates 1 --s0 0 --rwm0 50",
    ]);
    assert!(e.contains("line 2") && e.contains("name"), "{e}");
}

#[test]
fn eval_reports_every_run_and_their_summary() {
    let r = json(&ok(&eval_args(&[])));
    assert_eq!(r["mission"], "aggregation-xor");
    assert_eq!(r["robots"], 20);
    assert_eq!(r["duration_s"], 20.0);
    assert_eq!(r["seed"], 3);
    assert!(r["model_version"].as_u64().unwrap() >= 1);
    // The FSM is echoed in canonical form, which parses back to the same machine.
    assert!(r["fsm"].as_str().unwrap().starts_with("--nstates 2"), "{r}");

    let runs = r["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    let mut seeds = Vec::new();
    let mut scores = Vec::new();
    for (i, run) in runs.iter().enumerate() {
        assert_eq!(run["index"], i as u64);
        let score = run["score"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&score), "{run}");
        // AGGREGATION-XOR scores are fractions of the 20 robots.
        assert!(
            (score * 20.0 - (score * 20.0).round()).abs() < 1e-9,
            "{run}"
        );
        scores.push(score);
        seeds.push(run["seed"].as_u64().unwrap());
    }
    seeds.sort_unstable();
    seeds.dedup();
    assert_eq!(seeds.len(), 4, "every run has its own seed");

    let s = &r["summary"];
    assert_eq!(s["n"], 4);
    let mean = scores.iter().sum::<f64>() / 4.0;
    assert!((s["mean"].as_f64().unwrap() - mean).abs() < 1e-12, "{s}");
    let min = scores.iter().copied().fold(f64::INFINITY, f64::min);
    let max = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    assert_eq!(s["min"].as_f64().unwrap(), min);
    assert_eq!(s["max"].as_f64().unwrap(), max);
    let median = s["median"].as_f64().unwrap();
    assert!(min <= median && median <= max, "{s}");
}

#[test]
fn eval_output_does_not_depend_on_the_thread_count() {
    let one = ok(&eval_args(&["--threads", "1"]));
    let two = ok(&eval_args(&["--threads", "2"]));
    let all = ok(&eval_args(&[]));
    assert_eq!(one, two);
    assert_eq!(one, all);
    // ... but it does depend on the seed.
    let mut other = eval_args(&["--threads", "2"]);
    let at = other.iter().position(|a| *a == "3").unwrap();
    other[at] = "4";
    let other = json(&ok(&other));
    assert_ne!(json(&one)["runs"], other["runs"]);
}

#[test]
fn eval_text_output_lists_the_runs() {
    let args: Vec<&str> = eval_args(&[])
        .into_iter()
        .filter(|a| *a != "--json")
        .collect();
    let text = ok(&args);
    assert!(
        text.starts_with("aggregation-xor: 20 robots, 20 s, 4 runs from seed 3"),
        "{text}"
    );
    assert!(text.contains("mean "), "{text}");
}

#[test]
fn unknown_mission_is_bad_input_and_lists_the_missions() {
    let mut args = eval_args(&[]);
    args[2] = "aggregation";
    let e = bad_input(&args);
    assert!(e.contains("unknown mission `aggregation`"), "{e}");
    assert!(
        e.contains("aggregation-xor") && e.contains("foraging"),
        "{e}"
    );

    let e = bad_input(&["bench", "--mission", "flocking", "--duration", "1"]);
    assert!(
        e.contains("`flocking`") && e.contains("aggregation-xor"),
        "{e}"
    );
}

#[test]
fn invalid_fsm_is_bad_input_and_names_the_token() {
    let mut args = eval_args(&[]);
    args[4] = "--nstates 2 --s0 4 --att0 5 --n0 1 --n0x0 0 --c0x0 0 --p0x0 0.03 --s1 9";
    let e = bad_input(&args);
    assert!(e.contains("--fsm") && e.contains("`9`"), "{e}");

    args[4] = "--nstates 1 --s0 0 --rwm0 50 --bogus 1";
    let e = bad_input(&args);
    assert!(e.contains("--fsm") && e.contains("--bogus"), "{e}");

    args[4] = "--nstates 1 --s0 0 --rwm0";
    let e = bad_input(&args);
    assert!(e.contains("--rwm0") && e.contains("end of input"), "{e}");
}

#[test]
fn bad_durations_robots_and_runs_are_bad_input() {
    let with = |key: &'static str, value: &'static str| {
        let mut args = eval_args(&[]);
        match args.iter().position(|a| *a == key) {
            Some(at) => args[at + 1] = value,
            None => args.extend([key, value]),
        }
        bad_input(&args)
    };
    let e = with("--duration", "0");
    assert!(e.contains("--duration 0") && e.contains("0.1 s"), "{e}");
    let e = with("--duration", "0.05");
    assert!(e.contains("--duration 0.05") && e.contains("0.1 s"), "{e}");
    let e = with("--duration", "nan");
    assert!(e.contains("--duration NaN"), "{e}");
    let e = with("--duration", "1e9");
    assert!(e.contains("duration") && e.contains("100000 s"), "{e}");
    let e = with("--robots", "0");
    assert!(e.contains("robots = 0") && e.contains("1..="), "{e}");
    let e = with("--runs", "0");
    assert!(e.contains("--runs") && e.contains('0'), "{e}");

    let e = bad_input(&["bench", "--robots", "0", "--duration", "1"]);
    assert!(e.contains("--robots"), "{e}");
    let e = bad_input(&["bench", "--duration", "0"]);
    assert!(e.contains("--duration"), "{e}");
}

#[test]
fn bench_reports_positive_speeds() {
    let args = [
        "bench",
        "--mission",
        "foraging",
        "--robots",
        "20",
        "--duration",
        "5",
        "--reps",
        "1",
        "--json",
    ];
    let r = json(&ok(&args));
    let rows = r["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 2, "one row per benchmark FSM: {r}");
    for row in rows {
        assert_eq!(row["mission"], "foraging");
        assert_eq!(row["robots"], 20);
        assert_eq!(row["duration_s"], 5);
        let speed = row["robot_steps_per_s"].as_f64().unwrap();
        assert!(speed.is_finite() && speed > 0.0, "{row}");
        let ns = row["ns_per_robot_step"].as_f64().unwrap();
        assert!((speed * ns * 1e-9 - 1.0).abs() < 1e-9, "{row}");
    }
}

/// Regression: the tick count was cast to u32 (saturating) before validation, so the message
/// reported 429496729.5 s instead of the value given.
#[test]
fn too_long_a_duration_is_reported_as_given() {
    let mut args = eval_args(&[]);
    let at = args.iter().position(|a| *a == "--duration").unwrap();
    args[at + 1] = "1e9";
    let e = bad_input(&args);
    assert!(e.contains("1000000000"), "{e}");
}

/// Regression: `bench` multiplied the duration by 10 in u32, which overflowed above 429496729 s
/// (a panic in debug builds, a silent wrap to a few ticks in release builds).
#[test]
fn bench_rejects_a_duration_that_overflows_the_tick_count() {
    for d in ["429496730", "500000000"] {
        let e = bad_input(&[
            "bench",
            "--mission",
            "foraging",
            "--robots",
            "1",
            "--reps",
            "1",
            "--duration",
            d,
        ]);
        assert!(e.contains("duration"), "{e}");
    }
}

#[test]
fn without_a_terminal_progress_is_logged_at_the_chosen_interval() {
    let run = |every: &str| {
        let out = arlequin()
            .env("ARLEQUIN_PROGRESS_EVERY", every)
            .args([
                "eval",
                "--mission",
                "foraging",
                "--fsm",
                FSM,
                "--runs",
                "40",
            ])
            .args(["--threads", "1", "--json"])
            .output()
            .unwrap();
        assert!(out.status.success());
        String::from_utf8(out.stderr).unwrap()
    };
    let stderr = run("1");
    let line = stderr
        .lines()
        .find(|l| l.contains("eval: ") && l.contains("/40 runs"))
        .unwrap_or_else(|| panic!("no progress line in {stderr:?}"));
    assert!(line.contains("INFO") && line.contains("eta_s="), "{line}");
    let stderr = run("0");
    assert!(
        stderr.contains("ARLEQUIN_PROGRESS_EVERY=0") && stderr.contains("using 60"),
        "{stderr}"
    );
}
