//! The client commands (`submit`, `status`, `watch`, `result`, `cancel`) against a fake
//! coordinator: a Jobs service with canned answers that records what it receives, served on a
//! local port while the `arlequin` binary runs. Jobs of the fake: 1 running, 2 finished, 3 failed,
//! 4 cancelled, 42 (every submission) finished; any other id is not found.

use super::common::json;
use assert_cmd::Command;
use coordinator::modules::{Module, ModuleSet, Provenance};
use proto::v1;
use proto::v1::jobs_server::{Jobs, JobsServer};
use serde_json::Value;
use sim_core::controllers::neural::Network;
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio_stream::wrappers::TcpListenerStream;
use tonic::{Request, Response, Status};

/// Longest run of one command.
const LIMIT: Duration = Duration::from_secs(30);

/// A test certificate authority (valid until 2125) and the certificate it signed for the name
/// `coordinator.arlequin.test`, with its key.
const CA_PEM: &str = "-----BEGIN CERTIFICATE-----
MIIBnTCCAUOgAwIBAgIUI/QQ2xk6xQHR1iB5ntsr4TOqdqIwCgYIKoZIzj0EAwIw
GzEZMBcGA1UEAwwQYXJsZXF1aW4gdGVzdCBDQTAgFw0yNjEyMTMxMTI5MDdaGA8y
MTI2MTExOTExMjkwN1owGzEZMBcGA1UEAwwQYXJsZXF1aW4gdGVzdCBDQTBZMBMG
ByqGSM49AgEGCCqGSM49AwEHA0IABBQl3h85Ftm8KX95LQFf9Mb4Pg/WS9G30p6z
puyB1KOPJ+JJyqwtnK1qf/IROs6bGBaAxuINhRZyLXoi/enrdnujYzBhMB0GA1Ud
DgQWBBSw3w1rV9S/TObS47ecd/mDPEQLvTAfBgNVHSMEGDAWgBSw3w1rV9S/TObS
47ecd/mDPEQLvTAPBgNVHRMBAf8EBTADAQH/MA4GA1UdDwEB/wQEAwIBBjAKBggq
hkjOPQQDAgNIADBFAiAhzh5pr/sMh+WMV2eq5IwCyeK+FizMIxpeG3IFCdmGVAIh
ANpKIjqg4cCYhvDcyhWdxg0BNCqgcy9bUTqE7u914r9z
-----END CERTIFICATE-----
";
const SERVER_PEM: &str = "-----BEGIN CERTIFICATE-----
MIIB4DCCAYagAwIBAgIUa+eSkGrgGH6cRuR/Ci5FtQ/tIZowCgYIKoZIzj0EAwIw
GzEZMBcGA1UEAwwQYXJsZXF1aW4gdGVzdCBDQTAgFw0yNjEyMTMxMTI5MDdaGA8y
MTI2MTExOTExMjkwN1owJDEiMCAGA1UEAwwZY29vcmRpbmF0b3IuYXJsZXF1aW4u
dGVzdDBZMBMGByqGSM49AgEGCCqGSM49AwEHA0IABEMFwrhpC5Zohv+LItZwnsjb
PE6nXG1Hgiwj8xZwpENW6CMpnJETZyteRE2bFk27YZMZWTBAqBkcWw+6MWB96LSj
gZwwgZkwJAYDVR0RBB0wG4IZY29vcmRpbmF0b3IuYXJsZXF1aW4udGVzdDAMBgNV
HRMBAf8EAjAAMA4GA1UdDwEB/wQEAwIHgDATBgNVHSUEDDAKBggrBgEFBQcDATAd
BgNVHQ4EFgQU8vtQeMnp5ey6cUc2Uy9J80qiAUowHwYDVR0jBBgwFoAUsN8Na1fU
v0zm0uO3nHf5gzxEC70wCgYIKoZIzj0EAwIDSAAwRQIhAIVp6U8x/+fLvXXkxiPs
DykqencA/CEy4iSEx9Qwa0EpAiB0qoZ4PMpmu1DGpuQueOIa0CC8WmKi35hhADnd
dzstbQ==
-----END CERTIFICATE-----
";
const SERVER_KEY: &str = "-----BEGIN PRIVATE KEY-----
MIGHAgEAMBMGByqGSM49AgEGCCqGSM49AwEHBG0wawIBAQQg4gSIJU1r7EFwYRTt
miuxMu6v/jwtMUaY4c03F2p9/62hRANCAARDBcK4aQuWaIb/iyLWcJ7I2zxOp1xt
R4IsI/MWcKRDVugjKZyRE2crXkRNmxZNu2GTGVkwQKgZHFsPujFgfei0
-----END PRIVATE KEY-----
";

