//! The worker's gRPC health endpoint (standard `grpc.health.v1`, SERVING only while a session
//! with the coordinator is established) and the client check behind `arlequin-worker health`.

use crate::WorkerError;
use proto::transport::{self, TransportError, error_chain};
use std::net::SocketAddr;
use std::time::Duration;
use tokio_stream::wrappers::TcpListenerStream;
use tokio_util::sync::{CancellationToken, DropGuard};
use tonic_health::ServingStatus;
use tonic_health::server::HealthReporter;

/// The overall service name of the gRPC health protocol.
const OVERALL: &str = "";

/// Sets the status reported by a health endpoint; cheap to clone.
#[derive(Debug, Clone)]
pub struct HealthStatus {
    reporter: HealthReporter,
}

impl HealthStatus {
    /// Reports SERVING (`true`) or NOT_SERVING (`false`) for the overall service "".
    pub async fn set_serving(&self, serving: bool) {
        let status = if serving {
            ServingStatus::Serving
        } else {
            ServingStatus::NotServing
        };
        self.reporter.set_service_status(OVERALL, status).await;
    }
}

/// A running health endpoint; it stops when this is dropped.
#[derive(Debug)]
pub struct HealthServer {
    addr: SocketAddr,
    status: HealthStatus,
    _stop: DropGuard,
}

impl HealthServer {
    /// Binds `addr` (port 0 picks a free port) and serves the health service on it, reporting
    /// NOT_SERVING until told otherwise.
    pub async fn bind(addr: SocketAddr) -> Result<HealthServer, WorkerError> {
        let listener = tokio::net::TcpListener::bind(addr).await.map_err(|e| {
            WorkerError::Fatal(format!("cannot listen for health checks on {addr}: {e}"))
        })?;
        let addr = listener
            .local_addr()
            .map_err(|e| WorkerError::Fatal(format!("health listener: {e}")))?;
        let (reporter, service) = tonic_health::server::health_reporter();
        let status = HealthStatus { reporter };
        status.set_serving(false).await;
        let stop = CancellationToken::new();
        let stopped = stop.clone();
        tokio::spawn(async move {
            let served = tonic::transport::Server::builder()
                .add_service(service)
                .serve_with_incoming_shutdown(
                    TcpListenerStream::new(listener),
                    stopped.cancelled_owned(),
                )
                .await;
            if let Err(e) = served {
                tracing::error!("health endpoint on {addr} failed: {}", error_chain(&e));
            }
        });
        tracing::info!("serving gRPC health checks on {addr}");
        Ok(HealthServer {
            addr,
            status,
            _stop: stop.drop_guard(),
        })
    }

    /// The address it listens on.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// The handle that sets what it reports.
    pub fn status(&self) -> HealthStatus {
        self.status.clone()
    }
}

/// Asks the health endpoint at `addr` (`HOST:PORT` or an `http://` URL) for the overall
/// status, within `timeout`. `Ok(())` when it is SERVING; otherwise the reason.
pub async fn check(addr: &str, timeout: Duration) -> Result<(), String> {
    transport::health_check(addr, OVERALL, timeout)
        .await
        .map_err(|e| match e {
            TransportError::NotServing("NOT_SERVING") => {
                "not serving (no session with the coordinator)".to_owned()
            }
            e => e.to_string(),
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[tokio::test]
    async fn the_endpoint_follows_the_status() {
        let server = HealthServer::bind("127.0.0.1:0".parse().unwrap())
            .await
            .unwrap();
        let addr = server.addr().to_string();
        let t = Duration::from_secs(5);
        assert!(check(&addr, t).await.unwrap_err().contains("not serving"));
        server.status().set_serving(true).await;
        assert_eq!(check(&addr, t).await, Ok(()));
        server.status().set_serving(false).await;
        assert!(check(&format!("http://{addr}"), t).await.is_err());
        drop(server);
        tokio::time::sleep(Duration::from_millis(100)).await;
        assert!(check(&addr, Duration::from_millis(500)).await.is_err());
    }
}
