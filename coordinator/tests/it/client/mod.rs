//! The client commands (`submit`, `status`, `watch`, `result`, `cancel`) against a fake
//! coordinator: a Jobs service with canned answers that records what it receives, served on a
//! local port while the `arlequin` binary runs. Jobs of the fake: 1 running, 2 finished, 3 failed,
//! 4 cancelled, 42 (every submission) finished; any other id is not found.

use super::common::json;
use assert_cmd::Command;
use coordinator::modules::{Module, ModuleSet, Provenance};
use proto::v1;
use serde_json::Value;
use sim_core::controllers::neural::Network;

mod fake;
use fake::{CA_PEM, LIMIT, Server, serve, serve_with};

fn bare() -> Command {
    let mut c = Command::cargo_bin("arlequin").expect("the arlequin binary is built");
    for var in [
        "ARLEQUIN_LOG",
        "ARLEQUIN_COORDINATOR",
        "ARLEQUIN_TOKEN",
        "ARLEQUIN_TOKEN_FILE",
    ] {
        c.env_remove(var);
    }
    c.timeout(LIMIT);
    c
}

impl Server {
    fn arlequin(&self) -> Command {
        let mut c = bare();
        c.env("ARLEQUIN_COORDINATOR", format!("http://{}", self.addr));
        c
    }

    /// Runs the command line `line` (split at white space): exit code, stdout and stderr.
    fn run(&self, line: &str) -> (i32, String, String) {
        run(self.arlequin().args(line.split_whitespace()))
    }

    /// Runs `line`, expects success, returns stdout.
    fn ok(&self, line: &str) -> String {
        let (code, out, err) = self.run(line);
        assert_eq!(code, 0, "arlequin {line}: {err}");
        out
    }
}

fn run(c: &mut Command) -> (i32, String, String) {
    let out = c.output().unwrap();
    let text = |b: Vec<u8>| String::from_utf8(b).unwrap();
    let code = out.status.code().expect("ended within the time limit");
    (code, text(out.stdout), text(out.stderr))
}

/// `arlequin` without a coordinator running: the command line `line` (split at white space).
fn alone(line: &str) -> (i32, String, String) {
    run(bare().args(line.split_whitespace()))
}

/// A valid module-set file in `dir`, and its weights.
fn module_file(dir: &std::path::Path) -> (String, Vec<Vec<f64>>) {
    let weights: Vec<Vec<f64>> = (0..6)
        .map(|k| {
            (0..50)
                .map(|i| f64::from(k * 50 + i) / 100.0 - 1.5)
                .collect()
        })
        .collect();
    let provenance = Provenance {
        seed: 1,
        budget_per_design: 10,
        designs: 1,
        reevaluations: 1,
        design_scores: vec![1.0],
        reevaluation_mean: 1.0,
        mission: "exploration".into(),
        model_version: sim_core::MODEL_VERSION,
    };
    let modules = (weights.iter().enumerate())
        .map(|(k, w)| Module::new(k, &Network::from_slice(w).unwrap(), provenance.clone()))
        .collect();
    let path = dir.join("modules.json");
    ModuleSet::new(modules, "test")
        .unwrap()
        .write(&path)
        .unwrap();
    (path.to_str().unwrap().to_owned(), weights)
}

const SUBMIT: &str = "submit --method chocolate --mission foraging --budget 1000";

#[test]
fn submit_prints_the_id_and_sends_the_spec() {
    let server = serve(None);
    let dir = tempfile::tempdir().unwrap();
    let (modules, weights) = module_file(dir.path());
    let out = server.ok(&format!(
        "submit --method arlequin --mission aggregation-xor --robots 12 --duration 60 \
         --budget 5000 --seed 9 --non-elitist --test t-test --modules {modules}"
    ));
    assert_eq!(out, "42\n");
    let out = server.ok("submit --method evostick --mission foraging --budget 800");
    assert_eq!(out, "42\n");
    let seen = server.seen.lock().unwrap();
    let expected = v1::JobSpec {
        method: "arlequin".into(),
        mission: "aggregation-xor".into(),
        robots: 12,
        duration_s: 60.0,
        budget: 5000,
        seed: 9,
        non_elitist: true,
        test: "t-test".into(),
        modules: (weights.into_iter())
            .map(|weights| v1::Network { weights })
            .collect(),
        ..Default::default()
    };
    let defaults = v1::JobSpec {
        method: "evostick".into(),
        mission: "foraging".into(),
        // 0: the mission's own number of robots (20 for every built-in mission).
        robots: 0,
        duration_s: 0.0,
        budget: 800,
        seed: 1,
        non_elitist: false,
        test: String::new(),
        modules: Vec::new(),
        ..Default::default()
    };
    assert_eq!(seen.specs, vec![expected, defaults]);
    assert!(
        seen.auth.iter().all(Option::is_none),
        "no token, no metadata"
    );
}