/// What the fake received.
#[derive(Debug, Default)]
struct Seen {
    specs: Vec<v1::JobSpec>,
    /// The `authorization` metadata of every call.
    auth: Vec<Option<String>>,
}

#[derive(Clone)]
struct Fake {
    seen: Arc<Mutex<Seen>>,
    /// When set, calls without `authorization: Bearer <token>` are refused.
    token: Option<String>,
}

fn spec() -> v1::JobSpec {
    v1::JobSpec {
        method: "chocolate".into(),
        mission: "foraging".into(),
        // 0: the mission's own number of robots (20 for every built-in mission).
        robots: 0,
        duration_s: 0.0,
        budget: 1000,
        seed: 1,
        ..Default::default()
    }
}

fn job(id: u64, state: v1::JobState, used: u64) -> v1::JobInfo {
    v1::JobInfo {
        id,
        spec: Some(spec()),
        state: state as i32,
        message: if state == v1::JobState::Failed {
            "no worker answered for 600 s".into()
        } else {
            String::new()
        },
        progress: Some(v1::Progress {
            budget_used: used,
            budget: 1000,
            iteration: 3,
            step: 2,
            alive: 4,
            best_mean: (used > 0).then_some(0.625),
        }),
        created_ms: 1_735_689_599_000,
        workers: 2,
        queued_runs: 0,
        waiting_for_workers: false,
    }
}

fn known(id: u64) -> Result<v1::JobInfo, Status> {
    use v1::JobState::*;
    match id {
        1 => Ok(job(1, Running, 300)),
        2 | 42 => Ok(job(id, Finished, 1000)),
        3 => Ok(job(3, Failed, 600)),
        4 => Ok(job(4, Cancelled, 200)),
        _ => Err(Status::not_found(format!("no job {id}"))),
    }
}

impl Fake {
    fn check<T>(&self, request: &Request<T>) -> Result<(), Status> {
        let auth = request
            .metadata()
            .get("authorization")
            .map(|v| v.to_str().unwrap().to_owned());
        self.seen.lock().unwrap().auth.push(auth.clone());
        match &self.token {
            Some(t) if auth != Some(format!("Bearer {t}")) => {
                Err(Status::unauthenticated("missing or unknown token"))
            }
            _ => Ok(()),
        }
    }
}

type Events = Pin<Box<dyn tokio_stream::Stream<Item = Result<v1::JobEvent, Status>> + Send>>;

#[tonic::async_trait]
impl Jobs for Fake {
    async fn submit(
        &self,
        request: Request<v1::SubmitRequest>,
    ) -> Result<Response<v1::SubmitResponse>, Status> {
        self.check(&request)?;
        let spec = request.into_inner().spec.unwrap_or_default();
        if spec.budget == 0 {
            return Err(Status::invalid_argument("budget: at least 1 run"));
        }
        self.seen.lock().unwrap().specs.push(spec);
        Ok(Response::new(v1::SubmitResponse { id: 42 }))
    }

    async fn get(&self, request: Request<v1::JobRequest>) -> Result<Response<v1::JobInfo>, Status> {
        self.check(&request)?;
        known(request.get_ref().id).map(Response::new)
    }

    async fn list(
        &self,
        request: Request<v1::ListRequest>,
    ) -> Result<Response<v1::ListResponse>, Status> {
        self.check(&request)?;
        let jobs = (1..=4).map(|id| known(id).unwrap()).collect();
        Ok(Response::new(v1::ListResponse { jobs }))
    }

