//! Reaching the coordinator: the settings of the client endpoint (timeouts, keep-alives; the
//! endpoint, TLS and token themselves are `proto::transport`'s), and the jittered exponential
//! backoff between connection attempts.

use proto::transport::EndpointSettings;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

/// How long one TCP (and TLS) connection attempt may take.
pub const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);
/// Interval of HTTP/2 pings, which detect a coordinator that vanished without closing.
pub const KEEP_ALIVE_INTERVAL: Duration = Duration::from_secs(10);
/// How long an HTTP/2 ping may stay unanswered before the connection is dropped.
pub const KEEP_ALIVE_TIMEOUT: Duration = Duration::from_secs(10);
/// TCP keep-alive of the connection.
pub const TCP_KEEPALIVE: Duration = Duration::from_secs(30);
/// The timeouts and keep-alives of the connection to the coordinator.
pub const SETTINGS: EndpointSettings = EndpointSettings {
    connect_timeout: CONNECT_TIMEOUT,
    keep_alive_interval: KEEP_ALIVE_INTERVAL,
    keep_alive_timeout: KEEP_ALIVE_TIMEOUT,
    keep_alive_while_idle: true,
    tcp_keepalive: Some(TCP_KEEPALIVE),
};
/// Largest message the worker accepts from the coordinator.
pub const MAX_DECODING_MESSAGE_SIZE: usize = 64 * 1024 * 1024;

/// First delay before reconnecting.
pub const BACKOFF_START: Duration = Duration::from_millis(200);
/// Longest delay before reconnecting (before jitter).
pub const BACKOFF_CAP: Duration = Duration::from_secs(5);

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
}
