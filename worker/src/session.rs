//! One session with the coordinator: Hello, Welcome, then tasks dispatched to the pool (or
//! answered at once in trivial mode), results batched back, and heartbeats, until the stream
//! ends, the coordinator refuses the worker, or the worker shuts down.

use crate::WorkerError;
use crate::connect::MAX_DECODING_MESSAGE_SIZE;
use crate::health::HealthStatus;
use crate::pool::{Pool, error_result, trivial_evaluation};
use proto::transport::error_chain;
use proto::v1::coordinator_message::Kind as In;
use proto::v1::work_client::WorkClient;
use proto::v1::worker_message::Kind as Out;
use proto::v1::{
    CoordinatorMessage, Heartbeat, Hello, ResultBatch, Task, TaskResult, Welcome, WorkerMessage,
    task_result::Outcome,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use tokio::sync::mpsc;
use tokio::time::{Instant, MissedTickBehavior};
use tokio_stream::wrappers::ReceiverStream;
use tokio_util::sync::CancellationToken;
use tonic::metadata::AsciiMetadataValue;
use tonic::transport::Channel;
use tonic::{Code, Status, Streaming};

/// Interval of the worker's heartbeats.
pub const HEARTBEAT_INTERVAL: Duration = Duration::from_secs(5);
/// Most results in one ResultBatch: a batch this full is sent at once.
pub const MAX_BATCH: usize = 64;
/// Longest a result waits for others to share its ResultBatch.
pub const BATCH_DELAY: Duration = Duration::from_millis(2);
/// How long the coordinator may take to open the stream and send its Welcome.
const WELCOME_TIMEOUT: Duration = Duration::from_secs(30);
/// Shortest coordinator silence (no message at all) after which the stream is presumed dead.
const MIN_SILENCE: Duration = Duration::from_secs(30);
/// Messages queued towards the coordinator before the worker waits for it to read.
const OUTBOUND_CAPACITY: usize = 256;

/// What a session needs from its worker; shared by every session of the process.
pub(crate) struct Context {
    /// Coordinator URL, for logs.
    pub url: String,
    pub slots: u32,
    pub name: String,
    pub trivial: bool,
    /// The `authorization` header value, when a token is configured.
    pub auth: Option<AsciiMetadataValue>,
    /// The simulation pool (absent in trivial mode).
    pub pool: Option<Pool>,
    pub health: Option<HealthStatus>,
}

/// How a session ended.
#[derive(Debug)]
pub(crate) enum SessionEnd {
    /// The worker is shutting down.
    Shutdown,
    /// The stream ended or failed; the worker should reconnect.
    Lost {
        /// Whether the coordinator had welcomed the worker (the backoff then starts over).
        welcomed: bool,
        reason: String,
    },
    /// The coordinator refused the worker for good (versions, credentials, arguments).
    Refused(WorkerError),
}

fn lost(welcomed: bool, reason: impl Into<String>) -> SessionEnd {
    SessionEnd::Lost {
        welcomed,
        reason: reason.into(),
    }
}

/// A status that retrying cannot cure ends the worker; any other one is a lost stream.
fn from_status(status: &Status, welcomed: bool) -> SessionEnd {
    match status.code() {
        Code::FailedPrecondition
        | Code::Unauthenticated
        | Code::PermissionDenied
        | Code::InvalidArgument => SessionEnd::Refused(WorkerError::Refused {
            code: status.code(),
            message: status.message().to_owned(),
        }),
        code => lost(
            welcomed,
            format!("stream failed ({code:?}): {}", error_chain(status)),
        ),
    }
}

/// Runs one session over `channel` until it ends.
pub(crate) async fn run(
    ctx: &Context,
    channel: Channel,
    shutdown: &CancellationToken,
    reconnected: bool,
) -> SessionEnd {
    let (out, out_rx) = mpsc::channel(OUTBOUND_CAPACITY);
    let hello = Out::Hello(Hello {
        api_version: proto::API_VERSION,
        model_version: sim_core::MODEL_VERSION,
        slots: ctx.slots,
        name: ctx.name.clone(),
    });
    out.try_send(WorkerMessage { kind: Some(hello) })
        .expect("a new channel has room");
    let mut request = tonic::Request::new(ReceiverStream::new(out_rx));
    if let Some(auth) = &ctx.auth {
        request.metadata_mut().insert("authorization", auth.clone());
    }
    let mut client = WorkClient::new(channel).max_decoding_message_size(MAX_DECODING_MESSAGE_SIZE);
    let opened = tokio::select! {
        biased;
        () = shutdown.cancelled() => return SessionEnd::Shutdown,
        opened = tokio::time::timeout(WELCOME_TIMEOUT, client.session(request)) => opened,
    };
    let mut inbound = match opened {
        Err(_) => return lost(false, "the coordinator did not open the stream in time"),
        Ok(Err(status)) => return from_status(&status, false),
        Ok(Ok(response)) => response.into_inner(),
    };
    let first = tokio::select! {
        biased;
        () = shutdown.cancelled() => return SessionEnd::Shutdown,
        first = tokio::time::timeout(WELCOME_TIMEOUT, inbound.message()) => first,
    };
    let welcome = match first {
        Err(_) => return lost(false, "no Welcome from the coordinator in time"),
        Ok(Err(status)) => return from_status(&status, false),
        Ok(Ok(None)) => return lost(false, "the coordinator closed the stream before Welcome"),
        Ok(Ok(Some(CoordinatorMessage {
            kind: Some(In::Welcome(welcome)),
        }))) => welcome,
        Ok(Ok(Some(_))) => return lost(false, "the coordinator's first message is not Welcome"),
    };
    tracing::info!(
        slots = ctx.slots,
        "{} {} as worker {}",
        if reconnected {
            "reconnected to"
        } else {
            "connected to"
        },
        ctx.url,
        welcome.worker_id
    );
    if let Some(health) = &ctx.health {
        health.set_serving(true).await;
    }
    let end = Running::new(ctx, out)
        .serve(&mut inbound, &welcome, shutdown)
        .await;
    if let Some(health) = &ctx.health {
        health.set_serving(false).await;
    }
    end
}

/// The state of an established session.
struct Running<'a> {
    ctx: &'a Context,
    out: mpsc::Sender<WorkerMessage>,
    results_tx: mpsc::UnboundedSender<TaskResult>,
    results_rx: mpsc::UnboundedReceiver<TaskResult>,
    /// Cleared when the session ends, so that queued evaluations of it are skipped.
    live: Arc<AtomicBool>,
    /// Results not yet sent.
    pending: Vec<TaskResult>,
    /// When the oldest pending result must be sent at the latest.
    flush_at: Option<Instant>,
    /// Tasks handed to the pool whose results have not come back.
    busy: u64,
}

