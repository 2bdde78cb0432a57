//! coordinator: design loops, store, service and the arlequin CLI.
//!
//! # Layout
//! - [`irace`]: the numerical core of iterated racing (budget formulas, statistical tests,
//!   truncated normal sampling).
//! - [`summary`]: summary statistics of score samples.
//! - [`cli`]: the `arlequin` command line.

pub mod cli;
pub mod irace;
pub mod summary;
