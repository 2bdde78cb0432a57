//! The design service (`arlequin serve`): the Jobs and Work gRPC services over one store,
//! with token authentication, optional TLS, limits, health and a clean shutdown.
//!
//! - [`dispatch`]: task queues, worker credit, leases, fair sharing, verification by
//!   re-execution, the remote evaluator; [`faults`]: result checks and quarantine.
//! - [`manager`]: jobs on the shared engine, resumed at start-up.
//! - [`jobs`], [`work`]: the two gRPC services; [`spec`]: wire specs, validation, limits.
//! - [`auth`]: the shared-token check.
//!
//! Shutdown (SIGTERM, Ctrl-C, or the token given to [`serve`]): health turns NOT_SERVING, the
//! dispatcher closes (each job's batch in progress ends, what it recorded is flushed, the job
//! stays resumable), every stream handler ends its stream (tonic's graceful shutdown would wait
//! for them forever otherwise), the job tasks are awaited and the store is flushed.

pub mod auth;
pub mod dispatch;
pub mod faults;
pub mod jobs;
pub mod manager;
pub mod remote;
pub mod spec;
pub mod wire_check;
pub mod work;

use crate::store::Store;
use dispatch::{DispatchConfig, Dispatcher};
use manager::JobManager;
use proto::v1::jobs_server::JobsServer;
use proto::v1::work_server::WorkServer;
use std::net::SocketAddr;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;
use tokio::net::TcpListener;
use tokio_util::sync::CancellationToken;
use tokio_util::task::TaskTracker;
use tonic::codegen::http;
use tonic::service::interceptor::InterceptedService;
use tonic::transport::{Identity, Server, ServerTlsConfig};

/// Everything `arlequin serve` is configured with.
#[derive(Debug, Clone)]
pub struct ServeConfig {
    /// The store directory.
    pub store: PathBuf,
    /// The shared token clients and workers must present (none: no authentication).
    pub token: Option<String>,
    /// TLS certificate and key (PEM files); none: plain HTTP/2.
    pub tls: Option<(PathBuf, PathBuf)>,
    /// Limits on jobs.
    pub limits: spec::Limits,
    /// Dispatch settings.
    pub dispatch: DispatchConfig,
    /// Largest message accepted, in bytes.
    pub max_message_bytes: usize,
    /// How long the shutdown waits for jobs to stop.
    pub drain_timeout: Duration,
}

impl ServeConfig {
    /// Defaults for a store directory.
    pub fn new(store: PathBuf) -> ServeConfig {
        ServeConfig {
            store,
            token: None,
            tls: None,
            limits: spec::Limits::default(),
            dispatch: DispatchConfig::default(),
            max_message_bytes: 4 << 20,
            drain_timeout: Duration::from_secs(10),
        }
    }
}