impl Drop for Running<'_> {
    fn drop(&mut self) {
        self.live.store(false, Ordering::Release);
    }
}

impl<'a> Running<'a> {
    fn new(ctx: &'a Context, out: mpsc::Sender<WorkerMessage>) -> Running<'a> {
        let (results_tx, results_rx) = mpsc::unbounded_channel();
        Running {
            ctx,
            out,
            results_tx,
            results_rx,
            live: Arc::new(AtomicBool::new(true)),
            pending: Vec::new(),
            flush_at: None,
            busy: 0,
        }
    }

    async fn serve(
        mut self,
        inbound: &mut Streaming<CoordinatorMessage>,
        welcome: &Welcome,
        shutdown: &CancellationToken,
    ) -> SessionEnd {
        let start = Instant::now();
        let mut heartbeat =
            tokio::time::interval_at(start + HEARTBEAT_INTERVAL, HEARTBEAT_INTERVAL);
        heartbeat.set_missed_tick_behavior(MissedTickBehavior::Delay);
        // A coordinator that promised heartbeats and then says nothing for several of them is
        // presumed gone even if its connection still answers pings.
        let silence_limit = (welcome.heartbeat_interval_ms > 0).then(|| {
            Duration::from_millis(welcome.heartbeat_interval_ms.saturating_mul(4)).max(MIN_SILENCE)
        });
        let far = start + Duration::from_secs(86_400 * 365);
        let silence = tokio::time::sleep_until(silence_limit.map_or(far, |l| start + l));
        let flush = tokio::time::sleep_until(far);
        tokio::pin!(silence, flush);
        loop {
            let step = tokio::select! {
                biased;
                () = shutdown.cancelled() => Err(SessionEnd::Shutdown),
                message = inbound.message() => {
                    if let Some(limit) = silence_limit {
                        silence.as_mut().reset(Instant::now() + limit);
                    }
                    match message {
                        Ok(Some(message)) => {
                            self.on_message(message);
                            Ok(())
                        }
                        Ok(None) => Err(lost(true, "the coordinator closed the stream")),
                        Err(status) => Err(from_status(&status, true)),
                    }
                }
                Some(result) = self.results_rx.recv() => {
                    self.on_result(result);
                    Ok(())
                }
                () = &mut flush, if self.flush_at.is_some() => {
                    self.flush_at = None;
                    self.send_pending(shutdown, 0).await
                }
                _ = heartbeat.tick() => self.send_heartbeat(shutdown).await,
                () = &mut silence, if silence_limit.is_some() => Err(lost(
                    true,
                    format!("no message from the coordinator for {silence_limit:?}"),
                )),
            };
            let step = match step {
                Ok(()) => self.flush_due(shutdown).await,
                Err(end) => Err(end),
            };
            if let Err(end) = step {
                return end;
            }
            if let Some(at) = self.flush_at {
                flush.as_mut().reset(at);
            }
        }
    }

    fn on_message(&mut self, message: CoordinatorMessage) {
        match message.kind {
            Some(In::Tasks(batch)) => {
                tracing::debug!(tasks = batch.tasks.len(), "task batch");
                for task in batch.tasks {
                    self.dispatch(task);
                }
            }
            Some(In::Heartbeat(h)) => tracing::trace!(queued = h.busy, "coordinator heartbeat"),
            Some(In::Welcome(_)) => tracing::warn!("ignoring a second Welcome"),
            None => tracing::debug!("ignoring an empty or unknown coordinator message"),
        }
    }

    /// Starts task `task`: an undecodable key is answered at once with an error, a trivial
    /// task with its pseudo-score, any other goes to the pool.
    fn dispatch(&mut self, task: Task) {
        let Some(wire) = task.key else {
            self.push(error_result(task.id, "key is missing".into()));
            return;
        };
        let key = match proto::convert::key_from_wire(&wire) {
            Ok(key) => key,
            Err(e) => {
                tracing::debug!(task = task.id, "malformed key: {e}");
                self.push(error_result(task.id, e));
                return;
            }
        };
        match &self.ctx.pool {
            Some(pool) if !self.ctx.trivial => {
                pool.submit(task.id, key, self.live.clone(), self.results_tx.clone());
                self.busy += 1;
            }
            _ => self.push(TaskResult {
                id: task.id,
                outcome: Some(Outcome::Evaluation(trivial_evaluation(&wire))),
            }),
        }
    }

    fn on_result(&mut self, result: TaskResult) {
        self.busy = self.busy.saturating_sub(1);
        self.push(result);
        while let Ok(result) = self.results_rx.try_recv() {
            self.busy = self.busy.saturating_sub(1);
            self.push(result);
        }
    }

    fn push(&mut self, result: TaskResult) {
        self.pending.push(result);
        if self.flush_at.is_none() {
            self.flush_at = Some(Instant::now() + BATCH_DELAY);
        }
    }

    /// Sends full batches; and everything pending when nothing is being evaluated (no result
    /// could join them before the coordinator sends more work).
    async fn flush_due(&mut self, shutdown: &CancellationToken) -> Result<(), SessionEnd> {
        if self.busy == 0 {
            self.send_pending(shutdown, 0).await
        } else {
            self.send_pending(shutdown, MAX_BATCH).await
        }
    }

    /// Sends the pending results in batches of at most [`MAX_BATCH`], leaving fewer than
    /// `keep_below` of them pending (0: send all).
    async fn send_pending(
        &mut self,
        shutdown: &CancellationToken,
        keep_below: usize,
    ) -> Result<(), SessionEnd> {
        while !self.pending.is_empty() && self.pending.len() >= keep_below {
            let n = self.pending.len().min(MAX_BATCH);
            let results: Vec<TaskResult> = self.pending.drain(..n).collect();
            self.send(Out::Results(ResultBatch { results }), shutdown)
                .await?;
        }
        if self.pending.is_empty() {
            self.flush_at = None;
        }
        Ok(())
    }

    async fn send_heartbeat(&mut self, shutdown: &CancellationToken) -> Result<(), SessionEnd> {
        let sent_ms = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_millis() as u64);
        let busy = self.busy;
        self.send(Out::Heartbeat(Heartbeat { sent_ms, busy }), shutdown)
            .await
    }

    async fn send(&self, kind: Out, shutdown: &CancellationToken) -> Result<(), SessionEnd> {
        let message = WorkerMessage { kind: Some(kind) };
        tokio::select! {
            biased;
            () = shutdown.cancelled() => Err(SessionEnd::Shutdown),
            sent = self.out.send(message) => sent
                .map_err(|_| lost(true, "the stream to the coordinator closed")),
        }
    }
}
