//! The connection code of the coordinator's CLI and service and of the worker, written once.
//!
//! Token resolution ([`resolve_token`], [`bearer`]), the client endpoint with TLS, timeouts and
//! keep-alives ([`client_endpoint`]), error chains ([`error_chain`]), the health check client
//! ([`health_check`]) and the SIGINT/SIGTERM [`shutdown_signal`]. Callers map
//! [`TransportError`] into their own errors (exit code 2 when [`TransportError::is_input`]).

use std::future::Future;
use std::path::{Path, PathBuf};
use std::time::Duration;
use tonic::metadata::{AsciiMetadataValue, MetadataValue};
use tonic::transport::{Certificate, ClientTlsConfig, Endpoint};
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::{HealthCheckRequest, health_client::HealthClient};

/// Why a connection could not be set up; every message names the flag or file at fault and
/// what is allowed.
#[derive(Debug, thiserror::Error)]
pub enum TransportError {
    /// Both a token and a token file were given.
    #[error(
        "give the token with {} ({}) or {} ({}), not both",
        .0.token, .0.token_env, .0.file, .0.file_env
    )]
    TokenTwice(TokenFlags),
    /// The token file cannot be read.
    #[error("cannot read {flag} {}: {source}", .path.display())]
    TokenFileUnreadable {
        /// The option that named the file.
        flag: &'static str,
        /// The file.
        path: PathBuf,
        /// Why it cannot be read.
        source: std::io::Error,
    },
    /// The token file (named by the option) holds only white space.
    #[error("{} {}: the file is empty", .0, .1.display())]
    TokenFileEmpty(&'static str, PathBuf),
    /// The token given with the option is only white space.
    #[error("{0}: the token is empty")]
    TokenEmpty(&'static str),
    /// The token cannot be sent in a header.
    #[error("the token holds characters not allowed in a header (printable ASCII only)")]
    TokenNotAscii,
    /// The URL is neither `http://` nor `https://`.
    #[error("--coordinator {0}: the URL must start with http:// or https://")]
    UrlScheme(String),
    /// The URL cannot be parsed.
    #[error("--coordinator {url}: {reason}")]
    UrlInvalid {
        /// The URL.
        url: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An `https://` URL without a CA certificate to verify the coordinator with.
    #[error(
        "--coordinator {0}: an https:// coordinator needs --ca-cert FILE (the PEM \
         certificate of the authority that signed its certificate)"
    )]
    CaCertMissing(String),
    /// A CA certificate with an `http://` URL.
    #[error("--ca-cert is for TLS: use an https:// URL instead of --coordinator {0}")]
    CaCertWithoutTls(String),
    /// A TLS domain without TLS.
    #[error("--tls-domain needs --ca-cert and an https:// coordinator URL")]
    TlsDomainWithoutCaCert,
    /// The CA certificate file cannot be read.
    #[error("cannot read --ca-cert {}: {source}", .path.display())]
    CaCertUnreadable {
        /// The file.
        path: PathBuf,
        /// Why it cannot be read.
        source: std::io::Error,
    },
    /// The CA certificate file holds no PEM certificate (tonic would skip it silently).
    #[error("--ca-cert {} holds no PEM certificate", .0.display())]
    CaCertNotPem(PathBuf),
    /// TLS cannot be configured with the CA certificate.
    #[error("--ca-cert {}: {reason}", .path.display())]
    Tls {
        /// The file.
        path: PathBuf,
        /// What TLS said.
        reason: String,
    },
    /// The address of a health check is not a valid address.
    #[error("--addr {addr}: {reason}")]
    HealthAddress {
        /// The address.
        addr: String,
        /// What is wrong with it.
        reason: String,
    },
    /// The health endpoint cannot be reached.
    #[error("cannot reach {url}: {reason}")]
    HealthUnreachable {
        /// The URL dialled.
        url: String,
        /// Why.
        reason: String,
    },
    /// The health endpoint answered the check with an error.
    #[error("health check failed: {message}")]
    HealthFailed {
        /// The gRPC code of the answer.
        code: tonic::Code,
        /// Its message.
        message: String,
    },
    /// The health endpoint reported a status other than SERVING (`NOT_SERVING`, `UNKNOWN`...).
    #[error("not serving: {0}")]
    NotServing(&'static str),
    /// The health endpoint did not answer in time.
    #[error("no answer from {url} within {timeout:?}")]
    HealthTimeout {
        /// The URL dialled.
        url: String,
        /// How long it was given.
        timeout: Duration,
    },
}

impl TransportError {
    /// Whether the error is in the input (flags, files: exit code 2) rather than in the world
    /// (a health endpoint that does not serve: exit code 1).
    pub fn is_input(&self) -> bool {
        !matches!(
            self,
            TransportError::HealthUnreachable { .. }
                | TransportError::HealthFailed { .. }
                | TransportError::NotServing { .. }
                | TransportError::HealthTimeout { .. }
        )
    }
}

/// The names of the two token options and their variables, for messages.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TokenFlags {
    /// The option giving the token itself.
    pub token: &'static str,
    /// Its environment variable.
    pub token_env: &'static str,
    /// The option naming a token file.
    pub file: &'static str,
    /// Its environment variable.
    pub file_env: &'static str,
}

