//! What a worker is told to do ([`WorkerConfig`]) and its defaults (slots, name).

use std::net::SocketAddr;
use std::path::PathBuf;

/// The coordinator a worker dials when it is told none.
pub const DEFAULT_COORDINATOR: &str = "http://127.0.0.1:50051";

/// The largest number of slots a worker may announce (the API's limit).
pub const MAX_SLOTS: u32 = 4096;

/// The longest worker name the API accepts, in bytes.
pub const MAX_NAME_BYTES: usize = 256;

/// Everything one worker process needs: where to dial, how much to take on, how to identify
/// and authenticate itself, and whether to serve a health endpoint.
#[derive(Clone)]
pub struct WorkerConfig {
    /// Coordinator URL, `http://HOST:PORT` or `https://HOST:PORT` (the latter needs `ca_cert`).
    pub coordinator: String,
    /// Runs evaluated at once (1 to [`MAX_SLOTS`]); also the size of the simulation pool.
    pub slots: u32,
    /// Name announced in Hello, for the coordinator's logs (at most [`MAX_NAME_BYTES`]).
    pub name: String,
    /// Bearer token sent as `authorization: Bearer <token>` on the session call.
    pub token: Option<String>,
    /// PEM file of the CA that signed the coordinator's certificate: enables TLS.
    pub ca_cert: Option<PathBuf>,
    /// Name to verify the coordinator's certificate against (default: the URL's host).
    pub tls_domain: Option<String>,
    /// Where to serve the gRPC health service (SERVING only while the session is established).
    pub health_listen: Option<SocketAddr>,
    /// Answer every task at once with a pseudo-score derived from its key instead of
    /// simulating (for measuring the coordinator's capacity; never for real designs).
    pub trivial: bool,
}

impl WorkerConfig {
    /// A configuration for `coordinator` with the defaults: one slot per available core, the
    /// default name, no token, no TLS, no health endpoint, real simulations.
    pub fn new(coordinator: impl Into<String>) -> WorkerConfig {
        WorkerConfig {
            coordinator: coordinator.into(),
            slots: default_slots(),
            name: default_name(),
            token: None,
            ca_cert: None,
            tls_domain: None,
            health_listen: None,
            trivial: false,
        }
    }
}

impl Default for WorkerConfig {
    fn default() -> WorkerConfig {
        WorkerConfig::new(DEFAULT_COORDINATOR)
    }
}

impl std::fmt::Debug for WorkerConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("WorkerConfig")
            .field("coordinator", &self.coordinator)
            .field("slots", &self.slots)
            .field("name", &self.name)
            .field("token", &self.token.as_ref().map(|_| "<redacted>"))
            .field("ca_cert", &self.ca_cert)
            .field("tls_domain", &self.tls_domain)
            .field("health_listen", &self.health_listen)
            .field("trivial", &self.trivial)
            .finish()
    }
}

/// One slot per available core, within 1..=[`MAX_SLOTS`].
pub fn default_slots() -> u32 {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    u32::try_from(cores)
        .unwrap_or(MAX_SLOTS)
        .clamp(1, MAX_SLOTS)
}

/// The host name (from `/etc/hostname`, else `$HOSTNAME`, else `worker`) and the process id,
/// as `HOST-PID`, within [`MAX_NAME_BYTES`].
pub fn default_name() -> String {
    let host = std::fs::read_to_string("/etc/hostname")
        .ok()
        .map(|h| h.trim().to_owned())
        .filter(|h| !h.is_empty())
        .or_else(|| {
            std::env::var("HOSTNAME")
                .ok()
                .map(|h| h.trim().to_owned())
                .filter(|h| !h.is_empty())
        })
        .unwrap_or_else(|| "worker".to_owned());
    let suffix = format!("-{}", std::process::id());
    let mut end = host.len().min(MAX_NAME_BYTES - suffix.len());
    while !host.is_char_boundary(end) {
        end -= 1;
    }
    format!("{}{suffix}", &host[..end])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_within_the_api_limits() {
        let config = WorkerConfig::default();
        assert!((1..=MAX_SLOTS).contains(&config.slots));
        assert!(!config.name.is_empty() && config.name.len() <= MAX_NAME_BYTES);
        assert!(config.name.ends_with(&format!("-{}", std::process::id())));
        assert_eq!(config.coordinator, DEFAULT_COORDINATOR);
    }

    #[test]
    fn debug_hides_the_token() {
        let config = WorkerConfig {
            token: Some("s3cret".into()),
            ..WorkerConfig::default()
        };
        let text = format!("{config:?}");
        assert!(!text.contains("s3cret") && text.contains("redacted"));
    }
}