#[test]
fn json_outputs_parse() {
    let server = serve(None);
    assert_eq!(json(&server.ok(&format!("{SUBMIT} --json")))["id"], 42);
    let list = json(&server.ok("status --json"));
    let states: Vec<&str> = (list.as_array().unwrap().iter())
        .map(|j| j["state"].as_str().unwrap())
        .collect();
    assert_eq!(states, ["running", "finished", "failed", "cancelled"]);
    let one = json(&server.ok("status 3 --json"));
    assert_eq!(one["id"], 3);
    assert_eq!(one["spec"]["mission"], "foraging");
    assert_eq!(one["progress"]["budget_used"], 600);
    assert_eq!(one["message"], "no worker answered for 600 s");
    let result = json(&server.ok("result 2 --json"));
    assert_eq!(result["best"], "--nstates 1 --s0 0 --rwm0 5");
    assert_eq!(result["best_race_mean"], 0.625);
    assert_eq!(result["best_race_runs"], 40);
    assert_eq!(result["budget_used"], 1000);
    assert_eq!(result["elites"].as_array().unwrap().len(), 2);
    assert_eq!(json(&server.ok("cancel 1 --json"))["state"], "cancelled");
    let events: Vec<Value> = server.ok("watch 2 --json").lines().map(json).collect();
    assert_eq!(events.len(), 4);
    assert_eq!(events[1]["progress"]["budget_used"], 100);
    assert_eq!(events[3]["state"], "finished");
    let rules = json(&server.ok("rules --json"));
    assert_eq!(rules["methods"][0]["name"], "evostick");
    assert_eq!(rules["methods"][0]["budget_multiple"], 1000);
    assert_eq!(rules["missions"][0]["maximised"], true);
    assert_eq!(
        (rules["max_jobs"].as_u64(), rules["model_version"].as_u64()),
        (Some(2), Some(2))
    );
    let text = server.ok("rules");
    assert!(
        text.contains("evostick   budget at least 1000, a multiple of 1000"),
        "{text}"
    );
    assert!(
        text.contains("limits: budget at most 5000 runs, 50 robots"),
        "{text}"
    );
}

#[test]
fn text_outputs() {
    let server = serve(None);
    let table = server.ok("status");
    let lines: Vec<&str> = table.lines().collect();
    assert_eq!(lines.len(), 5, "{table}");
    assert!(lines[0].starts_with("id"), "{table}");
    assert!(
        lines[3].contains("failed") && lines[3].contains("600/1000"),
        "{table}"
    );
    let one = server.ok("status 1");
    assert!(one.contains("state: running"), "{one}");
    assert!(one.contains("2024-12-31 23:59:59 UTC"), "{one}");
    let result = server.ok("result 2");
    assert!(
        result.contains("best: --nstates 1 --s0 0 --rwm0 5"),
        "{result}"
    );
    assert!(
        result.contains("mean over its 40 race runs: 0.6250"),
        "{result}"
    );
    assert!(
        result.contains("elite 1: 0.5000 over 30 runs: --nstates 1 --s0 1"),
        "{result}"
    );
    let cancelled = server.ok("cancel 1");
    assert!(cancelled.starts_with("job 1 cancelled"), "{cancelled}");
}