/// Why the service could not start or stopped badly.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The store could not be opened.
    #[error(transparent)]
    Store(#[from] crate::store::StoreError),
    /// A TLS file could not be read.
    #[error("cannot read {path}: {source}")]
    TlsFile {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The transport failed.
    #[error("transport error: {0}")]
    Transport(#[from] tonic::transport::Error),
}

/// Serves on `listener` until `shutdown` is cancelled, then drains and returns.
pub async fn serve(
    config: ServeConfig,
    listener: TcpListener,
    shutdown: CancellationToken,
) -> Result<(), ServeError> {
    let store = Arc::new(Store::open(&config.store)?);
    tracing::info!(
        evaluations = store.evaluation_count(),
        "store opened at {}",
        config.store.display()
    );
    let tracker = TaskTracker::new();
    let dispatcher = Dispatcher::new(config.dispatch);
    let leases = tokio::spawn(Arc::clone(&dispatcher).watch_leases(shutdown.clone()));
    let manager = JobManager::new(Arc::clone(&store), Arc::clone(&dispatcher), tracker.clone());
    let resumed = manager.resume_all()?;
    if !resumed.is_empty() {
        tracing::info!(?resumed, "resumed unfinished jobs");
    }

    let check = auth::TokenCheck::new(config.token.clone());
    let jobs = jobs::JobsService::new(Arc::clone(&manager), config.limits, shutdown.clone());
    let work = work::WorkService::new(Arc::clone(&dispatcher), shutdown.clone(), tracker.clone());
    let jobs = JobsServer::new(jobs)
        .max_decoding_message_size(config.max_message_bytes)
        .max_encoding_message_size(config.max_message_bytes);
    let work = WorkServer::new(work)
        .max_decoding_message_size(config.max_message_bytes)
        .max_encoding_message_size(64 << 20);
    let (health, health_service) = tonic_health::server::health_reporter();
    health.set_serving::<JobsServer<jobs::JobsService>>().await;
    health.set_serving::<WorkServer<work::WorkService>>().await;

    let mut builder = Server::builder()
        .layer(tower::util::MapResponseLayer::new(
            oversized_is_resource_exhausted,
        ))
        .http2_keepalive_interval(Some(Duration::from_secs(5)))
        .http2_keepalive_timeout(Some(Duration::from_secs(3)))
        .tcp_keepalive(Some(Duration::from_secs(30)));
    if let Some((cert, key)) = &config.tls {
        let read = |path: &PathBuf| {
            std::fs::read(path).map_err(|source| ServeError::TlsFile {
                path: path.clone(),
                source,
            })
        };
        let identity = Identity::from_pem(read(cert)?, read(key)?);
        builder = builder.tls_config(ServerTlsConfig::new().identity(identity))?;
    }
    let addr: Option<SocketAddr> = listener.local_addr().ok();
    tracing::info!(?addr, store = %config.store.display(), "serving");
    let incoming = tokio_stream::wrappers::TcpListenerStream::new(listener);
    let stopping = {
        let shutdown = shutdown.clone();
        let health = health.clone();
        let dispatcher = Arc::clone(&dispatcher);
        async move {
            shutdown.cancelled().await;
            tracing::info!("shutting down: draining jobs and streams");
            health
                .set_not_serving::<JobsServer<jobs::JobsService>>()
                .await;
            health
                .set_not_serving::<WorkServer<work::WorkService>>()
                .await;
            dispatcher.close();
        }
    };
    let served = builder
        .add_service(health_service)
        .add_service(InterceptedService::new(jobs, check.clone()))
        .add_service(InterceptedService::new(work, check))
        .serve_with_incoming_shutdown(incoming, stopping)
        .await;
    // Also when the transport failed: stop the jobs cleanly.
    shutdown.cancel();
    dispatcher.close();
    tracker.close();
    if tokio::time::timeout(config.drain_timeout, tracker.wait())
        .await
        .is_err()
    {
        tracing::warn!("some jobs did not stop in time; the store keeps what was flushed");
    }
    let _ = leases.await;
    store.flush_async().await?;
    tracing::info!(evaluations = store.evaluation_count(), "stopped");
    served.map_err(ServeError::from)
}

/// tonic answers a request over the decoding limit with OUT_OF_RANGE; gRPC's status-code
/// guide names RESOURCE_EXHAUSTED for a message larger than the limit, and that is what clients
/// of this service are told to expect. The status travels in the `grpc-status` header of the
/// (trailers-only) response, so it is rewritten there.
fn oversized_is_resource_exhausted<B>(mut response: http::Response<B>) -> http::Response<B> {
    let headers = response.headers_mut();
    let out_of_range = headers.get("grpc-status").is_some_and(|v| v == "11");
    let oversized = headers
        .get("grpc-message")
        .and_then(|m| m.to_str().ok())
        .is_some_and(|m| m.contains("message%20length%20too%20large"));
    if out_of_range && oversized {
        headers.insert("grpc-status", http::HeaderValue::from_static("8"));
    }
    response
}
