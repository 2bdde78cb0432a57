//! The fake coordinator of the client tests: a Jobs service with canned answers that records what
//! it receives, served on a local port on its own runtime, optionally over TLS with a test
//! certificate.

use proto::v1;
use proto::v1::jobs_server::{Jobs, JobsServer};
use std::net::SocketAddr;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio_stream::wrappers::TcpListenerStream;
use tonic::{Request, Response, Status};
/// Longest run of one command.
pub(super) const LIMIT: Duration = Duration::from_secs(30);

/// A test certificate authority (valid until 2125) and the certificate it signed for the name
/// `coordinator.arlequin.test`, with its key.
pub(super) const CA_PEM: &str = "-----BEGIN CERTIFICATE-----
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
pub(super) struct Seen {
    pub(super) specs: Vec<v1::JobSpec>,
    /// The `authorization` metadata of every call.
    pub(super) auth: Vec<Option<String>>,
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
pub(super) struct Server {
    _runtime: tokio::runtime::Runtime,
    pub(super) addr: SocketAddr,
    pub(super) seen: Arc<Mutex<Seen>>,
}

pub(super) fn serve(token: Option<&str>) -> Server {
    serve_with(token, false)
}

/// A fake coordinator, over TLS (with the certificate of [`SERVER_PEM`]) when `tls`.
pub(super) fn serve_with(token: Option<&str>, tls: bool) -> Server {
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
