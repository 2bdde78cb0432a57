//! The Work service: one bidirectional stream per worker, from its hello to its end.
//!
//! The handler checks the hello (API and model versions, slots), registers the worker with the
//! dispatcher and spawns a task that reads its results and heartbeats. The response stream is
//! fed by the dispatcher (task batches) and by that task (welcome, heartbeats). The task ends
//! the stream when the worker's stream ends or errors, when the dispatcher drops the worker,
//! or when the coordinator shuts down: tonic's graceful shutdown waits for open streams, so
//! every handler must end its own.

use super::dispatch::Dispatcher;
use proto::v1;
use proto::v1::work_server::Work;
use std::pin::Pin;
use std::sync::Arc;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;
use tokio_stream::wrappers::UnboundedReceiverStream;
use tokio_stream::{Stream, StreamExt as _};
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use tonic::{Request, Response, Status, Streaming};

/// Largest slot count a worker may announce.
pub const MAX_SLOTS: u32 = 4096;
/// How long a new stream may take to send its hello.
pub const HELLO_TIMEOUT: Duration = Duration::from_secs(10);
/// Interval of the coordinator's heartbeats.
pub const HEARTBEAT_INTERVAL: Duration = Duration::from_secs(5);

/// The Work service of a coordinator.
#[derive(Debug, Clone)]
pub struct WorkService {
    dispatcher: Arc<Dispatcher>,
    shutdown: CancellationToken,
    tracker: TaskTracker,
}

impl WorkService {
    /// The service; its stream handlers end when `shutdown` is cancelled and are tracked by
    /// `tracker`.
    pub fn new(
        dispatcher: Arc<Dispatcher>,
        shutdown: CancellationToken,
        tracker: TaskTracker,
    ) -> WorkService {
        WorkService {
            dispatcher,
            shutdown,
            tracker,
        }
    }
}

fn now_ms() -> u64 {
    SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| u64::try_from(d.as_millis()).unwrap_or(u64::MAX))
}

/// Checks a hello; the status names the field and what is allowed.
pub fn check_hello(hello: &v1::Hello) -> Result<(), Status> {
    if hello.api_version != proto::API_VERSION {
        return Err(Status::failed_precondition(format!(
            "hello.api_version = {}: this coordinator speaks API version {}",
            hello.api_version,
            proto::API_VERSION
        )));
    }
    if hello.model_version != sim_core::MODEL_VERSION {
        return Err(Status::failed_precondition(format!(
            "hello.model_version = {}: this coordinator's jobs need simulation model version {}",
            hello.model_version,
            sim_core::MODEL_VERSION
        )));
    }
    if hello.slots == 0 || hello.slots > MAX_SLOTS {
        return Err(Status::invalid_argument(format!(
            "hello.slots = {}: allowed 1 to {MAX_SLOTS}",
            hello.slots
        )));
    }
    if hello.name.len() > 256 {
        return Err(Status::invalid_argument("hello.name: at most 256 bytes"));
    }
    if hello.name == crate::evaluator::LOCAL_ORIGIN {
        return Err(Status::invalid_argument(
            "hello.name = \"local\": reserved for the coordinator's own evaluations",
        ));
    }
    Ok(())
}

type SessionStream =
    Pin<Box<dyn Stream<Item = Result<v1::CoordinatorMessage, Status>> + Send + 'static>>;

#[tonic::async_trait]
impl Work for WorkService {
    type SessionStream = SessionStream;

    async fn session(
        &self,
        request: Request<Streaming<v1::WorkerMessage>>,
    ) -> Result<Response<SessionStream>, Status> {
        let mut inbound = request.into_inner();
        let first = tokio::time::timeout(HELLO_TIMEOUT, inbound.message())
            .await
            .map_err(|_| Status::deadline_exceeded("no hello within 10 s"))??;
        let hello = match first.and_then(|m| m.kind) {
            Some(v1::worker_message::Kind::Hello(h)) => h,
            _ => {
                return Err(Status::invalid_argument(
                    "the first message of a session must be a hello",
                ));
            }
        };
        check_hello(&hello)?;
        let (tx, rx) = mpsc::unbounded_channel();
        let welcome = |worker_id| v1::CoordinatorMessage {
            kind: Some(v1::coordinator_message::Kind::Welcome(v1::Welcome {
                worker_id,
                heartbeat_interval_ms: HEARTBEAT_INTERVAL.as_millis() as u64,
            })),
        };
        // The welcome must precede any task batch: send it before the worker can get tasks.
        let (welcome_tx, welcome_rx) = mpsc::unbounded_channel();
        let (worker, gone) = self
            .dispatcher
            .add_worker(hello.slots as usize, hello.name.clone(), tx.clone())
            .map_err(|why| {
                tracing::warn!(name = %hello.name, "worker refused: {why}");
                Status::permission_denied(why)
            })?;
        let _ = welcome_tx.send(Ok(welcome(worker)));
        drop(welcome_tx);
        let dispatcher = Arc::clone(&self.dispatcher);
        let shutdown = self.shutdown.clone();
        self.tracker.spawn(async move {
            let mut heartbeat = tokio::time::interval(HEARTBEAT_INTERVAL);
            heartbeat.tick().await;
            let why = loop {
                tokio::select! {
                    _ = shutdown.cancelled() => break "the coordinator is shutting down".to_owned(),
                    _ = gone.cancelled() => {
                        // Say why on the stream: silence, or a quarantine.
                        let why = dispatcher
                            .drop_reason(worker)
                            .unwrap_or_else(|| "dropped by the dispatcher".to_owned());
                        let _ = tx.send(Err(Status::unavailable(format!(
                            "the coordinator ends this session: {why}"
                        ))));
                        break why;
                    }
                    _ = heartbeat.tick() => {
                        let busy = dispatcher.stats().queued;
                        let beat = v1::CoordinatorMessage {
                            kind: Some(v1::coordinator_message::Kind::Heartbeat(v1::Heartbeat {
                                sent_ms: now_ms(),
                                busy,
                            })),
                        };
                        if tx.send(Ok(beat)).is_err() {
                            break "its response stream closed".to_owned();
                        }
                    }
                    message = inbound.message() => match message {
                        Ok(Some(m)) => match m.kind {
                            Some(v1::worker_message::Kind::Results(batch)) => {
                                dispatcher.complete(worker, batch.results);
                            }
                            Some(v1::worker_message::Kind::Heartbeat(_)) => dispatcher.touch(worker),
                            Some(v1::worker_message::Kind::Hello(_)) | None => {
                                let _ = tx.send(Err(Status::invalid_argument(
                                    "a session takes one hello, first",
                                )));
                                break "it sent a second hello".to_owned();
                            }
                        },
                        Ok(None) => break "it closed its stream".to_owned(),
                        Err(e) => break format!("its stream failed: {e}"),
                    },
                }
            };
            tracing::info!(worker, "session ends: {why}");
            dispatcher.remove_worker(worker);
            // Dropping `tx` (and the dispatcher's copy, removed above) ends the response.
        });
        let stream =
            UnboundedReceiverStream::new(welcome_rx).chain(UnboundedReceiverStream::new(rx));
        Ok(Response::new(Box::pin(stream)))
    }
}
