//! Reaching the coordinator: the client endpoint (timeouts, keep-alives, TLS), the bearer
//! token, and the jittered exponential backoff between connection attempts.

use crate::{WorkerConfig, WorkerError};
use std::path::Path;
use std::time::{Duration, SystemTime, UNIX_EPOCH};
use tonic::metadata::{AsciiMetadataValue, MetadataValue};
use tonic::transport::{Certificate, ClientTlsConfig, Endpoint};

/// How long one TCP (and TLS) connection attempt may take.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// Interval of HTTP/2 pings, which detect a coordinator that vanished without closing.
pub const KEEP_ALIVE_INTERVAL: Duration = Duration::from_secs(10);
/// How long an HTTP/2 ping may stay unanswered before the connection is dropped.
pub const KEEP_ALIVE_TIMEOUT: Duration = Duration::from_secs(10);
/// TCP keep-alive of the connection.
pub const TCP_KEEPALIVE: Duration = Duration::from_secs(30);
/// Largest message the worker accepts from the coordinator.
pub const MAX_DECODING_MESSAGE_SIZE: usize = 64 * 1024 * 1024;

/// First delay before reconnecting.
pub const BACKOFF_START: Duration = Duration::from_millis(200);
/// Longest delay before reconnecting (before jitter).
pub const BACKOFF_CAP: Duration = Duration::from_secs(5);

/// Builds the endpoint of the coordinator: plain HTTP/2 for `http://`, TLS with the given CA
/// for `https://` (which needs `ca_cert`). Reads the CA file.
pub fn endpoint(config: &WorkerConfig) -> Result<Endpoint, WorkerError> {
    let url = config.coordinator.trim();
    let https = url.starts_with("https://");
    if !https && !url.starts_with("http://") {
        return Err(WorkerError::Config(format!(
            "coordinator URL {url:?} must start with http:// or https://"
        )));
    }
    let endpoint = Endpoint::from_shared(url.to_owned())
        .map_err(|e| WorkerError::Config(format!("coordinator URL {url:?}: {}", chain(&e))))?
        .connect_timeout(CONNECT_TIMEOUT)
        .http2_keep_alive_interval(KEEP_ALIVE_INTERVAL)
        .keep_alive_timeout(KEEP_ALIVE_TIMEOUT)
        .keep_alive_while_idle(true)
        .tcp_keepalive(Some(TCP_KEEPALIVE));
    match (&config.ca_cert, https) {
        (None, false) => {
            if config.tls_domain.is_some() {
                return Err(WorkerError::Config(
                    "--tls-domain needs --ca-cert and an https:// coordinator URL".into(),
                ));
            }
            Ok(endpoint)
        }
        (None, true) => Err(WorkerError::Config(format!(
            "coordinator URL {url:?} is https:// but no --ca-cert FILE (PEM) is given to verify it"
        ))),
        (Some(_), false) => Err(WorkerError::Config(format!(
            "--ca-cert is given but coordinator URL {url:?} is not https://"
        ))),
        (Some(path), true) => {
            let pem = std::fs::read(path).map_err(|e| {
                WorkerError::Config(format!("cannot read --ca-cert {}: {e}", path.display()))
            })?;
            // tonic skips what is not a certificate, which would leave no trust anchor at all.
            if !String::from_utf8_lossy(&pem).contains("-----BEGIN CERTIFICATE-----") {
                return Err(WorkerError::Config(format!(
                    "--ca-cert {} holds no PEM certificate",
                    path.display()
                )));
            }
            let mut tls = ClientTlsConfig::new().ca_certificate(Certificate::from_pem(pem));
            if let Some(domain) = &config.tls_domain {
                tls = tls.domain_name(domain.clone());
            }
            endpoint.tls_config(tls).map_err(|e| {
                WorkerError::Config(format!("--ca-cert {}: {}", path.display(), chain(&e)))
            })
        }
    }
}

/// The `authorization` metadata value for a token (`Bearer <token>`).
pub fn bearer(token: &str) -> Result<AsciiMetadataValue, WorkerError> {
    MetadataValue::try_from(format!("Bearer {token}"))
        .map_err(|_| WorkerError::Config("the token must be printable ASCII".into()))
}