    type WatchStream = Events;

    async fn watch(&self, request: Request<v1::JobRequest>) -> Result<Response<Events>, Status> {
        self.check(&request)?;
        let last = known(request.get_ref().id)?;
        let running = |used| v1::JobEvent {
            job: Some(job(last.id, v1::JobState::Running, used)),
        };
        let mut events = vec![
            running(0),
            running(100),
            running(last.progress.unwrap().budget_used),
        ];
        if last.state != v1::JobState::Running as i32 {
            events.push(v1::JobEvent { job: Some(last) });
        }
        Ok(Response::new(Box::pin(tokio_stream::iter(
            events.into_iter().map(Ok),
        ))))
    }

    async fn result(
        &self,
        request: Request<v1::JobRequest>,
    ) -> Result<Response<v1::JobResult>, Status> {
        self.check(&request)?;
        let job = known(request.get_ref().id)?;
        if job.state != v1::JobState::Finished as i32 {
            return Err(Status::failed_precondition(format!(
                "job {} is not finished",
                job.id
            )));
        }
        let elite = |text: &str, mean_score, runs| v1::Elite {
            text: text.into(),
            mean_score,
            runs,
            weights: Vec::new(),
        };
        Ok(Response::new(v1::JobResult {
            id: job.id,
            elites: vec![
                elite("--nstates 1 --s0 0 --rwm0 5", 0.625, 40),
                elite("--nstates 1 --s0 1", 0.5, 30),
            ],
            budget_used: 1000,
            module_set_json: String::new(),
        }))
    }

    async fn cancel(
        &self,
        request: Request<v1::JobRequest>,
    ) -> Result<Response<v1::JobInfo>, Status> {
        self.check(&request)?;
        let mut job = known(request.get_ref().id)?;
        job.state = v1::JobState::Cancelled as i32;
        Ok(Response::new(job))
    }

    async fn rules(
        &self,
        request: Request<v1::RulesRequest>,
    ) -> Result<Response<v1::RulesResponse>, Status> {
        self.check(&request)?;
        Ok(Response::new(v1::RulesResponse {
            missions: vec![v1::MissionRule {
                name: "aggregation-xor".into(),
                description: "aggregate".into(),
                default_duration_s: 180.0,
                maximised: true,
            }],
            methods: vec![v1::MethodRule {
                name: "evostick".into(),
                minimum_budget: 1000,
                budget_multiple: 1000,
                fields: vec!["mission".into()],
            }],
            max_budget: 5000,
            max_robots: 50,
            max_duration_s: 600.0,
            max_jobs: 2,
            api_version: 1,
            model_version: 2,
        }))
    }
}

/// A fake coordinator running on its own runtime while the test thread runs the binary.
struct Server {
    _runtime: tokio::runtime::Runtime,
    addr: SocketAddr,
    seen: Arc<Mutex<Seen>>,
}

fn serve(token: Option<&str>) -> Server {
    serve_with(token, false)
}

/// A fake coordinator, over TLS (with the certificate of [`SERVER_PEM`]) when `tls`.
fn serve_with(token: Option<&str>, tls: bool) -> Server {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let listener = runtime
        .block_on(tokio::net::TcpListener::bind("127.0.0.1:0"))
        .unwrap();
    let addr = listener.local_addr().unwrap();
    let seen = Arc::new(Mutex::new(Seen::default()));
    let fake = Fake {
        seen: seen.clone(),
        token: token.map(str::to_owned),
    };
    let mut builder = tonic::transport::Server::builder();
    if tls {
        let identity = tonic::transport::Identity::from_pem(SERVER_PEM, SERVER_KEY);
        builder = builder
            .tls_config(tonic::transport::ServerTlsConfig::new().identity(identity))
            .unwrap();
    }
    runtime.spawn(
        builder
            .add_service(JobsServer::new(fake))
            .serve_with_incoming(TcpListenerStream::new(listener)),
    );
    Server {
        _runtime: runtime,
        addr,
        seen,
    }
}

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
