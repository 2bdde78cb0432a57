//! A lying worker for the service tests: an in-process client of the real Work protocol (hello,
//! welcome, task batches, result batches, heartbeats) that answers every task with one kind of
//! lie, goes silent, or drops its stream once it holds tasks; it reports what it saw.

use super::cluster;
use proto::v1;
use proto::v1::coordinator_message::Kind as FromCoordinator;
use proto::v1::work_client::WorkClient;
use proto::v1::worker_message::Kind as FromWorker;
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, oneshot};
use tonic::transport::Channel;

/// How the liar answers the tasks it receives.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Lie {
    /// A NaN score.
    NanScore,
    /// An `error` outcome.
    Error,
    /// No outcome at all.
    Empty,
    /// An evaluation of another model version.
    WrongModel,
    /// An evaluation of 1 step.
    WrongTicks,
    /// A score of 7.5 (AGGREGATION-XOR scores are in [0, 1]).
    OutOfRange,
    /// A plausible but wrong evaluation: the true AGGREGATION-XOR score moved by 1/N (N
    /// robots), kept in [0, 1]; every other field true. Every check of a single result admits
    /// it: only a re-execution finds it.
    WrongScore,
    /// Heartbeats until it holds tasks, then silence: never answers, no more heartbeats.
    Silence,
    /// Drops its stream as soon as it holds tasks.
    Disconnect,
}

impl Lie {
    /// The lies that answer: what they send for a task of `key`.
    pub fn outcome(self, key: &v1::EvalKey) -> Option<v1::task_result::Outcome> {
        let mission = key.mission.as_ref().expect("a key has a mission");
        let mut e = plausible(mission);
        match self {
            Lie::NanScore => e.score = f64::NAN,
            Lie::Error => return Some(v1::task_result::Outcome::Error("I lie".into())),
            Lie::Empty => return None,
            Lie::WrongModel => e.model_version = sim_core::MODEL_VERSION + 1,
            Lie::WrongTicks => e.ticks = 1,
            Lie::OutOfRange => e.score = 7.5,
            Lie::WrongScore => e = wrong_score(key),
            Lie::Silence | Lie::Disconnect => unreachable!("{self:?} does not answer"),
        }
        Some(v1::task_result::Outcome::Evaluation(e))
    }

    /// Whether this liar answers its tasks at all.
    pub fn answers(self) -> bool {
        !matches!(self, Lie::Silence | Lie::Disconnect)
    }

    /// What the coordinator's reason for refusing this lie says.
    pub fn needle(self) -> &'static str {
        match self {
            Lie::NanScore => "not finite",
            Lie::Error => "reported an error: I lie",
            Lie::Empty => "no outcome",
            Lie::WrongModel => "model version",
            Lie::WrongTicks => "ran 1 steps",
            Lie::OutOfRange => "outside the mission's range",
            Lie::WrongScore => "differs from its re-execution",
            Lie::Silence => "silent",
            Lie::Disconnect => "its stream ended",
        }
    }
}

/// An evaluation every check admits (score 0 is k/N for k = 0), though nothing was simulated.
pub fn plausible(mission: &v1::Mission) -> v1::Evaluation {
    v1::Evaluation {
        score: 0.0,
        ticks: mission.ticks,
        model_version: sim_core::MODEL_VERSION,
        non_finite_commands: 0,
    }
}

/// The true evaluation of `key` with its score moved to the neighbouring k/N.
pub fn wrong_score(key: &v1::EvalKey) -> v1::Evaluation {
    let sim_key = proto::convert::key_from_wire(key).expect("a valid key");
    let truth = sim_core::evaluate(&sim_key).expect("an evaluation");
    let mut e = proto::convert::evaluation_to_wire(&truth);
    let n = f64::from(sim_key.mission.robots);
    let k = (e.score * n).round();
    e.score = if k < n { k + 1.0 } else { k - 1.0 } / n;
    e
}

/// How the liar's session ended.
#[derive(Debug)]
pub enum End {
    /// The coordinator ended it with this status.
    Status(tonic::Status),
    /// The coordinator closed it without a status.
    Closed,
    /// The liar dropped it (the `Disconnect` lie).
    Dropped,
    /// The test stopped the liar while the session was open.
    Stopped,
}

/// What the liar saw and did.
#[derive(Debug)]
pub struct Report {
    /// Tasks received.
    pub tasks: usize,
    /// Lies sent (one per answered task).
    pub lies: usize,
    /// How the session ended.
    pub end: End,
}

/// An open, welcomed session.
pub struct Session {
    /// The id the coordinator gave this worker (its logs say `worker=ID`).
    pub worker_id: u64,
    heartbeat: Duration,
    tx: mpsc::Sender<v1::WorkerMessage>,
    inbound: tonic::Streaming<v1::CoordinatorMessage>,
    _client: WorkClient<Channel>,
}