#[test]
fn grpc_errors_have_messages_and_exit_codes() {
    let server = serve(None);
    for command in ["status", "watch", "result", "cancel"] {
        let (code, out, err) = server.run(&format!("{command} 7"));
        assert_eq!(code, 2, "{command}: {err}");
        assert!(err.contains("job 7 not found"), "{command}: {err}");
        assert!(out.is_empty());
    }
    let (code, _, err) = server.run("result 1");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("job 1 has no result yet"), "{err}");
    let (code, _, err) = server.run("submit --method chocolate --mission foraging --budget 0");
    assert_eq!(code, 2, "{err}");
    let refused = "the coordinator refused the job: budget: at least 1 run";
    assert!(err.contains(refused), "{err}");
}

#[test]
fn an_unreachable_coordinator_is_an_error() {
    let closed = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("http://{}", closed.local_addr().unwrap());
    drop(closed);
    let (code, _, err) = alone(&format!("status --coordinator {url}"));
    assert_eq!(code, 1, "{err}");
    let message = format!("cannot reach the coordinator at {url}");
    assert!(err.contains(&message), "{err}");
}

#[test]
fn the_token_is_sent() {
    let server = serve(Some("s3cret"));
    let out = run(server
        .arlequin()
        .env("ARLEQUIN_TOKEN", "s3cret")
        .arg("status"));
    assert_eq!(out.0, 0, "{}", out.2);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("token");
    std::fs::write(&file, "  s3cret\n").unwrap();
    let out = run(server
        .arlequin()
        .args(["status", "2", "--token-file"])
        .arg(&file));
    assert_eq!(out.0, 0, "{}", out.2);
    let bearer = Some("Bearer s3cret".to_owned());
    assert_eq!(server.seen.lock().unwrap().auth, vec![bearer; 2]);
    let (code, _, err) = server.run("status --token wrong");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("the coordinator refused the token"), "{err}");
    assert!(err.contains("ARLEQUIN_TOKEN"), "{err}");
}

#[test]
fn watch_exits_with_the_jobs_final_state() {
    let server = serve(None);
    let (code, out, err) = server.run("watch 2");
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("job 2 finished: 1000 of 1000 runs"), "{out}");
    let (code, _, err) = server.run("watch 3");
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("job 3 failed: no worker answered for 600 s"),
        "{err}"
    );
    let (code, _, err) = server.run("watch 4");
    assert_eq!(code, 3, "{err}");
    // The stream of job 1 ends while it runs: the client asks for its state and says so.
    let (code, _, err) = server.run("watch 1");
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("while it was running"), "{err}");
    let (code, out, err) = server.run(&format!("{SUBMIT} --watch"));
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("42\njob 42 finished"), "{out}");
}

#[test]
fn bad_connection_flags_are_usage_errors() {
    let (code, _, err) = alone("status --coordinator https://example.invalid:1");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--ca-cert"), "{err}");
    let (code, _, err) = alone("status --coordinator 127.0.0.1:50051");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("http://"), "{err}");
    let (code, _, err) =
        alone("submit --method arlequin --mission foraging --budget 10 --modules no/such.json");
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("no/such.json"), "{err}");
}

#[test]
fn every_client_command_has_help() {
    for command in ["submit", "status", "watch", "result", "cancel"] {
        let (code, out, err) = alone(&format!("{command} --help"));
        assert_eq!(code, 0, "{command}: {err}");
        for flag in [
            "--coordinator",
            "--token",
            "--token-file",
            "--ca-cert",
            "--json",
        ] {
            assert!(out.contains(flag), "{command} --help lacks {flag}: {out}");
        }
    }
}

#[test]
fn tls_with_a_ca_certificate() {
    let server = serve_with(Some("s3cret"), true);
    let dir = tempfile::tempdir().unwrap();
    let ca = dir.path().join("ca.pem");
    std::fs::write(&ca, CA_PEM).unwrap();
    let line = format!(
        "status --coordinator https://{} --token s3cret --ca-cert {}",
        server.addr,
        ca.display()
    );
    let (code, out, err) = alone(&format!("{line} --tls-domain coordinator.arlequin.test"));
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("id"), "{out}");
    // The certificate does not name 127.0.0.1.
    let (code, _, err) = alone(&line);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("cannot reach the coordinator"), "{err}");
    assert!(err.contains("certificate"), "{err}");
}