/// Reads a token file; its content is trimmed and must not be empty.
pub fn read_token_file(path: &Path) -> Result<String, WorkerError> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        WorkerError::Config(format!("cannot read token file {}: {e}", path.display()))
    })?;
    let token = text.trim();
    if token.is_empty() {
        return Err(WorkerError::Config(format!(
            "token file {} is empty",
            path.display()
        )));
    }
    Ok(token.to_owned())
}

/// An error and its sources, `outer: inner: innermost` (tonic's errors say little at the top).
pub fn chain(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(e) = source {
        let s = e.to_string();
        if !text.contains(&s) {
            text.push_str(": ");
            text.push_str(&s);
        }
        source = e.source();
    }
    text
}

/// Exponential backoff between connection attempts: 200 ms, doubling, at most 5 s, each delay
/// lengthened by up to a quarter at random, so that workers restarted together spread out.
#[derive(Debug)]
pub struct Backoff {
    base: Duration,
    attempt: u64,
    seed: u64,
}

impl Backoff {
    /// A backoff at its first delay, its jitter seeded from the process id and the clock.
    pub fn new() -> Backoff {
        let nanos = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |d| d.as_nanos() as u64);
        Backoff {
            base: BACKOFF_START,
            attempt: 0,
            seed: sim_core::rng::mix64(nanos ^ (u64::from(std::process::id()) << 32)),
        }
    }

    /// Back to the first delay (after a session was established).
    pub fn reset(&mut self) {
        self.base = BACKOFF_START;
    }

    /// The number of delays handed out so far.
    pub fn attempts(&self) -> u64 {
        self.attempt
    }

    /// The next delay: the current base plus up to 25 % jitter; the base then doubles.
    pub fn next_delay(&mut self) -> Duration {
        self.attempt += 1;
        let r = sim_core::rng::mix64(self.seed.wrapping_add(self.attempt));
        let fraction = (r >> 11) as f64 / (1u64 << 53) as f64;
        let delay = self.base + self.base.mul_f64(0.25 * fraction);
        self.base = (self.base * 2).min(BACKOFF_CAP);
        delay
    }
}

impl Default for Backoff {
    fn default() -> Backoff {
        Backoff::new()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backoff_doubles_up_to_the_cap_with_bounded_jitter() {
        let mut b = Backoff::new();
        let mut base = BACKOFF_START;
        for _ in 0..12 {
            let d = b.next_delay();
            assert!(d >= base && d <= base + base / 4, "{d:?} vs base {base:?}");
            base = (base * 2).min(BACKOFF_CAP);
        }
        b.reset();
        assert!(b.next_delay() < BACKOFF_START * 2);
        assert_eq!(b.attempts(), 13);
    }

    #[test]
    fn https_needs_a_ca_certificate() {
        let config = WorkerConfig::new("https://coordinator.example:50051");
        let e = endpoint(&config).unwrap_err().to_string();
        assert!(e.contains("--ca-cert"), "{e}");
        let config = WorkerConfig {
            ca_cert: Some("/nonexistent/ca.pem".into()),
            ..WorkerConfig::new("http://127.0.0.1:1")
        };
        assert!(endpoint(&config).unwrap_err().to_string().contains("https"));
        let config = WorkerConfig::new("ftp://127.0.0.1:1");
        assert!(endpoint(&config).is_err());
        assert!(endpoint(&WorkerConfig::new("http://127.0.0.1:1")).is_ok());
    }

    #[test]
    fn token_files_are_trimmed() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("token");
        std::fs::write(&path, "  abc.def\n").unwrap();
        assert_eq!(read_token_file(&path).unwrap(), "abc.def");
        std::fs::write(&path, " \n").unwrap();
        assert!(
            read_token_file(&path)
                .unwrap_err()
                .to_string()
                .contains("empty")
        );
        assert_eq!(bearer("abc").unwrap(), "Bearer abc");
        assert!(bearer("a\nb").is_err());
    }
}