impl TokenFlags {
    /// `--token` (`ARLEQUIN_TOKEN`) and `--token-file` (`ARLEQUIN_TOKEN_FILE`), as every
    /// arlequin command names them.
    pub const ARLEQUIN: TokenFlags = TokenFlags {
        token: "--token",
        token_env: "ARLEQUIN_TOKEN",
        file: "--token-file",
        file_env: "ARLEQUIN_TOKEN_FILE",
    };
}

/// The token from `token` or from the file `file`, not both; surrounding white space is
/// dropped and an empty token is refused. `None` when neither is given.
pub fn resolve_token(
    token: Option<&str>,
    file: Option<&Path>,
    flags: TokenFlags,
) -> Result<Option<String>, TransportError> {
    match (token, file) {
        (Some(_), Some(_)) => Err(TransportError::TokenTwice(flags)),
        (Some(t), None) => match t.trim() {
            "" => Err(TransportError::TokenEmpty(flags.token)),
            t => Ok(Some(t.to_owned())),
        },
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path).map_err(|source| {
                TransportError::TokenFileUnreadable {
                    flag: flags.file,
                    path: path.to_owned(),
                    source,
                }
            })?;
            match text.trim() {
                "" => Err(TransportError::TokenFileEmpty(flags.file, path.to_owned())),
                t => Ok(Some(t.to_owned())),
            }
        }
        (None, None) => Ok(None),
    }
}

/// The `authorization` metadata value for `token`: `Bearer <token>`.
pub fn bearer(token: &str) -> Result<AsciiMetadataValue, TransportError> {
    MetadataValue::try_from(format!("Bearer {token}")).map_err(|_| TransportError::TokenNotAscii)
}

/// The timeouts and keep-alives of a client connection.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EndpointSettings {
    /// Longest wait for the TCP (and TLS) connection.
    pub connect_timeout: Duration,
    /// Interval of the HTTP/2 pings that detect a dead connection.
    pub keep_alive_interval: Duration,
    /// How long a ping may stay unanswered before the connection is dropped.
    pub keep_alive_timeout: Duration,
    /// Whether to ping also while no call is in flight.
    pub keep_alive_while_idle: bool,
    /// TCP keep-alive of the connection (none: the system's default).
    pub tcp_keepalive: Option<Duration>,
}

/// The endpoint of a coordinator at `url`: plain HTTP/2 for `http://`, TLS verified with the
/// PEM authority `ca_cert` (read here; required) for `https://`, the certificate checked
/// against `tls_domain` if given (else the URL's host).
pub fn client_endpoint(
    url: &str,
    ca_cert: Option<&Path>,
    tls_domain: Option<&str>,
    settings: EndpointSettings,
) -> Result<Endpoint, TransportError> {
    let url = url.trim();
    let https = if url.starts_with("https://") {
        true
    } else if url.starts_with("http://") {
        false
    } else {
        return Err(TransportError::UrlScheme(url.to_owned()));
    };
    let endpoint = Endpoint::from_shared(url.to_owned())
        .map_err(|e| TransportError::UrlInvalid {
            url: url.to_owned(),
            reason: error_chain(&e),
        })?
        .connect_timeout(settings.connect_timeout)
        .http2_keep_alive_interval(settings.keep_alive_interval)
        .keep_alive_timeout(settings.keep_alive_timeout)
        .keep_alive_while_idle(settings.keep_alive_while_idle)
        .tcp_keepalive(settings.tcp_keepalive);
    match (ca_cert, https) {
        (None, false) if tls_domain.is_some() => Err(TransportError::TlsDomainWithoutCaCert),
        (None, false) => Ok(endpoint),
        (None, true) => Err(TransportError::CaCertMissing(url.to_owned())),
        (Some(_), false) => Err(TransportError::CaCertWithoutTls(url.to_owned())),
        (Some(path), true) => {
            let pem = std::fs::read(path).map_err(|source| TransportError::CaCertUnreadable {
                path: path.to_owned(),
                source,
            })?;
            // tonic skips what is not a certificate, which would leave no trust anchor at all.
            if !String::from_utf8_lossy(&pem).contains("-----BEGIN CERTIFICATE-----") {
                return Err(TransportError::CaCertNotPem(path.to_owned()));
            }
            let mut tls = ClientTlsConfig::new().ca_certificate(Certificate::from_pem(pem));
            if let Some(domain) = tls_domain {
                tls = tls.domain_name(domain);
            }
            endpoint.tls_config(tls).map_err(|e| TransportError::Tls {
                path: path.to_owned(),
                reason: error_chain(&e),
            })
        }
    }
}

