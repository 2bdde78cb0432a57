//! The pure numerical core of irace's iterated racing: budget arithmetic, race statistics and the truncated normal.
//!
//! Everything here follows irace's published algorithm (versions 1.07 to 4.x, with the choices
//! documented per function) and is written from its description, not from irace's code. The functions are pure: they
//! take numbers (and, for sampling, a [`UniformSource`]) and return numbers, so the design loop
//! that drives races, the result store and the sampling model can be built and tested on top of
//! them without any I/O.
//!
//! * [`budget`]: N_iter, N_min, B_j and N_j with its elitist fallbacks, and
//!   [`budget_checks`]: the minimum budget, the first-test check, budget accounting and pair
//!   counts.
//! * [`model_factors`]: the closed-form factors of the sampling model: elite weights, σ shrink,
//!   categorical update and cap, soft-restart factors.
//! * [`stat_test`]: the per-step race test (F-test with Conover post-hoc, the two-alive Wilcoxon
//!   rule, t-tests) and the end-of-race ranking, built on [`rank`],
//!   [`friedman`], [`wilcoxon`], [`two_alive`] and [`ttest`].
//! * [`tnorm`]: the truncated normal law and Robert's (1995) rejection sampler.
//! * [`draw`]: per-type numerical draws (uniform and model-based, log scale, ordinal) built on
//!   [`tnorm`].
//!
//! Cost matrices are slices of rows: one row per (instance, seed) pair, one column per alive
//! candidate. irace minimises cost.

pub mod budget;
pub mod budget_checks;
pub mod draw;
pub mod friedman;
pub mod iterated;
pub mod model;
pub mod model_factors;
pub mod race;
pub mod rank;
pub mod stat_test;
pub mod tnorm;
pub mod ttest;
pub mod two_alive;
pub mod wilcoxon;

#[cfg(test)]
mod testdata;

/// A source of uniform random numbers in `[0, 1)`.
///
/// The samplers of this module draw all their randomness through this trait, so the caller can
/// plug in its own deterministic generator (for example a seeded ChaCha stream). Any closure
/// `FnMut() -> f64` is a source.
pub trait UniformSource {
    /// Returns a number drawn uniformly from `[0, 1)`.
    fn uniform(&mut self) -> f64;
}

impl<F: FnMut() -> f64> UniformSource for F {
    fn uniform(&mut self) -> f64 {
        self()
    }
}

/// Errors of the statistical tests on malformed input.
#[derive(Debug, Clone, PartialEq)]
pub enum StatTestError {
    /// The cost matrix has no rows.
    NoRows,
    /// A row does not have as many columns as the first one.
    RaggedRow {
        /// Index of the offending row.
        row: usize,
        /// Its length.
        len: usize,
        /// The length of the first row.
        expected: usize,
    },
    /// The matrix has fewer candidate columns than the test needs.
    TooFewCandidates {
        /// Number of columns given.
        got: usize,
        /// Minimum number of columns the test needs.
        min: usize,
    },
    /// A cost is NaN or infinite (+Inf results are rejected before any test).
    NonFinite {
        /// Row of the value.
        row: usize,
        /// Column of the value.
        col: usize,
    },
    /// The confidence level is not strictly between 0 and 1.
    InvalidConfidence(f64),
    /// Two paired samples of different lengths.
    LengthMismatch {
        /// Length of the first sample.
        first: usize,
        /// Length of the second sample.
        second: usize,
    },
}

impl std::fmt::Display for StatTestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::NoRows => write!(f, "the cost matrix has no rows"),
            Self::RaggedRow { row, len, expected } => {
                write!(f, "row {row} has {len} columns, expected {expected}")
            }
            Self::TooFewCandidates { got, min } => {
                write!(
                    f,
                    "{got} candidate column(s), the test needs at least {min}"
                )
            }
            Self::NonFinite { row, col } => {
                write!(f, "cost at row {row}, column {col} is not finite")
            }
            Self::InvalidConfidence(c) => write!(f, "confidence {c} is not in (0, 1)"),
            Self::LengthMismatch { first, second } => {
                write!(f, "paired samples of lengths {first} and {second}")
            }
        }
    }
}

impl std::error::Error for StatTestError {}

/// Checks that `costs` is a non-empty rectangular matrix of finite values with at least
/// `min_cols` columns and returns `(rows, columns)`.
pub(crate) fn check_matrix<R: AsRef<[f64]>>(
    costs: &[R],
    min_cols: usize,
) -> Result<(usize, usize), StatTestError> {
    let first = costs.first().ok_or(StatTestError::NoRows)?;
    let k = first.as_ref().len();
    for (row, r) in costs.iter().enumerate() {
        let r = r.as_ref();
        if r.len() != k {
            return Err(StatTestError::RaggedRow {
                row,
                len: r.len(),
                expected: k,
            });
        }
        if let Some(col) = r.iter().position(|v| !v.is_finite()) {
            return Err(StatTestError::NonFinite { row, col });
        }
    }
    if k < min_cols {
        return Err(StatTestError::TooFewCandidates {
            got: k,
            min: min_cols,
        });
    }
    Ok((costs.len(), k))
}

/// Checks that `confidence` is in `(0, 1)` and returns `alpha = 1 - confidence`.
pub(crate) fn alpha_of(confidence: f64) -> Result<f64, StatTestError> {
    if confidence > 0.0 && confidence < 1.0 {
        Ok(1.0 - confidence)
    } else {
        Err(StatTestError::InvalidConfidence(confidence))
    }
}
