//! The PFSM runtime (placeholder).
/// A running PFSM.
pub struct Pfsm;