/// An error and its causes, joined by ": ", each said once; tonic's own top layer
/// ("transport error") is dropped when its causes say more.
pub fn error_chain(error: &dyn std::error::Error) -> String {
    let mut parts = vec![error.to_string()];
    let mut source = error.source();
    while let Some(s) = source {
        let text = s.to_string();
        if !parts.iter().any(|p| p.contains(&text)) {
            parts.push(text);
        }
        source = s.source();
    }
    if parts.len() > 1 && parts[0] == "transport error" {
        parts.remove(0);
    }
    parts.join(": ")
}

/// Asks the gRPC health endpoint at `addr` (`HOST:PORT` or an `http://` URL) for the status of
/// `service` ("" for the whole server), within `timeout`: `Ok(())` when it is SERVING.
pub async fn health_check(
    addr: &str,
    service: &str,
    timeout: Duration,
) -> Result<(), TransportError> {
    let url = if addr.contains("://") {
        addr.to_owned()
    } else {
        format!("http://{addr}")
    };
    let endpoint = Endpoint::from_shared(url.clone())
        .map_err(|e| TransportError::HealthAddress {
            addr: addr.to_owned(),
            reason: error_chain(&e),
        })?
        .connect_timeout(timeout);
    let ask = async {
        let channel = endpoint
            .connect()
            .await
            .map_err(|e| TransportError::HealthUnreachable {
                url: url.clone(),
                reason: error_chain(&e),
            })?;
        let request = HealthCheckRequest {
            service: service.to_owned(),
        };
        let response = HealthClient::new(channel)
            .check(request)
            .await
            .map_err(|s| TransportError::HealthFailed {
                code: s.code(),
                message: s.message().to_owned(),
            })?;
        match response.into_inner().status() {
            ServingStatus::Serving => Ok(()),
            other => Err(TransportError::NotServing(other.as_str_name())),
        }
    };
    tokio::time::timeout(timeout, ask)
        .await
        .unwrap_or(Err(TransportError::HealthTimeout { url, timeout }))
}

/// The signal that asked a process to stop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Signal {
    /// SIGINT (Ctrl-C).
    Interrupt,
    /// SIGTERM (`docker stop`, `kill`, Slurm).
    Terminate,
}

/// Resolves at the first SIGINT or SIGTERM (on unix; Ctrl-C elsewhere), telling which. Its
/// handlers are registered when it is called (within a tokio runtime), not when it is first
/// polled, so that a signal arriving before a spawned task first runs is not lost; a handler
/// that cannot be registered is logged and never fires.
pub fn shutdown_signal() -> impl Future<Output = Signal> + Send + 'static {
    #[cfg(unix)]
    {
        use tokio::signal::unix::SignalKind;
        let interrupted = watch(SignalKind::interrupt(), "SIGINT");
        let terminated = watch(SignalKind::terminate(), "SIGTERM");
        async move {
            tokio::select! {
                () = interrupted => Signal::Interrupt,
                () = terminated => Signal::Terminate,
            }
        }
    }
    #[cfg(not(unix))]
    async {
        if let Err(e) = tokio::signal::ctrl_c().await {
            tracing::warn!("cannot watch Ctrl-C: {e}");
            std::future::pending::<()>().await;
        }
        Signal::Interrupt
    }
}

/// Registers a handler for `kind` now; the future resolves when the signal arrives (never if
/// the handler cannot be registered).
#[cfg(unix)]
fn watch(
    kind: tokio::signal::unix::SignalKind,
    name: &'static str,
) -> impl Future<Output = ()> + Send + 'static {
    let handler = tokio::signal::unix::signal(kind)
        .inspect_err(|e| tracing::warn!("cannot watch {name}: {e}"))
        .ok();
    async move {
        match handler {
            Some(mut handler) => {
                handler.recv().await;
            }
            None => std::future::pending().await,
        }
    }
}

#[cfg(test)]
mod tests;