/// Opens a session named `name` with 2 slots and reads the welcome; the error is the status
/// the coordinator refused it with.
pub async fn connect(url: &str, name: &str) -> Result<Session, tonic::Status> {
    let mut client = WorkClient::connect(url.to_owned())
        .await
        .map_err(|e| tonic::Status::unavailable(format!("cannot reach {url}: {e}")))?;
    let (tx, rx) = mpsc::channel(64);
    let hello = v1::Hello {
        api_version: proto::API_VERSION,
        model_version: sim_core::MODEL_VERSION,
        slots: 2,
        name: name.to_owned(),
    };
    // Queued before the call: the coordinator answers only once it has read the hello.
    tx.send(message(FromWorker::Hello(hello)))
        .await
        .expect("queued");
    let mut inbound = client
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await?
        .into_inner();
    let first = tokio::time::timeout(Duration::from_secs(10), inbound.message())
        .await
        .map_err(|_| tonic::Status::deadline_exceeded("no welcome within 10 s"))??;
    match first.and_then(|m| m.kind) {
        Some(FromCoordinator::Welcome(w)) => Ok(Session {
            worker_id: w.worker_id,
            heartbeat: Duration::from_millis(w.heartbeat_interval_ms.clamp(100, 5000)),
            tx,
            inbound,
            _client: client,
        }),
        other => panic!("the first message is not a welcome: {other:?}"),
    }
}

fn message(kind: FromWorker) -> v1::WorkerMessage {
    v1::WorkerMessage { kind: Some(kind) }
}

impl Session {
    /// Lies until the session ends or `stop` fires; the session is dropped on return.
    async fn lie(mut self, lie: Lie, mut stop: oneshot::Receiver<()>) -> Report {
        let (mut tasks, mut lies) = (0, 0);
        let mut beat = tokio::time::interval(self.heartbeat);
        let end = loop {
            tokio::select! {
                _ = &mut stop => break End::Stopped,
                // A silent liar goes quiet once it holds tasks: its silence is then measured
                // from its last heartbeat, however long the job took to start.
                _ = beat.tick(), if lie != Lie::Silence || tasks == 0 => {
                    let beat = v1::Heartbeat { sent_ms: 0, busy: 0 };
                    let _ = self.tx.send(message(FromWorker::Heartbeat(beat))).await;
                }
                m = self.inbound.message() => match m {
                    Err(status) => break End::Status(status),
                    Ok(None) => break End::Closed,
                    Ok(Some(v1::CoordinatorMessage { kind: Some(FromCoordinator::Tasks(b)) })) => {
                        tasks += b.tasks.len();
                        if lie == Lie::Disconnect {
                            break End::Dropped;
                        }
                        if !lie.answers() {
                            continue;
                        }
                        let results: Vec<v1::TaskResult> = b
                            .tasks
                            .iter()
                            .map(|t| {
                                let key = t.key.as_ref().expect("a task has a key");
                                v1::TaskResult { id: t.id, outcome: lie.outcome(key) }
                            })
                            .collect();
                        lies += results.len();
                        let batch = v1::ResultBatch { results };
                        let _ = self.tx.send(message(FromWorker::Results(batch))).await;
                    }
                    Ok(Some(_)) => {} // heartbeats
                },
            }
        };
        Report { tasks, lies, end }
    }
}

/// A liar running on its own thread and runtime.
pub struct Liar {
    /// Its worker id.
    pub worker_id: u64,
    stop: Option<oneshot::Sender<()>>,
    thread: std::thread::JoinHandle<Report>,
}

impl Liar {
    /// Connects a liar named `name` to `url`; returns once it is welcomed.
    pub fn start(url: &str, name: &str, lie: Lie) -> Liar {
        let (url, name) = (url.to_owned(), name.to_owned());
        let (ready_tx, ready_rx) = std::sync::mpsc::channel();
        let (stop, stop_rx) = oneshot::channel();
        let thread = std::thread::spawn(move || {
            cluster::runtime().block_on(async move {
                let session = connect(&url, &name).await.expect("the liar is welcomed");
                ready_tx.send(session.worker_id).expect("the test waits");
                session.lie(lie, stop_rx).await
            })
        });
        let worker_id = match ready_rx.recv_timeout(Duration::from_secs(20)) {
            Ok(id) => id,
            Err(e) => match thread.join() {
                Err(panic) => std::panic::resume_unwind(panic),
                Ok(_) => panic!("the liar did not connect: {e}"),
            },
        };
        Liar {
            worker_id,
            stop: Some(stop),
            thread,
        }
    }

    /// Waits up to `grace` for the session to end by itself, then stops it; its report.
    pub fn finish(mut self, grace: Duration) -> Report {
        let started = Instant::now();
        while !self.thread.is_finished() && started.elapsed() < grace {
            std::thread::sleep(Duration::from_millis(20));
        }
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        let stopped = Instant::now();
        while !self.thread.is_finished() {
            assert!(
                stopped.elapsed() < Duration::from_secs(10),
                "the liar does not stop"
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        self.thread
            .join()
            .unwrap_or_else(|p| std::panic::resume_unwind(p))
    }
}
