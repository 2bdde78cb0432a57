//! worker: the stateless evaluator of the distributed service.
//!
//! A worker will dial out to the coordinator, hold one bidirectional stream, receive batches of
//! evaluation keys within its credit and return their scores, running every simulation on a
//! blocking pool. It owns no state: any worker may run any key and return the same bits, because
//! an evaluation is a pure function of its key ([`sim_core::evaluate`]). Until the service
//! exists, this crate exposes that single entry point so that the dependency edge is in place.

/// Evaluates one key exactly as the coordinator's in-process evaluator does.
pub fn evaluate(key: &sim_core::EvalKey) -> Result<sim_core::Evaluation, sim_core::EvalError> {
    sim_core::evaluate(key)
}
