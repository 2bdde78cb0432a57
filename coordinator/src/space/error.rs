//! [`SpaceError`]: everything that can be wrong with a parameter space, a parameter file, an
//! expression or a configuration, with messages that say where and what is allowed.

use sim_core::controllers::pfsm::ConfigError;

/// An invalid expression, parameter file, parameter space or configuration.
///
/// Every message names the place (line, parameter, expression column or configuration string)
/// and says what would be allowed, so it can be shown verbatim to a user.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpaceError {
    /// An expression that does not parse.
    #[error("expression `{text}`, column {column}: {message}")]
    Expr {
        /// The whole expression text.
        text: String,
        /// 1-based character column of the offending token (one past the end for an error at
        /// the end of the text).
        column: usize,
        /// What is wrong, and what would be allowed.
        message: String,
    },
    /// A problem in a parameter, forbidden or dependency file.
    #[error("line {line}: {message}")]
    Line {
        /// 1-based line number.
        line: usize,
        /// What is wrong (possibly the message of a nested error).
        message: String,
    },
    /// A problem with one parameter of a space, or with its value in a configuration.
    #[error("parameter `{name}`: {message}")]
    Param {
        /// The parameter's name.
        name: String,
        /// What is wrong, and what would be allowed.
        message: String,
    },
    /// A forbidden expression that refers to unknown parameters.
    #[error("forbidden expression {index} (`{expr}`): {message}")]
    Forbidden {
        /// 0-based position in [`ParamSpace::forbidden`](super::ParamSpace::forbidden).
        index: usize,
        /// The expression, printed as R.
        expr: String,
        /// What is wrong.
        message: String,
    },
    /// A problem with the space or configuration as a whole (digits, configuration length,
    /// a finite-state machine that the grammar cannot express).
    #[error("{message}")]
    Space {
        /// What is wrong, and what would be allowed.
        message: String,
    },
    /// The AutoMoDe configuration string built from a configuration was rejected by
    /// [`parse_config`](sim_core::controllers::pfsm::parse_config).
    #[error("configuration string `{config}`: {source}")]
    Automode {
        /// The configuration string.
        config: String,
        /// The parser's error.
        #[source]
        source: ConfigError,
    },
}

impl SpaceError {
    /// A [`SpaceError::Param`] error.
    pub(crate) fn param(name: &str, message: impl Into<String>) -> Self {
        SpaceError::Param {
            name: name.to_owned(),
            message: message.into(),
        }
    }

    /// A [`SpaceError::Space`] error.
    pub(crate) fn space(message: impl Into<String>) -> Self {
        SpaceError::Space {
            message: message.into(),
        }
    }

    /// A [`SpaceError::Line`] error.
    pub(crate) fn line(line: usize, message: impl Into<String>) -> Self {
        SpaceError::Line {
            line,
            message: message.into(),
        }
    }
}
