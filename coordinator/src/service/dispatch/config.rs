//! The dispatcher's settings and counters.

use std::time::Duration;

/// Dispatch settings.
#[derive(Debug, Clone, Copy)]
pub struct DispatchConfig {
    /// Shortest lease of a task.
    pub min_lease: Duration,
    /// A lease lasts this many times the median run time, if that is longer than `min_lease`.
    pub lease_factor: u32,
    /// A worker that sent nothing (results or heartbeats) for this long is dropped.
    pub worker_timeout: Duration,
    /// Refused results after which a worker is quarantined.
    pub max_faults: u32,
    /// How long a quarantined worker's name is refused.
    pub quarantine_for: Duration,
    /// Largest number of tasks in one message.
    pub max_batch: usize,
    /// Share of the results verified by re-execution, in [0, 1] ([`Sampling`]: 0 off, 1 all).
    pub verify_fraction: f64,
    /// How the coordinator evaluates a key itself.
    pub local: LocalEvaluation,
}

/// How the coordinator evaluates a key itself (to settle a refused result or to re-execute
/// one).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LocalEvaluation {
    /// The simulation (sim-core): what any honest worker computes.
    #[default]
    Simulate,
    /// The pseudo-score of `arlequin-worker --trivial` (for benchmarks of trivial workers).
    Pseudo,
}

impl Default for DispatchConfig {
    fn default() -> Self {
        DispatchConfig {
            min_lease: Duration::from_secs(10),
            lease_factor: 10,
            worker_timeout: Duration::from_secs(10),
            max_faults: 3,
            quarantine_for: Duration::from_secs(600),
            max_batch: 256,
            verify_fraction: 0.01,
            local: LocalEvaluation::Simulate,
        }
    }
}

/// Counters for logs and benchmarks.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DispatchStats {
    /// Tasks sent to workers (re-sends included).
    pub dispatched: u64,
    /// Tasks completed (first valid result).
    pub completed: u64,
    /// Tasks put back in a queue (worker lost, lease expired, result refused).
    pub requeued: u64,
    /// Results refused as a worker's fault.
    pub faults: u64,
    /// Workers quarantined.
    pub quarantined: u64,
    /// Keys the coordinator evaluated itself to settle a refused result.
    pub confirmed_locally: u64,
    /// Results dropped as late, duplicate or not assigned to the sender.
    pub ignored: u64,
    /// Workers connected now.
    pub workers: u64,
    /// Tasks waiting for a worker now (re-executions included).
    pub queued: u64,
    /// Re-executions started.
    pub verifications: u64,
    /// Of those, started because a batch lacked only held results.
    pub forced: u64,
    /// Re-executions that agreed with the result they checked.
    pub verified: u64,
    /// Results that differed from their re-execution (each quarantined its worker).
    pub mismatches: u64,
    /// Results held for verification now.
    pub held: u64,
}
