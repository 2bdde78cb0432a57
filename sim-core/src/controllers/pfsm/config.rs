//! The AutoMoDe configuration string (`--nstates 2 --s0 4 ...`): parser and printer.
//! (Placeholder; being written.)
use super::spec::FsmSpec;

/// An invalid configuration string.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ConfigError {
    /// What is wrong.
    pub message: String,
}

/// Parses a configuration string.
pub fn parse_config(_s: &str) -> Result<FsmSpec, ConfigError> {
    Err(ConfigError { message: "not yet implemented".into() })
}

/// Prints a PFSM as its canonical configuration string.
pub fn print_config(_f: &FsmSpec) -> String {
    String::new()
}
