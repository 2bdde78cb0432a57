//! A fake coordinator for the worker's tests: a real tonic `Work` server on 127.0.0.1:0 that
//! hands each session to the test, which then plays the coordinator's side by hand.
#![allow(dead_code)]

use proto::v1::coordinator_message::Kind as In;
use proto::v1::work_server::{Work, WorkServer};
use proto::v1::worker_message::Kind as Out;
use proto::v1::{
    CoordinatorMessage, Heartbeat, Hello, Task, TaskBatch, TaskResult, Welcome, WorkerMessage,
};
use sim_core::controllers::pfsm::parse_config;
use sim_core::{ControlSoftware, EvalKey, MissionId, MissionSpec, ModelParams};
use std::future::Future;
use std::time::Duration;
use tokio::sync::mpsc;
use tokio_stream::wrappers::{ReceiverStream, TcpListenerStream};
use tokio_util::sync::{CancellationToken, DropGuard};
use tonic::metadata::MetadataMap;
use tonic::transport::ServerTlsConfig;
use tonic::{Request, Response, Status, Streaming};

/// The longest any single wait of a test may take.
pub const STEP: Duration = Duration::from_secs(20);

/// Runs a test body within 60 s.
pub async fn bounded<T>(body: impl Future<Output = T>) -> T {
    tokio::time::timeout(Duration::from_secs(60), body)
        .await
        .expect("the test did not finish within 60 s")
}

/// A session as the fake coordinator sees it.
pub struct Session {
    /// Request metadata of the Session call.
    pub metadata: MetadataMap,
    inbound: Streaming<WorkerMessage>,
    outbound: mpsc::Sender<Result<CoordinatorMessage, Status>>,
}

impl Session {
    /// The worker's next message (heartbeats included).
    pub async fn next(&mut self) -> Option<Out> {
        tokio::time::timeout(STEP, self.inbound.message())
            .await
            .expect("the worker said nothing in time")
            .ok()
            .flatten()
            .map(|m| m.kind.expect("a message with a kind"))
    }

    /// The worker's Hello (which must be its first message).
    pub async fn hello(&mut self) -> Hello {
        match self.next().await {
            Some(Out::Hello(h)) => h,
            other => panic!("expected Hello first, got {other:?}"),
        }
    }

    /// Sends a coordinator message.
    pub async fn send(&self, kind: In) {
        self.outbound
            .send(Ok(CoordinatorMessage { kind: Some(kind) }))
            .await
            .expect("the stream is open");
    }

    /// Sends Welcome.
    pub async fn welcome(&self, worker_id: u64) {
        self.send(In::Welcome(Welcome {
            worker_id,
            heartbeat_interval_ms: 5000,
        }))
        .await;
    }

    /// Sends one batch of tasks.
    pub async fn tasks(&self, tasks: Vec<Task>) {
        self.send(In::Tasks(TaskBatch { tasks })).await;
    }

    /// Sends a heartbeat.
    pub async fn heartbeat(&self) {
        self.send(In::Heartbeat(Heartbeat {
            sent_ms: 0,
            busy: 0,
        }))
        .await;
    }

    /// Ends the stream with an error status.
    pub async fn fail(&self, status: Status) {
        let _ = self.outbound.send(Err(status)).await;
    }

    /// Collects `n` results; returns them and the number of ResultBatch messages they took.
    pub async fn results(&mut self, n: usize) -> (Vec<TaskResult>, usize) {
        let mut results = Vec::new();
        let mut batches = 0;
        while results.len() < n {
            match self.next().await {
                Some(Out::Results(batch)) => {
                    assert!(!batch.results.is_empty(), "an empty ResultBatch");
                    batches += 1;
                    results.extend(batch.results);
                }
                Some(Out::Heartbeat(_)) => {}
                other => panic!("expected results, got {other:?}"),
            }
        }
        (results, batches)
    }
}

/// What the fake does with each Session call.
#[derive(Clone)]
struct Fake {
    sessions: mpsc::UnboundedSender<Session>,
    refuse: Option<Status>,
}

#[tonic::async_trait]
impl Work for Fake {
    type SessionStream = ReceiverStream<Result<CoordinatorMessage, Status>>;

    async fn session(
        &self,
        request: Request<Streaming<WorkerMessage>>,
    ) -> Result<Response<Self::SessionStream>, Status> {
        if let Some(status) = &self.refuse {
            return Err(status.clone());
        }
        let (outbound, rx) = mpsc::channel(64);
        let metadata = request.metadata().clone();
        let _ = self.sessions.send(Session {
            metadata,
            inbound: request.into_inner(),
            outbound,
        });
        Ok(Response::new(ReceiverStream::new(rx)))
    }
}

/// A running fake coordinator; it stops when dropped.
pub struct FakeCoordinator {
    /// Its URL, `http://127.0.0.1:PORT`.
    pub url: String,
    sessions: mpsc::UnboundedReceiver<Session>,
    _stop: DropGuard,
}

impl FakeCoordinator {
    /// Starts a fake that accepts every session (or refuses each with `refuse`).
    pub async fn start(refuse: Option<Status>) -> FakeCoordinator {
        FakeCoordinator::start_with(refuse, None).await
    }

    /// Starts a fake that serves TLS with `tls` (its URL is then `https://`).
    pub async fn start_with(
        refuse: Option<Status>,
        tls: Option<ServerTlsConfig>,
    ) -> FakeCoordinator {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let scheme = if tls.is_some() { "https" } else { "http" };
        let url = format!("{scheme}://{}", listener.local_addr().unwrap());
        let (sessions, rx) = mpsc::unbounded_channel();
        let stop = CancellationToken::new();
        let stopped = stop.clone();
        let mut server = tonic::transport::Server::builder();
        if let Some(tls) = tls {
            server = server.tls_config(tls).unwrap();
        }
        tokio::spawn(async move {
            server
                .add_service(WorkServer::new(Fake { sessions, refuse }))
                .serve_with_incoming_shutdown(
                    TcpListenerStream::new(listener),
                    stopped.cancelled_owned(),
                )
                .await
                .unwrap();
        });
        FakeCoordinator {
            url,
            sessions: rx,
            _stop: stop.drop_guard(),
        }
    }

    /// The next session a worker opens.
    pub async fn accept(&mut self) -> Session {
        tokio::time::timeout(STEP, self.sessions.recv())
            .await
            .expect("no session in time")
            .expect("the fake is running")
    }
}

/// A small valid key: a one-state FSM, 5 robots, 50 ticks of aggregation-xor.
pub fn small_key(seed: u64) -> EvalKey {
    EvalKey {
        control: ControlSoftware::Fsm(parse_config("--nstates 1 --s0 1").unwrap()),
        mission: MissionSpec {
            ticks: 50,
            robots: 5,
            ..MissionSpec::new(MissionId::AggregationXor)
        },
        model: ModelParams::DESIGN,
        seed,
    }
}

/// A task of key `key`.
pub fn task(id: u64, key: &EvalKey) -> Task {
    Task {
        id,
        key: Some(proto::convert::key_to_wire(key)),
    }
}

/// The configuration of a test worker for `url`.
pub fn config(url: &str, slots: u32) -> worker::WorkerConfig {
    worker::WorkerConfig {
        slots,
        name: "test-worker".into(),
        ..worker::WorkerConfig::new(url)
    }
}
