//! worker: the stateless evaluator of the distributed service.
//!
//! A worker dials out to the coordinator, holds one bidirectional `Work.Session` stream,
//! receives batches of evaluation keys within its slots and returns their evaluations, running
//! every simulation on a rayon pool off the async executor. It owns no state: any worker may run
//! any key and return the same bits, because an evaluation is a pure function of its key
//! ([`sim_core::evaluate`]). When the stream ends it drops what it was doing (the coordinator
//! re-queues it) and reconnects with backoff; a coordinator that refuses it (versions,
//! credentials) ends it.
//!
//! [`run`] is the whole worker; [`Worker`] splits it into binding (validation, health
//! endpoint) and running. Modules: [`config`] (what to do), [`connect`] (endpoint settings,
//! backoff; the endpoint, TLS and token come from `proto::transport`), [`health`] (the health
//! endpoint and its check), `session` (one stream) and `pool` (the simulation pool).

pub mod config;
pub mod connect;
pub mod health;
mod pool;
mod session;

pub use config::WorkerConfig;

use proto::transport::{self, TransportError};
use session::{Context, SessionEnd};
use std::net::SocketAddr;
use tokio_util::sync::CancellationToken;
use tonic::transport::Endpoint;

/// Evaluates one key exactly as the coordinator's in-process evaluator does.
pub fn evaluate(key: &sim_core::EvalKey) -> Result<sim_core::Evaluation, sim_core::EvalError> {
    sim_core::evaluate(key)
}

/// Why a worker stopped other than by being asked to.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// The configuration cannot work (bad URL, TLS files, token, slots, name).
    #[error("{0}")]
    Config(String),
    /// The coordinator refused this worker; retrying would not help.
    #[error("the coordinator refused this worker ({code:?}): {message}")]
    Refused {
        /// The gRPC status code of the refusal.
        code: tonic::Code,
        /// The coordinator's explanation.
        message: String,
    },
    /// Anything else that stops the worker (a port that cannot be bound, no threads).
    #[error("{0}")]
    Fatal(String),
}

impl From<TransportError> for WorkerError {
    /// A token, URL or TLS file that cannot work is a configuration error.
    fn from(e: TransportError) -> WorkerError {
        WorkerError::Config(e.to_string())
    }
}

/// A worker ready to run: its configuration validated, its endpoint built, its health
/// endpoint (if any) listening and reporting NOT_SERVING.
pub struct Worker {
    endpoint: Endpoint,
    context: Context,
    health: Option<health::HealthServer>,
}

impl std::fmt::Debug for Worker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Worker")
            .field("coordinator", &self.context.url)
            .field("slots", &self.context.slots)
            .field("name", &self.context.name)
            .field("trivial", &self.context.trivial)
            .field("health_addr", &self.health_addr())
            .finish_non_exhaustive()
    }
}

impl Worker {
    /// Validates `config`, reads its files, starts the simulation pool and binds the health
    /// endpoint. Must be called within a tokio runtime.
    pub async fn bind(config: WorkerConfig) -> Result<Worker, WorkerError> {
        if !(1..=config::MAX_SLOTS).contains(&config.slots) {
            return Err(WorkerError::Config(format!(
                "slots = {} is out of range: 1 to {}",
                config.slots,
                config::MAX_SLOTS
            )));
        }
        if config.name.len() > config::MAX_NAME_BYTES {
            return Err(WorkerError::Config(format!(
                "the name is {} bytes long, at most {} are allowed",
                config.name.len(),
                config::MAX_NAME_BYTES
            )));
        }
        let endpoint = transport::client_endpoint(
            &config.coordinator,
            config.ca_cert.as_deref(),
            config.tls_domain.as_deref(),
            connect::SETTINGS,
        )?;
        let auth = config.token.as_deref().map(transport::bearer).transpose()?;
        let pool = if config.trivial {
            None
        } else {
            Some(pool::Pool::new(config.slots as usize)?)
        };
        let health = match config.health_listen {
            Some(addr) => Some(health::HealthServer::bind(addr).await?),
            None => None,
        };
        let context = Context {
            url: config.coordinator.trim().to_owned(),
            slots: config.slots,
            name: config.name,
            trivial: config.trivial,
            auth,
            pool,
            health: health.as_ref().map(health::HealthServer::status),
        };
        Ok(Worker {
            endpoint,
            context,
            health,
        })
    }

    /// The address of the health endpoint, when there is one.
    pub fn health_addr(&self) -> Option<SocketAddr> {
        self.health.as_ref().map(health::HealthServer::addr)
    }

    /// Connects, serves sessions and reconnects after each lost one, until `shutdown` is
    /// cancelled (`Ok`) or the coordinator refuses the worker (`Err`). Simulations still
    /// running at shutdown are abandoned (their pool threads finish them in the background).
    pub async fn run(self, shutdown: CancellationToken) -> Result<(), WorkerError> {
        let ctx = &self.context;
        let mut backoff = connect::Backoff::new();
        let mut welcomed_once = false;
        tracing::info!(
            slots = ctx.slots,
            name = %ctx.name,
            trivial = ctx.trivial,
            "worker dialling {}",
            ctx.url
        );
        loop {
            let connected = tokio::select! {
                biased;
                () = shutdown.cancelled() => return Ok(()),
                connected = self.endpoint.connect() => connected,
            };
            match connected {
                Err(e) => {
                    tracing::warn!(
                        "cannot reach the coordinator at {}: {}",
                        ctx.url,
                        transport::error_chain(&e)
                    );
                }
                Ok(channel) => match session::run(ctx, channel, &shutdown, welcomed_once).await {
                    SessionEnd::Shutdown => return Ok(()),
                    SessionEnd::Refused(e) => return Err(e),
                    SessionEnd::Lost { welcomed, reason } => {
                        if welcomed {
                            welcomed_once = true;
                            backoff.reset();
                        }
                        tracing::warn!("session with the coordinator lost: {reason}");
                    }
                },
            }
            let delay = backoff.next_delay();
            tracing::warn!(
                attempt = backoff.attempts(),
                "reconnecting to the coordinator at {} in {} ms",
                ctx.url,
                delay.as_millis()
            );
            tokio::select! {
                biased;
                () = shutdown.cancelled() => return Ok(()),
                () = tokio::time::sleep(delay) => {}
            }
        }
    }
}

/// The whole worker: [`Worker::bind`] then [`Worker::run`].
pub async fn run(config: WorkerConfig, shutdown: CancellationToken) -> Result<(), WorkerError> {
    Worker::bind(config).await?.run(shutdown).await
}
