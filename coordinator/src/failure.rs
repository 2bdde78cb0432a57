//! A failure as a command reports it: the message a person reads and the exit status that
//! classifies it (2 bad input, 1 a run that failed, 130 interrupted, ...). The library's
//! long-running operations (studies, module generation glue) return it so that every front end
//! reports them the same way; `arlequin` prints the message and exits with the code.

/// What went wrong, and how the command ends.
#[derive(Debug)]
pub struct Failure {
    /// Exit code: 2 for bad input, 1 for a run that failed, 130 for an interruption.
    pub code: u8,
    /// What went wrong, printed after "error: ".
    pub message: String,
}

impl Failure {
    /// Bad input (exit code 2).
    pub fn usage(message: impl Into<String>) -> Self {
        Failure {
            code: 2,
            message: message.into(),
        }
    }

    /// A run that failed (exit code 1).
    pub fn run(message: impl Into<String>) -> Self {
        Failure {
            code: 1,
            message: message.into(),
        }
    }

    /// Interrupted by the user, everything done so far kept (exit code 130).
    pub fn interrupted(message: impl Into<String>) -> Self {
        Failure {
            code: 130,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for Failure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<anyhow::Error> for Failure {
    fn from(e: anyhow::Error) -> Self {
        Failure::run(format!("{e:#}"))
    }
}

impl From<proto::transport::TransportError> for Failure {
    /// Bad flags or files exit 2, a health endpoint that does not serve exits 1.
    fn from(e: proto::transport::TransportError) -> Self {
        Failure {
            code: if e.is_input() { 2 } else { 1 },
            message: e.to_string(),
        }
    }
}
